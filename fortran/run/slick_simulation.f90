!> A whole run: the scene from the case, the time loop, and the run directory with its
!> outputs. What the run records along the way is slick_observers'.
module slick_simulation
  use, intrinsic :: iso_fortran_env, only: output_unit
  use slick_kinds, only: dp, i8, precision_name
  use slick_status, only: status_ok, status_output_failed, status_interrupted, status_unstable, &
                          status_unfinished_run
  use slick_namelist, only: read_text_file
  use slick_progress, only: publish_progress, output_is_terminal
  use slick_checkpoint, only: read_checkpoint, require_checkpoint, case_fingerprint, &
    checkpoint_file
  use slick_signals, only: catch_signals, release_signals, signal_requested, signal_name
  use slick_case, only: case_config, write_case, effective_gravity, reduced_gravity_fraction, &
                        scene_levels, buoyancy_velocity, water_sound_speed, water_compression
  use slick_fay, only: paper_fay_diameter, planar_fay_diameter
  use slick_geometry, only: geometry_id, geometries
  use slick_particles, only: particle_set
  use slick_scene, only: build_model, build_phases, build_particles, build_planes, &
                         build_level_map
  use slick_equations, only: equation_of_state
  use slick_integrator, only: solver_state, start_solver, advance, integrator_id
  use slick_output, only: write_series, write_particles, write_summary, summary_entry, &
                          partial_suffix
  use slick_files, only: make_directories, replace_file, remove_file, remove_matching, &
                         absolute_path
  use slick_kernels, only: kernel_support_factor
  use slick_health, only: health_limits, check_health
  use slick_threads, only: threads_for_run
  use slick_build, only: solver_digest
  use slick_observers, only: run_record, run_observers, start_observers, observe_step, &
                             store_row, store_profile, take_snapshot, take_checkpoint, &
                             series_columns, profile_names, particles_per_level, seconds_since
  implicit none
  private
  public :: run_record, run_case, time_step_limit

  !> The files a run leaves, and any figure drawn from them (whatever draws it, by its
  !> kind); removed at the start of a fresh run so that no stale file survives (a resumed
  !> run keeps them until its own replace them).
  character(len=*), parameter :: output_files(9) = &
    [character(len=16) :: 'summary.json', 'series.csv', 'particles.csv', 'case.nml', &
     'profile.csv', 'checkpoint.bin', 'snapshot_*.vtk', '*.png', '*.pdf']

contains

  !> Run the case to its end time and write its run directory. With `resume`, continue
  !> from the checkpoint in the run directory. A fresh run refuses a run directory that
  !> holds an unfinished run (status_unfinished_run) unless `overwrite`. Ctrl-C or SIGTERM
  !> stop the run after the step in progress: it writes its results so far (summary
  !> status "interrupted") and a checkpoint to resume from, and returns
  !> status_interrupted. A `speaker` names the program in the run's header (slick_sph
  !> by default); with `caller_draws_progress` the progress lines are left to the caller,
  !> which reads them from slick_progress.
  subroutine run_case(case, resume, overwrite, record, status, message, speaker, &
                      caller_draws_progress)
    type(case_config), intent(in) :: case
    logical, intent(in) :: resume, overwrite
    character(len=*), intent(in), optional :: speaker
    logical, intent(in), optional :: caller_draws_progress
    type(run_record), intent(out) :: record
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    type(solver_state) :: state
    type(run_observers) :: watch

    status = status_ok
    message = ''
    watch%echo = case%output%progress
    if (present(speaker)) watch%speaker = speaker
    if (present(caller_draws_progress)) watch%step_lines = .not. caller_draws_progress
    if (watch%echo .and. output_is_terminal()) watch%progress_lines = 100
    call system_clock(watch%clock_start, watch%clock_rate)
    call set_up_scene(case, state, record)
    call open_run_directory(case, resume, overwrite, record, watch%fingerprint, status, &
                            message)
    if (status /= status_ok) return
    call choose_time_step(case, state, record, watch%echo)
    call start_observers(watch, case, state, record, &
                         max(1, ceiling(case%time%end_time / state%time_step - 1.0e-9_dp)))
    if (resume) then
      call read_checkpoint(trim(record%directory)//'/'//checkpoint_file, watch%fingerprint, &
                           watch%total_steps, state, record%series, record%series_rows, &
                           record%profile, record%profile_rows, record%health, &
                           record%earlier_wall_time, status, message)
      if (status /= status_ok) then
        call remove_file(trim(record%directory)//'/case.nml'//partial_suffix)
        return
      end if
      record%resumed_from_step = state%step
    end if
    if (watch%echo) write (output_unit, '(a,i0,a,i0,a,i0,a)') trim(watch%speaker)//': ', &
      record%oil_particles, ' oil and ', record%water_particles, ' water particles, ', &
      watch%total_steps, ' steps'
    if (watch%echo .and. resume) write (output_unit, '(a,i0)') &
      '  resumed from the checkpoint of step ', state%step
    if (watch%echo .and. len_trim(record%threads_warning) > 0) write (output_unit, '(a)') &
      'warning: '//trim(record%threads_warning)
    ! Before a caller's own progress lines, which another runtime writes.
    if (watch%echo) flush (output_unit)

    call time_loop(case, state, record, watch, status, message)
    call keep_what_stopped(case, state, record, watch, status, message)
    if (status /= status_ok) return
    call close_record(case, state, record, watch)
    call write_results(state, record, status, message)
    if (status /= status_ok) return
    call write_summary_and_status(case, state, record, watch, status, message)
  end subroutine run_case

  !> The phases, the model, the planes, the particles and the levels of the case, the
  !> solver started on them, and the run's threads.
  subroutine set_up_scene(case, state, record)
    type(case_config), intent(in) :: case
    type(solver_state), intent(inout) :: state
    type(run_record), intent(inout) :: record
    state%phases = build_phases(case)
    state%model = build_model(case, state%phases)
    state%planes = build_planes(case)
    call build_particles(case, state%phases, state%particles)
    state%levels = build_level_map(case, state%phases)
    call threads_for_run(state%particles%moving, record%threads, record%threads_chosen_by, &
                         record%idle_processors, record%threads_warning)
    state%integrator = integrator_id(case%time%integrator)
    state%renormalise_every = case%sph%renormalise_every
    state%time_step = case%time%time_step
    state%restitution = case%boundary%restitution
    state%radius = case%boundary%particle_radius
    state%skin = real(case%sph%neighbour_skin * kernel_support_factor &
                      * case%sph%smoothing_ratio * case%scene%particle_spacing, kind(state%skin))
    call start_solver(state)
    record%phases = state%phases
    associate (p => state%particles, oil => state%phases%spreading)
      record%oil_particles = p%last(oil) - p%first(oil) + 1
      record%moving_particles = p%moving
      record%water_particles = p%count - record%oil_particles
    end associate
  end subroutine set_up_scene

  !> The run directory made, a fresh run's old outputs removed (an unfinished run's only
  !> with `overwrite`), and the case as the run reads it written there (case.nml.part
  !> until the run's results are written); the fingerprint a checkpoint must carry to
  !> resume this run.
  subroutine open_run_directory(case, resume, overwrite, record, fingerprint, status, message)
    type(case_config), intent(in) :: case
    logical, intent(in) :: resume, overwrite
    type(run_record), intent(inout) :: record
    character(len=:), allocatable, intent(out) :: fingerprint
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    character(len=:), allocatable :: case_text
    logical :: ok
    integer :: k
    status = status_ok
    record%directory = trim(case%output%output_root)//'/'//trim(case%output%run_name)
    ! A resume that cannot go on leaves no run directory behind.
    if (resume) then
      call require_checkpoint(trim(record%directory)//'/'//checkpoint_file, status, message)
      if (status /= status_ok) return
    end if
    call make_directories(record%directory, ok)
    if (.not. ok) then
      status = status_output_failed
      message = trim(record%directory)//': cannot create the run directory'
      return
    end if
    if (.not. (resume .or. overwrite)) then
      call refuse_unfinished(record%directory, status, message)
      if (status /= status_ok) return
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
  end subroutine open_run_directory

  !> status_unfinished_run when `directory` holds an unfinished run: a summary whose
  !> status is not "completed" (a run that stopped keeps what it computed, and only the
  !> user may let a fresh run replace it), or a checkpoint without a summary (a run
  !> killed before it could write one).
  subroutine refuse_unfinished(directory, status, message)
    character(len=*), intent(in) :: directory
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    character(len=:), allocatable :: summary, ended
    character(len=*), parameter :: key = '"status": "'
    logical :: summarised, checkpointed
    integer :: at
    status = status_ok
    message = ''
    ended = ''
    inquire (file=trim(directory)//'/summary.json', exist=summarised)
    inquire (file=trim(directory)//'/'//checkpoint_file, exist=checkpointed)
    if (summarised) then
      call read_text_file(trim(directory)//'/summary.json', summary, status, message)
      at = 0
      if (status == status_ok) at = index(summary, key)
      if (at > 0) then
        at = at + len(key)
        ended = summary(at:at + index(summary(at:), '"') - 2)
        if (ended == 'completed') ended = ''
        if (len(ended) > 0) ended = 'a run that ended "'//ended//'"'
      end if
      status = status_ok
      message = ''
    else if (checkpointed) then
      ended = 'the checkpoint of a run that did not finish'
    end if
    if (len(ended) == 0) return
    status = status_unfinished_run
    message = absolute_path(directory)//' holds '//ended//'; --resume goes on from it '// &
              '(pyslick.run(..., resume=True)), --overwrite replaces it (overwrite=True), '// &
              'or give the run another run_name'
  end subroutine refuse_unfinished

  !> The case's time step, or the stable one when it gives 0; a warning when the case's
  !> exceeds the stable one.
  subroutine choose_time_step(case, state, record, echo)
    type(case_config), intent(in) :: case
    type(solver_state), intent(inout) :: state
    type(run_record), intent(inout) :: record
    logical, intent(in) :: echo
    record%stable_time_step = time_step_limit(case, state%particles)
    if (case%time%time_step == 0.0_dp) state%time_step = record%stable_time_step
    record%time_step = state%time_step
    if (state%time_step > record%stable_time_step) then
      write (record%warning, '(a,es10.3,a,es10.3,a)') 'time_step = ', state%time_step, &
        ' s exceeds the stability limit ', record%stable_time_step, &
        ' s (CFL, force and viscous limits of the initial state)'
      if (echo) write (output_unit, '(a)') 'warning: '//trim(record%warning)
    end if
  end subroutine choose_time_step

  !> Step to the end, checking the state's health and calling the observers after each
  !> step; a failed check, a file that cannot be written or a signal ends the loop early.
  subroutine time_loop(case, state, record, watch, status, message)
    type(case_config), intent(in) :: case
    type(solver_state), intent(inout) :: state
    type(run_record), intent(inout) :: record
    type(run_observers), intent(inout) :: watch
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    type(health_limits) :: limits
    status = status_ok
    limits = limits_of(case)
    watch%next_progress = 1 + (10 * state%step) / watch%total_steps
    call system_clock(watch%loop_start)
    watch%progress_clock = watch%loop_start
    watch%progress_step = state%step
    call publish_progress(state%step, watch%total_steps)
    call catch_signals()
    do while (state%step < watch%total_steps)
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
      call observe_step(watch, case, state, record, status, message)
      if (status /= status_ok) exit
      record%interrupted_by = signal_requested()
      if (record%interrupted_by /= 0) exit
    end do
    call release_signals()
    call publish_progress(0, 0)
    ! A run that stopped part-way leaves its redrawn progress line open: end it.
    if (watch%line_open) write (output_unit, '(a)') ''
    watch%line_open = .false.
  end subroutine time_loop

  !> A run stopped by a health check or by a file it could not write keeps what it
  !> computed: the series to the last good step, the state where it stopped
  !> (particles.csv, and for a health check a VTK snapshot), and a summary marked
  !> "unstable" or "failed" with the diagnosis; the status it returns comes with the
  !> summary. An interrupted run leaves a checkpoint; only a checkpoint that cannot be
  !> written returns a status here.
  subroutine keep_what_stopped(case, state, record, watch, status, message)
    type(case_config), intent(in) :: case
    type(solver_state), intent(in) :: state
    type(run_record), intent(inout) :: record
    type(run_observers), intent(inout) :: watch
    integer, intent(inout) :: status
    character(len=*), intent(inout) :: message
    if (status /= status_ok) then
      record%stopped_by = status
      record%diagnosis = message
      if (status == status_unstable .and. record%wall_reached >= 0.0_dp) &
        write (record%diagnosis, '(a,f0.3,a)') trim(message)//' (the oil had reached a '// &
          'side wall at t = ', record%wall_reached, ' s: the tank is too short for this '// &
          'end_time; lengthen tank_length)'
      status = status_ok
      if (record%stopped_by == status_unstable) then
        call take_snapshot(state, record, status, message)
        if (status /= status_ok) then
          record%diagnosis = trim(record%diagnosis)//'; and '//message
          status = status_ok
        end if
      end if
    end if
    if (record%interrupted_by /= 0) then
      ! The checkpoint first, with the series as an uninterrupted run has it; then the
      ! row of the step reached, for the files written now.
      call take_checkpoint(watch, case, state, record, status, message)
      if (status /= status_ok) return
      if (record%series(record%series_rows, 1) < state%step * state%time_step) &
        call store_row(watch, case, state, record)
    end if
  end subroutine keep_what_stopped

  !> The run's counts and times, the final profile (unless the schedule just took it),
  !> the final state with its pressures, and Fay's diameter at the final time.
  subroutine close_record(case, state, record, watch)
    type(case_config), intent(in) :: case
    type(solver_state), intent(inout) :: state
    type(run_record), intent(inout) :: record
    type(run_observers), intent(inout) :: watch
    integer(i8) :: clock_now
    call system_clock(clock_now)
    record%loop_time = seconds_since(watch, watch%loop_start, clock_now)
    record%steps = state%step
    record%collisions = state%collisions
    record%neighbour_builds = state%pairs%builds
    record%level_splits = state%splits
    record%level_merges = state%merges
    record%ring_splits = state%ring_splits
    record%merge_energy_lost = state%merge_energy_lost
    if (record%profile_rows == 0) then
      call store_profile(watch, case, state, record)
    else if (record%profile(record%profile_rows, 1) < state%step * state%time_step) then
      call store_profile(watch, case, state, record)
    end if
    ! Pressure and sound speed of the final density, for the particle file.
    call equation_of_state(state%phases, state%particles)
    record%particles = state%particles
    record%series = record%series(1:record%series_rows, :)
    associate (t => record%series(record%series_rows, 1), s => case%scene)
      record%fay_axisymmetric = paper_fay_diameter(t, s%column_width, s%column_height, &
                                                   reduced_gravity_fraction(case), &
                                                   case%fluid%gravity)
      record%fay_planar = planar_fay_diameter(t, s%column_width, s%column_height, &
                                              reduced_gravity_fraction(case), case%fluid%gravity)
    end associate
    ! The law of the scene's geometry on moving water (a floating slick's 2D section
    ! spreads by the planar law, the circular slick by the axisymmetric one); the paper's
    ! rigid plane keeps the paper's comparison, the axisymmetric law of its cylinder.
    record%fay_law = 'axisymmetric'
    if (case%scene%water == 'moving') &
      record%fay_law = geometries(geometry_id(case%scene%geometry))%spreading_law
    if (record%fay_law == 'planar') then
      record%fay_final = record%fay_planar
    else
      record%fay_final = record%fay_axisymmetric
    end if
  end subroutine close_record

  !> series.csv, particles.csv and profile.csv, then case.nml in place of case.nml.part:
  !> a run directory with case.nml holds a whole run's results.
  subroutine write_results(state, record, status, message)
    type(solver_state), intent(in) :: state
    type(run_record), intent(in) :: record
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    character(len=:), allocatable :: directory
    logical :: ok
    directory = trim(record%directory)
    call write_series(directory//'/series.csv', series_columns(state%levels%levels), &
                      record%series, status, message)
    if (status == status_ok) call write_particles(directory//'/particles.csv', &
                                                  record%particles, status, message)
    if (status == status_ok) call write_series(directory//'/profile.csv', profile_names, &
                                               record%profile(1:record%profile_rows, :), &
                                               status, message)
    if (status == status_ok) then
      call replace_file(directory//'/case.nml'//partial_suffix, directory//'/case.nml', ok)
      if (.not. ok) then
        status = status_output_failed
        message = directory//'/case.nml: cannot write the file (is another run writing '// &
                  'the same run directory?)'
      end if
    end if
    if (status /= status_ok) call remove_file(directory//'/case.nml'//partial_suffix)
  end subroutine write_results

  !> summary.json, and the run's status: a health check's or an output's that stopped
  !> it, status_interrupted after a signal, else status_ok.
  subroutine write_summary_and_status(case, state, record, watch, status, message)
    type(case_config), intent(in) :: case
    type(solver_state), intent(in) :: state
    type(run_record), intent(inout) :: record
    type(run_observers), intent(in) :: watch
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    integer(i8) :: clock_now
    call system_clock(clock_now)
    record%wall_time = record%earlier_wall_time + seconds_since(watch, watch%clock_start, &
                                                                clock_now)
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
  end subroutine write_summary_and_status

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
    type(summary_entry) :: entries(54)
    character(len=16) :: wait_policy
    integer :: last, length, found, k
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
    ! The pair checks run every check_every steps: a run shorter than that has not
    ! measured them (null, not the sentinels).
    entries(26) = real_entry('min_pair_distance_m', record%health%min_pair_distance)
    entries(27) = real_entry('min_mean_neighbours', record%health%min_mean_neighbours)
    entries(28) = real_entry('max_mean_neighbours', record%health%max_mean_neighbours)
    if (record%health%min_mean_neighbours == huge(1.0_dp)) then
      entries(26)%value = 'null'
      entries(27)%value = 'null'
      entries(28)%value = 'null'
    end if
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
    ! The phase table's names, particles.csv's phase k the k-th; the one D is of.
    entries(42)%key = 'phases'
    entries(42)%value = '['
    do k = 1, record%phases%count
      if (k > 1) entries(42)%value = trim(entries(42)%value)//','
      entries(42)%value = trim(entries(42)%value)//'"'//trim(record%phases%name(k))//'"'
    end do
    entries(42)%value = trim(entries(42)%value)//']'
    entries(43) = integer_entry('spreading_phase', record%phases%spreading)
    entries(44) = integer_entry('idle_processors', record%idle_processors)
    entries(45) = text_entry('threads_warning', record%threads_warning)
    entries(46) = text_entry('fay_law', record%fay_law)
    entries(47) = real_entry('fay_planar_diameter_m', record%fay_planar)
    entries(48) = real_entry('fay_axisymmetric_diameter_m', record%fay_axisymmetric)
    ! The numerics in the flow's scales (slick_case's scaled_eos_b): B, the water's sound
    ! speed against the buoyancy velocity, and with moving water its compression at rest.
    entries(49) = real_entry('eos_b_pa', case%sph%eos_b)
    entries(50) = real_entry('water_sound_speed_m_s', water_sound_speed(case))
    entries(51) = real_entry('buoyancy_velocity_m_s', buoyancy_velocity(case))
    entries(52) = real_entry('effective_mach_number', &
                             buoyancy_velocity(case) / water_sound_speed(case))
    entries(53) = real_entry('water_compression', water_compression(case))
    if (case%scene%water /= 'moving') entries(53)%value = 'null'
    entries(54) = integer_entry('ring_splits', record%ring_splits)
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

end module slick_simulation
