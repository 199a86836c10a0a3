!> How fast can the pair loops of the paper's scene be on this machine?
!>
!> A measurement beside the solver: 2,500 particles on the cr092 lattice (dx = 0.02 m,
!> h = 1.3 dx, jittered by 10 % of dx, small random velocities), the solver's neighbour
!> list (slick_neighbours, with the solver's skin or with none), and the work one step does
!> over those pairs, timed over many repeats in three forms:
!>
!>   plain_half  issue 4's "plain cell-list loop": pressure, artificial viscosity and
!>               continuity only, each pair once, added to both particles (scalar code);
!>   all_full    every pair term cr092 uses (the CSPM density sums of Eq. 4, then Eqs. 1,
!>               2 with the laminar term, 6 and the CSPM moments) over a full list (each
!>               pair twice, from both sides), so a particle only gathers and never
!>               scatters, the inner loops under `!$omp simd`: the form that vectorises;
!>   cell_gather the same work as all_full without a list: each particle gathers from
!>               the particles of the 3 x 3 cells around it, which stand in three
!>               contiguous runs once the particles are in cell order (DualSPHysics' CPU
!>               form); candidates beyond the support add exactly zero, branch-free;
!>   solver      the same work done by the solver's own passes (evaluate_kernels,
!>               renormalise_density, compute_rates of slick_equations: the half list,
!>               each pair once, added to both particles by bands), on one thread.
!>
!> `pair_floor loops SKIN` times the first two, `pair_floor solver SKIN` the third (SKIN
!> as a fraction of the support 2h); each prints lines "form pairs ns-per-pair check".
!> The loops are in the working precision `wp`, which benchmarks/pair_floor.py also builds
!> in single precision; positions and the list stay in double (`dp`), as the solver has
!> them. benchmarks/pair_floor.py compiles and runs it and writes docs/pair_floor.md.
module pair_floor_loops
  implicit none
  private
  public :: wp, plain_half, all_full, cell_gather

  !> Working precision of the loops (see benchmarks/pair_floor.py).
  integer, parameter :: wp = kind(1.0d0)
  real(wp), parameter :: pi = 3.14159265358979324_wp
  real(wp), parameter :: sigma = 10.0_wp / (7.0_wp * pi)     ! 2D cubic spline
  real(wp), parameter :: alpha = 0.3_wp, epsilon = 0.01_wp

contains

  !> W of the 2D cubic spline, branch-free as in slick_kernels.
  elemental real(wp) function kernel_w(r, h) result(w)
    real(wp), intent(in) :: r, h
    real(wp) :: q
    q = r / h
    w = sigma / h**2 * (0.25_wp * max(2.0_wp - q, 0.0_wp)**3 - max(1.0_wp - q, 0.0_wp)**3)
  end function kernel_w

  !> (dW/dr)/r of the 2D cubic spline, branch-free as in slick_kernels.
  elemental real(wp) function kernel_f(r, h) result(f)
    real(wp), intent(in) :: r, h
    real(wp) :: inv_h, q, inside
    inv_h = 1.0_wp / h
    q = r * inv_h
    inside = 0.5_wp + sign(0.5_wp, 1.0_wp - q)
    f = sigma * inv_h**4 * (inside * (-3.0_wp + 2.25_wp * q) &
                            - (1.0_wp - inside) * 0.75_wp * max(2.0_wp - q, 0.0_wp)**2 &
                            / max(q, 1.0_wp))
  end function kernel_f

  !> Pressure, Eq. 6 and Eq. 1 over a half list (i < j), scattered to both particles.
  pure subroutine plain_half(i, j, x, y, h, vx, vy, mass, rho, c, p_rho2, drho, ax, ay)
    integer, intent(in) :: i(:), j(:)
    real(wp), intent(in) :: x(:), y(:), h(:), vx(:), vy(:), mass(:), rho(:), c(:), p_rho2(:)
    real(wp), intent(inout) :: drho(:), ax(:), ay(:)
    integer :: k, a, b
    real(wp) :: dx, dy, r2, h_ab, f, v_dot_x, chi, term
    do k = 1, size(i)
      a = i(k)
      b = j(k)
      dx = x(a) - x(b)
      dy = y(a) - y(b)
      r2 = dx * dx + dy * dy
      h_ab = 0.5_wp * (h(a) + h(b))
      f = kernel_f(sqrt(r2), h_ab)
      v_dot_x = (vx(a) - vx(b)) * dx + (vy(a) - vy(b)) * dy
      chi = h_ab * min(v_dot_x, 0.0_wp) / (r2 + epsilon * h_ab**2)
      term = (p_rho2(a) + p_rho2(b) - alpha * 0.5_wp * (c(a) + c(b)) * chi &
              / (0.5_wp * (rho(a) + rho(b)))) * f
      drho(a) = drho(a) + mass(b) * v_dot_x * f
      drho(b) = drho(b) + mass(a) * v_dot_x * f
      ax(a) = ax(a) - mass(b) * term * dx
      ay(a) = ay(a) - mass(b) * term * dy
      ax(b) = ax(b) + mass(a) * term * dx
      ay(b) = ay(b) + mass(a) * term * dy
    end do
  end subroutine plain_half

  !> Eq. 4's two sums, then the seven rate sums of Eqs. 1, 2 (with the laminar term), 6 and
  !> the CSPM moments, over a full list: particle a's partners are
  !> partner(start(a):start(a+1)-1).
  pure subroutine all_full(start, partner, x, y, h, vx, vy, mass, rho, c, p_rho2, vol, nu, &
                           shepard, sums)
    integer, intent(in) :: start(:), partner(:)
    real(wp), intent(in) :: x(:), y(:), h(:), vx(:), vy(:), mass(:), rho(:), c(:), p_rho2(:)
    real(wp), intent(in) :: vol(:), nu(:)
    real(wp), intent(inout) :: shepard(:, :), sums(:, :)
    integer :: a, k, b
    real(wp) :: dx, dy, r2, h_ab, w, f, dvx, dvy, v_dot_x, chi, pressure, viscous, laminar
    real(wp) :: s1, s2, t1, t2, t3, t4, t5, t6, t7
    do a = 1, size(start) - 1
      s1 = 0.0_wp
      s2 = 0.0_wp
      !$omp simd reduction(+:s1, s2)
      do k = start(a), start(a + 1) - 1
        b = partner(k)
        w = kernel_w(sqrt((x(a) - x(b))**2 + (y(a) - y(b))**2), 0.5_wp * (h(a) + h(b)))
        s1 = s1 + mass(b) * w
        s2 = s2 + vol(b) * w
      end do
      shepard(a, 1) = s1
      shepard(a, 2) = s2
    end do
    do a = 1, size(start) - 1
      t1 = 0.0_wp; t2 = 0.0_wp; t3 = 0.0_wp; t4 = 0.0_wp; t5 = 0.0_wp; t6 = 0.0_wp
      t7 = 0.0_wp
      !$omp simd reduction(+:t1, t2, t3, t4, t5, t6, t7)
      do k = start(a), start(a + 1) - 1
        b = partner(k)
        dx = x(a) - x(b)
        dy = y(a) - y(b)
        r2 = dx * dx + dy * dy
        h_ab = 0.5_wp * (h(a) + h(b))
        f = kernel_f(sqrt(r2), h_ab)
        dvx = vx(a) - vx(b)
        dvy = vy(a) - vy(b)
        v_dot_x = dvx * dx + dvy * dy
        pressure = (p_rho2(a) + p_rho2(b)) * f
        chi = h_ab * min(v_dot_x, 0.0_wp) / (r2 + epsilon * h_ab**2)
        viscous = -alpha * 0.5_wp * (c(a) + c(b)) * chi / (0.5_wp * (rho(a) + rho(b))) * f
        laminar = 2.0_wp * r2 * f / (r2 + epsilon * h_ab**2)
        t1 = t1 + mass(b) * v_dot_x * f
        t2 = t2 - mass(b) * pressure * dx
        t3 = t3 - mass(b) * pressure * dy
        t4 = t4 - mass(b) * viscous * dx + nu(a) * vol(b) * laminar * dvx
        t5 = t5 - mass(b) * viscous * dy + nu(a) * vol(b) * laminar * dvy
        t6 = t6 - vol(b) * dx * dx * f
        t7 = t7 - vol(b) * dy * dy * f
      end do
      sums(a, :) = [t1, t2, t3, t4, t5, t6, t7]
    end do
  end subroutine all_full

  !> all_full's work with each particle's candidates in runs(1, r, a) .. runs(2, r, a),
  !> r = 1..3, of the particles in cell order: no list, every candidate evaluated.
  pure subroutine cell_gather(runs, x, y, h, vx, vy, mass, rho, c, p_rho2, vol, nu, shepard, &
                              sums)
    integer, intent(in) :: runs(:, :, :)
    real(wp), intent(in) :: x(:), y(:), h(:), vx(:), vy(:), mass(:), rho(:), c(:), p_rho2(:)
    real(wp), intent(in) :: vol(:), nu(:)
    real(wp), intent(inout) :: shepard(:, :), sums(:, :)
    integer :: a, b, r
    real(wp) :: dx, dy, r2, h_ab, w, f, dvx, dvy, v_dot_x, chi, pressure, viscous, laminar
    real(wp) :: s1, s2, t1, t2, t3, t4, t5, t6, t7
    do a = 1, size(x)
      s1 = 0.0_wp
      s2 = 0.0_wp
      do r = 1, 3
        !$omp simd reduction(+:s1, s2)
        do b = runs(1, r, a), runs(2, r, a)
          w = kernel_w(sqrt((x(a) - x(b))**2 + (y(a) - y(b))**2), 0.5_wp * (h(a) + h(b)))
          s1 = s1 + mass(b) * w
          s2 = s2 + vol(b) * w
        end do
      end do
      shepard(a, 1) = s1
      shepard(a, 2) = s2
    end do
    do a = 1, size(x)
      t1 = 0.0_wp; t2 = 0.0_wp; t3 = 0.0_wp; t4 = 0.0_wp; t5 = 0.0_wp; t6 = 0.0_wp
      t7 = 0.0_wp
      do r = 1, 3
        !$omp simd reduction(+:t1, t2, t3, t4, t5, t6, t7)
        do b = runs(1, r, a), runs(2, r, a)
          dx = x(a) - x(b)
          dy = y(a) - y(b)
          r2 = dx * dx + dy * dy
          h_ab = 0.5_wp * (h(a) + h(b))
          f = kernel_f(sqrt(r2), h_ab)
          dvx = vx(a) - vx(b)
          dvy = vy(a) - vy(b)
          v_dot_x = dvx * dx + dvy * dy
          pressure = (p_rho2(a) + p_rho2(b)) * f
          chi = h_ab * min(v_dot_x, 0.0_wp) / (r2 + epsilon * h_ab**2)
          viscous = -alpha * 0.5_wp * (c(a) + c(b)) * chi / (0.5_wp * (rho(a) + rho(b))) * f
          laminar = 2.0_wp * r2 * f / (r2 + epsilon * h_ab**2)
          t1 = t1 + mass(b) * v_dot_x * f
          t2 = t2 - mass(b) * pressure * dx
          t3 = t3 - mass(b) * pressure * dy
          t4 = t4 - mass(b) * viscous * dx + nu(a) * vol(b) * laminar * dvx
          t5 = t5 - mass(b) * viscous * dy + nu(a) * vol(b) * laminar * dvy
          t6 = t6 - vol(b) * dx * dx * f
          t7 = t7 - vol(b) * dy * dy * f
        end do
      end do
      sums(a, :) = [t1, t2, t3, t4, t5, t6, t7]
    end do
  end subroutine cell_gather

end module pair_floor_loops

program pair_floor
  use slick_kinds, only: hp, wp_solver => wp
  use slick_model, only: sph_model
  use slick_phases, only: phase_table, add_phase
  use slick_particles, only: particle_set, allocate_particles, reorder_particles
  use slick_neighbours, only: pair_list, cell_ranks, follow_ranks, search_pairs
  use slick_equations, only: rate_set, start_scheme, evaluate_kernels, renormalise_density, &
                             equation_of_state, compute_rates
  use pair_floor_loops, only: wp, plain_half, all_full, cell_gather
  implicit none
  integer, parameter :: dp = kind(1.0d0)
  integer, parameter :: side = 50, n = side * side, repeats = 2000
  real(dp), parameter :: spacing = 0.02_dp, h0 = 1.3_dp * spacing
  type(particle_set) :: particles
  type(phase_table) :: phases
  type(pair_list) :: pairs
  integer, allocatable :: start(:), partner(:), filled(:), runs(:, :, :)
  real(dp) :: jitter(n, 4), skin
  real(wp_solver) :: support(n)
  integer :: a, k, inside, rank(n)
  character(len=16) :: form, skin_text

  call get_command_argument(1, form)
  call get_command_argument(2, skin_text)
  read (skin_text, *) skin
  call random_seed(put=[(12345 + a, a = 1, 64)])
  call random_number(jitter)
  call add_phase(phases, 'oil', .true., 850.0_dp, 0.85e5_dp, 7.0_dp, 3.32e-3_dp)
  call allocate_particles(particles, [n], 1)
  do a = 1, n
    particles%pos(a, 1) = spacing * (mod(a - 1, side) + 0.1_dp * (jitter(a, 1) - 0.5_dp))
    particles%pos(a, 2) = spacing * ((a - 1) / side + 0.1_dp * (jitter(a, 2) - 0.5_dp))
  end do
  particles%smoothing_length = real(h0, wp_solver)
  particles%vel(:, 1) = real(0.1_dp * (jitter(:, 3) - 0.5_dp), wp_solver)
  particles%vel(:, 2) = real(0.1_dp * (jitter(:, 4) - 0.5_dp), wp_solver)
  particles%mass = real(850.0_dp * spacing**2, wp_solver)
  particles%density = real(850.0_dp * (1.0_dp + 0.01_dp * jitter(:, 1)), wp_solver)

  ! The solver's list, as the solver builds it: the particles put in cell order, then
  ! the pairs closer than 2h plus the skin, each once.
  support = real(2.0_dp * h0, wp_solver)
  call cell_ranks(particles%pos, support, real(skin * 2.0_dp * h0, wp_solver), &
                  particles%phase, phases, pairs, rank)
  call reorder_particles(particles, rank)
  call follow_ranks(pairs, rank)
  call search_pairs(particles%pos, support, real(skin * 2.0_dp * h0, wp_solver), n, phases, &
                    pairs)
  associate (b => pairs%block(1), x => particles%pos(:, 1), y => particles%pos(:, 2))
    inside = count((x(b%i(1:b%count)) - x(b%j(1:b%count)))**2 &
                   + (y(b%i(1:b%count)) - y(b%j(1:b%count)))**2 < (2.0_dp * h0)**2)
    ! The same pairs as a full list: each particle's partners together, in either order.
    allocate (start(n + 1), partner(2 * b%count), filled(n))
    filled = 0
    do k = 1, b%count
      filled(b%i(k)) = filled(b%i(k)) + 1
      filled(b%j(k)) = filled(b%j(k)) + 1
    end do
    start(1) = 1
    do a = 1, n
      start(a + 1) = start(a) + filled(a)
    end do
    filled = start(1:n)
    do k = 1, b%count
      partner(filled(b%i(k))) = b%j(k)
      filled(b%i(k)) = filled(b%i(k)) + 1
      partner(filled(b%j(k))) = b%i(k)
      filled(b%j(k)) = filled(b%j(k)) + 1
    end do
  end associate
  ! Each particle's three runs of candidates: the cells above, at and below its own in
  ! each of the three columns around it (cells are numbered with y fastest).
  allocate (runs(2, 3, n))
  block
    integer :: cell, column, row, other, columns, rows
    columns = pairs%cells(1)
    rows = pairs%cells(2)
    do a = 1, n
      cell = pairs%cell_of(a) - 1
      column = cell / rows
      row = mod(cell, rows)
      do k = 1, 3
        other = min(max(column + k - 2, 0), columns - 1)
        if (column + k - 2 /= other) then
          runs(:, k, a) = [1, 0]
          cycle
        end if
        runs(1, k, a) = pairs%phase_start(1, other * rows + max(row - 1, 0) + 1)
        runs(2, k, a) = pairs%phase_start(2, other * rows + min(row + 1, rows - 1) + 1) - 1
      end do
    end do
  end block

  select case (form)
  case ('loops')
    call time_loops()
  case ('solver')
    call time_solver()
  case default
    error stop 'usage: pair_floor loops|solver SKIN'
  end select

contains

  !> Print one result line: ns per pair inside the support and step.
  subroutine report(name, seconds, check)
    character(len=*), intent(in) :: name
    real(dp), intent(in) :: seconds, check
    print '(a, 1x, i0, 1x, i0, 1x, f0.3, 1x, es12.5)', name, inside, pairs%block(1)%count, &
      1.0e9_dp * seconds / repeats / inside, check
  end subroutine report

  subroutine time_loops()
    real(wp), dimension(n) :: x, y, h, vx, vy, mass, rho, c, p_rho2, vol, nu, drho, ax, ay
    real(wp) :: shepard(n, 2), sums(n, 7)
    integer(8) :: t0, t1, rate
    integer :: rep, variant
    character(len=11), parameter :: names(3) = ['plain_half ', 'all_full   ', 'cell_gather']
    x = real(particles%pos(:, 1), wp); y = real(particles%pos(:, 2), wp)
    h = real(particles%smoothing_length, wp)
    vx = real(particles%vel(:, 1), wp); vy = real(particles%vel(:, 2), wp)
    mass = real(particles%mass, wp); rho = real(particles%density, wp)
    c = 31.6_wp
    p_rho2 = 0.85e5_wp * ((rho / 850.0_wp)**7 - 1.0_wp) / rho**2
    vol = mass / rho
    nu = 3.32e-3_wp / rho
    do variant = 1, 3
      call system_clock(t0, rate)
      do rep = 1, repeats
        shepard = 0.0_wp; sums = 0.0_wp; drho = 0.0_wp; ax = 0.0_wp; ay = 0.0_wp
        select case (variant)
        case (1)
          associate (b => pairs%block(1))
            call plain_half(b%i(1:b%count), b%j(1:b%count), x, y, h, vx, vy, mass, rho, c, &
                            p_rho2, drho, ax, ay)
          end associate
        case (2)
          call all_full(start, partner, x, y, h, vx, vy, mass, rho, c, p_rho2, vol, nu, &
                        shepard, sums)
        case (3)
          call cell_gather(runs, x, y, h, vx, vy, mass, rho, c, p_rho2, vol, nu, shepard, sums)
        end select
        ! A dependence of the next repeat on this one, so no repeat can be skipped.
        vx(1) = vx(1) + 1.0e-30_wp * (ax(1) + sums(1, 4))
      end do
      call system_clock(t1)
      call report(trim(names(variant)), real(t1 - t0, dp) / rate, &
                  real(sum(drho) + sum(sums(:, 1)), dp))
    end do
  end subroutine time_loops

  subroutine time_solver()
    type(sph_model) :: model
    type(rate_set) :: rates
    integer(8) :: t0, t1, rate
    integer :: rep
    call start_scheme(model, particles, rates)
    call equation_of_state(phases, particles)
    call system_clock(t0, rate)
    do rep = 1, repeats
      call evaluate_kernels(model, particles%pos, particles%smoothing_length, pairs)
      call renormalise_density(model, particles, pairs, rates)
      call compute_rates(model, phases, particles, pairs, rates)
      particles%vel(1, 1) = particles%vel(1, 1) + real(1.0e-30_dp * rates%acceleration(1, 1), &
                                                       wp_solver)
    end do
    call system_clock(t1)
    call report('solver', real(t1 - t0, dp) / rate, real(sum(rates%density), dp))
  end subroutine time_solver

end program pair_floor
