!> A whole run: the scene from the case, the time loop with its diagnostics and progress
!> lines, and the run directory with its outputs.
module slick_simulation
  use, intrinsic :: iso_fortran_env, only: output_unit
  use slick_kinds, only: dp, hp, wp, i8, dims, message_length, path_length, precision_name
  use slick_status, only: status_ok, status_output_failed, status_interrupted, status_unstable
  use slick_namelist, only: read_text_file
  use slick_checkpoint, only: write_checkpoint, read_checkpoint, case_fingerprint, &
                              checkpoint_file
  use slick_signals, only: catch_signals, release_signals, signal_requested, signal_name
  use slick_case, only: case_config, write_case, effective_gravity, reduced_gravity_fraction, &
                        scene_levels
  use slick_fay, only: paper_fay_diameter
  use slick_profile, only: thickness_profile, slick_extent, interpolated_extent
  use slick_particles, only: particle_set
  use slick_scene, only: build_model, build_phases, build_particles, build_planes, &
                         build_level_map
  use slick_axis, only: ring_length
  use slick_equations, only: equation_of_state
  use slick_integrator, only: solver_state, start_solver, advance, integrator_id
  use slick_output, only: write_series, write_particles, write_snapshot, write_summary, &
                          summary_entry, partial_suffix
  use slick_files, only: make_directories, replace_file, remove_file, remove_matching, &
                         absolute_path
  use slick_kernels, only: kernel_support_factor
  use slick_boundary, only: distance_to_plane
  use slick_health, only: health_limits, health_record, check_health
  use slick_threads, only: threads_for_run
  use slick_build, only: solver_digest
  implicit none
  private
  public :: run_record, run_case, slick_diameter, time_step_limit, series_names, profile_names

  type :: run_record
    integer :: oil_particles = 0
    integer :: moving_particles = 0          !< oil and moving water: the work of a step
    integer :: threads = 1                   !< OpenMP threads of the run
    character(len=32) :: threads_chosen_by = ''  !< slick_threads' threads_for_run
    integer :: water_particles = 0
    integer :: steps = 0
    integer :: collisions = 0
    integer :: neighbour_builds = 0          !< how often the neighbour list was rebuilt
    integer :: level_splits = 0              !< particles the levels split
    integer :: level_merges = 0              !< particles the levels' merges made
    real(dp) :: merge_energy_lost = 0.0_dp   !< J (per m in 2D), the merges' kinetic energy
    !> One row per stored step, the columns of series_names.
    real(dp), allocatable :: series(:, :)
    !> The oil's thickness profiles: rows (time s, x m, thickness m), profile_rows of them.
    real(dp), allocatable :: profile(:, :)
    integer :: profile_rows = 0
    type(particle_set) :: particles          !< the state at the end of the run
    real(dp) :: wall_time = 0.0_dp           !< s, set-up, time loop and output
    real(dp) :: loop_time = 0.0_dp           !< s, the time loop alone
    type(health_record) :: health            !< extremes the health checks saw
    real(dp) :: time_step = 0.0_dp           !< s, the step the run used
    real(dp) :: stable_time_step = 0.0_dp    !< s, the limit checked before the run
    real(dp) :: fay_final = 0.0_dp           !< m, Fay's diameter at the final time
    integer :: resumed_from_step = 0         !< the checkpoint's step, 0 for a fresh run
    integer :: interrupted_by = 0            !< the signal that stopped the run, or 0
    character(len=message_length) :: warning = ''
    !> What stopped the run before its end: status_unstable (a health check) or
    !> status_output_failed (a snapshot or checkpoint that could not be written); 0 when
    !> nothing did.
    integer :: stopped_by = status_ok
    !> Why it stopped ('' when nothing stopped it).
    character(len=message_length) :: diagnosis = ''
    !> When the oil first came within a kernel support of a side wall, s (-1: never).
    real(dp) :: wall_reached = -1.0_dp
    character(len=path_length) :: directory = ''
  end type run_record

  !> The columns of series.csv: time (s), the paper's diameter D (twice the largest
  !> distance of an oil particle from the spreading centre), the oil's leftmost and
  !> rightmost centres (m), and the slick's extent from its thickness profile (m,
  !> slick_profile): by whole bins, and where the profile interpolated between the bins'
  !> centres crosses the threshold.
  character(len=*), parameter :: series_names(6) = [character(len=24) :: 'time_s', &
    'diameter_m', 'left_front_m', 'right_front_m', 'extent_m', 'extent_interpolated_m']
  !> With levels of resolution, a column more per level: its moving particles
  !> (level_<k>_particles, k = 0 the finest).
  character(len=24), parameter :: level_column = 'level_#_particles'

  !> The columns of profile.csv: the oil's thickness (m) against x (m, the bin's centre)
  !> at each profile's time (s).
  character(len=*), parameter :: profile_names(3) = [character(len=16) :: 'time_s', 'x_m', &
    'thickness_m']

  !> The files a run leaves, and those pyslick draws from them; removed at the start of a
  !> fresh run so that no stale file survives (a resumed run keeps them until its own
  !> replace them).
  character(len=*), parameter :: output_files(12) = &
    [character(len=16) :: 'summary.json', 'series.csv', 'particles.csv', 'case.nml', &
     'profile.csv', 'checkpoint.bin', 'snapshot_*.vtk', 'diameter.png', 'profile.png', &
     'handoff.png', 'figure6.png', 'figure6.pdf']

contains

  !> Run the case to its end time and write its run directory. With `resume`, continue
  !> from the checkpoint in the run directory. Ctrl-C or SIGTERM stop the run after the
  !> step in progress: it writes its results so far (summary status "interrupted") and a
  !> checkpoint to resume from, and returns status_interrupted.
  subroutine run_case(case, resume, record, status, message)
    type(case_config), intent(in) :: case
    logical, intent(in) :: resume
    type(run_record), intent(out) :: record
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    type(solver_state) :: state
    type(health_limits) :: limits
    character(len=:), allocatable :: case_text, fingerprint
    real(dp), allocatable :: thickness(:)
    logical, allocatable :: touching(:)
    integer :: total_steps, rows, next_progress, k
    integer(i8) :: clock_start, clock_now, clock_rate, loop_start, progress_clock
    integer :: progress_step
    logical :: ok, echo

    status = status_ok
    message = ''
    echo = case%output%progress
    call system_clock(clock_start, clock_rate)

    state%phases = build_phases(case)
    state%model = build_model(case, state%phases)
    state%planes = build_planes(case)
    call build_particles(case, state%phases, state%particles)
    state%levels = build_level_map(case, state%phases)
    call threads_for_run(state%particles%moving, record%threads, record%threads_chosen_by)
    state%integrator = integrator_id(case%time%integrator)
    state%renormalise_every = case%sph%renormalise_every
    state%time_step = case%time%time_step
    state%restitution = case%boundary%restitution
    state%radius = case%boundary%particle_radius
    state%skin = real(case%sph%neighbour_skin * kernel_support_factor &
                      * case%sph%smoothing_ratio * case%scene%particle_spacing, kind(state%skin))
    call start_solver(state)
    record%oil_particles = state%particles%last(1)
    record%moving_particles = state%particles%moving
    record%water_particles = state%particles%count - state%particles%last(1)

    record%directory = trim(case%output%output_root)//'/'//trim(case%output%run_name)
    call make_directories(record%directory, ok)
    if (.not. ok) then
      status = status_output_failed
      message = trim(record%directory)//': cannot create the run directory'
      return
    end if
    ! A resumed run keeps the files of the run it continues (an interrupted one's, say)
    ! until its own replace them.
    if (.not. resume) then
      do k = 1, size(output_files)
        call remove_matching(trim(record%directory)//'/'//trim(output_files(k)))
      end do
    end if
    call write_case(case, trim(record%directory)//'/case.nml'//partial_suffix, status, message)
    if (status /= status_ok) return
    call read_text_file(trim(record%directory)//'/case.nml'//partial_suffix, case_text, status, &
                        message)
    if (status /= status_ok) return
    ! A checkpoint resumes only in the build that wrote it: another one's numbers differ.
    fingerprint = 'solver '//solver_digest//new_line('a')//case_fingerprint(case_text)

    record%stable_time_step = time_step_limit(case, state%particles)
    if (case%time%time_step == 0.0_dp) state%time_step = record%stable_time_step
    record%time_step = state%time_step
    limits = limits_of(case)
    if (state%time_step > record%stable_time_step) then
      write (record%warning, '(a,es10.3,a,es10.3,a)') 'time_step = ', state%time_step, &
        ' s exceeds the stability limit ', record%stable_time_step, &
        ' s (CFL, force and viscous limits of the initial state)'
      if (echo) write (output_unit, '(a)') 'warning: '//trim(record%warning)
    end if

    total_steps = max(1, ceiling(case%time%end_time / state%time_step - 1.0e-9_dp))
    rows = total_steps / case%output%series_every + 2
    allocate (record%series(rows, size(series_columns(state%levels%levels))), &
              record%profile(0, size(profile_names)))
    rows = 0
    call store_row()
    if (resume) then
      call read_checkpoint(trim(record%directory)//'/'//checkpoint_file, fingerprint, &
                           total_steps, state, record%series, rows, record%profile, &
                           record%profile_rows, record%health, status, message)
      if (status /= status_ok) then
        call remove_file(trim(record%directory)//'/case.nml'//partial_suffix)
        return
      end if
      record%resumed_from_step = state%step
    end if
    if (echo) write (output_unit, '(a,i0,a,i0,a,i0,a)') 'slick_sph: ', &
      record%oil_particles, ' oil and ', record%water_particles, ' water particles, ', &
      total_steps, ' steps'
    if (echo .and. resume) write (output_unit, '(a,i0)') '  resumed from the checkpoint of step ', &
      state%step
    next_progress = 1 + (10 * state%step) / total_steps

    call system_clock(loop_start)
    progress_clock = loop_start
    progress_step = state%step
    call catch_signals()
    do while (state%step < total_steps)
      call advance(state)
      call check_health(limits, state%phases, state%particles, state%pairs, state%planes, &
                        state%time_step, state%step, state%step * state%time_step, &
                        record%health, status, message)
      if (status == status_ok .and. state%images_short) then
        status = status_unstable
        write (message, '(a,i0,a)') 'at step ', state%step, ': more particles came within '// &
          'reach of the axis than it has images for (the fluid there is compressed '// &
          'threefold: the run diverged); reduce time_step'
      end if
      if (status /= status_ok) then
        message = trim(case%path)//': '//message
        exit
      end if
      if (mod(state%step, case%output%series_every) == 0 .or. state%step == total_steps) &
        call store_row()
      if (case%output%profile_every > 0) then
        if (mod(state%step, case%output%profile_every) == 0) call store_profile()
      end if
      if (case%output%snapshot_every > 0) then
        if (mod(state%step, case%output%snapshot_every) == 0) call snapshot()
        if (status /= status_ok) exit
      end if
      if (case%output%checkpoint_every > 0) then
        if (mod(state%step, case%output%checkpoint_every) == 0) call checkpoint()
        if (status /= status_ok) exit
      end if
      if (echo .and. state%step * 10 >= next_progress * total_steps) then
        call progress_line()
        next_progress = next_progress + 1
      end if
      record%interrupted_by = signal_requested()
      if (record%interrupted_by /= 0) exit
    end do
    call release_signals()
    ! A run stopped by a health check or by a file it could not write keeps what it
    ! computed: the series to the last good step, the state where it stopped
    ! (particles.csv, and for a health check a VTK snapshot), and a summary marked
    ! "unstable" or "failed" with the diagnosis; it then returns that status.
    if (status /= status_ok) then
      record%stopped_by = status
      record%diagnosis = message
      if (status == status_unstable .and. record%wall_reached >= 0.0_dp) &
        write (record%diagnosis, '(a,f0.3,a)') trim(message)//' (the oil had reached a '// &
          'side wall at t = ', record%wall_reached, ' s: the tank is too short for this '// &
          'end_time; lengthen tank_length)'
      status = status_ok
      if (record%stopped_by == status_unstable) then
        call snapshot()
        if (status /= status_ok) then
          record%diagnosis = trim(record%diagnosis)//'; and '//message
          status = status_ok
        end if
      end if
    end if
    if (record%interrupted_by /= 0) then
      ! The checkpoint first, with the series as an uninterrupted run has it; then the
      ! row of the step reached, for the files written now.
      call checkpoint()
      if (status /= status_ok) return
      if (record%series(rows, 1) < state%step * state%time_step) call store_row()
    end if
    call system_clock(clock_now)
    record%loop_time = real(clock_now - loop_start, dp) / real(clock_rate, dp)
    record%steps = state%step
    record%collisions = state%collisions
    record%neighbour_builds = state%pairs%builds
    record%level_splits = state%splits
    record%level_merges = state%merges
    record%merge_energy_lost = state%merge_energy_lost

    ! The final profile, unless the schedule just took it.
    if (record%profile_rows == 0) then
      call store_profile()
    else if (record%profile(record%profile_rows, 1) < state%step * state%time_step) then
      call store_profile()
    end if
    ! Pressure and sound speed of the final density, for the particle file.
    call equation_of_state(state%phases, state%particles)
    record%particles = state%particles
    record%series = record%series(1:rows, :)
    record%fay_final = paper_fay_diameter(record%series(rows, 1), case%scene%column_width, &
                                          case%scene%column_height, &
                                          reduced_gravity_fraction(case), case%fluid%gravity)

    call write_series(trim(record%directory)//'/series.csv', &
                      series_columns(state%levels%levels), record%series, &
                      status, message)
    if (status == status_ok) call write_particles(trim(record%directory)//'/particles.csv', &
                                                  record%particles, status, message)
    if (status == status_ok) call write_series(trim(record%directory)//'/profile.csv', &
                                               profile_names, &
                                               record%profile(1:record%profile_rows, :), &
                                               status, message)
    if (status == status_ok) then
      call replace_file(trim(record%directory)//'/case.nml'//partial_suffix, &
                        trim(record%directory)//'/case.nml', ok)
      if (.not. ok) then
        status = status_output_failed
        message = trim(record%directory)//'/case.nml: cannot write the file (is another '// &
                  'run writing the same run directory?)'
      end if
    end if
    if (status /= status_ok) then
      call remove_file(trim(record%directory)//'/case.nml'//partial_suffix)
      return
    end if
    call system_clock(clock_now)
    record%wall_time = real(clock_now - clock_start, dp) / real(clock_rate, dp)
    call write_summary(trim(record%directory)//'/summary.json', summary_of(case, record), &
                       status, message)
    if (status == status_ok .and. record%stopped_by /= status_ok) then
      status = record%stopped_by
      message = trim(record%diagnosis)//'; the results to that step are in '// &
                absolute_path(record%directory)
    else if (status == status_ok .and. record%interrupted_by /= 0) then
      status = status_interrupted
      write (message, '(a,i0,a,es10.3,a)') trim(case%path)//': interrupted by '// &
        signal_name(record%interrupted_by)//' at step ', state%step, ' (t = ', &
        state%step * state%time_step, ' s); the results so far are in '// &
        absolute_path(record%directory)//', and the run goes on from there with --resume'
    end if

  contains

    !> The checkpoint holds the series rows of the regular schedule only: the extra row
    !> of a final step that is not on it would not be in a longer run's series.
    subroutine checkpoint()
      integer :: kept
      kept = rows
      if (mod(state%step, case%output%series_every) /= 0 .and. &
          record%series(rows, 1) == state%step * state%time_step) kept = rows - 1
      call write_checkpoint(trim(record%directory)//'/'//checkpoint_file, fingerprint, state, &
                            record%series(1:kept, :), record%profile(1:record%profile_rows, :), &
                            record%health, status, message)
    end subroutine checkpoint

    subroutine store_row()
      rows = rows + 1
      record%series(rows, 1) = state%step * state%time_step
      associate (p => state%particles)
        call slick_diameter(p%pos(p%first(1):p%last(1), 1), case%scene%spread_centre, &
                            record%series(rows, 2), record%series(rows, 3), &
                            record%series(rows, 4))
      end associate
      call oil_profile(thickness)
      record%series(rows, 5) = slick_extent(thickness, 0.0_dp, case%output%profile_bin, &
                                            case%output%extent_threshold, &
                                            case%scene%spread_centre)
      record%series(rows, 6) = interpolated_extent(thickness, 0.0_dp, case%output%profile_bin, &
                                                   case%output%extent_threshold, &
                                                   case%scene%spread_centre)
      if (state%levels%levels > 1) record%series(rows, size(series_names) + 1:) = &
        particles_per_level(state%particles, state%levels%levels)
      call watch_walls()
    end subroutine store_row

    !> Note the first time the oil comes within a kernel support of a side wall (a plane
    !> whose normal is more horizontal than vertical) it did not touch at the start: from
    !> then on the slick feels the tank, and Fay's laws no longer apply.
    subroutine watch_walls()
      integer :: plane, a
      real(dp) :: nearest, reach
      logical :: near
      if (record%wall_reached >= 0.0_dp) return
      if (.not. allocated(touching)) allocate (touching(state%planes%count))
      reach = kernel_support_factor * case%sph%smoothing_ratio * case%scene%particle_spacing
      associate (p => state%particles, planes => state%planes)
        do plane = 1, planes%count
          if (abs(planes%normal(1, plane)) <= abs(planes%normal(dims, plane))) cycle
          nearest = huge(1.0_dp)
          do a = p%first(1), p%last(1)
            nearest = min(nearest, distance_to_plane(planes%point(:, plane), &
                                                     planes%normal(:, plane), p%pos, a))
          end do
          near = nearest < reach
          if (rows == 1) then
            touching(plane) = near
          else if (near .and. .not. touching(plane)) then
            record%wall_reached = record%series(rows, 1)
            write (record%warning, '(a,es10.3,a,f0.3,a)') 'the oil reached the side wall at x = ', &
              planes%point(1, plane), ' m at t = ', record%wall_reached, &
              ' s: from then on the slick feels the tank (lengthen tank_length)'
            if (echo) write (output_unit, '(a)') 'warning: '//trim(record%warning)
            return
          end if
        end do
      end associate
    end subroutine watch_walls

    !> The oil's thickness profile over the tank, in bins of profile_bin from x = 0.
    subroutine oil_profile(thickness)
      real(dp), allocatable, intent(inout) :: thickness(:)
      real(wp), allocatable :: area(:)
      integer :: first, last
      if (.not. allocated(thickness)) &
        allocate (thickness(max(1, ceiling(case%scene%tank_length / case%output%profile_bin))))
      associate (p => state%particles)
        first = p%first(1)
        last = p%last(1)
        ! Each particle's area in the section: of the circular slick, its ring's volume
        ! over the ring's length.
        area = p%mass(first:last) / p%density(first:last)
        if (case%scene%geometry == 'axisymmetric') area = area / real(ring_length( &
          real(p%pos(first:last, 1), dp) - case%scene%column_centre), wp)
        call thickness_profile(p%pos(first:last, 1), area, 0.0_dp, case%output%profile_bin, &
                               thickness)
      end associate
    end subroutine oil_profile

    !> Rows (time, bin centre, thickness) of the present profile, from its first to its
    !> last bin holding oil.
    subroutine store_profile()
      real(dp), allocatable :: grown(:, :)
      integer :: first, last, k, more
      call oil_profile(thickness)
      first = findloc(thickness > 0.0_dp, .true., dim=1)
      last = findloc(thickness > 0.0_dp, .true., dim=1, back=.true.)
      if (first == 0) return
      more = last - first + 1
      if (record%profile_rows + more > size(record%profile, 1)) then
        allocate (grown(2 * size(record%profile, 1) + more, size(profile_names)))
        grown(1:record%profile_rows, :) = record%profile(1:record%profile_rows, :)
        call move_alloc(grown, record%profile)
      end if
      do k = first, last
        record%profile_rows = record%profile_rows + 1
        record%profile(record%profile_rows, :) = [state%step * state%time_step, &
                                                  (k - 0.5_dp) * case%output%profile_bin, &
                                                  thickness(k)]
      end do
    end subroutine store_profile

    subroutine snapshot()
      character(len=32) :: name
      write (name, '(a,i7.7,a)') '/snapshot_', state%step, '.vtk'
      call write_snapshot(trim(record%directory)//trim(name), state%particles, &
                          state%step * state%time_step, status, message)
    end subroutine snapshot

    subroutine progress_line()
      real(dp) :: elapsed, remaining
      call system_clock(clock_now)
      elapsed = real(clock_now - clock_start, dp) / real(clock_rate, dp)
      ! From the pace of the last tenth of the run, not of the whole: on a shared machine
      ! the pace changes.
      remaining = real(clock_now - progress_clock, dp) / real(clock_rate, dp) &
                  * real(total_steps - state%step, dp) / real(max(state%step - progress_step, 1), dp)
      progress_clock = clock_now
      progress_step = state%step
      write (output_unit, '(a,i3,a,i0,a,i0,a,f7.4,a,f7.4,a,f8.1,a,f8.1,a)') '  ', &
        nint(100.0_dp * state%step / total_steps), '%  step ', state%step, '/', total_steps, &
        '  t = ', state%step * state%time_step, ' s  D = ', record%series(rows, 2), &
        ' m  elapsed ', elapsed, ' s  left ', remaining, ' s'
      flush (output_unit)
    end subroutine progress_line

  end subroutine run_case

  !> Twice the largest horizontal distance of a particle from the spreading centre, and
  !> the leftmost and rightmost particle centres, in m (paper, section 3.3).
  pure subroutine slick_diameter(x, centre, diameter, left, right)
    real(hp), intent(in) :: x(:)
    real(dp), intent(in) :: centre
    real(dp), intent(out) :: diameter, left, right
    left = real(minval(x), dp)
    right = real(maxval(x), dp)
    diameter = 2.0_dp * max(centre - left, right - centre)
  end subroutine slick_diameter

  !> The largest stable fixed time step for the run, in s: the CFL limit
  !> cfl_number h / (c + v), the force limit 0.25 sqrt(h / g) and the viscous limit
  !> 0.125 h**2 / nu (Monaghan 1992; Morris et al. 1997), with h and c of the initial
  !> state and v = sqrt(2 g h0) the speed of a free fall from the column's top, the
  !> fastest the collapse can make the fluid (the initial state is at rest).
  pure real(dp) function time_step_limit(case, particles)
    type(case_config), intent(in) :: case
    type(particle_set), intent(in) :: particles
    real(dp) :: h_min, c_max, g
    integer :: n
    n = particles%moving
    g = effective_gravity(case)
    h_min = minval(particles%smoothing_length(1:n))
    ! The layer criterion may split particles down to the finest spacing: the step is
    ! theirs from the start.
    if (case%scene%layer_particles > 0) h_min = min(h_min, case%sph%smoothing_ratio &
                                                     * case%scene%finest_spacing)
    c_max = maxval(particles%sound_speed(1:n)) + sqrt(2.0_dp * g * case%scene%column_height)
    time_step_limit = case%time%cfl_number * h_min / c_max
    if (g > 0.0_dp) time_step_limit = min(time_step_limit, 0.25_dp * sqrt(h_min / g))
    if (largest_kinematic_viscosity(case) > 0.0_dp) time_step_limit = &
      min(time_step_limit, 0.125_dp * h_min**2 / largest_kinematic_viscosity(case))
  end function time_step_limit

  !> The health limits of the case, in the solver's units.
  pure type(health_limits) function limits_of(case) result(limits)
    type(case_config), intent(in) :: case
    limits%density_tolerance = case%checks%density_tolerance
    limits%courant_limit = case%checks%courant_limit
    limits%kinematic_viscosity = largest_kinematic_viscosity(case)
    limits%min_neighbours = case%checks%min_neighbours
    limits%max_neighbours = case%checks%max_neighbours
    limits%min_spacing = case%checks%min_spacing_ratio * case%scene%particle_spacing
    limits%domain_margin = case%scene%particle_spacing
    limits%check_every = case%checks%check_every
  end function limits_of

  !> The largest kinematic viscosity of the moving fluids under the laminar term, m2/s
  !> (0 without it): the viscous limit of the time step.
  pure real(dp) function largest_kinematic_viscosity(case)
    type(case_config), intent(in) :: case
    largest_kinematic_viscosity = 0.0_dp
    if (.not. case%sph%laminar_viscosity) return
    largest_kinematic_viscosity = case%fluid%oil_viscosity / case%fluid%oil_density
    if (case%scene%water == 'moving') largest_kinematic_viscosity = max( &
      largest_kinematic_viscosity, case%fluid%water_viscosity / case%fluid%water_density)
  end function largest_kinematic_viscosity

  function summary_of(case, record) result(entries)
    type(case_config), intent(in) :: case
    type(run_record), intent(in) :: record
    type(summary_entry) :: entries(41)
    character(len=16) :: wait_policy
    integer :: last, length, found
    real(dp), allocatable :: per_level(:)
    last = size(record%series, 1)
    entries(1) = text_entry('case', case%path)
    entries(2) = text_entry('run_name', case%output%run_name)
    if (record%stopped_by == status_unstable) then
      entries(3) = text_entry('status', 'unstable')
    else if (record%stopped_by /= status_ok) then
      entries(3) = text_entry('status', 'failed')
    else
      entries(3) = text_entry('status', merge('interrupted', 'completed  ', &
                                              record%interrupted_by /= 0))
    end if
    entries(4) = integer_entry('oil_particles', record%oil_particles)
    entries(5) = integer_entry('water_particles', record%water_particles)
    entries(6) = integer_entry('steps', record%steps)
    entries(7) = real_entry('time_step_s', record%time_step)
    entries(8) = real_entry('stable_time_step_s', record%stable_time_step)
    entries(9) = real_entry('max_courant', record%health%max_courant)
    entries(10) = real_entry('end_time_s', record%series(last, 1))
    entries(11) = real_entry('diameter_m', record%series(last, 2))
    entries(12) = real_entry('fay_diameter_m', record%fay_final)
    entries(13) = real_entry('difference_m', record%fay_final - record%series(last, 2))
    entries(14) = real_entry('restitution', case%boundary%restitution)
    entries(15) = text_entry('gravity_model', case%fluid%gravity_model)
    entries(16) = text_entry('water', case%scene%water)
    entries(17) = integer_entry('collisions', record%collisions)
    entries(18) = real_entry('wall_time_s', record%wall_time)
    entries(19) = real_entry('loop_time_s', record%loop_time)
    entries(20) = real_entry('particle_steps_per_second', &
      real(record%moving_particles, dp) * (record%steps - record%resumed_from_step) &
      / max(record%loop_time, 1.0e-9_dp))
    entries(21) = integer_entry('threads', record%threads)
    entries(22) = integer_entry('neighbour_builds', record%neighbour_builds)
    entries(23) = text_entry('warning', record%warning)
    entries(24) = text_entry('solver', 'slick_sph')
    entries(25) = real_entry('max_density_deviation', record%health%max_density_deviation)
    entries(26) = real_entry('min_pair_distance_m', record%health%min_pair_distance)
    entries(27) = real_entry('min_mean_neighbours', record%health%min_mean_neighbours)
    entries(28) = real_entry('max_mean_neighbours', record%health%max_mean_neighbours)
    entries(29) = integer_entry('resumed_from_step', record%resumed_from_step)
    entries(30) = text_entry('precision', precision_name)
    entries(31) = integer_entry('moving_particles', record%moving_particles)
    entries(32) = real_entry('extent_m', record%series(last, 5))
    entries(33) = real_entry('wall_reached_s', record%wall_reached)
    entries(34) = text_entry('diagnosis', record%diagnosis)
    ! How the threads waited between loops: libgomp spins a while, then sleeps, unless
    ! OMP_WAIT_POLICY or GOMP_SPINCOUNT says otherwise.
    call get_environment_variable('OMP_WAIT_POLICY', wait_policy, length, found)
    if (found /= 0) wait_policy = 'unset'
    entries(35) = text_entry('omp_wait_policy', wait_policy)
    entries(36) = text_entry('threads_chosen_by', record%threads_chosen_by)
    entries(37) = text_entry('solver_digest', solver_digest)
    ! The moving particles of each level at the end (one level: all of them).
    per_level = particles_per_level(record%particles, scene_levels(case))
    entries(38)%key = 'particles_per_level'
    write (entries(38)%value, '("[",*(i0,:,", "))') nint(per_level)
    entries(38)%value = trim(entries(38)%value)//']'
    entries(39) = integer_entry('level_splits', record%level_splits)
    entries(40) = integer_entry('level_merges', record%level_merges)
    entries(41) = real_entry('merge_kinetic_energy_lost_j', record%merge_energy_lost)
  end function summary_of

  pure type(summary_entry) function text_entry(key, value) result(entry)
    character(len=*), intent(in) :: key, value
    entry%key = key
    entry%value = '"'//json_escaped(trim(value))//'"'
  end function text_entry

  pure type(summary_entry) function integer_entry(key, value) result(entry)
    character(len=*), intent(in) :: key
    integer, intent(in) :: value
    entry%key = key
    write (entry%value, '(i0)') value
  end function integer_entry

  pure type(summary_entry) function real_entry(key, value) result(entry)
    character(len=*), intent(in) :: key
    real(dp), intent(in) :: value
    entry%key = key
    write (entry%value, '(es24.16e3)') value
    entry%value = adjustl(entry%value)
  end function real_entry

  pure function json_escaped(text) result(out)
    character(len=*), intent(in) :: text
    character(len=:), allocatable :: out
    integer :: k
    out = ''
    do k = 1, len(text)
      if (text(k:k) == '"' .or. text(k:k) == '\') then
        out = out//'\'//text(k:k)
      else
        out = out//text(k:k)
      end if
    end do
  end function json_escaped

  !> The columns of series.csv for a scene of `levels` levels of resolution.
  pure function series_columns(levels) result(names)
    integer, intent(in) :: levels
    character(len=len(level_column)), allocatable :: names(:)
    integer :: k
    names = [character(len=len(level_column)) :: series_names]
    if (levels < 2) return
    do k = 0, levels - 1
      names = [character(len=len(level_column)) :: names, level_column(1:6)// &
               achar(iachar('0') + k)//level_column(8:)]
    end do
  end function series_columns

  !> The moving particles of each level of resolution, 0 (the finest) first.
  pure function particles_per_level(particles, levels) result(counts)
    type(particle_set), intent(in) :: particles
    integer, intent(in) :: levels
    real(dp) :: counts(levels)
    integer :: k
    do k = 0, levels - 1
      counts(k + 1) = count(particles%level(1:particles%moving) == k)
    end do
  end function particles_per_level

end module slick_simulation
