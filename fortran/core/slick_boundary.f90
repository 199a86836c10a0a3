!> Rigid planes and the particle-plane collisions of Eqs. 7-8.
!>
!> A particle collides with a plane when its centre comes closer to it than its radius r.
!> Eq. 8 moves the centre back along the normal by (1 + CR)(r - d), d the signed distance
!> of the centre from the plane; Eq. 7 reverses the normal velocity and scales it by CR,
!> leaving the tangential part as it is. A particle that leaves one plane into another
!> (a corner, the paper's Figure 2) is treated again until it is clear of every plane.
module slick_boundary
  use slick_kinds, only: dp, hp, wp, dims
  implicit none
  private
  public :: plane_set, make_planes, collide_with_planes, collide_particle, distance_to_plane

  type :: plane_set
    integer :: count = 0
    real(dp), allocatable :: point(:, :)    !< m, a point on each plane (dims, plane)
    real(dp), allocatable :: normal(:, :)   !< unit normal, pointing into the fluid
  end type plane_set

  !> Passes over the planes per particle and step; two meet at a corner, so a few passes
  !> settle any sequence of reflections that a step can produce.
  integer, parameter :: max_passes = 8
  real(dp), parameter :: contact_tolerance = 1.0e-9_dp

contains

  !> Planes through `point(k, :)` with normals `normal(k, :)`, which are normalised here.
  pure function make_planes(point, normal) result(planes)
    real(dp), intent(in) :: point(:, :), normal(:, :)
    type(plane_set) :: planes
    integer :: k
    planes%count = size(point, 1)
    planes%point = transpose(point)
    planes%normal = transpose(normal)
    do k = 1, planes%count
      planes%normal(:, k) = planes%normal(:, k) / norm2(planes%normal(:, k))
    end do
  end function make_planes

  !> Signed distance of particle a (positions pos) from the plane through `point` with
  !> unit `normal`, positive on the fluid side, in m.
  pure real(dp) function distance_to_plane(point, normal, pos, a)
    real(dp), intent(in) :: point(:), normal(:)
    real(hp), intent(in) :: pos(:, :)
    integer, intent(in) :: a
    distance_to_plane = sum((real(pos(a, :), dp) - point) * normal)
  end function distance_to_plane

  !> Apply Eqs. 7-8 to every particle; `collisions` counts the particle-plane impacts.
  subroutine collide_with_planes(planes, restitution, radius, pos, vel, collisions)
    type(plane_set), intent(in) :: planes
    real(dp), intent(in) :: restitution, radius
    real(hp), intent(inout) :: pos(:, :)
    real(wp), intent(inout) :: vel(:, :)
    integer, intent(out) :: collisions
    integer :: a
    collisions = 0
    ! Particles collide independently, so threads share them with the same result.
    !$omp parallel do schedule(static) reduction(+:collisions)
    do a = 1, size(pos, 1)
      call collide_particle(planes, restitution, radius, pos, vel, a, collisions)
    end do
    !$omp end parallel do
  end subroutine collide_with_planes

  !> Eqs. 7-8 for particle a (positions pos, velocities vel); `collisions` grows by its
  !> impacts.
  pure subroutine collide_particle(planes, restitution, radius, pos, vel, a, collisions)
    type(plane_set), intent(in) :: planes
    real(dp), intent(in) :: restitution, radius
    real(hp), intent(inout) :: pos(:, :)
    real(wp), intent(inout) :: vel(:, :)
    integer, intent(in) :: a
    integer, intent(inout) :: collisions
    integer :: k, pass, dim
    real(dp) :: d, shift, normal_speed
    logical :: hit
    do pass = 1, max_passes
      hit = .false.
      do k = 1, planes%count
        d = 0.0_dp
        do dim = 1, dims
          d = d + (real(pos(a, dim), dp) - planes%point(dim, k)) * planes%normal(dim, k)
        end do
        ! The tolerance keeps a particle left exactly at d = r (CR = 0) from counting as
        ! a new impact because of round-off.
        if (d >= radius * (1.0_dp - contact_tolerance)) cycle
        hit = .true.
        collisions = collisions + 1
        shift = (1.0_dp + restitution) * (radius - d)
        pos(a, :) = pos(a, :) + real(shift * planes%normal(:, k), hp)
        ! Only a particle moving into the plane has its normal velocity reversed; one
        ! already leaving it keeps its velocity.
        normal_speed = sum(real(vel(a, :), dp) * planes%normal(:, k))
        if (normal_speed < 0.0_dp) vel(a, :) = vel(a, :) - real((1.0_dp + restitution) &
                                                             * normal_speed * planes%normal(:, k), wp)
      end do
      if (.not. hit) exit
    end do
  end subroutine collide_particle

end module slick_boundary
