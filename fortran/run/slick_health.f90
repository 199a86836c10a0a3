!> Run-time health checks of the solver state, cheap enough to stay on in every run.
!>
!> A weakly compressible SPH run that goes wrong usually shows it some steps before it
!> produces NaN: a density far from the rest density, a Courant number past 1, particles
!> pushed through a plane, pairs collapsing onto each other (tensile instability), or a
!> neighbourhood that empties (the fluid flew apart) or swells (h ran away). Each check
!> names the step, the time, the particle and the limit it broke, and suggests a remedy.
!>
!> The O(N) checks run every step; those over the pairs or the planes every
!> `check_every` steps (they cost about as much as one pass over the pairs).
module slick_health
  use, intrinsic :: ieee_arithmetic, only: ieee_is_finite
  use slick_kinds, only: dp, wp, i8, message_length
  use slick_status, only: status_ok, status_unstable
  use slick_phases, only: phase_table, interaction_count, partner_receives
  use slick_particles, only: particle_set
  use slick_neighbours, only: pair_list
  use slick_boundary, only: plane_set, distance_to_plane
  implicit none
  private
  public :: health_limits, health_record, check_health

  !> What a healthy state stays within; set from the case's &checks group.
  type :: health_limits
    real(dp) :: density_tolerance = 0.5_dp    !< largest |rho/rho0 - 1|
    real(dp) :: courant_limit = 1.0_dp        !< largest dt (c + |v|) / h
    real(dp) :: kinematic_viscosity = 0.0_dp  !< m2/s, for the viscous limit (0: none)
    real(dp) :: min_neighbours = 4.0_dp       !< fewest neighbours per particle, on average
    real(dp) :: max_neighbours = 200.0_dp     !< most neighbours per particle, on average
    real(dp) :: min_spacing = 0.0_dp          !< m, closest two particles may come
    real(dp) :: domain_margin = 0.0_dp        !< m, how far behind a plane a centre may be
    integer :: check_every = 10               !< steps between the pair and plane checks
  end type health_limits

  !> The extremes the checks saw, reported in the run's summary.
  type :: health_record
    real(dp) :: max_density_deviation = 0.0_dp  !< largest |rho/rho0 - 1|
    real(dp) :: max_courant = 0.0_dp
    real(dp) :: min_pair_distance = huge(1.0_dp)  !< m
    real(dp) :: min_mean_neighbours = huge(1.0_dp)
    real(dp) :: max_mean_neighbours = 0.0_dp
  end type health_record

  !> A check that failed: the particle it names (0: the particles as a whole), what
  !> broke and what to change.
  type :: health_failure
    logical :: failed = .false.
    integer :: culprit = 0
    character(len=message_length) :: what = '', remedy = ''
  end type health_failure

contains

  !> Check the state after `step` steps (time `time`, s). On failure `status` is
  !> status_unstable and `message` says what broke, where, and what to change.
  subroutine check_health(limits, phases, particles, pairs, planes, time_step, step, time, &
                          record, status, message)
    type(health_limits), intent(in) :: limits
    type(phase_table), intent(in) :: phases
    type(particle_set), intent(in) :: particles
    type(pair_list), intent(in) :: pairs
    type(plane_set), intent(in) :: planes
    real(dp), intent(in) :: time_step, time
    integer, intent(in) :: step
    type(health_record), intent(inout) :: record
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    type(health_failure) :: failure
    character(len=32) :: who
    character(len=64) :: where

    status = status_ok
    message = ''
    call check_particles(limits, phases%rest_density, particles, time_step, record, failure)
    if (.not. failure%failed .and. limits%check_every >= 1) then
      if (mod(step, limits%check_every) == 0) then
        call check_planes(limits, planes, particles, failure)
        if (.not. failure%failed) call check_pairs(limits, pairs, particles, record, failure)
      end if
    end if
    if (.not. failure%failed) return
    status = status_unstable
    write (where, '(a,i0,a,es10.3,a)') 'unstable at step ', step, ' (t = ', time, ' s)'
    if (failure%culprit > 0) then
      write (who, '(a,i0)') ', particle ', particles%id(failure%culprit)
    else
      who = ''
    end if
    message = trim(where)//trim(who)//': '//trim(failure%what)//'; '//trim(failure%remedy)
  end subroutine check_health

  !> Every step, in one pass over the moving particles: finite values, a positive h, the
  !> density within its tolerance, the Courant number and the viscous limit.
  subroutine check_particles(limits, rest_density, particles, time_step, record, failure)
    type(health_limits), intent(in) :: limits
    real(dp), intent(in) :: rest_density(:)
    type(particle_set), intent(in) :: particles
    real(dp), intent(in) :: time_step
    type(health_record), intent(inout) :: record
    type(health_failure), intent(inout) :: failure
    integer :: a, n, worst_density, worst_courant, smallest_h
    real(dp) :: deviation, courant, finite_sum, local, h_min, off
    character(len=message_length) :: detail
    ! One pass over the particles for every per-step check: this runs after each step.
    ! Threads share it; the reductions are sums (only finiteness is asked of it), maxima
    ! and minima, whose values no order changes. The particle to name is looked for
    ! only when a check fails.
    n = particles%moving
    finite_sum = 0.0_dp
    deviation = 0.0_dp
    courant = 0.0_dp
    h_min = huge(1.0_dp)
    associate (p => particles)
      !$omp parallel do schedule(static) private(off, local) &
      !$omp reduction(+:finite_sum) reduction(max:deviation, courant) reduction(min:h_min)
      do a = 1, n
        ! A NaN or Inf anywhere makes the sum non-finite.
        finite_sum = finite_sum + (sum(real(p%pos(a, :), dp)) + sum(real(p%vel(a, :), dp)) &
                                   + p%density(a) + p%smoothing_length(a))
        off = abs(p%density(a) / rest_density(p%phase(a)) - 1.0_dp)
        deviation = max(deviation, off)
        local = (p%sound_speed(a) + norm2(real(p%vel(a, :), dp))) / p%smoothing_length(a)
        courant = max(courant, local)
        h_min = min(h_min, real(p%smoothing_length(a), dp))
      end do
      !$omp end parallel do
      worst_density = 1
      worst_courant = 1
      smallest_h = 1
      if (deviation > limits%density_tolerance) then
        do worst_density = 1, n - 1
          if (abs(p%density(worst_density) / rest_density(p%phase(worst_density)) - 1.0_dp) &
              == deviation) exit
        end do
      end if
      if (courant * time_step > limits%courant_limit) then
        do worst_courant = 1, n - 1
          if ((p%sound_speed(worst_courant) + norm2(real(p%vel(worst_courant, :), dp))) &
              / p%smoothing_length(worst_courant) == courant) exit
        end do
      end if
      courant = courant * time_step

      if (.not. ieee_is_finite(finite_sum)) then
        do a = 1, n
          if (.not. all(ieee_is_finite([real(p%pos(a, :), dp), real(p%vel(a, :), dp), &
                                        real([p%density(a), p%smoothing_length(a)], dp)]))) exit
        end do
        call fail(failure, a, 'its position, velocity, density or smoothing length is not '// &
                  'finite (the run diverged)', 'reduce time_step or raise av_alpha')
        return
      end if
      if (h_min <= 0.0_dp) then
        write (detail, '(a,es10.3,a)') 'its smoothing length fell to ', h_min, ' m'
        smallest_h = first_with_h(particles, h_min)
        call fail(failure, smallest_h, detail, &
                  'reduce time_step or set variable_smoothing = .false.')
        return
      end if

      record%max_density_deviation = max(record%max_density_deviation, deviation)
      if (deviation > limits%density_tolerance) then
        write (detail, '(a,es10.3,a,f0.1,a,f0.3,a)') 'density ', p%density(worst_density), &
          ' kg/m3 is ', 100.0_dp * deviation, ' % off the rest density (&checks '// &
          'density_tolerance = ', limits%density_tolerance, ')'
        call fail(failure, worst_density, detail, 'reduce time_step, or raise eos_b (a '// &
                  'stiffer fluid) or av_alpha')
        return
      end if

      record%max_courant = max(record%max_courant, courant)
      if (courant > limits%courant_limit) then
        write (detail, '(a,f0.3,a,f0.3,a)') 'dt (c + |v|) / h = ', courant, &
          ' exceeds &checks courant_limit = ', limits%courant_limit, ' (the CFL limit)'
        call fail(failure, worst_courant, detail, 'reduce time_step, or set time_step = 0 '// &
                  'to choose it from the CFL limit')
        return
      end if
      if (limits%kinematic_viscosity > 0.0_dp) then
        if (time_step > 0.125_dp * h_min**2 / limits%kinematic_viscosity) then
          write (detail, '(a,es10.3,a)') 'time_step exceeds the viscous limit '// &
            '0.125 h^2 / nu = ', 0.125_dp * h_min**2 / limits%kinematic_viscosity, ' s'
          smallest_h = first_with_h(particles, h_min)
          call fail(failure, smallest_h, detail, &
                    'reduce time_step or set laminar_viscosity = .false.')
          return
        end if
      end if
    end associate
  end subroutine check_particles

  !> Every check_every steps: no centre well behind a plane.
  subroutine check_planes(limits, planes, particles, failure)
    type(health_limits), intent(in) :: limits
    type(plane_set), intent(in) :: planes
    type(particle_set), intent(in) :: particles
    type(health_failure), intent(inout) :: failure
    integer :: a, k, n, plane
    real(dp) :: deepest
    character(len=message_length) :: detail
    ! Planes: a centre well behind one has been pushed through it.
    n = particles%moving
    do plane = 1, planes%count
      deepest = huge(1.0_dp)
      !$omp parallel do schedule(static) reduction(min:deepest)
      do k = 1, n
        deepest = min(deepest, distance_to_plane(planes%point(:, plane), &
                                                 planes%normal(:, plane), particles%pos, k))
      end do
      !$omp end parallel do
      if (-deepest > limits%domain_margin) then
        do a = 1, n - 1
          if (distance_to_plane(planes%point(:, plane), planes%normal(:, plane), &
                                particles%pos, a) == deepest) exit
        end do
        write (detail, '(a,es10.3,a,i0,a)') 'its centre is ', -deepest, ' m behind plane ', &
          plane, ' (the particle left the domain)'
        call fail(failure, a, detail, 'reduce time_step')
        return
      end if
    end do
  end subroutine check_planes

  !> Every check_every steps: the closest pair, and the mean count of neighbours.
  subroutine check_pairs(limits, pairs, particles, record, failure)
    type(health_limits), intent(in) :: limits
    type(pair_list), intent(in) :: pairs
    type(particle_set), intent(in) :: particles
    type(health_record), intent(inout) :: record
    type(health_failure), intent(inout) :: failure
    integer :: a, b, kind, n, pair
    real(dp) :: closest, mean
    real(wp) :: shortest
    integer(i8) :: inside
    character(len=message_length) :: detail
    ! Pairs: the closest two particles, and the neighbours within the support (W > 0).
    n = particles%moving
    closest = huge(1.0_dp)
    mean = 0.0_dp
    a = 0
    b = 0
    do kind = 1, interaction_count
      associate (block => pairs%block(kind))
        if (block%count == 0) cycle
        shortest = huge(1.0_wp)
        inside = 0
        !$omp parallel do schedule(static) reduction(min:shortest) reduction(+:inside)
        do pair = 1, block%count
          shortest = min(shortest, block%r(pair))
          inside = inside + merge(1, 0, block%w(pair) > 0.0_wp)
        end do
        !$omp end parallel do
        if (shortest < closest) then
          closest = shortest
          pair = findloc(block%r(1:block%count), shortest, dim=1)
          a = block%i(pair)
          b = block%j(pair)
        end if
        ! A pair is a neighbour of both its particles, or only of the moving one.
        mean = mean + merge(2, 1, partner_receives(kind)) * real(inside, dp)
      end associate
    end do
    if (a == 0) return
    record%min_pair_distance = min(record%min_pair_distance, closest)
    if (closest < limits%min_spacing) then
      write (detail, '(a,i0,a,es10.3,a,es10.3,a)') 'it and particle ', particles%id(b), ' are ', &
        closest, ' m apart, under &checks min_spacing_ratio x particle_spacing = ', &
        limits%min_spacing, ' m (particles clumping: tensile instability)'
      call fail(failure, a, detail, 'raise smoothing_ratio or av_alpha, or reduce time_step')
      return
    end if
    mean = mean / real(max(n, 1), dp)
    record%min_mean_neighbours = min(record%min_mean_neighbours, mean)
    record%max_mean_neighbours = max(record%max_mean_neighbours, mean)
    if (mean < limits%min_neighbours) then
      write (detail, '(a,f0.2,a,f0.2,a)') 'the particles have ', mean, &
        ' neighbours on average, under &checks min_neighbours = ', limits%min_neighbours, &
        ' (the fluid flew apart or h collapsed)'
      call fail(failure, 0, detail, 'reduce time_step, raise smoothing_ratio, or with few '// &
                'particles across the column reduce particle_spacing')
    else if (mean > limits%max_neighbours) then
      write (detail, '(a,f0.2,a,f0.2,a)') 'the particles have ', mean, &
        ' neighbours on average, over &checks max_neighbours = ', limits%max_neighbours, &
        ' (the smoothing length ran away)'
      call fail(failure, 0, detail, 'reduce time_step or set variable_smoothing = .false.')
    end if
  end subroutine check_pairs

  !> The first moving particle whose smoothing length is h.
  integer function first_with_h(particles, h)
    type(particle_set), intent(in) :: particles
    real(dp), intent(in) :: h
    do first_with_h = 1, particles%moving - 1
      if (particles%smoothing_length(first_with_h) == h) exit
    end do
  end function first_with_h

  !> A check failed: particle `culprit` (0: the particles as a whole), by its place in the
  !> scene as built, broke `what`; `remedy` is what to change.
  pure subroutine fail(failure, culprit, what, remedy)
    type(health_failure), intent(inout) :: failure
    integer, intent(in) :: culprit
    character(len=*), intent(in) :: what, remedy
    failure%failed = .true.
    failure%culprit = culprit
    failure%what = what
    failure%remedy = remedy
  end subroutine fail

end module slick_health
