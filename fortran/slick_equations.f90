!> The SPH equations: kernel values on the pairs, CSPM density (Eq. 4), the Tait equation
!> of state, and the rates of change of density (Eq. 1), velocity (Eq. 2 with the
!> artificial viscosity of Eq. 6) and smoothing length (Eq. 5).
!>
!> Every sum runs over the pair list once; each pair adds its share to both particles.
!> Fixed particles (still water) contribute to the moving ones but receive nothing.
module slick_equations
  use slick_kinds, only: dp, i8
  !$ use omp_lib, only: omp_get_num_threads, omp_get_thread_num, omp_get_max_threads
  use slick_kernels, only: kernel_value, kernel_on_pairs
  use slick_particles, only: particle_set
  use slick_neighbours, only: pair_list
  implicit none
  private
  public :: sph_model, rate_set, allocate_rates, evaluate_kernels, renormalise_density
  public :: equation_of_state, compute_rates, tait_pressure, tait_sound_speed
  public :: tait_density

  !> Everything the equations need from the case, resolved once before the time loop.
  type :: sph_model
    integer :: kernel = 1
    integer :: dimensions = 2
    real(dp) :: rest_density = 850.0_dp       !< kg/m3, rho0 of the Tait EOS
    real(dp) :: eos_b = 0.85e5_dp             !< Pa
    real(dp) :: eos_gamma = 7.0_dp
    real(dp) :: av_alpha = 0.3_dp
    real(dp) :: av_beta = 0.0_dp
    real(dp) :: av_epsilon = 0.01_dp
    real(dp) :: dynamic_viscosity = 0.0_dp    !< Pa s of the moving fluid
    real(dp) :: gravity = 9.81_dp             !< m/s2, acting in -y
    real(dp) :: moment_floor = 0.25_dp
    logical :: cspm_gradient = .true.
    logical :: laminar_viscosity = .true.
    logical :: variable_smoothing = .true.
  end type sph_model

  !> Rates of change of the moving particles.
  type :: rate_set
    real(dp), allocatable :: density(:)            !< kg/m3/s
    real(dp), allocatable :: ax(:), ay(:)          !< m/s2
    real(dp), allocatable :: smoothing_length(:)   !< m/s
    ! The pressure part of the acceleration and the kernel-gradient first moments that
    ! the CSPM correction divides it by.
    real(dp), allocatable :: pressure_x(:), pressure_y(:), moment_x(:), moment_y(:)
    ! Per-particle values every pair of the particle uses, for all particles (fixed too).
    real(dp), allocatable :: volume(:), pressure_over_rho2(:), kinematic_viscosity(:)
    !> Sums per chunk of the pairs (particle, quantity, chunk).
    real(dp), allocatable :: chunk_sums(:, :, :)
  end type rate_set

  ! Softening of 1/r^2 in the laminar viscosity term, as a fraction of h_ab^2: the same
  ! guard against coincident particles as Eq. 6 uses.
  real(dp), parameter :: viscous_softening = 0.01_dp
  !> Fewest chunks the pair sums are cut into (see ensure_chunks).
  integer, parameter :: min_chunks = 2

contains

  subroutine allocate_rates(rates, mobile)
    type(rate_set), intent(out) :: rates
    integer, intent(in) :: mobile
    allocate (rates%density(mobile), rates%ax(mobile), rates%ay(mobile), &
              rates%smoothing_length(mobile), rates%pressure_x(mobile), rates%pressure_y(mobile), &
              rates%moment_x(mobile), rates%moment_y(mobile))
    allocate (rates%volume(0), rates%pressure_over_rho2(0), rates%kinematic_viscosity(0), &
              rates%chunk_sums(0, 7, 0))
  end subroutine allocate_rates

  !> Separation, mean smoothing length h_ab = (h_a + h_b)/2, W and (dW/dr)/r of every
  !> pair for the current positions.
  subroutine evaluate_kernels(model, x, y, h, pairs)
    type(sph_model), intent(in) :: model
    real(dp), intent(in) :: x(:), y(:), h(:)
    type(pair_list), intent(inout) :: pairs
    integer :: n, lo, hi
    n = pairs%count
    ! The loops over pairs work on plain arrays: through the derived type's components
    ! gfortran must assume each store may change the other components' descriptors, and
    ! the same loop runs four times slower.
    ! Each thread takes one contiguous share of the pairs.
    !$omp parallel private(lo, hi)
    call thread_share(n, lo, hi)
    call pair_geometry(pairs%i(lo:hi), pairs%j(lo:hi), x, y, h, pairs%dx(lo:hi), &
                       pairs%dy(lo:hi), pairs%r(lo:hi), pairs%h(lo:hi))
    call kernel_on_pairs(model%kernel, model%dimensions, pairs%r(lo:hi), pairs%h(lo:hi), &
                         pairs%w(lo:hi), pairs%gradient(lo:hi))
    !$omp end parallel
  end subroutine evaluate_kernels

  !> Separation and mean smoothing length of pairs (i, j).
  pure subroutine pair_geometry(i, j, x, y, h, dx, dy, r, h_ab)
    integer, intent(in) :: i(:), j(:)
    real(dp), intent(in) :: x(:), y(:), h(:)
    real(dp), intent(out) :: dx(:), dy(:), r(:), h_ab(:)
    integer :: k
    do k = 1, size(i)
      dx(k) = x(i(k)) - x(j(k))
      dy(k) = y(i(k)) - y(j(k))
      r(k) = sqrt(dx(k)**2 + dy(k)**2)
      h_ab(k) = 0.5_dp * (h(i(k)) + h(j(k)))
    end do
  end subroutine pair_geometry

  !> Eq. 4: rho_a* = sum_b m_b W_ab / sum_b (m_b / rho_b) W_ab over the moving fluid,
  !> the particle's own term W(0, h_a) included in both sums. Only pairs of two moving
  !> particles enter: still water is another fluid. The sums use the work space of
  !> `rates`, cut into chunks as compute_rates does (see ensure_chunks).
  subroutine renormalise_density(model, particles, pairs, rates)
    type(sph_model), intent(in) :: model
    type(particle_set), intent(inout) :: particles
    type(pair_list), intent(in) :: pairs
    type(rate_set), intent(inout) :: rates
    integer :: n, c, first, last, a, chunks
    real(dp) :: self

    n = particles%mobile
    call ensure_chunks(rates, n)
    chunks = size(rates%chunk_sums, 3)
    if (size(rates%volume) /= particles%count) call start_rates(model, particles, rates)
    rates%volume(1:n) = particles%mass(1:n) / particles%density(1:n)
    !$omp parallel private(c, first, last, a, self)
    !$omp do schedule(static)
    do c = 1, chunks
      first = int(int(pairs%moving, i8) * (c - 1) / chunks) + 1
      last = int(int(pairs%moving, i8) * c / chunks)
      rates%chunk_sums(:, 1:2, c) = 0.0_dp
      call shepard_sums(pairs%i(first:last), pairs%j(first:last), pairs%w(first:last), &
                        particles%mass(1:n), rates%volume(1:n), rates%chunk_sums(:, 1, c), &
                        rates%chunk_sums(:, 2, c))
    end do
    !$omp end do
    call thread_share(n, first, last)
    ! pressure_x and pressure_y hold the two sums here; compute_rates clears them later.
    call add_chunks(rates%chunk_sums(first:last, 1, :), rates%pressure_x(first:last))
    call add_chunks(rates%chunk_sums(first:last, 2, :), rates%pressure_y(first:last))
    do a = first, last
      self = kernel_value(model%kernel, model%dimensions, 0.0_dp, particles%smoothing_length(a))
      particles%density(a) = (rates%pressure_x(a) + particles%mass(a) * self) &
                             / (rates%pressure_y(a) + rates%volume(a) * self)
    end do
    !$omp end parallel
  end subroutine renormalise_density

  !> The per-chunk sums for n moving particles.
  !> The per-chunk sums for n moving particles. There are max(2, threads) chunks: each
  !> thread takes whole chunks, and 1 and 2 threads (any counts giving the same number
  !> of chunks) add the same numbers in the same order, so their results agree to the
  !> last bit. More chunks would cost memory traffic on every step for nothing here.
  subroutine ensure_chunks(rates, n)
    type(rate_set), intent(inout) :: rates
    integer, intent(in) :: n
    integer :: chunks
    chunks = min_chunks
    !$ chunks = max(min_chunks, omp_get_max_threads())
    if (size(rates%chunk_sums, 1) /= n .or. size(rates%chunk_sums, 3) /= chunks) then
      deallocate (rates%chunk_sums)
      allocate (rates%chunk_sums(n, 7, chunks))
    end if
  end subroutine ensure_chunks

  !> Add each pair's m W and V W to both particles' sums (V = m / rho, the volume).
  pure subroutine shepard_sums(i, j, w, mass, volume, numerator, denominator)
    integer, intent(in) :: i(:), j(:)
    real(dp), intent(in) :: w(:), mass(:), volume(:)
    real(dp), intent(inout) :: numerator(:), denominator(:)
    integer :: k
    do k = 1, size(i)
      numerator(i(k)) = numerator(i(k)) + mass(j(k)) * w(k)
      numerator(j(k)) = numerator(j(k)) + mass(i(k)) * w(k)
      denominator(i(k)) = denominator(i(k)) + volume(j(k)) * w(k)
      denominator(j(k)) = denominator(j(k)) + volume(i(k)) * w(k)
    end do
  end subroutine shepard_sums

  !> Tait pressure B ((rho/rho0)**gamma - 1), in Pa.
  elemental real(dp) function tait_pressure(model, density)
    type(sph_model), intent(in) :: model
    real(dp), intent(in) :: density
    ! A whole gamma (the usual 7) as an integer power: a few multiplications, not pow().
    if (model%eos_gamma == aint(model%eos_gamma)) then
      tait_pressure = model%eos_b * ((density / model%rest_density)**nint(model%eos_gamma) &
                                     - 1.0_dp)
    else
      tait_pressure = model%eos_b * ((density / model%rest_density)**model%eos_gamma - 1.0_dp)
    end if
  end function tait_pressure

  !> Density at which the Tait pressure equals `pressure`, in kg/m3.
  elemental real(dp) function tait_density(model, pressure)
    type(sph_model), intent(in) :: model
    real(dp), intent(in) :: pressure
    tait_density = model%rest_density * (1.0_dp + pressure / model%eos_b)**(1.0_dp / model%eos_gamma)
  end function tait_density

  !> Sound speed sqrt(dP/drho) of the Tait equation, in m/s.
  elemental real(dp) function tait_sound_speed(model, density)
    type(sph_model), intent(in) :: model
    real(dp), intent(in) :: density
    if (model%eos_gamma == aint(model%eos_gamma)) then
      tait_sound_speed = sqrt(model%eos_gamma * model%eos_b / model%rest_density &
                              * (density / model%rest_density)**(nint(model%eos_gamma) - 1))
    else
      tait_sound_speed = sqrt(model%eos_gamma * model%eos_b / model%rest_density &
                              * (density / model%rest_density)**(model%eos_gamma - 1.0_dp))
    end if
  end function tait_sound_speed

  subroutine equation_of_state(model, particles)
    type(sph_model), intent(in) :: model
    type(particle_set), intent(inout) :: particles
    integer :: n, a
    n = particles%mobile
    ! Threaded although it is O(N): a serial pass here leaves the other thread waiting
    ! (5 % of a step at 1e5 particles on two threads).
    !$omp parallel do schedule(static)
    do a = 1, n
      particles%pressure(a) = tait_pressure(model, particles%density(a))
      particles%sound_speed(a) = tait_sound_speed(model, particles%density(a))
    end do
    !$omp end parallel do
  end subroutine equation_of_state

  !> Rates of the moving particles from the current state (pressure and sound speed must
  !> be up to date). A fixed partner takes the moving particle's pressure in the pair, so
  !> still water supports the oil like a dummy boundary particle.
  subroutine compute_rates(model, particles, pairs, rates)
    type(sph_model), intent(in) :: model
    type(particle_set), intent(in) :: particles
    type(pair_list), intent(in) :: pairs
    type(rate_set), intent(inout) :: rates
    integer :: n, m, c, first, last, chunks

    n = particles%mobile
    m = pairs%count
    call start_rates(model, particles, rates)
    ! A pair adds to both its particles, and another thread may hold the other one. The
    ! groups are cut into chunks (ensure_chunks), each summed into its own columns and
    ! the columns added in chunk order: thread counts with the same chunks then give
    ! the same sums to the last bit.
    call ensure_chunks(rates, n)
    chunks = size(rates%chunk_sums, 3)
    !$omp parallel private(c, first, last)
    !$omp do schedule(static)
    do c = 1, chunks
      first = int(int(pairs%groups, i8) * (c - 1) / chunks) + 1
      last = int(int(pairs%groups, i8) * c / chunks)
      rates%chunk_sums(:, :, c) = 0.0_dp
      associate (sums => rates%chunk_sums)
        call sums_of(first, last, sums(:, 1, c), sums(:, 2, c), sums(:, 3, c), sums(:, 4, c), &
                     sums(:, 5, c), sums(:, 6, c), sums(:, 7, c))
      end associate
    end do
    !$omp end do
    call thread_share(n, first, last)
    call add_chunks(rates%chunk_sums(first:last, 1, :), rates%density(first:last))
    call add_chunks(rates%chunk_sums(first:last, 2, :), rates%pressure_x(first:last))
    call add_chunks(rates%chunk_sums(first:last, 3, :), rates%pressure_y(first:last))
    call add_chunks(rates%chunk_sums(first:last, 4, :), rates%ax(first:last))
    call add_chunks(rates%chunk_sums(first:last, 5, :), rates%ay(first:last))
    call add_chunks(rates%chunk_sums(first:last, 6, :), rates%moment_x(first:last))
    call add_chunks(rates%chunk_sums(first:last, 7, :), rates%moment_y(first:last))
    !$omp end parallel

    associate (rho => particles%density)
      if (model%cspm_gradient) then
        rates%ax = rates%ax + rates%pressure_x / max(rates%moment_x, model%moment_floor)
        rates%ay = rates%ay + rates%pressure_y / max(rates%moment_y, model%moment_floor)
      else
        rates%ax = rates%ax + rates%pressure_x
        rates%ay = rates%ay + rates%pressure_y
      end if
      rates%ay = rates%ay - model%gravity

      ! Eq. 5 with n_d = 2: dh/dt = -(1/2) (h/rho) d rho/dt.
      if (model%variable_smoothing) then
        rates%smoothing_length = -(particles%smoothing_length(1:n) &
                                   / (model%dimensions * rho(1:n))) * rates%density
      else
        rates%smoothing_length = 0.0_dp
      end if
    end associate

  contains

    subroutine sums_of(first_group, last_group, drho, pressure_x, pressure_y, ax, ay, &
                       moment_x, moment_y)
      integer, intent(in) :: first_group, last_group
      real(dp), intent(inout) :: drho(:), pressure_x(:), pressure_y(:), ax(:), ay(:)
      real(dp), intent(inout) :: moment_x(:), moment_y(:)
      call pair_sums(model, first_group, last_group, pairs%moving, &
                     pairs%group_start(1:pairs%groups + 1), pairs%i(1:m), pairs%j(1:m), &
                     pairs%dx(1:m), pairs%dy(1:m), pairs%r(1:m), pairs%h(1:m), &
                     pairs%gradient(1:m), particles%mass, particles%density, &
                     particles%sound_speed, particles%vx, particles%vy, &
                     rates%pressure_over_rho2, rates%volume, rates%kinematic_viscosity, &
                     drho, pressure_x, pressure_y, ax, ay, moment_x, moment_y)
    end subroutine sums_of

  end subroutine compute_rates

  !> total = the sum of the columns of `columns`, in column order.
  pure subroutine add_chunks(columns, total)
    real(dp), intent(in) :: columns(:, :)
    real(dp), intent(out) :: total(:)
    integer :: c
    total = columns(:, 1)
    do c = 2, size(columns, 2)
      total = total + columns(:, c)
    end do
  end subroutine add_chunks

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

  !> The pair sums of Eqs. 1, 2 and 6 and the CSPM moments of groups first_group to
  !> last_group, added to the rate arrays.
  !> Pairs 1..moving have two moving particles; the rest a fixed second particle, which
  !> receives nothing. Pairs come in groups with the same first particle a: its sums stay
  !> in registers and go to memory once per group.
  pure subroutine pair_sums(model, first_group, last_group, moving, group_start, i, j, dx, &
                            dy, r, h_ab, gradient, mass, rho, c, vx, vy, p_rho2, vol, nu, &
                            drho, pressure_x, pressure_y, ax, ay, moment_x, moment_y)
    type(sph_model), intent(in) :: model
    integer, intent(in) :: first_group, last_group, moving
    integer, intent(in) :: group_start(:), i(:), j(:)
    real(dp), intent(in) :: dx(:), dy(:), r(:), h_ab(:), gradient(:)
    real(dp), intent(in) :: mass(:), rho(:), c(:), vx(:), vy(:), p_rho2(:), vol(:), nu(:)
    real(dp), intent(inout) :: drho(:), pressure_x(:), pressure_y(:), ax(:), ay(:)
    real(dp), intent(inout) :: moment_x(:), moment_y(:)
    integer :: g, k, a, b
    real(dp) :: f, dvx, dvy, v_dot_x, coefficient, chi, viscous_pi, laminar, r2, mirror
    real(dp) :: sum_rho, sum_px, sum_py, sum_ax, sum_ay, sum_mx, sum_my, grad_x, grad_y

    do g = first_group, last_group
      a = i(group_start(g))
      sum_rho = 0.0_dp
      sum_px = 0.0_dp
      sum_py = 0.0_dp
      sum_ax = 0.0_dp
      sum_ay = 0.0_dp
      sum_mx = 0.0_dp
      sum_my = 0.0_dp
      do k = group_start(g), group_start(g + 1) - 1
        f = gradient(k)
        ! A pair in the skin of the list, beyond the support, adds exactly nothing.
        if (f == 0.0_dp) cycle
        b = j(k)
        grad_x = dx(k) * f
        grad_y = dy(k) * f
        dvx = vx(a) - vx(b)
        dvy = vy(a) - vy(b)
        v_dot_x = dvx * dx(k) + dvy * dy(k)
        r2 = r(k)**2

        ! Eq. 2's pressure term, -(P_a/rho_a^2 + P_b/rho_b^2) grad_a W_ab, kept apart so
        ! that the CSPM correction can divide it by the kernel-gradient moments. A fixed
        ! partner b mirrors a's pressure: P_b/rho_b^2 becomes P_a/rho_b^2.
        if (k <= moving) then
          coefficient = p_rho2(a) + p_rho2(b)
        else
          mirror = rho(a) / rho(b)
          coefficient = p_rho2(a) * (1.0_dp + mirror * mirror)
        end if
        ! Eq. 6: the artificial viscosity of approaching pairs (chi = 0 for receding ones).
        ! (Three separate divisions beat one reciprocal of their product here: they run in
        ! parallel, the product would chain them.)
        chi = h_ab(k) * min(v_dot_x, 0.0_dp) / (r2 + model%av_epsilon * h_ab(k)**2)
        viscous_pi = (-model%av_alpha * 0.5_dp * (c(a) + c(b)) * chi &
                      + model%av_beta * chi**2) / (0.5_dp * (rho(a) + rho(b)))
        ! Eq. 2, laminar term: 2 nu_a sum_b (m_b/rho_b) v_ab (x_ab . grad_a W) / |x_ab|^2.
        laminar = 0.0_dp
        if (model%laminar_viscosity) &
          laminar = 2.0_dp * r2 * f / (r2 + viscous_softening * h_ab(k)**2)

        ! Eq. 1: d rho_a/dt = sum_b m_b v_ab . grad_a W_ab (the same product for b).
        sum_rho = sum_rho + mass(b) * v_dot_x * f
        sum_px = sum_px - mass(b) * coefficient * grad_x
        sum_py = sum_py - mass(b) * coefficient * grad_y
        sum_ax = sum_ax - mass(b) * viscous_pi * grad_x + nu(a) * vol(b) * laminar * dvx
        sum_ay = sum_ay - mass(b) * viscous_pi * grad_y + nu(a) * vol(b) * laminar * dvy
        ! sum_b V_b (x_b - x_a) d_x W_ab: 1 inside the fluid, less where the support is
        ! cut by a free surface or a plane (used only with the CSPM correction).
        sum_mx = sum_mx - vol(b) * dx(k) * grad_x
        sum_my = sum_my - vol(b) * dy(k) * grad_y

        if (k <= moving) then
          drho(b) = drho(b) + mass(a) * v_dot_x * f
          pressure_x(b) = pressure_x(b) + mass(a) * coefficient * grad_x
          pressure_y(b) = pressure_y(b) + mass(a) * coefficient * grad_y
          ax(b) = ax(b) + mass(a) * viscous_pi * grad_x - nu(b) * vol(a) * laminar * dvx
          ay(b) = ay(b) + mass(a) * viscous_pi * grad_y - nu(b) * vol(a) * laminar * dvy
          moment_x(b) = moment_x(b) - vol(a) * dx(k) * grad_x
          moment_y(b) = moment_y(b) - vol(a) * dy(k) * grad_y
        end if
      end do
      drho(a) = drho(a) + sum_rho
      pressure_x(a) = pressure_x(a) + sum_px
      pressure_y(a) = pressure_y(a) + sum_py
      ax(a) = ax(a) + sum_ax
      ay(a) = ay(a) + sum_ay
      moment_x(a) = moment_x(a) + sum_mx
      moment_y(a) = moment_y(a) + sum_my
    end do
  end subroutine pair_sums

  !> Compute once per particle what every pair of it would otherwise recompute: P/rho^2,
  !> the volume m/rho and the kinematic viscosity. (The sums need no zeroing: add_chunks
  !> writes them whole.) Fixed particles keep their density, so theirs are computed when
  !> the arrays are made and not again: with still water they are most of the particles.
  subroutine start_rates(model, particles, rates)
    type(sph_model), intent(in) :: model
    type(particle_set), intent(in) :: particles
    type(rate_set), intent(inout) :: rates
    integer :: n, a
    n = particles%mobile
    if (size(rates%volume) /= particles%count) then
      deallocate (rates%volume, rates%pressure_over_rho2, rates%kinematic_viscosity)
      n = particles%count
      allocate (rates%volume(n), rates%pressure_over_rho2(n), rates%kinematic_viscosity(n))
    end if
    ! Threaded for the reason equation_of_state is.
    !$omp parallel do schedule(static)
    do a = 1, n
      rates%volume(a) = particles%mass(a) / particles%density(a)
      rates%pressure_over_rho2(a) = particles%pressure(a) / particles%density(a)**2
      rates%kinematic_viscosity(a) = model%dynamic_viscosity / particles%density(a)
    end do
    !$omp end parallel do
  end subroutine start_rates

end module slick_equations
