!> The axis of the circular slick: images of the moving particles beside it.
!>
!> In the meridian plane (r, z) of an axisymmetric flow the axis r = 0 is a line of
!> symmetry: the flow beyond it is the mirror image of the flow before it, with the
!> radial velocity reversed. The particles of the phase that acts as the axis
!> (interaction_axis) are those images. At every build of the neighbour list the moving
!> particles within `reach` of the axis (a support plus the list's skin) each take one of
!> the phase's slots, and the slots left over are parked below the tank, out of every
!> particle's reach; at every step each image takes its particle's state, mirrored. A
!> particle beside the axis then sees the fluid itself beyond it (oil images of oil,
!> water of water, at their own density, pressure and velocity), where a wall-like
!> layer would show it a copy of its own state: near the axis, where the rings are thin
!> and d rho/dt has its v_r / r, that copy's error drives the flow (docs/model.md).
!>
!> A particle that has no image between builds is one that was further than `reach`
!> at the build: the list's skin keeps it beyond a support of the axis until the next.
module slick_axis
  use slick_kinds, only: dp, hp, wp, pi, dims
  use slick_particles, only: particle_set, copy_state
  use slick_refinement, only: level_map, split_particles, level_spacing
  implicit none
  private
  public :: place_images, mirror_images, split_rings

contains

  !> Give the slots of phase `images` to the moving particles closer than `reach` to the
  !> axis x = axis_x, in index order, and park the rest at (axis_x - park, -park).
  !> `enough` is false when there were fewer slots than such particles.
  subroutine place_images(particles, images, axis_x, reach, park, enough)
    type(particle_set), intent(inout) :: particles
    integer, intent(in) :: images
    real(wp), intent(in) :: axis_x, reach, park
    logical, intent(out) :: enough
    integer :: a, slot
    slot = particles%first(images) - 1
    enough = .true.
    do a = 1, particles%moving
      if (real(particles%pos(a, 1), wp) - axis_x >= reach) cycle
      if (slot == particles%last(images)) then
        enough = .false.
        exit
      end if
      slot = slot + 1
      particles%image_of(slot) = a
    end do
    do slot = slot + 1, particles%last(images)
      particles%image_of(slot) = 0
      particles%pos(slot, :) = real(-park, hp)
      particles%pos(slot, 1) = real(axis_x - park, hp)
      particles%vel(slot, :) = 0.0_wp
    end do
    call mirror_images(particles, images, axis_x)
  end subroutine place_images

  !> Every image of phase `images` takes its particle's present state, mirrored in the
  !> axis x = axis_x.
  subroutine mirror_images(particles, images, axis_x)
    type(particle_set), intent(inout) :: particles
    integer, intent(in) :: images
    real(wp), intent(in) :: axis_x
    integer :: slot, a
    do slot = particles%first(images), particles%last(images)
      a = particles%image_of(slot)
      if (a == 0) cycle
      call copy_state(particles, a, slot)
      particles%pos(slot, 1) = 2.0_hp * real(axis_x, hp) - particles%pos(a, 1)
      particles%vel(slot, 1) = -particles%vel(a, 1)
    end do
  end subroutine mirror_images

  !> Split every moving particle whose ring has grown (grown_rings: the criterion) in two
  !> along its height (split_in_height: the stencil), the axis and the levels' spacings
  !> those of `map`; `splits` counts the particles split.
  subroutine split_rings(particles, phases, moving_phases, map, splits)
    type(particle_set), intent(inout) :: particles
    integer, intent(in) :: phases, moving_phases
    type(level_map), intent(in) :: map
    integer, intent(out) :: splits
    real(wp) :: axis_x
    axis_x = real(map%axis_x, wp)
    call split_in_height(particles, phases, moving_phases, axis_x, &
                         grown_rings(particles, axis_x, map%spacing), splits)
  end subroutine split_rings

  !> The rings' criterion, one mark per moving particle: its area in the meridian plane,
  !> m / (2 pi r rho), exceeds two cells of its level, 2 s^2 (s = spacing 2^level, m;
  !> slick_refinement). A ring drawn towards the axis keeps its volume, and its section
  !> grows as r0/r past what one particle of its lattice can stand for.
  pure function grown_rings(particles, axis_x, spacing) result(split)
    type(particle_set), intent(in) :: particles
    real(wp), intent(in) :: axis_x
    real(dp), intent(in) :: spacing
    logical :: split(particles%moving)
    integer :: a
    do a = 1, particles%moving
      split(a) = meridian_area(particles, a, axis_x) &
                 > real(2.0_dp * level_spacing(spacing, particles%level(a))**2, wp)
    end do
  end function grown_rings

  !> The ring's split: each moving particle marked `split` becomes two of half its mass
  !> at its radius, one above the other, a quarter of its section's side from its centre
  !> (the ring cut in two along its height); `splits` counts the particles split; the set
  !> grows by as many.
  subroutine split_in_height(particles, phases, moving_phases, axis_x, split, splits)
    type(particle_set), intent(inout) :: particles
    integer, intent(in) :: phases, moving_phases
    real(wp), intent(in) :: axis_x
    logical, intent(in) :: split(:)
    integer, intent(out) :: splits
    integer, allocatable :: source(:), half(:)
    integer :: k
    real(wp) :: area
    splits = count(split)
    if (splits == 0) return
    call split_particles(particles, phases, moving_phases, split, 1, source, half)
    ! The lower half (0) and the upper (1), each still its mother's copy until here.
    do k = 1, particles%moving
      if (.not. split(source(k))) cycle
      area = meridian_area(particles, k, axis_x)
      particles%mass(k) = 0.5_wp * particles%mass(k)
      particles%pos(k, dims) = particles%pos(k, dims) &
                               + real((2 * half(k) - 1) * 0.25_wp * sqrt(area), hp)
    end do
  end subroutine split_in_height

  !> Particle a's area in the meridian plane, m / (2 pi r rho) (m2).
  pure real(wp) function meridian_area(particles, a, axis_x)
    type(particle_set), intent(in) :: particles
    integer, intent(in) :: a
    real(wp), intent(in) :: axis_x
    meridian_area = particles%mass(a) / (2.0_wp * real(pi, wp) &
                    * abs(real(particles%pos(a, 1), wp) - axis_x) * particles%density(a))
  end function meridian_area

end module slick_axis
