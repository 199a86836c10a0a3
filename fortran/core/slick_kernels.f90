!> Smoothing kernels W(r, h) and their radial derivatives dW/dr.
!>
!> Both kernels have compact support of radius 2h, so one cell list serves either.
!> Normalisation constants make the integral of W over its support equal to 1 in the
!> dimension asked for (2 or 3).
module slick_kernels
  use slick_kinds, only: dp, wp, pi
  implicit none
  private
  public :: kernel_cubic_spline, kernel_wendland_c2, kernel_wendland_c4
  public :: kernel_support_factor, kernel_value, kernel_derivative, kernel_id
  public :: kernel_normalisation, kernel_on_pairs, lattice_moment

  integer, parameter :: kernel_cubic_spline = 1
  integer, parameter :: kernel_wendland_c2 = 2
  integer, parameter :: kernel_wendland_c4 = 3
  !> Support radius over smoothing length, the same for every kernel.
  real(dp), parameter :: kernel_support_factor = 2.0_dp

contains

  !> Kernel identifier from its case-file name; 0 when the name is not known.
  pure integer function kernel_id(name)
    character(len=*), intent(in) :: name
    select case (trim(adjustl(name)))
    case ('cubic_spline')
      kernel_id = kernel_cubic_spline
    case ('wendland_c2')
      kernel_id = kernel_wendland_c2
    case ('wendland_c4')
      kernel_id = kernel_wendland_c4
    case default
      kernel_id = 0
    end select
  end function kernel_id

  !> Factor sigma such that W = sigma / h**dim * f(q).
  pure real(dp) function kernel_normalisation(kind, dim)
    integer, intent(in) :: kind, dim
    kernel_normalisation = 0.0_dp
    select case (kind)
    case (kernel_cubic_spline)
      ! Monaghan & Lattanzio (1985) M4 spline with support 2h.
      if (dim == 2) kernel_normalisation = 10.0_dp / (7.0_dp * pi)
      if (dim == 3) kernel_normalisation = 1.0_dp / pi
    case (kernel_wendland_c2)
      ! Wendland C2 written in q = r/h on [0, 2] (Dehnen & Aly 2012 scaling).
      if (dim == 2) kernel_normalisation = 7.0_dp / (4.0_dp * pi)
      if (dim == 3) kernel_normalisation = 21.0_dp / (16.0_dp * pi)
    case (kernel_wendland_c4)
      ! Wendland C4, (1 - u)^6 (1 + 6 u + 35 u^2 / 3) in u = q / 2 (Dehnen & Aly 2012,
      ! Table 1: 9 / pi and 495 / (32 pi) over the support radius 2h to the dim).
      if (dim == 2) kernel_normalisation = 9.0_dp / (4.0_dp * pi)
      if (dim == 3) kernel_normalisation = 495.0_dp / (256.0_dp * pi)
    end select
  end function kernel_normalisation

  !> W(r, h) in 1/m**dim.
  elemental real(dp) function kernel_value(kind, dim, r, h) result(w)
    integer, intent(in) :: kind, dim
    real(dp), intent(in) :: r, h
    real(dp) :: q, sigma
    q = r / h
    sigma = kernel_normalisation(kind, dim) / h**dim
    w = 0.0_dp
    select case (kind)
    case (kernel_cubic_spline)
      if (q < 1.0_dp) then
        w = sigma * (1.0_dp - 1.5_dp * q**2 + 0.75_dp * q**3)
      else if (q < 2.0_dp) then
        w = sigma * 0.25_dp * (2.0_dp - q)**3
      end if
    case (kernel_wendland_c2)
      if (q < 2.0_dp) then
        w = sigma * (1.0_dp - 0.5_dp * q)**4 * (2.0_dp * q + 1.0_dp)
      end if
    case (kernel_wendland_c4)
      if (q < 2.0_dp) then
        w = sigma * (1.0_dp - 0.5_dp * q)**6 * (1.0_dp + 3.0_dp * q + 35.0_dp / 12.0_dp * q**2)
      end if
    end select
  end function kernel_value

  !> dW/dr (r, h) in 1/m**(dim+1); zero at r = 0 and beyond the support.
  elemental real(dp) function kernel_derivative(kind, dim, r, h) result(dw)
    integer, intent(in) :: kind, dim
    real(dp), intent(in) :: r, h
    real(dp) :: q, sigma
    q = r / h
    sigma = kernel_normalisation(kind, dim) / h**(dim + 1)
    dw = 0.0_dp
    select case (kind)
    case (kernel_cubic_spline)
      if (q < 1.0_dp) then
        dw = sigma * (-3.0_dp * q + 2.25_dp * q**2)
      else if (q < 2.0_dp) then
        dw = -sigma * 0.75_dp * (2.0_dp - q)**2
      end if
    case (kernel_wendland_c2)
      if (q < 2.0_dp) then
        dw = -sigma * 5.0_dp * q * (1.0_dp - 0.5_dp * q)**3
      end if
    case (kernel_wendland_c4)
      if (q < 2.0_dp) then
        dw = -sigma * 14.0_dp / 3.0_dp * q * (1.0_dp + 2.5_dp * q) * (1.0_dp - 0.5_dp * q)**5
      end if
    end select
  end function kernel_derivative

  !> The kernel gradient's first moment along one axis on the square (cubic) lattice of
  !> unit spacing with h = ratio: M = sum_b (x_b - x_a) dW_ab/dx_a over the lattice's nodes,
  !> each of unit volume. Each node's sum is 1 in the continuum; on the lattice it is not
  !> (0.974 for Wendland C2 at h = 1.3 dx), and a pressure gradient summed on it is M times
  !> the true one.
  pure real(dp) function lattice_moment(kind, dim, ratio)
    integer, intent(in) :: kind, dim
    real(dp), intent(in) :: ratio
    integer :: i, j, k, reach, last_k
    real(dp) :: r
    reach = ceiling(kernel_support_factor * ratio)
    last_k = merge(reach, 0, dim == 3)
    lattice_moment = 0.0_dp
    do k = -last_k, last_k
      do j = -reach, reach
        do i = -reach, reach
          r = sqrt(real(i * i + j * j + k * k, dp))
          if (r > 0.0_dp) lattice_moment = lattice_moment &
            - real(i * i, dp) * kernel_derivative(kind, dim, r, ratio) / r
        end do
      end do
    end do
  end function lattice_moment

  !> W and (dW/dr)/r for many (r, h) at once, in the dimension `dim`, in the solver's
  !> precision (wp). The same values as kernel_value and kernel_derivative / r, written
  !> without branches so the compiler can vectorise the loop; (dW/dr)/r stays finite at
  !> r = 0, where it is the limit.
  pure subroutine kernel_on_pairs(kind, dim, r, h, w, gradient)
    integer, intent(in) :: kind, dim
    real(wp), intent(in) :: r(:), h(:)
    real(wp), intent(out) :: w(:), gradient(:)
    real(wp) :: sigma, q, inv_h, scale, far, near, inside, cube
    integer :: k

    sigma = real(kernel_normalisation(kind, dim), wp)
    ! One more 1/h in 3D, as a factor: an `if` on dim inside the loops stops gfortran
    ! from vectorising them.
    cube = merge(1.0_wp, 0.0_wp, dim == 3)
    select case (kind)
    case (kernel_cubic_spline)
      do k = 1, size(r)
        inv_h = 1.0_wp / h(k)
        q = r(k) * inv_h
        scale = sigma * inv_h * inv_h * (1.0_wp + cube * (inv_h - 1.0_wp))
        far = max(2.0_wp - q, 0.0_wp)
        near = max(1.0_wp - q, 0.0_wp)
        ! 1 - 1.5 q^2 + 0.75 q^3 = (2 - q)^3 / 4 - (1 - q)^3 on q < 1.
        w(k) = scale * (0.25_wp * far**3 - near**3)
        ! dW/dq / q: -3 + 2.25 q inside q < 1, -0.75 (2 - q)^2 / q outside (the two
        ! agree at q = 1). Both are computed and weighted by inside = 1 or 0: gfortran
        ! turns a merge here into a branch and would not vectorise the loop.
        inside = 0.5_wp + sign(0.5_wp, 1.0_wp - q)
        gradient(k) = scale * inv_h**2 * (inside * (-3.0_wp + 2.25_wp * q) &
                                          - (1.0_wp - inside) * 0.75_wp * far**2 / max(q, 1.0_wp))
      end do
    case (kernel_wendland_c2)
      do k = 1, size(r)
        inv_h = 1.0_wp / h(k)
        q = r(k) * inv_h
        scale = sigma * inv_h * inv_h * (1.0_wp + cube * (inv_h - 1.0_wp))
        far = max(1.0_wp - 0.5_wp * q, 0.0_wp)
        w(k) = scale * far**4 * (2.0_wp * q + 1.0_wp)
        gradient(k) = -5.0_wp * scale * inv_h**2 * far**3
      end do
    case (kernel_wendland_c4)
      do k = 1, size(r)
        inv_h = 1.0_wp / h(k)
        q = r(k) * inv_h
        scale = sigma * inv_h * inv_h * (1.0_wp + cube * (inv_h - 1.0_wp))
        far = max(1.0_wp - 0.5_wp * q, 0.0_wp)
        w(k) = scale * far**6 * (1.0_wp + 3.0_wp * q + 35.0_wp / 12.0_wp * q * q)
        gradient(k) = -14.0_wp / 3.0_wp * scale * inv_h**2 * (1.0_wp + 2.5_wp * q) * far**5
      end do
    case default
      w = 0.0_wp
      gradient = 0.0_wp
    end select
  end subroutine kernel_on_pairs

end module slick_kernels
