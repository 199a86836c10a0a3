!> The geometry of a scene: what a particle of the 2D section stands for. Planar: a cell of
!> a section, per metre of its depth. Axisymmetric: the ring its cell sweeps about the
!> axis, a vertical line at x = axis_x (the circular slick; docs/model.md). A particle's
!> mass is its density times its cell's area times its measure (1, or the ring's length),
!> and every sum over pairs weighs a particle with its mass over its measure; so a
!> geometry is its measure here, and the terms of its own (the ring forms of the pair
!> terms, the hoop term of Eq. 5) chosen before the time loop. A new geometry is a
!> constant, a name and its measure here and a row of GEOMETRIES in slick_pair_loops
!> (docs/architecture.md, "Where to add").
module slick_geometry
  use slick_kinds, only: dp, pi
  implicit none
  private
  public :: geometry_planar, geometry_axisymmetric, geometry_names, geometry_id
  public :: section_measure, ring_length

  integer, parameter :: geometry_planar = 1
  integer, parameter :: geometry_axisymmetric = 2
  !> The case's `&scene geometry` values, by constant.
  character(len=*), parameter :: geometry_names(2) = [character(len=16) :: 'planar', &
    'axisymmetric']

contains

  !> The constant of a geometry's name, 0 for a name that is none.
  pure integer function geometry_id(name)
    character(len=*), intent(in) :: name
    geometry_id = findloc(geometry_names, name, dim=1)
  end function geometry_id

  !> The length a particle of the section at distance `radius` (m) from the axis sweeps:
  !> 1 in a planar section (its mass is per metre of depth), the ring's 2 pi |r| about
  !> the axis (m).
  elemental real(dp) function section_measure(geometry, radius)
    integer, intent(in) :: geometry
    real(dp), intent(in) :: radius
    if (geometry == geometry_axisymmetric) then
      section_measure = ring_length(radius)
    else
      section_measure = 1.0_dp
    end if
  end function section_measure

  !> The length 2 pi |r| of the ring a particle at radius r stands for (m). The images
  !> behind the axis (r < 0) stand for the rings of their particles.
  elemental real(dp) function ring_length(radius)
    real(dp), intent(in) :: radius
    ring_length = 2.0_dp * pi * abs(radius)
  end function ring_length

end module slick_geometry
