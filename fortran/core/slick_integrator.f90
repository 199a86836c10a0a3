!> One time step of the solver: neighbours, SPH rates, explicit update, collisions.
module slick_integrator
  use slick_kinds, only: dp, hp, wp
  use slick_kernels, only: kernel_support_factor
  use slick_model, only: sph_model
  use slick_phases, only: phase_table, phase_acting_as, interaction_axis, moving_phase_count
  use slick_particles, only: particle_set, allocate_half_steps, reorder_particles
  use slick_neighbours, only: pair_list, pairs_are_stale, cell_ranks, follow_ranks, search_pairs
  use slick_equations, only: rate_set, start_scheme, evaluate_kernels, renormalise_density, &
                             equation_of_state, compute_rates
  use slick_boundary, only: plane_set, collide_particle
  use slick_axis, only: place_images, mirror_images, split_rings
  use slick_refinement, only: level_map, refine_particles, coarsen_particles, follow_layer
  implicit none
  private
  public :: solver_state, integrator_euler, integrator_symplectic_euler, integrator_leapfrog
  public :: integrator_id, integrator_names
  public :: start_solver, fit_work_space, advance, refresh_pressure, current_rates

  !> The paper's explicit Euler: positions move with the velocity at the start of the step.
  integer, parameter :: integrator_euler = 1
  !> Semi-implicit Euler: velocities first, positions with the new velocity.
  integer, parameter :: integrator_symplectic_euler = 2
  !> Leapfrog (kick-drift-kick with the kicks of consecutive steps merged): velocities,
  !> densities and smoothing lengths live at half steps (particles%vel_half, ...),
  !> positions at whole steps, at the cost of one rate evaluation per step like Euler.
  !> The rates at a whole step take those fields predicted to it, X_n = X_{n-1/2} + dt/2
  !> dX/dt_{n-1}, which keeps the scheme second order in dt (tests/test_integrators.py).
  integer, parameter :: integrator_leapfrog = 3
  character(len=*), parameter :: integrator_names(3) = [character(len=16) :: 'euler', &
    'symplectic_euler', 'leapfrog']

  type :: solver_state
    type(sph_model) :: model
    type(phase_table) :: phases
    type(plane_set) :: planes
    type(particle_set) :: particles
    type(pair_list) :: pairs
    type(rate_set) :: rates
    integer :: integrator = integrator_euler
    integer :: renormalise_every = 1
    real(dp) :: time_step = 0.0_dp       !< s
    real(dp) :: restitution = 1.0_dp     !< CR
    real(dp) :: radius = 0.0_dp          !< m, particle radius of Eq. 8
    real(wp) :: skin = 0.0_wp            !< m, margin of the neighbour list
    integer :: step = 0                  !< steps taken
    integer :: collisions = 0            !< particle-plane impacts so far
    !> The levels' splits and merges so far (particles split, particles made by a
    !> merge), the kinetic energy the merges took (J, per m of section in 2D), and the
    !> rings the axis's criterion split (rearrange_particles counts them all).
    integer :: splits = 0, merges = 0, ring_splits = 0
    real(dp) :: merge_energy_lost = 0.0_dp
    !> The phase of the circular slick's axis images (0 without it), and whether its
    !> slots ran short at the last build of the neighbour list.
    integer :: axis_images = 0
    logical :: images_short = .false.
    !> Where each level of resolution belongs (one level: uniform spacing).
    type(level_map) :: levels
    real(wp), allocatable :: support(:)  !< m, 2h per particle
    integer, allocatable :: rank(:)      !< work space of the reordering
  end type solver_state

contains

  pure integer function integrator_id(name)
    character(len=*), intent(in) :: name
    integrator_id = findloc(integrator_names, name, dim=1)
  end function integrator_id

  !> Choose the loops and allocate the work space once, so the step loop allocates
  !> nothing while the pair count stays within what it has seen.
  subroutine start_solver(state)
    type(solver_state), intent(inout) :: state
    call fit_work_space(state)
    if (state%integrator == integrator_leapfrog) call allocate_half_steps(state%particles)
    state%step = 0
    state%collisions = 0
    state%splits = 0
    state%merges = 0
    state%ring_splits = 0
    state%merge_energy_lost = 0.0_dp
    state%axis_images = phase_acting_as(state%phases, interaction_axis)
  end subroutine start_solver

  !> The work space that goes with the particles' count: the rates, the supports and the
  !> reordering's ranks (again whenever particles are added or removed).
  subroutine fit_work_space(state)
    type(solver_state), intent(inout) :: state
    call start_scheme(state%model, state%particles, state%rates)
    if (allocated(state%support)) deallocate (state%support, state%rank)
    allocate (state%support(state%particles%count), state%rank(state%particles%count))
  end subroutine fit_work_space

  !> Pairs, kernels and pressure for the current positions: what a step starts from, and
  !> what diagnostics of the current state need. When the pairs are rebuilt, the moving
  !> particles are first put in cell order.
  subroutine refresh_pressure(state, renormalise)
    type(solver_state), intent(inout) :: state
    logical, intent(in) :: renormalise
    logical :: enough
    associate (p => state%particles, images => state%axis_images)
      if (images > 0) call mirror_images(p, images, state%model%axis_x)
      state%support = real(kernel_support_factor, wp) * p%smoothing_length
      if (pairs_are_stale(p%pos, state%support, state%skin, p%moving, state%pairs)) then
        call rearrange_particles(state)
        if (images > 0) then
          call place_images(p, images, state%model%axis_x, real(kernel_support_factor, wp) &
                            * maxval(p%smoothing_length(1:p%moving)) + state%skin, &
                            state%model%axis_park, enough)
          state%images_short = .not. enough
          state%support = real(kernel_support_factor, wp) * p%smoothing_length
        end if
        call cell_ranks(p%pos, state%support, state%skin, p%phase, state%phases, &
                        state%pairs, state%rank)
        call reorder_particles(p, state%rank)
        state%support(state%rank) = state%support
        call follow_ranks(state%pairs, state%rank)
        call search_pairs(p%pos, state%support, state%skin, p%moving, state%phases, &
                          state%pairs)
      end if
      call evaluate_kernels(state%model, p%pos, p%smoothing_length, state%pairs)
      if (renormalise) then
        if (allocated(p%density_half)) then
          ! The leapfrog's half-step densities take the same correction.
          p%density_half = p%density_half - p%density(1:p%moving)
          call renormalise_density(state%model, p, state%pairs, state%rates)
          p%density_half = p%density_half + p%density(1:p%moving)
        else
          call renormalise_density(state%model, p, state%pairs, state%rates)
        end if
      end if
      call equation_of_state(state%phases, p)
      if (images > 0) call mirror_images(p, images, state%model%axis_x)
    end associate
  end subroutine refresh_pressure

  !> At a build of the neighbour list, the particles split and merged where the scene's
  !> criteria mark them (docs/model.md): each criterion marks particles, and a split
  !> stencil or the merge acts on the marks. The levels' bands or the layer's thickness
  !> (refine_particles: split into the finer level; below a band, coarsen_particles:
  !> merged into the coarser), then the rings' area beside the axis of the circular
  !> slick (split_rings: cut in two along the height). The run's counts of the splits and merges, and the
  !> kinetic energy the merges took, are kept here only. The work arrays follow the new
  !> count.
  subroutine rearrange_particles(state)
    type(solver_state), intent(inout) :: state
    integer :: splits, merges, moving_phases
    real(dp) :: energy_lost
    moving_phases = moving_phase_count(state%phases)
    associate (p => state%particles)
      if (state%levels%levels > 1) then
        if (state%levels%layer_particles > 0) call follow_layer(state%levels, p)
        call refine_particles(p, state%phases%count, moving_phases, state%levels, splits)
        call coarsen_particles(p, state%phases%count, moving_phases, state%levels, merges, &
                               energy_lost)
        state%splits = state%splits + splits
        state%merges = state%merges + merges
        state%merge_energy_lost = state%merge_energy_lost + energy_lost
        if (splits + merges > 0) then
          call fit_work_space(state)
          state%support = real(kernel_support_factor, wp) * p%smoothing_length
        end if
      end if
      if (state%axis_images > 0) then
        call split_rings(p, state%phases%count, moving_phases, state%levels, splits)
        state%ring_splits = state%ring_splits + splits
        if (splits > 0) call fit_work_space(state)
      end if
    end associate
  end subroutine rearrange_particles

  !> The rates of the present state (state%rates): pairs, kernels and pressure
  !> refreshed, then the sums. What a step integrates, and what the probes return.
  subroutine current_rates(state, renormalise)
    type(solver_state), intent(inout) :: state
    logical, intent(in) :: renormalise
    call refresh_pressure(state, renormalise)
    call compute_rates(state%model, state%phases, state%particles, state%pairs, state%rates)
  end subroutine current_rates

  !> Advance the state by one time step.
  subroutine advance(state)
    type(solver_state), intent(inout) :: state
    integer :: n, impacts
    logical :: renormalise
    real(dp) :: dt

    dt = state%time_step
    renormalise = state%renormalise_every > 0
    if (renormalise) renormalise = mod(state%step, state%renormalise_every) == 0
    call current_rates(state, renormalise)

    associate (p => state%particles, r => state%rates)
      n = p%moving
      call update_fields(state%integrator, state%step, dt, state%planes, state%restitution, &
                         state%radius, p, r, impacts)
    end associate
    state%collisions = state%collisions + impacts
    state%step = state%step + 1
  end subroutine advance

  !> The explicit update of the moving particles over one step and their collisions
  !> with the planes, shared among the threads (each particle on its own: the same
  !> numbers for any thread count); `impacts` counts the collisions.
  subroutine update_fields(integrator, step, dt, planes, restitution, radius, p, r, impacts)
    integer, intent(in) :: integrator, step
    real(dp), intent(in) :: dt, restitution, radius
    type(plane_set), intent(in) :: planes
    type(particle_set), intent(inout) :: p
    type(rate_set), intent(in) :: r
    integer, intent(out) :: impacts
    integer :: a
    real(dp) :: kick
    ! The leapfrog starts from the whole step with half a kick.
    kick = dt
    if (integrator == integrator_leapfrog .and. step == 0) kick = 0.5_dp * dt
    impacts = 0
    !$omp parallel do schedule(static) reduction(+:impacts)
    do a = 1, p%moving
      select case (integrator)
      case (integrator_euler)
        p%pos(a, :) = p%pos(a, :) + real(dt, hp) * p%vel(a, :)
        p%vel(a, :) = p%vel(a, :) + real(dt * r%acceleration(a, :), wp)
      case (integrator_symplectic_euler)
        p%vel(a, :) = p%vel(a, :) + real(dt * r%acceleration(a, :), wp)
        p%pos(a, :) = p%pos(a, :) + real(dt, hp) * p%vel(a, :)
      case (integrator_leapfrog)
        ! The kick to the half step, then the drift.
        if (step == 0) then
          p%vel_half(a, :) = p%vel(a, :)
          p%density_half(a) = p%density(a)
          p%smoothing_length_half(a) = p%smoothing_length(a)
        end if
        p%vel_half(a, :) = p%vel_half(a, :) + real(kick * r%acceleration(a, :), wp)
        p%density_half(a) = p%density_half(a) + real(kick * r%density(a), wp)
        p%smoothing_length_half(a) = p%smoothing_length_half(a) &
                                     + real(kick * r%smoothing_length(a), wp)
        p%pos(a, :) = p%pos(a, :) + real(dt, hp) * p%vel_half(a, :)
      end select
      ! The shifting's drift, where the case has it.
      if (allocated(r%shift)) p%pos(a, :) = p%pos(a, :) + real(dt, hp) * r%shift(a, :)
      if (integrator == integrator_leapfrog) then
        call collide_particle(planes, restitution, radius, p%pos, &
                              p%vel_half, a, impacts)
        ! The fields at the new whole step, predicted: what the next rates and the
        ! output see.
        p%vel(a, :) = p%vel_half(a, :) + real(0.5_dp * dt * r%acceleration(a, :), wp)
        p%density(a) = p%density_half(a) + real(0.5_dp * dt * r%density(a), wp)
        p%smoothing_length(a) = p%smoothing_length_half(a) &
                                + real(0.5_dp * dt * r%smoothing_length(a), wp)
      else
        p%density(a) = p%density(a) + real(dt * r%density(a), wp)
        p%smoothing_length(a) = p%smoothing_length(a) + real(dt * r%smoothing_length(a), wp)
        call collide_particle(planes, restitution, radius, p%pos, p%vel, a, &
                              impacts)
      end if
    end do
    !$omp end parallel do
  end subroutine update_fields

end module slick_integrator
