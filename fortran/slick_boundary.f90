!> Rigid planes and the particle-plane collisions of Eqs. 7-8.
!>
!> A particle collides with a plane when its centre comes closer to it than its radius r.
!> Eq. 8 moves the centre back along the normal by (1 + CR)(r - d), d the signed distance
!> of the centre from the plane; Eq. 7 reverses the normal velocity and scales it by CR,
!> leaving the tangential part as it is. A particle that leaves one plane into another
!> (a corner, the paper's Figure 2) is treated again until it is clear of every plane.
module slick_boundary
  use slick_kinds, only: dp
  implicit none
  private
  public :: plane_set, make_planes, collide_with_planes, distance_to_plane

  type :: plane_set
    integer :: count = 0
    real(dp), allocatable :: x(:), y(:)     !< m, a point on each plane
    real(dp), allocatable :: nx(:), ny(:)   !< unit normal, pointing into the fluid
  end type plane_set

  !> Passes over the planes per particle and step; two meet at a corner, so a few passes
  !> settle any sequence of reflections that a step can produce.
  integer, parameter :: max_passes = 8
  real(dp), parameter :: contact_tolerance = 1.0e-9_dp

contains

  !> Planes through (x, y) with normals (nx, ny), which are normalised here.
  pure function make_planes(x, y, nx, ny) result(planes)
    real(dp), intent(in) :: x(:), y(:), nx(:), ny(:)
    type(plane_set) :: planes
    real(dp) :: norm(size(x))
    planes%count = size(x)
    norm = hypot(nx, ny)
    allocate (planes%x(size(x)), planes%y(size(x)), planes%nx(size(x)), planes%ny(size(x)))
    planes%x = x
    planes%y = y
    planes%nx = nx / norm
    planes%ny = ny / norm
  end function make_planes

  !> Signed distance of (px, py) from plane k, positive on the fluid side, in m.
  elemental real(dp) function distance_to_plane(x, y, nx, ny, px, py)
    real(dp), intent(in) :: x, y, nx, ny, px, py
    distance_to_plane = (px - x) * nx + (py - y) * ny
  end function distance_to_plane

  !> Apply Eqs. 7-8 to every particle; `collisions` counts the particle-plane impacts.
  subroutine collide_with_planes(planes, restitution, radius, x, y, vx, vy, collisions)
    type(plane_set), intent(in) :: planes
    real(dp), intent(in) :: restitution, radius
    real(dp), intent(inout) :: x(:), y(:), vx(:), vy(:)
    integer, intent(out) :: collisions
    integer :: a, k, pass
    real(dp) :: d, shift, normal_speed
    logical :: hit

    collisions = 0
    ! Particles collide independently, so threads share them with the same result.
    !$omp parallel do schedule(static) private(pass, hit, k, d, shift, normal_speed) &
    !$omp reduction(+:collisions)
    do a = 1, size(x)
      do pass = 1, max_passes
        hit = .false.
        do k = 1, planes%count
          d = distance_to_plane(planes%x(k), planes%y(k), planes%nx(k), planes%ny(k), &
                                x(a), y(a))
          ! The tolerance keeps a particle left exactly at d = r (CR = 0) from counting as
          ! a new impact because of round-off.
          if (d >= radius * (1.0_dp - contact_tolerance)) cycle
          hit = .true.
          collisions = collisions + 1
          shift = (1.0_dp + restitution) * (radius - d)
          x(a) = x(a) + shift * planes%nx(k)
          y(a) = y(a) + shift * planes%ny(k)
          ! Only a particle moving into the plane has its normal velocity reversed; one
          ! already leaving it keeps its velocity.
          normal_speed = vx(a) * planes%nx(k) + vy(a) * planes%ny(k)
          if (normal_speed < 0.0_dp) then
            vx(a) = vx(a) - (1.0_dp + restitution) * normal_speed * planes%nx(k)
            vy(a) = vy(a) - (1.0_dp + restitution) * normal_speed * planes%ny(k)
          end if
        end do
        if (.not. hit) exit
      end do
    end do
    !$omp end parallel do
  end subroutine collide_with_planes

end module slick_boundary
