!> How fast can the pair loops of the paper's scene be on this machine?
!>
!> A stand-alone measurement, not part of the solver: 2,500 particles on the cr092 lattice
!> (dx = 0.02 m, h = 1.3 dx, jittered by 10 % of dx), exact neighbour lists (no skin), and
!> two forms of the work one step does over its pairs, each timed over many repeats:
!>
!>   plain_half  issue 4's "plain cell-list loop": pressure, artificial viscosity and
!>               continuity only, each pair once, added to both particles (scalar code);
!>   all_full    every pair term cr092 uses (the CSPM density sums of Eq. 4, then Eqs. 1,
!>               2 with the laminar term, 6 and the CSPM moments) over a full list (each
!>               pair twice, from both sides), so a particle only gathers and never
!>               scatters, the inner loops under `!$omp simd`: the form that vectorises.
!>               The solver itself does the same work over a half list in scalar loops.
!>
!> Prints one line per form: name, pairs, ns per pair and step. benchmarks/pair_floor.py
!> compiles it with and without -march=native and writes docs/pair_floor.md.
module pair_floor_loops
  implicit none
  private
  public :: dp, plain_half, all_full

  integer, parameter :: dp = kind(1.0d0)
  real(dp), parameter :: pi = 3.14159265358979324_dp
  real(dp), parameter :: sigma = 10.0_dp / (7.0_dp * pi)     ! 2D cubic spline
  real(dp), parameter :: alpha = 0.3_dp, epsilon = 0.01_dp

contains

  !> W of the 2D cubic spline, branch-free as in slick_kernels.
  elemental real(dp) function kernel_w(r, h) result(w)
    real(dp), intent(in) :: r, h
    real(dp) :: q
    q = r / h
    w = sigma / h**2 * (0.25_dp * max(2.0_dp - q, 0.0_dp)**3 - max(1.0_dp - q, 0.0_dp)**3)
  end function kernel_w

  !> (dW/dr)/r of the 2D cubic spline, branch-free as in slick_kernels.
  elemental real(dp) function kernel_f(r, h) result(f)
    real(dp), intent(in) :: r, h
    real(dp) :: inv_h, q, inside
    inv_h = 1.0_dp / h
    q = r * inv_h
    inside = 0.5_dp + sign(0.5_dp, 1.0_dp - q)
    f = sigma * inv_h**4 * (inside * (-3.0_dp + 2.25_dp * q) &
                            - (1.0_dp - inside) * 0.75_dp * max(2.0_dp - q, 0.0_dp)**2 &
                            / max(q, 1.0_dp))
  end function kernel_f

  !> Pressure, Eq. 6 and Eq. 1 over a half list (i < j), scattered to both particles.
  pure subroutine plain_half(i, j, x, y, h, vx, vy, mass, rho, c, p_rho2, drho, ax, ay)
    integer, intent(in) :: i(:), j(:)
    real(dp), intent(in) :: x(:), y(:), h(:), vx(:), vy(:), mass(:), rho(:), c(:), p_rho2(:)
    real(dp), intent(inout) :: drho(:), ax(:), ay(:)
    integer :: k, a, b
    real(dp) :: dx, dy, r2, h_ab, f, v_dot_x, chi, term
    do k = 1, size(i)
      a = i(k)
      b = j(k)
      dx = x(a) - x(b)
      dy = y(a) - y(b)
      r2 = dx * dx + dy * dy
      h_ab = 0.5_dp * (h(a) + h(b))
      f = kernel_f(sqrt(r2), h_ab)
      v_dot_x = (vx(a) - vx(b)) * dx + (vy(a) - vy(b)) * dy
      chi = h_ab * min(v_dot_x, 0.0_dp) / (r2 + epsilon * h_ab**2)
      term = (p_rho2(a) + p_rho2(b) - alpha * 0.5_dp * (c(a) + c(b)) * chi &
              / (0.5_dp * (rho(a) + rho(b)))) * f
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
    real(dp), intent(in) :: x(:), y(:), h(:), vx(:), vy(:), mass(:), rho(:), c(:), p_rho2(:)
    real(dp), intent(in) :: vol(:), nu(:)
    real(dp), intent(inout) :: shepard(:, :), sums(:, :)
    integer :: a, k, b
    real(dp) :: dx, dy, r2, h_ab, w, f, dvx, dvy, v_dot_x, chi, pressure, viscous, laminar
    real(dp) :: s1, s2, t1, t2, t3, t4, t5, t6, t7
    do a = 1, size(start) - 1
      s1 = 0.0_dp
      s2 = 0.0_dp
      !$omp simd reduction(+:s1, s2)
      do k = start(a), start(a + 1) - 1
        b = partner(k)
        w = kernel_w(sqrt((x(a) - x(b))**2 + (y(a) - y(b))**2), 0.5_dp * (h(a) + h(b)))
        s1 = s1 + mass(b) * w
        s2 = s2 + vol(b) * w
      end do
      shepard(a, 1) = s1
      shepard(a, 2) = s2
    end do
    do a = 1, size(start) - 1
      t1 = 0.0_dp; t2 = 0.0_dp; t3 = 0.0_dp; t4 = 0.0_dp; t5 = 0.0_dp; t6 = 0.0_dp
      t7 = 0.0_dp
      !$omp simd reduction(+:t1, t2, t3, t4, t5, t6, t7)
      do k = start(a), start(a + 1) - 1
        b = partner(k)
        dx = x(a) - x(b)
        dy = y(a) - y(b)
        r2 = dx * dx + dy * dy
        h_ab = 0.5_dp * (h(a) + h(b))
        f = kernel_f(sqrt(r2), h_ab)
        dvx = vx(a) - vx(b)
        dvy = vy(a) - vy(b)
        v_dot_x = dvx * dx + dvy * dy
        pressure = (p_rho2(a) + p_rho2(b)) * f
        chi = h_ab * min(v_dot_x, 0.0_dp) / (r2 + epsilon * h_ab**2)
        viscous = -alpha * 0.5_dp * (c(a) + c(b)) * chi / (0.5_dp * (rho(a) + rho(b))) * f
        laminar = 2.0_dp * r2 * f / (r2 + epsilon * h_ab**2)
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

end module pair_floor_loops

program pair_floor
  use pair_floor_loops, only: dp, plain_half, all_full
  implicit none
  integer, parameter :: side = 50, n = side * side
  real(dp), parameter :: spacing = 0.02_dp, h0 = 1.3_dp * spacing
  real(dp) :: x(n), y(n), h(n), vx(n), vy(n), mass(n), rho(n), c(n), p_rho2(n), vol(n), nu(n)
  real(dp) :: jitter(n, 4), shepard(n, 2), sums(n, 7), drho(n), ax(n), ay(n)
  integer, allocatable :: i(:), j(:), start(:), partner(:)
  integer :: a, b, pairs, full, repeats
  integer, parameter :: seed_size = 64

  call random_seed(put=[(12345 + a, a = 1, seed_size)])
  call random_number(jitter)
  do a = 1, n
    x(a) = spacing * (mod(a - 1, side) + 0.1_dp * (jitter(a, 1) - 0.5_dp))
    y(a) = spacing * ((a - 1) / side + 0.1_dp * (jitter(a, 2) - 0.5_dp))
  end do
  h = h0
  vx = 0.1_dp * (jitter(:, 3) - 0.5_dp)
  vy = 0.1_dp * (jitter(:, 4) - 0.5_dp)
  mass = 850.0_dp * spacing**2
  rho = 850.0_dp * (1.0_dp + 0.01_dp * jitter(:, 1))
  c = 31.6_dp
  p_rho2 = 0.85e5_dp * ((rho / 850.0_dp)**7 - 1.0_dp) / rho**2
  vol = mass / rho
  nu = 3.32e-3_dp / rho

  ! Exact lists by brute force: partners closer than the support 2h.
  allocate (i(n * 20), j(n * 20), start(n + 1), partner(n * 40))
  pairs = 0
  full = 0
  do a = 1, n
    start(a) = full + 1
    do b = 1, n
      if (b == a .or. (x(a) - x(b))**2 + (y(a) - y(b))**2 >= (2.0_dp * h0)**2) cycle
      full = full + 1
      partner(full) = b
      if (b > a) then
        pairs = pairs + 1
        i(pairs) = a
        j(pairs) = b
      end if
    end do
  end do
  start(n + 1) = full + 1
  repeats = 2000

  call time_form('plain_half')
  call time_form('all_full')

contains

  subroutine time_form(name)
    character(len=*), intent(in) :: name
    integer(8) :: t0, t1, rate
    integer :: rep
    real(dp) :: check
    call system_clock(t0, rate)
    do rep = 1, repeats
      shepard = 0.0_dp; sums = 0.0_dp; drho = 0.0_dp; ax = 0.0_dp; ay = 0.0_dp
      select case (name)
      case ('plain_half')
        call plain_half(i(1:pairs), j(1:pairs), x, y, h, vx, vy, mass, rho, c, p_rho2, &
                        drho, ax, ay)
      case ('all_full')
        call all_full(start, partner(1:full), x, y, h, vx, vy, mass, rho, c, p_rho2, vol, &
                      nu, shepard, sums)
      end select
      ! A dependence of the next repeat on this one, so no repeat can be skipped.
      vx(1) = vx(1) + 1.0e-30_dp * (ax(1) + sums(1, 4))
    end do
    call system_clock(t1)
    check = sum(drho) + sum(sums(:, 1))
    print '(a, 1x, i0, 1x, f0.3, 1x, es12.5)', name, pairs, &
      1.0e9_dp * real(t1 - t0, dp) / rate / repeats / pairs, check
  end subroutine time_form

end program pair_floor
