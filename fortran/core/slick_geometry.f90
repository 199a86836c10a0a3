!> The geometry of a scene: what a particle of the 2D section stands for. Planar: a cell of
!> a section, per metre of its depth. Axisymmetric: the ring its cell sweeps about the
!> axis, a vertical line at x = axis_x (the circular slick; docs/model.md). A particle's
!> mass is its density times its cell's area times its measure (1, or the ring's length),
!> and every sum over pairs weighs a particle with its mass over its measure; splits and
!> merges share and keep mass by the measure. A geometry is a row of `geometries` here
!> (what the rest of the solver asks of it: its measure, the boundary at its symmetry
!> line, whether Eq. 5 follows the section's area, the law a slick in it spreads by), its measure, and a
!> row of GEOMETRIES in slick_pair_loops (its pair weights and the terms of its own,
!> chosen before the time loop; docs/architecture.md, "Where to add").
module slick_geometry
  use slick_kinds, only: dp, pi
  implicit none
  private
  public :: geometry_planar, geometry_axisymmetric, geometry_names, geometry_id
  public :: geometry_traits, geometries, section_measure, ring_length

  integer, parameter :: geometry_planar = 1
  integer, parameter :: geometry_axisymmetric = 2

  !> What a geometry is to the rest of the solver.
  type :: geometry_traits
    !> The case's `&scene geometry` value.
    character(len=16) :: name
    !> Its measure is 1 everywhere: a particle's pair mass is its mass.
    logical :: unit_measure
    !> Its symmetry line (x = column_centre with `symmetry`) is an axis, whose particles
    !> are the images of the moving ones beside it (slick_axis), not a plane of mirrored
    !> wall particles.
    logical :: axis
    !> Eq. 5 (variable h) follows a particle's area in the section, not its volume: the
    !> ring's own growth v_r / r taken out of its rate (slick_equations).
    logical :: section_smoothing
    !> The law of Fay a slick on moving water spreads by in it (slick_fay).
    character(len=16) :: spreading_law
  end type geometry_traits

  !> The geometries, by constant.
  type(geometry_traits), parameter :: geometries(2) = [ &
    geometry_traits('planar', .true., .false., .false., 'planar'), &
    geometry_traits('axisymmetric', .false., .true., .true., 'axisymmetric')]
  !> The case's `&scene geometry` values, by constant.
  character(len=16), parameter :: geometry_names(2) = geometries%name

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
    if (geometries(geometry)%unit_measure) then
      section_measure = 1.0_dp
    else
      section_measure = ring_length(radius)
    end if
  end function section_measure

  !> The length 2 pi |r| of the ring a particle at radius r stands for (m). The images
  !> behind the axis (r < 0) stand for the rings of their particles.
  elemental real(dp) function ring_length(radius)
    real(dp), intent(in) :: radius
    ring_length = 2.0_dp * pi * abs(radius)
  end function ring_length

end module slick_geometry
