!> The driver of the SPH equations: kernel values on the pairs, the CSPM density (Eq. 4),
!> the Tait equation of state of each phase, and the rates of change of density (Eq. 1),
!> velocity (Eq. 2 with the artificial viscosity of Eq. 6) and smoothing length (Eq. 5).
!>
!> The pair terms themselves are in slick_pair_loops; this module chooses their loops
!> (start_scheme, before the time loop), runs them over the pair blocks, and adds what
!> is per particle (the CSPM division, gravity, Eq. 5).
!>
!> Threads and the order of sums: a pair adds to both its particles, and the particles
!> of a pair lie in one band of cells or in two neighbouring ones (slick_neighbours).
!> The even bands run first, in parallel, then the odd bands: no two threads ever add
!> to one particle at once, and each particle receives its shares in the same order for
!> any number of threads, so the results agree to the last bit.
module slick_equations
  use slick_kinds, only: dp, hp, wp, i8, dims
  !$ use omp_lib, only: omp_get_num_threads, omp_get_thread_num
  use slick_kernels, only: kernel_value, kernel_on_pairs
  use slick_model, only: sph_model
  use slick_phases, only: phase_table, interaction_count, interaction_same_fluid, &
                          interaction_axis, partner_receives, phase_acting_as
  use slick_particles, only: particle_set
  use slick_neighbours, only: pair_list
  use slick_level_coupling, only: level_coupling, couple_levels, couple_nowhere, &
                                  couple_across_levels
  use slick_pair_loops, only: pair_loop_of, run_pair_loop, shepard_sums, pair_field_count, &
                              pair_sum_count, field_mass, field_density, field_sound_speed, &
                              field_pressure, field_pressure_over_rho2, field_rest_pressure, &
                              field_volume, field_kinematic_viscosity, field_viscosity, &
                              field_abscissa, field_velocity, sum_drho, sum_pressure, &
                              sum_force, sum_moment
  use slick_geometry, only: geometries, section_measure
  use slick_hydrostatic_split, only: rest_state
  use slick_tait, only: tait_pressure, tait_sound_speed
  implicit none
  private
  public :: rate_set, start_scheme, evaluate_kernels, renormalise_density
  public :: equation_of_state, compute_rates
  public :: thread_share

  !> Rates of change of the moving particles, the sums they come from, and the
  !> per-particle values every pair uses.
  type :: rate_set
    !> The pair loop of each interaction, chosen by start_scheme.
    integer :: loop(interaction_count) = 0
    real(hp), allocatable :: density(:)              !< kg/m3/s
    real(hp), allocatable :: acceleration(:, :)      !< m/s2
    real(hp), allocatable :: smoothing_length(:)     !< m/s
    !> m/s, the particle shifting's drift of each moving particle (allocated with
    !> shifting only): positions move at the velocity plus it.
    real(hp), allocatable :: shift(:, :)
    real(hp), allocatable :: spread(:)   !< the shifting's position divergence, work space
    real(wp) :: shift_speed = 0.0_wp     !< m/s, A times the largest speed, this step's
    !> The pair sums of the moving particles (slick_pair_loops' PAIR_SUMS: Eq. 1's rate,
    !> the pressure part of the acceleration, the viscous part, and the kernel-gradient
    !> first moments that the CSPM correction divides the pressure part by), one column
    !> per particle.
    real(hp), allocatable :: sums(:, :)
    !> What every pair of a particle reads of it (slick_pair_loops' PAIR_FIELDS), one
    !> column per particle, for all particles (fixed too).
    real(wp), allocatable :: fields(:, :)
    real(wp), allocatable :: volume(:)     !< m / rho, as the pair sums weigh it
    !> The hydrostatic split (rest_state), per particle: the weight that the water's
    !> pressure at rest (left out of the pressure sums) balances, N/m3; zero without
    !> the split.
    real(wp), allocatable :: rest_weight(:)
    !> Each particle's mass over its geometry's measure (slick_geometry), the mass the
    !> pair sums weigh it with: its mass in a planar section; in the circular slick its
    !> ring's mass per unit length, m / (2 pi r), that of its cell of the meridian plane.
    real(wp), allocatable :: pair_mass(:)
    logical :: fixed_ready = .false.             !< the fixed particles' values are set
    !> Where levels of resolution meet, the particles whose pressure sum is coupled.
    type(level_coupling) :: coupling
  end type rate_set

  ! 1/r per particle is softened to r / (r^2 + axis_softening h^2): the guard of Eq. 6
  ! against coincident particles, here against a particle on the axis.
  real(wp), parameter :: axis_softening = 0.01_wp

contains

  !> Choose the pair loops of the model and allocate the rates of `particles`. A term
  !> the model does not use gets a loop without it.
  subroutine start_scheme(model, particles, rates)
    type(sph_model), intent(in) :: model
    type(particle_set), intent(in) :: particles
    type(rate_set), intent(out) :: rates
    integer :: kind, n
    do kind = 1, interaction_count
      rates%loop(kind) = pair_loop_of(model, kind)
    end do
    n = particles%moving
    allocate (rates%density(n), rates%acceleration(n, dims), rates%smoothing_length(n), &
              rates%sums(pair_sum_count, n))
    if (model%shifting > 0.0_wp) allocate (rates%shift(n, dims), rates%spread(n))
    n = particles%count
    allocate (rates%fields(pair_field_count, n), rates%volume(n), rates%rest_weight(n))
    rates%rest_weight = 0.0_wp
    allocate (rates%pair_mass(n))
    rates%fixed_ready = .false.

  end subroutine start_scheme

  !> Separation, mean smoothing length h_ab = (h_a + h_b)/2, W and (dW/dr)/r of every
  !> pair for the current positions.
  subroutine evaluate_kernels(model, pos, h, pairs)
    type(sph_model), intent(in) :: model
    real(hp), intent(in) :: pos(:, :)
    real(wp), intent(in) :: h(:)
    type(pair_list), intent(inout) :: pairs
    integer :: kind, lo, hi
    do kind = 1, interaction_count
      associate (b => pairs%block(kind))
        if (b%count == 0) cycle
        ! Each thread takes one contiguous share of the pairs.
        !$omp parallel private(lo, hi)
        call thread_share(b%count, lo, hi)
        call pair_geometry(lo, hi, size(pos, 1), size(b%sep, 1), b%i, b%j, pos, h, b%sep, &
                           b%r, b%h)
        call kernel_on_pairs(model%kernel, dims, b%r(lo:hi), b%h(lo:hi), b%w(lo:hi), &
                             b%gradient(lo:hi))
        !$omp end parallel
      end associate
    end do
  end subroutine evaluate_kernels

  !> Separation and mean smoothing length of pairs lo..hi of the `rows` pairs (i, j) of
  !> particles 1..n. Explicit shapes, for the reason of the pair loops
  !> (slick_pair_loops); whole arrays, since a section would be copied in and out.
  pure subroutine pair_geometry(lo, hi, n, rows, i, j, pos, h, sep, r, h_ab)
    integer, intent(in) :: lo, hi, n, rows, i(rows), j(rows)
    real(hp), intent(in) :: pos(n, dims)
    real(wp), intent(in) :: h(n)
    real(wp), intent(inout) :: sep(rows, dims), r(rows), h_ab(rows)
    integer :: k, d
    real(wp) :: component, r2
    do k = lo, hi
      r2 = 0.0_wp
      do d = 1, dims
        component = real(pos(i(k), d) - pos(j(k), d), wp)
        sep(k, d) = component
        r2 = r2 + component**2
      end do
      r(k) = sqrt(r2)
      h_ab(k) = 0.5_wp * (h(i(k)) + h(j(k)))
    end do
  end subroutine pair_geometry

  !> Eq. 4: rho_a* = sum_b m_b W_ab / sum_b (m_b / rho_b) W_ab over the particles of a's
  !> own fluid, the particle's own term W(0, h_a) included in both sums. Other phases
  !> do not enter: the density of one fluid is not smoothed into another's.
  subroutine renormalise_density(model, particles, pairs, rates)
    type(sph_model), intent(in) :: model
    type(particle_set), intent(inout) :: particles
    type(pair_list), intent(in) :: pairs
    type(rate_set), intent(inout) :: rates
    integer :: n, a, first, last
    real(wp) :: self

    n = particles%moving
    ! The numerator and denominator are summed in the density and moment rates, which
    ! compute_rates clears before it uses them.
    associate (b => pairs%block(interaction_same_fluid), numerator => rates%density, &
               denominator => rates%smoothing_length)
      !$omp parallel private(a, first, last, self)
      !$omp do schedule(static)
      do a = 1, n
        rates%pair_mass(a) = pair_mass_of(model, particles, a)
        rates%volume(a) = rates%pair_mass(a) / particles%density(a)
        numerator(a) = 0.0_hp
        denominator(a) = 0.0_hp
      end do
      !$omp end do
      call by_bands(pairs%bands, b%band_group_start, interaction_same_fluid, sums)
      call thread_share(n, first, last)
      do a = first, last
        self = real(kernel_value(model%kernel, dims, 0.0_dp, &
                                 real(particles%smoothing_length(a), dp)), wp)
        particles%density(a) = real((numerator(a) + rates%pair_mass(a) * self) &
                                    / (denominator(a) + rates%volume(a) * self), wp)
      end do
      !$omp end parallel
    end associate

  contains

    subroutine sums(kind, first_group, last_group)
      integer, intent(in) :: kind, first_group, last_group
      associate (b => pairs%block(kind))
        call shepard_sums(first_group, last_group, b%group_start, b%i, b%j, b%w, &
                          rates%pair_mass, rates%volume, rates%density, rates%smoothing_length)
      end associate
    end subroutine sums

  end subroutine renormalise_density

  !> Inside a parallel region: `work` over the groups of each band, the even bands first
  !> and then the odd ones (see the module's header).
  !> `kind` is handed on to `work` (a private variable of the region must not reach an
  !> internal procedure by host association: that would be the shared original).
  subroutine by_bands(bands, band_group_start, kind, work)
    integer, intent(in) :: bands, band_group_start(:), kind
    interface
      subroutine work(kind, first_group, last_group)
        integer, intent(in) :: kind, first_group, last_group
      end subroutine work
    end interface
    integer :: colour, band, first, last
    ! Each thread takes the bands whose first group lies in its share of all the groups:
    ! a run of neighbouring bands with about as many particles as the other threads'. A
    ! thin slick has short bands, and threads taking bands in turn would write to the
    ! same cache lines at every band's edge.
    call thread_share(band_group_start(bands + 1) - 1, first, last)
    do colour = 1, 2
      do band = colour, bands, 2
        if (band_group_start(band) < first .or. band_group_start(band) > last) cycle
        if (band_group_start(band + 1) > band_group_start(band)) &
          call work(kind, band_group_start(band), band_group_start(band + 1) - 1)
      end do
      !$omp barrier
    end do
  end subroutine by_bands

  !> Pressure and sound speed of the moving particles, each phase with its own EOS.
  subroutine equation_of_state(phases, particles)
    type(phase_table), intent(in) :: phases
    type(particle_set), intent(inout) :: particles
    integer :: p, a
    do p = 1, phases%count
      if (.not. phases%moves(p)) cycle
      associate (rho0 => phases%rest_density(p), b => phases%eos_b(p), &
                 gamma => phases%eos_gamma(p), tension => phases%tension(p))
        ! Threaded although it is O(N): a serial pass here leaves the other thread
        ! waiting for a measurable part of a step.
        !$omp parallel do schedule(static)
        do a = particles%first(p), particles%last(p)
          particles%pressure(a) = tait_pressure(rho0, b, gamma, particles%density(a))
          if (.not. tension) particles%pressure(a) = max(0.0_wp, particles%pressure(a))
          particles%sound_speed(a) = tait_sound_speed(rho0, b, gamma, particles%density(a))
        end do
        !$omp end parallel do
      end associate
    end do
  end subroutine equation_of_state

  !> Rates of the moving particles from the current state (pressure and sound speed must
  !> be up to date): each interaction's pair loop over its block, then the per-particle
  !> parts.
  subroutine compute_rates(model, phases, particles, pairs, rates)
    type(sph_model), intent(in) :: model
    type(phase_table), intent(in) :: phases
    type(particle_set), intent(in) :: particles
    type(pair_list), intent(in) :: pairs
    type(rate_set), intent(inout) :: rates
    integer :: n, a, kind, first, last
    real(hp) :: gravity

    n = particles%moving
    gravity = real(model%gravity, hp)
    ! One parallel region for the whole evaluation: each barrier between its parts costs
    ! a thread's wake-up on a busy machine.
    !$omp parallel private(a, kind, first, last)
    call start_rates(model, phases, particles, rates)
    do kind = 1, interaction_count
      if (pairs%block(kind)%count == 0) cycle
      if (partner_receives(kind)) then
        call by_bands(pairs%bands, pairs%block(kind)%band_group_start, kind, loop_over)
      else
        ! The partner receives nothing: any split of the groups is race-free.
        call thread_share(pairs%block(kind)%groups, first, last)
        call loop_over(kind, first, last)
        !$omp barrier
      end if
    end do

    if (model%coupling_scope /= couple_nowhere) &
      call couple_levels(rates%coupling, model%coupling_scope, pairs, particles%level, n, &
                         rates%volume, particles%density, &
                         rates%fields(field_pressure_over_rho2, :), &
                         model%uncoupled_surface, particles%smoothing_length, &
                         rates%sums(sum_pressure:sum_pressure + dims - 1, :))

    !$omp do schedule(static)
    do a = 1, n
      associate (pressure => rates%sums(sum_pressure:sum_pressure + dims - 1, a), &
                 force => rates%sums(sum_force:sum_force + dims - 1, a), &
                 moment => rates%sums(sum_moment:sum_moment + dims - 1, a))
        if (model%cspm_gradient) then
          rates%acceleration(a, :) = force + pressure &
                                     / max(moment, real(model%moment_floor, hp))
        else
          rates%acceleration(a, :) = force + pressure
        end if
      end associate
      rates%density(a) = rates%sums(sum_drho, a)
      rates%acceleration(a, dims) = rates%acceleration(a, dims) - gravity
      if (model%split%depth > 0.0_dp) rates%acceleration(a, dims) = &
        rates%acceleration(a, dims) + rates%rest_weight(a) / particles%density(a)
      ! Eq. 5: dh/dt = -(1/n_d) (h/rho) d rho/dt.
      if (model%variable_smoothing) then
        rates%smoothing_length(a) = -(particles%smoothing_length(a) &
                                      / (dims * particles%density(a))) * rates%density(a)
      else
        rates%smoothing_length(a) = 0.0_hp
      end if
    end do
    !$omp end do
    if (allocated(rates%shift)) call shift_particles(model, particles, pairs, rates)
    if (geometries(model%geometry)%section_smoothing .and. model%variable_smoothing) &
      call meridian_smoothing_rate(model, particles, rates)
    !$omp end parallel

  contains

    subroutine loop_over(kind, first_group, last_group)
      integer, intent(in) :: kind, first_group, last_group
      call run_pair_loop(rates%loop(kind), model, first_group, last_group, &
                         pairs%block(kind), rates%fields, rates%sums)
    end subroutine loop_over

  end subroutine compute_rates

  !> Inside a parallel region: the particle shifting's drift of every moving particle
  !> (rates%shift, m/s), -A U h grad C with grad C = sum_b V_b grad_a W_ab over every
  !> partner (both fluids, the walls, the symmetry plane's particles: an interface and a
  !> wall are inside the fluid, a free surface is not) and U the largest speed of the
  !> moving particles at the step's start (Sun et al. 2017's delta-plus SPH, -CFL Ma
  !> (2h)^2 grad C per step, is A = 4: over a step the particles are moved down grad C in
  !> proportion to the way the flow goes, and a fluid at rest, moving at its noise, hardly
  !> at all). Cut near a free surface, where C falls for want of partners rather than
  !> for disorder: in full from a position divergence -sum_b V_b |x_ab|^2
  !> (dW/dr)/r of shift_inside of the lattice's, nothing below shift_outside (0.63 of it
  !> on the lattice's surface row with the cubic spline at h = 1.3 dx, 0.94 on the row
  !> below, 0.95-1.0 inside a disordered fluid). Where levels meet (a partner of another
  !> level) C's gradient is the lattices' mismatch, and there is no drift. Its own pass
  !> over the pairs, in their order (the same bits for any thread count), so that a case
  !> without shifting runs the pair loops it had. docs/model.md, "Particle shifting".
  subroutine shift_particles(model, particles, pairs, rates)
    type(sph_model), intent(in) :: model
    type(particle_set), intent(in) :: particles
    type(pair_list), intent(in) :: pairs
    type(rate_set), intent(inout) :: rates
    real(wp), parameter :: shift_outside = 0.92_wp, shift_inside = 0.98_wp
    real(wp) :: share, largest
    integer :: a, b, c, k, kind
    !$omp single
    largest = 0.0_wp
    do a = 1, particles%moving
      largest = max(largest, norm2(particles%vel(a, :)))
    end do
    rates%shift_speed = model%shifting * largest
    rates%shift = 0.0_hp
    rates%spread = 0.0_hp
    do kind = 1, interaction_count
      associate (block => pairs%block(kind))
        do k = 1, block%count
          a = block%i(k)
          b = block%j(k)
          rates%shift(a, :) = rates%shift(a, :) + rates%volume(b) * block%sep(k, :) &
                              * block%gradient(k)
          rates%spread(a) = rates%spread(a) - rates%volume(b) * block%r(k)**2 &
                            * block%gradient(k)
          if (b > particles%moving) cycle
          rates%shift(b, :) = rates%shift(b, :) - rates%volume(a) * block%sep(k, :) &
                              * block%gradient(k)
          rates%spread(b) = rates%spread(b) - rates%volume(a) * block%r(k)**2 &
                            * block%gradient(k)
        end do
      end associate
    end do
    !$omp end single
    !$omp do schedule(static)
    do a = 1, particles%moving
      share = min(max((real(rates%spread(a), wp) / model%full_spread - shift_outside) &
                      / (shift_inside - shift_outside), 0.0_wp), 1.0_wp)
      rates%shift(a, :) = -real(share * rates%shift_speed * particles%smoothing_length(a), &
                                hp) * rates%shift(a, :)
    end do
    !$omp end do
    if (model%coupling_scope == couple_across_levels) then
      !$omp do schedule(static)
      do c = 1, size(rates%coupling%particle)
        rates%shift(rates%coupling%particle(c), :) = 0.0_hp
      end do
      !$omp end do
    end if
  end subroutine shift_particles

  !> Inside a parallel region, for the circular slick with Eq. 5: h follows a particle's
  !> area in the meridian plane (its neighbours there), whose rate is the divergence in
  !> (r, z) alone, -(1/rho) d rho/dt - v_r / r; the ring's own growth v_r / r is taken
  !> back out of the rate compute_rates gave, 1/r softened within a fraction of h of the
  !> axis as Eq. 6 softens 1/|x_ab|.
  subroutine meridian_smoothing_rate(model, particles, rates)
    type(sph_model), intent(in) :: model
    type(particle_set), intent(in) :: particles
    type(rate_set), intent(inout) :: rates
    integer :: a
    real(wp) :: r, h
    !$omp do schedule(static)
    do a = 1, particles%moving
      r = real(particles%pos(a, 1), wp) - model%axis_x
      h = particles%smoothing_length(a)
      rates%smoothing_length(a) = rates%smoothing_length(a) &
        - real(0.5_wp * h * particles%vel(a, 1) * r / (r**2 + axis_softening * h**2), hp)
    end do
    !$omp end do
  end subroutine meridian_smoothing_rate

  !> Particle a's mass over its geometry's measure: its mass in a planar section, its
  !> ring's mass per unit length m / (2 pi |r|) in the circular slick.
  pure real(wp) function pair_mass_of(model, particles, a)
    type(sph_model), intent(in) :: model
    type(particle_set), intent(in) :: particles
    integer, intent(in) :: a
    ! A planar section's measure is 1: its mass as it is, without a call to the geometry
    ! per particle and step.
    if (geometries(model%geometry)%unit_measure) then
      pair_mass_of = particles%mass(a)
    else
      pair_mass_of = particles%mass(a) / real(section_measure(model%geometry, &
        real(particles%pos(a, 1), dp) - model%axis_x), wp)
    end if
  end function pair_mass_of

  !> Inside a parallel region: compute once per particle what every pair of it would
  !> otherwise recompute (P/rho^2, the volume m/rho, the viscosities), and clear the sums.
  !> Fixed particles keep their density, so theirs are computed once: with still water
  !> they are most of the particles.
  subroutine start_rates(model, phases, particles, rates)
    type(sph_model), intent(in) :: model
    type(phase_table), intent(in) :: phases
    type(particle_set), intent(in) :: particles
    type(rate_set), intent(inout) :: rates
    integer :: n, a, images
    n = particles%moving
    if (.not. rates%fixed_ready) n = particles%count
    !$omp do schedule(static)
    do a = 1, n
      call per_particle(a, particles%phase(a))
      if (a <= particles%moving) rates%sums(:, a) = 0.0_hp
    end do
    !$omp end do
    ! The circular slick's axis images change with the particles they mirror, and take
    ! those particles' viscosity.
    images = phase_acting_as(phases, interaction_axis)
    if (images > 0) then
      !$omp do schedule(static)
      do a = particles%first(images), particles%last(images)
        call per_particle(a, particles%phase(max(particles%image_of(a), 1)))
      end do
      !$omp end do
    end if
    !$omp single
    rates%fixed_ready = .true.
    !$omp end single

  contains

    !> Particle a's values, with the viscosity of phase `phase`.
    subroutine per_particle(a, phase)
      integer, intent(in) :: a, phase
      real(wp) :: rest_pressure, viscosity
      rates%pair_mass(a) = pair_mass_of(model, particles, a)
      rates%volume(a) = rates%pair_mass(a) / particles%density(a)
      rest_pressure = 0.0_wp
      if (model%split%depth > 0.0_dp) call rest_state(model%split, &
        real(particles%pos(a, dims), dp), rest_pressure, rates%rest_weight(a))
      viscosity = real(phases%viscosity(phase), wp)
      associate (f => rates%fields(:, a))
        f(field_mass) = rates%pair_mass(a)
        f(field_density) = particles%density(a)
        f(field_sound_speed) = particles%sound_speed(a)
        f(field_pressure) = particles%pressure(a)
        f(field_pressure_over_rho2) = (particles%pressure(a) - rest_pressure) &
                                      / particles%density(a)**2
        f(field_rest_pressure) = rest_pressure
        f(field_volume) = rates%volume(a)
        f(field_kinematic_viscosity) = viscosity / particles%density(a)
        f(field_viscosity) = viscosity
        f(field_abscissa) = real(particles%pos(a, 1), wp)
        f(field_velocity:field_velocity + dims - 1) = particles%vel(a, :)
      end associate
    end subroutine per_particle

  end subroutine start_rates

  !> The share lo..hi of 1..n that the calling OpenMP thread takes (all of it outside a
  !> parallel region or without OpenMP).
  subroutine thread_share(n, lo, hi)
    integer, intent(in) :: n
    integer, intent(out) :: lo, hi
    integer :: threads, t
    threads = 1
    t = 0
    !$ threads = omp_get_num_threads()
    !$ t = omp_get_thread_num()
    lo = int(int(n, i8) * t / threads) + 1
    hi = int(int(n, i8) * (t + 1) / threads)
  end subroutine thread_share

end module slick_equations
