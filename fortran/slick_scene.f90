!> The initial state of a scene, built from the case: the phases, the oil column as a
!> square lattice (standing on the rigid plane, or in moving water), the water (none,
!> fixed particles under the plane, or a moving layer), the planes, and the SPH model.
module slick_scene
  use slick_kinds, only: dp, hp, wp, dims
  use slick_case, only: case_config, effective_gravity, draft_of, water_level
  use slick_model, only: sph_model
  use slick_phases, only: phase_table, add_phase, interaction_wall
  use slick_particles, only: particle_set, allocate_particles
  use slick_boundary, only: plane_set, make_planes
  use slick_equations, only: tait_density, tait_sound_speed, tait_pressure
  use slick_kernels, only: kernel_id
  implicit none
  private
  public :: build_model, build_phases, build_particles, build_planes, lattice_counts
  public :: column_base, wall_layers

contains

  pure function build_model(case) result(model)
    type(case_config), intent(in) :: case
    type(sph_model) :: model
    model%kernel = kernel_id(case%sph%kernel)
    model%av_alpha = real(case%sph%av_alpha, wp)
    model%av_beta = real(case%sph%av_beta, wp)
    model%av_epsilon = real(case%sph%av_epsilon, wp)
    model%gravity = effective_gravity(case)
    model%moment_floor = real(case%sph%cspm_moment_floor, wp)
    model%density_diffusion = real(case%sph%density_diffusion, wp)
    model%cspm_gradient = case%sph%pressure_gradient == 'cspm'
    model%laminar_viscosity = case%sph%laminar_viscosity .and. (case%fluid%oil_viscosity > 0.0_dp &
      .or. (case%scene%water == 'moving' .and. case%fluid%water_viscosity > 0.0_dp))
    model%variable_smoothing = case%sph%variable_smoothing
  end function build_model

  !> The oil; with still water a fixed phase after it; with moving water a second fluid
  !> and the tank's walls. Every phase has the case's B and gamma (see docs/model.md for
  !> why one B).
  pure function build_phases(case) result(phases)
    type(case_config), intent(in) :: case
    type(phase_table) :: phases
    associate (f => case%fluid, p => case%sph)
      call add_phase(phases, 'oil', .true., f%oil_density, p%eos_b, p%eos_gamma, &
                     f%oil_viscosity)
      select case (case%scene%water)
      case ('static')
        call add_phase(phases, 'still_water', .false., f%water_density, p%eos_b, &
                       p%eos_gamma, f%water_viscosity)
      case ('moving')
        call add_phase(phases, 'water', .true., f%water_density, p%eos_b, p%eos_gamma, &
                       f%water_viscosity)
        call add_phase(phases, 'wall', .false., f%water_density, p%eos_b, p%eos_gamma, &
                       f%water_viscosity, fixed_as=interaction_wall)
      end select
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
  !> rho_o/rho_w h0 below the water level (floating) or at it (dropped), on the lattice.
  pure real(dp) function column_base(case)
    type(case_config), intent(in) :: case
    real(dp) :: dx
    dx = case%scene%particle_spacing
    if (case%scene%water /= 'moving') then
      column_base = case%scene%plane_level
    else if (case%scene%column_release == 'dropped') then
      column_base = dx * nint(water_level(case) / dx)
    else
      column_base = dx * nint((water_level(case) - draft_of(case)) / dx)
    end if
  end function column_base

  !> Particles sit at the centres of square cells of side dx, so the column's faces lie
  !> half a spacing beyond the outermost centres and the lowest row rests on its base at
  !> the particle radius. Each particle's mass is its density times dx**2. Moving water
  !> fills the tank from the bottom to the water level, except where the oil is.
  subroutine build_particles(case, phases, particles)
    type(case_config), intent(in) :: case
    type(phase_table), intent(in) :: phases
    type(particle_set), intent(out) :: particles
    integer :: oil_columns, oil_rows, water_columns, water_rows, i, j, k, oil, water, wall
    integer :: layers, wall_rows
    real(dp) :: dx, left, right, base, top, level, x, y, g, pressure
    logical :: hydrostatic

    call lattice_counts(case, oil_columns, oil_rows, water_columns, water_rows)
    dx = case%scene%particle_spacing
    left = case%scene%column_centre - 0.5_dp * oil_columns * dx
    right = left + oil_columns * dx
    base = column_base(case)
    top = base + oil_rows * dx
    level = dx * water_rows
    g = effective_gravity(case)
    hydrostatic = case%sph%initial_pressure == 'hydrostatic'
    oil = oil_columns * oil_rows
    water = 0
    do j = 1, water_rows
      do i = 1, water_columns
        if (is_water(i, j)) water = water + 1
      end do
    end do
    layers = wall_layers(case)
    wall_rows = nint(case%scene%tank_height / dx)
    wall = layers * (water_columns + 2 * layers) + 2 * layers * wall_rows
    select case (phases%count)
    case (1)
      call allocate_particles(particles, [oil], 1)
    case (2)
      call allocate_particles(particles, [oil, water], 1)
    case default
      call allocate_particles(particles, [oil, water, wall], 2)
    end select

    k = 0
    do j = 1, oil_rows
      do i = 1, oil_columns
        k = k + 1
        particles%pos(k, :) = real([left + (i - 0.5_dp) * dx, base + (j - 0.5_dp) * dx], hp)
        ! Start from the column's own weight, so the first steps do not spend
        ! themselves compressing the fluid from rest density.
        pressure = 0.0_dp
        if (hydrostatic) pressure = phases%rest_density(1) * g * (top - (base + (j - 0.5_dp) * dx))
        particles%density(k) = real(density_at(1, pressure), wp)
      end do
    end do
    do j = 1, water_rows
      do i = 1, water_columns
        if (.not. is_water(i, j)) cycle
        k = k + 1
        x = (i - 0.5_dp) * dx
        if (case%scene%water == 'static') then
          ! Still water sits below the plane and keeps its rest density.
          y = case%scene%plane_level - (j - 0.5_dp) * dx
          particles%pos(k, :) = real([x, y], hp)
          particles%density(k) = real(phases%rest_density(2), wp)
          cycle
        end if
        y = (j - 0.5_dp) * dx
        particles%pos(k, :) = real([x, y], hp)
        pressure = 0.0_dp
        if (hydrostatic) then
          if (x > left .and. x < right) then
            pressure = phases%rest_density(1) * g * (top - base) &
                       + phases%rest_density(2) * g * (base - y)
          else
            pressure = phases%rest_density(2) * g * (level - y)
          end if
        end if
        particles%density(k) = real(density_at(2, pressure), wp)
      end do
    end do
    ! The walls: `layers` rows under the bottom (past the corners) and columns beside the
    ! side walls up to the tank's top, on the water's lattice, at the water's rest density.
    do j = 1, layers
      do i = 1 - layers, water_columns + layers
        call wall_particle((i - 0.5_dp) * dx, -(j - 0.5_dp) * dx)
      end do
    end do
    do j = 1, wall_rows
      do i = 1, layers
        call wall_particle(-(i - 0.5_dp) * dx, (j - 0.5_dp) * dx)
        call wall_particle(water_columns * dx + (i - 0.5_dp) * dx, (j - 0.5_dp) * dx)
      end do
    end do
    particles%smoothing_length = real(case%sph%smoothing_ratio * dx, wp)
    particles%mass = particles%density * real(dx**dims, wp)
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

  contains

    subroutine wall_particle(x, y)
      real(dp), intent(in) :: x, y
      k = k + 1
      particles%pos(k, :) = real([x, y], hp)
      particles%density(k) = real(phases%rest_density(3), wp)
    end subroutine wall_particle

    !> Whether water lattice site (i, j) holds a particle: all of them under the plane;
    !> in moving water, those outside the oil.
    pure logical function is_water(i, j)
      integer, intent(in) :: i, j
      real(dp) :: xs, ys
      is_water = .true.
      if (case%scene%water /= 'moving') return
      xs = (i - 0.5_dp) * dx
      ys = (j - 0.5_dp) * dx
      is_water = .not. (xs > left .and. xs < right .and. ys > base)
    end function is_water

    pure real(dp) function density_at(p, pressure)
      integer, intent(in) :: p
      real(dp), intent(in) :: pressure
      density_at = tait_density(phases%rest_density(p), phases%eos_b(p), phases%eos_gamma(p), &
                                pressure)
    end function density_at

  end subroutine build_particles

end module slick_scene
