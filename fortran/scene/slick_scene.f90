!> The initial state of a scene, built from the case: the phases, the oil column as a
!> square lattice (standing on the rigid plane, or in moving water), the water (none,
!> fixed particles under the plane, or a moving layer), the planes, and the SPH model.
module slick_scene
  use slick_kinds, only: dp, hp, wp, dims
  use slick_case, only: case_config, effective_gravity, draft_of, water_level, refinements, &
                        scene_levels
  use slick_model, only: sph_model
  use slick_phases, only: phase_table, add_phase, interaction_wall, interaction_symmetry, &
                          interaction_axis, moving_phase_count
  use slick_particles, only: particle_set, allocate_particles
  use slick_boundary, only: plane_set, make_planes
  use slick_geometry, only: geometry_id, geometries, section_measure
  use slick_tait, only: tait_density, tait_sound_speed, tait_pressure, tait_hydrostatic
  use slick_kernels, only: kernel_id, kernel_support_factor, lattice_moment
  use slick_hydrostatic_split, only: split_water, tabulate_rest_column
  use slick_refinement, only: level_map, level_spacing, target_level
  use slick_level_coupling, only: couple_across_levels, couple_everywhere
  use slick_lattice, only: cell_edges, mirrored_edges, edge_at_or_below, edge_at_or_above
  implicit none
  private
  public :: build_model, build_phases, build_particles, build_planes, lattice_counts
  public :: column_base, wall_layers, park_distance, split_water_of, build_level_map

  !> The phase of moving water, whose rest state the hydrostatic split takes off.
  character(len=*), parameter :: moving_water = 'water'
  !> The regions of the level map's floors (slick_refinement, target_level): the
  !> column's, and the water's beyond it.
  integer, parameter :: near = 1, far = 2

  !> Where build_particles puts a scene's particles (the column's sides, base and top,
  !> the water's level, the tank's left edge, m), and its two passes over them: the
  !> first counts each phase's particles, the second places them.
  type :: scene_layout
    real(dp) :: dx = 0, left = 0, right = 0, base = 0, top = 0, level = 0, low = 0
    real(dp) :: g = 0                      !< m/s2, the gravity of the rest state
    logical :: hydrostatic = .false.       !< start from the pressure at rest (else rest density)
    logical :: halved = .false.            !< the half beside a symmetry plane
    logical :: axis = .false.              !< the symmetry line is the geometry's axis (images)
    integer :: oil_rows = 0, water_columns = 0, water_rows = 0, layers = 0
    integer :: pass = 0
    integer, allocatable :: counts(:)      !< particles of each phase laid so far
    type(level_map) :: levels
  end type scene_layout

contains

  !> The model of `case`, whose phase table is `phases`.
  pure function build_model(case, phases) result(model)
    type(case_config), intent(in) :: case
    type(phase_table), intent(in) :: phases
    type(sph_model) :: model
    model%kernel = kernel_id(case%sph%kernel)
    model%av_alpha = real(case%sph%av_alpha, wp)
    model%av_beta = real(case%sph%av_beta, wp)
    model%av_epsilon = real(case%sph%av_epsilon, wp)
    model%gravity = effective_gravity(case)
    model%rest_gravity = rest_gravity(case)
    model%moment_floor = real(case%sph%cspm_moment_floor, wp)
    model%density_diffusion = real(case%sph%density_diffusion, wp)
    model%interface_diffusion = real(case%sph%interface_diffusion, wp)
    model%shifting = real(case%sph%shifting, wp)
    model%full_spread = real(dims * lattice_moment(kernel_id(case%sph%kernel), dims, &
                                                   case%sph%smoothing_ratio), wp)
    if (case%sph%hydrostatic_split > 0.0_dp) model%split = tabulate_rest_column( &
      split_water_of(case, phases), water_level(case), &
      -(wall_layers(case) + 1) * bottom_spacing(case))
    model%levels = scene_levels(case)
    if (model%levels > 1) model%coupling_scope = couple_across_levels
    if (case%sph%pressure_reference == 'local_mean') model%coupling_scope = couple_everywhere
    model%uncoupled_surface = case%scene%layer_particles > 0 &
      .or. model%coupling_scope == couple_everywhere
    model%cspm_gradient = case%sph%pressure_gradient == 'cspm'
    model%laminar_viscosity = case%sph%laminar_viscosity .and. (case%fluid%oil_viscosity > 0.0_dp &
      .or. (case%scene%water == 'moving' .and. case%fluid%water_viscosity > 0.0_dp))
    model%variable_smoothing = case%sph%variable_smoothing
    ! The symmetry plane x = column_centre, the fluid on its +x side.
    if (case%scene%symmetry) model%symmetry_normal(1) = 1.0_wp
    model%geometry = geometry_id(case%scene%geometry)
    if (geometries(model%geometry)%axis) then
      model%axis_x = real(case%scene%column_centre, wp)
      model%axis_park = real(park_distance(case), wp)
    end if
  end function build_model

  !> Where the levels of the moving water stand (slick_refinement): particle_spacing is
  !> level `refinements` (the layer criterion's finer levels below it), band j from j
  !> level_depth below the water level down within column_width/2 + level_depth of the
  !> column's centre, from j far_level_depth beyond; each floor and each side of the
  !> column's region an edge of the coarsest level's lattice (at or below the column's
  !> base, beside the column), so that each level's cells fill its band. The layer
  !> criterion's bins are two particle_spacing wide, from the tank's (or the half tank's)
  !> left edge, all at the base level until the oil is followed.
  pure function build_level_map(case, phases) result(map)
    type(case_config), intent(in) :: case
    type(phase_table), intent(in) :: phases
    type(level_map) :: map
    integer :: k, band
    real(dp) :: reach, left, right
    real(dp), allocatable :: xe(:), ye(:)
    map%base = refinements(case)
    map%levels = scene_levels(case)
    map%spacing = case%scene%finest_spacing
    map%phase = findloc(phases%name(1:phases%count), moving_water, 1)
    map%geometry = geometry_id(case%scene%geometry)
    map%axis_x = case%scene%column_centre
    allocate (map%floor_height(0:map%levels - 1, 2))
    map%floor_height = huge(1.0_dp)
    map%floor_height(map%levels - 1, :) = 0.0_dp
    if (map%levels > 1) then
      ye = lattice_y(case, map%levels - 1, tank_low(case) - 1.0_dp)
      do k = map%base, map%levels - 2
        band = k - map%base + 1
        map%floor_height(k, near) = edge_at_or_below(ye, water_level(case) - band &
          * case%scene%level_depth, 0.0_dp, column_base(case))
        map%floor_height(k, far) = edge_at_or_below(ye, water_level(case) - band &
          * case%scene%far_level_depth, 0.0_dp, column_base(case))
      end do
      xe = lattice_x(case, map%levels - 1)
      call column_sides(case, left, right)
      reach = 0.5_dp * case%scene%column_width + case%scene%level_depth
      map%near_low = edge_at_or_below(xe, case%scene%column_centre - reach, xe(1), left)
      map%near_high = edge_at_or_above(xe, case%scene%column_centre + reach, right, xe(size(xe)))
    end if
    map%support_ratio = kernel_support_factor * case%sph%smoothing_ratio
    map%layer_particles = case%scene%layer_particles
    if (map%layer_particles == 0) return
    map%oil_phase = findloc(phases%name(1:phases%count), 'oil', 1)
    map%surface = water_level(case)
    map%centre = case%scene%column_centre
    map%layer_low = tank_low(case)
    map%layer_width = 2.0_dp * case%scene%particle_spacing
    allocate (map%layer_level(ceiling((case%scene%tank_length - map%layer_low) &
                                      / map%layer_width) + 1))
    map%layer_level = map%base
  end function build_level_map

  !> The cell edges of level k's lattice across the tank (or the half tank), m: the
  !> tank's ends and the column's sides among them (slick_lattice).
  pure function lattice_x(case, k) result(edges)
    type(case_config), intent(in) :: case
    integer, intent(in) :: k
    real(dp), allocatable :: edges(:)
    real(dp) :: left, right
    call column_sides(case, left, right)
    edges = cell_edges([tank_low(case), case%scene%tank_length, left, right], &
                       level_spacing(case%scene%finest_spacing, k), scene_levels(case) - 1 - k, &
                       left, right)
  end function lattice_x

  !> The cell edges of level k's lattice from the bottom to the tank's top at x, m: the
  !> oil's base among them and, in the column, the oil's top, beside it the water's
  !> surface (slick_lattice). The water beside the column and the oil meet at the
  !> column's sides, so their rows need not agree above the base: a freeboard or a
  !> draft of a fraction of a spacing is no sliver of cells.
  pure function lattice_y(case, k, x) result(edges)
    type(case_config), intent(in) :: case
    integer, intent(in) :: k
    real(dp), intent(in) :: x
    real(dp), allocatable :: edges(:)
    real(dp) :: left, right, upper
    call column_sides(case, left, right)
    upper = water_level(case)
    if (x > left .and. x < right) upper = column_base(case) + case%scene%column_height
    edges = cell_edges([0.0_dp, case%scene%tank_height, column_base(case), upper], &
                       level_spacing(case%scene%finest_spacing, k), scene_levels(case) - 1 - k, &
                       column_base(case), case%scene%tank_height)
  end function lattice_y

  !> The column's sides in moving water, m (the left one the symmetry plane with
  !> `symmetry`).
  pure subroutine column_sides(case, left, right)
    type(case_config), intent(in) :: case
    real(dp), intent(out) :: left, right
    left = case%scene%column_centre - 0.5_dp * case%scene%column_width
    right = case%scene%column_centre + 0.5_dp * case%scene%column_width
    if (case%scene%symmetry) left = tank_low(case)
  end subroutine column_sides

  !> The tank's (or the half tank's) left edge, m.
  pure real(dp) function tank_low(case)
    type(case_config), intent(in) :: case
    tank_low = 0.0_dp
    if (case%scene%symmetry) tank_low = case%scene%column_centre
  end function tank_low

  !> The spacing of the coarsest level, the water's at the bottom (m).
  pure real(dp) function bottom_spacing(case)
    type(case_config), intent(in) :: case
    bottom_spacing = case%scene%particle_spacing
    if (case%scene%water == 'moving') bottom_spacing = level_spacing(bottom_spacing, &
                                                                      case%scene%water_levels - 1)
  end function bottom_spacing

  !> What the hydrostatic split of `case` takes off: its depth, the moving water's row of
  !> `phases` and the gravities.
  pure function split_water_of(case, phases) result(water)
    type(case_config), intent(in) :: case
    type(phase_table), intent(in) :: phases
    type(split_water) :: water
    integer :: w
    w = findloc(phases%name(1:phases%count), moving_water, 1)
    water = split_water(depth=case%sph%hydrostatic_split, rest_density=phases%rest_density(w), &
                        b=phases%eos_b(w), gamma=phases%eos_gamma(w), &
                        rest_gravity=rest_gravity(case), gravity=effective_gravity(case))
  end function split_water_of

  !> The pressure gradient per unit density (m/s2) that holds a fluid at rest on the
  !> lattice under the case's pressure sum. The symmetric sum over the lattice is its
  !> kernel moment M times the true gradient (0.974 for Wendland C2 at h = 1.3 dx), so the
  !> fluid is at rest under dP/dz = -rho g / M, the pressure it starts from; the CSPM sum
  !> is divided by its moments and holds rho g. Started from rho g, a 3 m tank of water
  !> settled and rang (docs/model.md).
  pure real(dp) function rest_gravity(case)
    type(case_config), intent(in) :: case
    rest_gravity = effective_gravity(case)
    if (case%sph%pressure_gradient /= 'cspm') rest_gravity = rest_gravity &
      / lattice_moment(kernel_id(case%sph%kernel), dims, case%sph%smoothing_ratio)
  end function rest_gravity

  !> The oil; with still water a fixed phase after it; with moving water a second fluid
  !> and the tank's walls. Every phase has the case's B and gamma (see docs/model.md for
  !> why one B).
  pure function build_phases(case) result(phases)
    type(case_config), intent(in) :: case
    type(phase_table) :: phases
    associate (f => case%fluid, p => case%sph)
      call add_phase(phases, 'oil', .true., f%oil_density, p%eos_b, p%eos_gamma, &
                     f%oil_viscosity)
      phases%spreading = phases%count
      select case (case%scene%water)
      case ('static')
        call add_phase(phases, 'still_water', .false., f%water_density, p%eos_b, &
                       p%eos_gamma, f%water_viscosity)
      case ('moving')
        call add_phase(phases, moving_water, .true., f%water_density, p%eos_b, p%eos_gamma, &
                       f%water_viscosity)
        call add_phase(phases, 'wall', .false., f%water_density, p%eos_b, p%eos_gamma, &
                       f%water_viscosity, fixed_as=interaction_wall)
        if (geometries(geometry_id(case%scene%geometry))%axis) then
          call add_phase(phases, 'axis', .false., f%water_density, p%eos_b, p%eos_gamma, &
                         f%water_viscosity, fixed_as=interaction_axis)
        else if (case%scene%symmetry) then
          call add_phase(phases, 'symmetry', .false., f%water_density, p%eos_b, p%eos_gamma, &
                         f%water_viscosity, fixed_as=interaction_symmetry)
        end if
      end select
      phases%tension(1:phases%count) = p%negative_pressure == 'kept'
    end associate
  end function build_phases

  pure function build_planes(case) result(planes)
    type(case_config), intent(in) :: case
    type(plane_set) :: planes
    integer :: n
    n = case%boundary%plane_count
    associate (b => case%boundary)
      planes = make_planes(reshape([b%plane_x(1:n), b%plane_y(1:n)], [n, dims]), &
                           reshape([b%plane_normal_x(1:n), b%plane_normal_y(1:n)], [n, dims]))
    end associate
  end function build_planes

  !> Oil columns and rows, and water columns and rows (zero without water).
  pure subroutine lattice_counts(case, oil_columns, oil_rows, water_columns, water_rows)
    type(case_config), intent(in) :: case
    integer, intent(out) :: oil_columns, oil_rows, water_columns, water_rows
    associate (s => case%scene)
      oil_columns = max(1, nint(s%column_width / s%particle_spacing))
      oil_rows = max(1, nint(s%column_height / s%particle_spacing))
      water_columns = 0
      water_rows = 0
      if (s%water /= 'none') water_columns = max(1, nint(s%tank_length / s%particle_spacing))
      if (s%water == 'static') water_rows = nint(s%plane_level / s%particle_spacing)
      if (s%water == 'moving') water_rows = nint(s%water_depth / s%particle_spacing)
    end associate
  end subroutine lattice_counts

  !> Layers of wall particles behind the tank's walls and bottom under moving water: as
  !> many as the kernel's support reaches, so a fluid particle at the wall has full
  !> support.
  pure integer function wall_layers(case)
    type(case_config), intent(in) :: case
    wall_layers = 0
    if (case%scene%water == 'moving') wall_layers = ceiling(2.0_dp * case%sph%smoothing_ratio &
                                                            - 1.0e-9_dp)
  end function wall_layers

  !> Height of the column's base, in m: on the rigid plane; in moving water the draft
  !> rho_o/rho_w h0 below the water level (floating) or at it (dropped).
  pure real(dp) function column_base(case)
    type(case_config), intent(in) :: case
    if (case%scene%water /= 'moving') then
      column_base = case%scene%plane_level
    else if (case%scene%column_release == 'dropped') then
      column_base = water_level(case)
    else
      column_base = water_level(case) - draft_of(case)
    end if
  end function column_base

  !> How close to the axis of the circular slick a moving particle must be to need an
  !> image at the scene's start, in m: a support of the coarsest level plus the neighbour
  !> list's skin.
  pure real(dp) function axis_reach(case)
    type(case_config), intent(in) :: case
    axis_reach = (1.0_dp + case%sph%neighbour_skin) * kernel_support_factor &
                 * case%sph%smoothing_ratio * case%scene%particle_spacing &
                 * 2.0_dp**(case%scene%water_levels - 1)
  end function axis_reach

  !> Where the axis's unused image slots wait (m behind the axis and below the bottom):
  !> beyond the reach of any particle, however its support grows.
  pure real(dp) function park_distance(case)
    type(case_config), intent(in) :: case
    park_distance = 4.0_dp * axis_reach(case) + wall_layers(case) * case%scene%particle_spacing
  end function park_distance

  !> On the rigid plane particles sit at the centres of square cells of side dx, so the
  !> column's faces lie half a spacing beyond the outermost centres and the lowest row
  !> rests on its base at the particle radius; still water fills whole rows under the
  !> plane. Moving water, the oil in it and the tank's walls are laid on the scene's
  !> lattice (slick_lattice; docs/model.md, "The lattice"): cells of about each level's
  !> spacing whose edges include every level the scene names, so that the water's depth,
  !> the draft and the column are the case's. Each particle's mass is its density times
  !> its cell's area (times its ring's circumference in the circular slick); its h is
  !> smoothing_ratio times its level's spacing. With `symmetry` only the half x >
  !> column_centre is built, against a symmetry plane at column_centre.
  subroutine build_particles(case, phases, particles)
    type(case_config), intent(in) :: case
    type(phase_table), intent(in) :: phases
    type(particle_set), intent(out) :: particles
    type(scene_layout) :: layout
    integer :: k
    real(dp) :: spacing

    layout = layout_of(case, phases)
    ! The same layout twice: to count each phase's particles, then to place them.
    do while (layout%pass < 2)
      layout%pass = layout%pass + 1
      layout%counts = 0
      if (case%scene%water == 'moving') then
        call lay_out_moving_water(case, phases, layout, particles)
      else
        call lay_out_on_plane(case, phases, layout, particles)
      end if
      if (layout%pass == 1) call allocate_particles(particles, layout%counts, &
                                                    moving_phase_count(phases))
    end do
    ! Until here a particle's mass holds its cell's area.
    do k = 1, particles%count
      spacing = level_spacing(layout%levels%spacing, particles%level(k))
      particles%smoothing_length(k) = real(case%sph%smoothing_ratio * spacing, wp)
      particles%mass(k) = particles%density(k) * particles%mass(k)
    end do
    ! A particle is what its cell sweeps: a metre of a planar section, or its ring.
    particles%mass = particles%mass * real(section_measure(geometry_id(case%scene%geometry), &
      real(particles%pos(:, 1), dp) - case%scene%column_centre), wp)
    do k = 1, particles%count
      associate (p => particles%phase(k))
        if (phases%moves(p)) then
          particles%pressure(k) = tait_pressure(phases%rest_density(p), phases%eos_b(p), &
                                                phases%eos_gamma(p), particles%density(k))
          particles%sound_speed(k) = tait_sound_speed(phases%rest_density(p), &
                                                      phases%eos_b(p), phases%eos_gamma(p), &
                                                      particles%density(k))
        else
          ! A fixed particle keeps its state; only its sound speed enters the artificial
          ! viscosity, and its pressure is the moving partner's.
          particles%sound_speed(k) = real(sqrt(phases%eos_gamma(p) * phases%eos_b(p) &
                                               / phases%rest_density(p)), wp)
        end if
      end associate
    end do
  end subroutine build_particles

  !> Where `case` puts its column, water and walls (build_particles).
  function layout_of(case, phases) result(layout)
    type(case_config), intent(in) :: case
    type(phase_table), intent(in) :: phases
    type(scene_layout) :: layout
    integer :: oil_columns
    call lattice_counts(case, oil_columns, layout%oil_rows, layout%water_columns, &
                        layout%water_rows)
    layout%dx = case%scene%particle_spacing
    layout%left = case%scene%column_centre - 0.5_dp * oil_columns * layout%dx
    layout%right = layout%left + oil_columns * layout%dx
    layout%base = column_base(case)
    layout%top = layout%base + layout%oil_rows * layout%dx
    layout%level = layout%dx * layout%water_rows
    layout%g = rest_gravity(case)
    layout%hydrostatic = case%sph%initial_pressure == 'hydrostatic'
    layout%halved = case%scene%symmetry
    layout%axis = geometries(geometry_id(case%scene%geometry))%axis
    ! The tank's (or the half tank's) left edge. On the plane the half column is laid
    ! from the symmetry plane: nint(column_width / (2 dx)) columns, so an odd number of
    ! columns in the whole column rounds its half up (docs/model.md).
    layout%low = tank_low(case)
    if (layout%halved) then
      layout%left = layout%low
      layout%right = layout%low + nint(0.5_dp * case%scene%column_width / layout%dx) * layout%dx
    end if
    if (case%scene%water == 'moving') then
      ! The lattice holds the case's column and water as they are.
      call column_sides(case, layout%left, layout%right)
      layout%top = layout%base + case%scene%column_height
      layout%level = water_level(case)
    end if
    layout%layers = wall_layers(case)
    layout%levels = build_level_map(case, phases)
    allocate (layout%counts(phases%count))
  end function layout_of

  !> The oil on the rigid plane, and still water under it.
  subroutine lay_out_on_plane(case, phases, layout, particles)
    type(case_config), intent(in) :: case
    type(phase_table), intent(in) :: phases
    type(scene_layout), intent(inout) :: layout
    type(particle_set), intent(inout) :: particles
    real(dp) :: x, y, area
    integer :: i, j
    area = level_spacing(layout%levels%spacing, layout%levels%base)**dims
    ! The oil, starting from the column's own weight, so the first steps do not spend
    ! themselves compressing the fluid from rest density.
    do j = 1, layout%oil_rows
      do i = 1, nint((layout%right - layout%left) / layout%dx)
        x = layout%left + (i - 0.5_dp) * layout%dx
        y = layout%base + (j - 0.5_dp) * layout%dx
        call put(phases, layout, particles, 1, x, y, oil_at_rest(phases, layout, y), &
                 layout%levels%base, area)
      end do
    end do
    if (case%scene%water /= 'static') return
    ! Still water sits below the plane and keeps its rest density.
    do j = 1, layout%water_rows
      do i = 1, layout%water_columns
        call put(phases, layout, particles, 2, (i - 0.5_dp) * layout%dx, &
                 case%scene%plane_level - (j - 0.5_dp) * layout%dx, -1.0_dp, &
                 layout%levels%base, area)
      end do
    end do
  end subroutine lay_out_on_plane

  !> The oil in moving water, the water in its levels (the coarsest, at the bottom,
  !> first), each level's cells where the map puts that level, and the walls.
  subroutine lay_out_moving_water(case, phases, layout, particles)
    type(case_config), intent(in) :: case
    type(phase_table), intent(in) :: phases
    type(scene_layout), intent(inout) :: layout
    type(particle_set), intent(inout) :: particles
    real(dp), allocatable :: xe(:), ye(:)
    real(dp) :: x, y
    integer :: i, j, k
    allocate (xe(0), ye(0))  ! (so gfortran 12 does not warn of the descriptors)
    xe = lattice_x(case, layout%levels%base)
    ye = lattice_y(case, layout%levels%base, 0.5_dp * (layout%left + layout%right))
    do i = 1, size(xe) - 1
      x = 0.5_dp * (xe(i) + xe(i + 1))
      if (x < layout%left .or. x > layout%right) cycle
      do j = 1, size(ye) - 1
        y = 0.5_dp * (ye(j) + ye(j + 1))
        if (y < layout%base .or. y > layout%top) cycle
        call put(phases, layout, particles, 1, x, y, oil_at_rest(phases, layout, y), &
                 layout%levels%base, (xe(i + 1) - xe(i)) * (ye(j + 1) - ye(j)))
      end do
    end do
    do k = layout%levels%levels - 1, layout%levels%base, -1
      xe = lattice_x(case, k)
      do i = 1, size(xe) - 1
        x = 0.5_dp * (xe(i) + xe(i + 1))
        ye = lattice_y(case, k, x)
        do j = 1, size(ye) - 1
          y = 0.5_dp * (ye(j) + ye(j + 1))
          if (y > layout%level) exit
          if (x > layout%left .and. x < layout%right .and. y > layout%base) cycle
          if (target_level(layout%levels, x, y) /= k) cycle
          call put(phases, layout, particles, 2, x, y, water_at_rest(phases, layout, x, y), k, &
                   (xe(i + 1) - xe(i)) * (ye(j + 1) - ye(j)))
        end do
      end do
    end do
    call lay_out_walls(case, phases, layout, particles)
  end subroutine lay_out_moving_water

  !> The walls at the water's rest density: `layers` rows under the bottom (past the
  !> corners), the mirror of the water's coarsest cells above them, and columns beside
  !> the side walls up to the tank's top, each the mirror of the level beside it (the
  !> finest above the water). With a symmetry plane its particles take the left wall's
  !> place; behind the axis of the circular slick the bottom goes on, as the image of
  !> the bottom, and the axis's image slots wait parked (slick_axis places them).
  subroutine lay_out_walls(case, phases, layout, particles)
    type(case_config), intent(in) :: case
    type(phase_table), intent(in) :: phases
    type(scene_layout), intent(inout) :: layout
    type(particle_set), intent(inout) :: particles
    real(dp), allocatable :: xe(:), ye(:)
    integer :: coarsest, i
    allocate (xe(0), ye(0))  ! (so gfortran 12 does not warn of the descriptors)
    coarsest = layout%levels%levels - 1
    xe = lattice_x(case, coarsest)
    if (.not. (layout%halved .and. .not. layout%axis)) &
      xe = mirrored_edges(xe, layout%layers, .true.)
    xe = mirrored_edges(xe, layout%layers, .false.)
    ! (The lattices below the oil's base are the same at every x.)
    ye = mirrored_edges(lattice_y(case, coarsest, layout%low), layout%layers, .true.)
    call wall_cells(phases, layout, particles, 3, xe, ye(1:layout%layers + 1), coarsest)
    call wall_columns(case, phases, layout, particles, 3, .not. layout%halved, .true.)
    if (.not. layout%halved) return
    if (layout%axis) then
      do i = 1, image_slots(case, layout)
        call put(phases, layout, particles, 4, layout%low - park_distance(case), &
                 -park_distance(case), -1.0_dp, layout%levels%base, layout%dx**dims)
      end do
      return
    end if
    ! The corner behind the symmetry plane and under the bottom.
    xe = mirrored_edges(lattice_x(case, coarsest), layout%layers, .true.)
    call wall_cells(phases, layout, particles, 4, xe(1:layout%layers + 1), &
                    ye(1:layout%layers + 1), coarsest)
    call wall_columns(case, phases, layout, particles, 4, .true., .false.)
  end subroutine lay_out_walls

  !> `layers` columns of phase p behind the tank's left edge (with on_left) and its
  !> right (with on_right), from the bottom to the tank's top, each row on the lattice
  !> of the level the map puts beside it, mirrored.
  subroutine wall_columns(case, phases, layout, particles, p, on_left, on_right)
    type(case_config), intent(in) :: case
    type(phase_table), intent(in) :: phases
    type(scene_layout), intent(inout) :: layout
    type(particle_set), intent(inout) :: particles
    integer, intent(in) :: p
    logical, intent(in) :: on_left, on_right
    real(dp), allocatable :: xe(:), ye(:)
    real(dp) :: y, inside
    integer :: level_k, row, n
    allocate (xe(0), ye(0))  ! (so gfortran 12 does not warn of the descriptors)
    associate (layers => layout%layers)
      do level_k = layout%levels%levels - 1, 0, -1
        xe = lattice_x(case, level_k)
        n = size(xe)
        xe = mirrored_edges(mirrored_edges(xe, layers, .true.), layers, .false.)
        if (on_left) then
          inside = 0.5_dp * (xe(layers + 1) + xe(layers + 2))
          ye = lattice_y(case, level_k, inside)
          do row = 1, size(ye) - 1
            y = 0.5_dp * (ye(row) + ye(row + 1))
            if (wall_level(layout, p, inside, y) == level_k) &
              call wall_cells(phases, layout, particles, p, xe(1:layers + 1), ye(row:row + 1), &
                              level_k)
          end do
        end if
        if (on_right) then
          inside = 0.5_dp * (xe(layers + n - 1) + xe(layers + n))
          ye = lattice_y(case, level_k, inside)
          do row = 1, size(ye) - 1
            y = 0.5_dp * (ye(row) + ye(row + 1))
            if (wall_level(layout, p, inside, y) == level_k) &
              call wall_cells(phases, layout, particles, p, xe(layers + n:), ye(row:row + 1), &
                              level_k)
          end do
        end if
      end do
    end associate
  end subroutine wall_columns

  !> A fixed particle of phase p and level `level_k` in each cell of the lattice `xe` x `ye`.
  subroutine wall_cells(phases, layout, particles, p, xe, ye, level_k)
    type(phase_table), intent(in) :: phases
    type(scene_layout), intent(inout) :: layout
    type(particle_set), intent(inout) :: particles
    integer, intent(in) :: p, level_k
    real(dp), intent(in) :: xe(:), ye(:)
    integer :: a, b
    do b = 1, size(ye) - 1
      do a = 1, size(xe) - 1
        call put(phases, layout, particles, p, 0.5_dp * (xe(a) + xe(a + 1)), &
                 0.5_dp * (ye(b) + ye(b + 1)), -1.0_dp, level_k, &
                 (xe(a + 1) - xe(a)) * (ye(b + 1) - ye(b)))
      end do
    end do
  end subroutine wall_cells

  !> The oil's pressure at rest at height y in the column, Pa (0 when the case starts
  !> from rest density).
  pure real(dp) function oil_at_rest(phases, layout, y)
    type(phase_table), intent(in) :: phases
    type(scene_layout), intent(in) :: layout
    real(dp), intent(in) :: y
    oil_at_rest = merge(at_rest(phases, layout, 1, 0.0_dp, layout%top - y), 0.0_dp, &
                        layout%hydrostatic)
  end function oil_at_rest

  !> The water's pressure at rest at (x, y), Pa; under the column it carries the oil's
  !> weight.
  pure real(dp) function water_at_rest(phases, layout, x, y)
    type(phase_table), intent(in) :: phases
    type(scene_layout), intent(in) :: layout
    real(dp), intent(in) :: x, y
    if (.not. layout%hydrostatic) then
      water_at_rest = 0.0_dp
    else if (x > layout%left .and. x < layout%right) then
      water_at_rest = at_rest(phases, layout, 2, &
                              at_rest(phases, layout, 1, 0.0_dp, layout%top - layout%base), &
                              layout%base - y)
    else
      water_at_rest = at_rest(phases, layout, 2, 0.0_dp, layout%level - y)
    end if
  end function water_at_rest

  !> The level of the wall of phase p beside the water at (x, y), just inside it: the
  !> water's (above the water, the finest band's). The symmetry plane stands at the
  !> slick's centre, which the layer criterion refines once the layer has thinned:
  !> there its columns beside the top band are of the finest level from the start.
  integer function wall_level(layout, p, x, y)
    type(scene_layout), intent(in) :: layout
    integer, intent(in) :: p
    real(dp), intent(in) :: x, y
    wall_level = target_level(layout%levels, x, y)
    if (p == 4 .and. layout%levels%layer_particles > 0 .and. wall_level == layout%levels%base) &
      wall_level = 0
  end function wall_level

  !> The pressure of phase p at rest, `depth` below a level at `top_pressure` (Pa).
  pure real(dp) function at_rest(phases, layout, p, top_pressure, depth)
    type(phase_table), intent(in) :: phases
    type(scene_layout), intent(in) :: layout
    integer, intent(in) :: p
    real(dp), intent(in) :: top_pressure, depth
    at_rest = tait_hydrostatic(phases%rest_density(p), phases%eos_b(p), phases%eos_gamma(p), &
                               layout%g, top_pressure, depth)
  end function at_rest

  !> The axis's image slots: three times as many as the lattice has fluid particles
  !> within the reach of the axis.
  integer function image_slots(case, layout)
    type(case_config), intent(in) :: case
    type(scene_layout), intent(in) :: layout
    image_slots = 3 * size(lattice_y(case, layout%levels%base, &
                                     0.5_dp * (layout%left + layout%right))) &
                  * ceiling(axis_reach(case) / layout%dx)
  end function image_slots

  !> A particle of phase p and level `level_k` at (x, y) in a cell of `area` (m2), of the
  !> density of its phase's Tait equation at `pressure` (or its rest density for
  !> pressure < 0, a fixed particle): counted on the layout's first pass, placed on its
  !> second.
  subroutine put(phases, layout, particles, p, x, y, pressure, level_k, area)
    type(phase_table), intent(in) :: phases
    type(scene_layout), intent(inout) :: layout
    type(particle_set), intent(inout) :: particles
    integer, intent(in) :: p, level_k
    real(dp), intent(in) :: x, y, pressure, area
    integer :: at
    layout%counts(p) = layout%counts(p) + 1
    if (layout%pass == 1) return
    at = particles%first(p) + layout%counts(p) - 1
    particles%pos(at, :) = real([x, y], hp)
    particles%level(at) = level_k
    particles%mass(at) = real(area, wp)
    if (pressure < 0.0_dp) then
      particles%density(at) = real(phases%rest_density(p), wp)
    else
      particles%density(at) = real(tait_density(phases%rest_density(p), phases%eos_b(p), &
                                                phases%eos_gamma(p), pressure), wp)
    end if
  end subroutine put

end module slick_scene
