!> What a run records and the observers that record it: the series (diameter, fronts,
!> extent, particles per level), the thickness profiles, the wall watch, snapshots,
!> checkpoints and progress lines. The time loop calls observe_step after every step; each
!> observer keeps its own schedule from the case's &output group. A new observer is a
!> procedure here and a line in observe_step.
module slick_observers
  use, intrinsic :: iso_fortran_env, only: output_unit
  use slick_kinds, only: dp, hp, wp, i8, dims, message_length, path_length
  use slick_status, only: status_ok
  use slick_checkpoint, only: write_checkpoint, checkpoint_file
  use slick_case, only: case_config
  use slick_profile, only: thickness_profile, slick_extent, interpolated_extent
  use slick_particles, only: particle_set
  use slick_geometry, only: section_measure
  use slick_integrator, only: solver_state
  use slick_output, only: write_snapshot
  use slick_kernels, only: kernel_support_factor
  use slick_boundary, only: distance_to_plane
  use slick_health, only: health_record
  use slick_phases, only: phase_table
  use slick_progress, only: publish_progress, output_is_terminal
  implicit none
  private
  public :: run_record, run_observers, series_names, profile_names, series_columns
  public :: start_observers, observe_step, store_row, store_profile, take_snapshot
  public :: take_checkpoint, particles_per_level, slick_diameter, seconds_since

  type :: run_record
    integer :: oil_particles = 0
    integer :: moving_particles = 0          !< oil and moving water: the work of a step
    integer :: threads = 1                   !< OpenMP threads of the run
    character(len=32) :: threads_chosen_by = ''  !< slick_threads' threads_for_run
    integer :: idle_processors = 1           !< processors other work left idle at the start
    !> When the threads are more than the idle processors, what that costs ('' if not).
    character(len=message_length) :: threads_warning = ''
    integer :: water_particles = 0
    integer :: steps = 0
    integer :: collisions = 0
    integer :: neighbour_builds = 0          !< how often the neighbour list was rebuilt
    integer :: level_splits = 0              !< particles the levels split
    integer :: level_merges = 0              !< particles the levels' merges made
    integer :: ring_splits = 0               !< rings the axis's criterion split
    real(dp) :: merge_energy_lost = 0.0_dp   !< J (per m in 2D), the merges' kinetic energy
    !> One row per stored step, the columns of series_names; series_rows of them.
    real(dp), allocatable :: series(:, :)
    integer :: series_rows = 0
    !> The oil's thickness profiles: rows (time s, x m, thickness m), profile_rows of them.
    real(dp), allocatable :: profile(:, :)
    integer :: profile_rows = 0
    type(particle_set) :: particles          !< the state at the end of the run
    type(phase_table) :: phases              !< the run's phases (particles.csv's phase: a row)
    real(dp) :: wall_time = 0.0_dp           !< s, set-up, time loop and output, every session
    real(dp) :: earlier_wall_time = 0.0_dp   !< s, the sessions before a resume
    real(dp) :: loop_time = 0.0_dp           !< s, the time loop alone
    type(health_record) :: health            !< extremes the health checks saw
    real(dp) :: time_step = 0.0_dp           !< s, the step the run used
    real(dp) :: stable_time_step = 0.0_dp    !< s, the limit checked before the run
    !> m, Fay's gravity-inertial diameter at the final time by the law the run is compared
    !> with (fay_law), and by each of the two laws.
    real(dp) :: fay_final = 0.0_dp
    character(len=16) :: fay_law = ''        !< 'planar' or 'axisymmetric'
    real(dp) :: fay_planar = 0.0_dp, fay_axisymmetric = 0.0_dp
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

  !> The observers' own state over a run.
  type :: run_observers
    logical :: echo = .false.                !< progress lines and warnings on standard output
    !> False when the caller draws the progress itself from slick_progress (pyslick.run):
    !> the run's header and warnings are still written, under the caller's name.
    logical :: step_lines = .true.
    character(len=16) :: speaker = 'slick_sph'  !< the program the header names
    integer :: total_steps = 1
    integer(i8) :: clock_start = 0, clock_rate = 1   !< the run's start, for elapsed times
    integer(i8) :: loop_start = 0            !< the time loop's start
    !> The progress line's pace: the clock and step of the line before, and the tenth of
    !> the run the next one marks.
    integer(i8) :: progress_clock = 0
    integer :: progress_step = 0
    integer :: next_progress = 1
    !> Lines per run: a hundred redrawn in place on a terminal, else one per tenth.
    integer :: progress_lines = 10
    logical :: line_open = .false.           !< a redrawn line waits for its newline
    !> What a checkpoint must match to resume: the build and the case.
    character(len=:), allocatable :: fingerprint
    real(dp), allocatable :: thickness(:)    !< the oil's profile, m, in bins of profile_bin
    logical, allocatable :: touching(:)      !< side walls the oil touched at the start
  end type run_observers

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

contains

  !> Make room for the series of a run of `total_steps` steps and store its first row.
  subroutine start_observers(watch, case, state, record, total_steps)
    type(run_observers), intent(inout) :: watch
    type(case_config), intent(in) :: case
    type(solver_state), intent(in) :: state
    type(run_record), intent(inout) :: record
    integer, intent(in) :: total_steps
    watch%total_steps = total_steps
    allocate (record%series(total_steps / case%output%series_every + 2, &
                            size(series_columns(state%levels%levels))), &
              record%profile(0, size(profile_names)))
    record%series_rows = 0
    call store_row(watch, case, state, record)
  end subroutine start_observers

  !> After a step: each observer whose schedule falls on it. A snapshot or checkpoint that
  !> cannot be written returns its status.
  subroutine observe_step(watch, case, state, record, status, message)
    type(run_observers), intent(inout) :: watch
    type(case_config), intent(in) :: case
    type(solver_state), intent(in) :: state
    type(run_record), intent(inout) :: record
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    status = status_ok
    message = ''
    associate (step => state%step, schedule => case%output)
      if (mod(step, schedule%series_every) == 0 .or. step == watch%total_steps) &
        call store_row(watch, case, state, record)
      if (schedule%profile_every > 0) then
        if (mod(step, schedule%profile_every) == 0) &
          call store_profile(watch, case, state, record)
      end if
      if (schedule%snapshot_every > 0) then
        if (mod(step, schedule%snapshot_every) == 0) &
          call take_snapshot(state, record, status, message)
        if (status /= status_ok) return
      end if
      if (schedule%checkpoint_every > 0) then
        if (mod(step, schedule%checkpoint_every) == 0) &
          call take_checkpoint(watch, case, state, record, status, message)
        if (status /= status_ok) return
      end if
      call publish_progress(step, watch%total_steps)
      if (watch%echo .and. watch%step_lines .and. int(step, i8) * watch%progress_lines >= &
          int(watch%next_progress, i8) * watch%total_steps) then
        call progress_line(watch, state, record)
        watch%next_progress = watch%next_progress + 1
      end if
    end associate
  end subroutine observe_step

  !> A row of the series: time, diameter, fronts, extents (and the particles per level).
  subroutine store_row(watch, case, state, record)
    type(run_observers), intent(inout) :: watch
    type(case_config), intent(in) :: case
    type(solver_state), intent(in) :: state
    type(run_record), intent(inout) :: record
    integer :: row
    record%series_rows = record%series_rows + 1
    row = record%series_rows
    record%series(row, 1) = state%step * state%time_step
    associate (p => state%particles, oil => state%phases%spreading)
      call slick_diameter(p%pos(p%first(oil):p%last(oil), 1), case%scene%spread_centre, &
                          record%series(row, 2), record%series(row, 3), record%series(row, 4))
    end associate
    call oil_profile(case, state, watch%thickness)
    associate (bin => case%output%profile_bin, threshold => case%output%extent_threshold)
      record%series(row, 5) = slick_extent(watch%thickness, 0.0_dp, bin, threshold, &
                                           case%scene%spread_centre)
      record%series(row, 6) = interpolated_extent(watch%thickness, 0.0_dp, bin, threshold, &
                                                  case%scene%spread_centre)
    end associate
    if (state%levels%levels > 1) record%series(row, size(series_names) + 1:) = &
      particles_per_level(state%particles, state%levels%levels)
    call watch_walls(watch, case, state, record)
  end subroutine store_row

  !> Note the first time the oil comes within a kernel support of a side wall (a plane
  !> whose normal is more horizontal than vertical) it did not touch at the start: from
  !> then on the slick feels the tank, and Fay's laws no longer apply.
  subroutine watch_walls(watch, case, state, record)
    type(run_observers), intent(inout) :: watch
    type(case_config), intent(in) :: case
    type(solver_state), intent(in) :: state
    type(run_record), intent(inout) :: record
    integer :: plane, a
    real(dp) :: nearest, reach
    logical :: near
    if (record%wall_reached >= 0.0_dp) return
    if (.not. allocated(watch%touching)) allocate (watch%touching(state%planes%count))
    reach = kernel_support_factor * case%sph%smoothing_ratio * case%scene%particle_spacing
    associate (p => state%particles, planes => state%planes, oil => state%phases%spreading)
      do plane = 1, planes%count
        if (abs(planes%normal(1, plane)) <= abs(planes%normal(dims, plane))) cycle
        nearest = huge(1.0_dp)
        do a = p%first(oil), p%last(oil)
          nearest = min(nearest, distance_to_plane(planes%point(:, plane), &
                                                   planes%normal(:, plane), p%pos, a))
        end do
        near = nearest < reach
        if (record%series_rows == 1) then
          watch%touching(plane) = near
        else if (near .and. .not. watch%touching(plane)) then
          record%wall_reached = record%series(record%series_rows, 1)
          write (record%warning, '(a,es10.3,a,f0.3,a)') 'the oil reached the side wall at x = ', &
            planes%point(1, plane), ' m at t = ', record%wall_reached, &
            ' s: from then on the slick feels the tank (lengthen tank_length)'
          if (watch%echo) write (output_unit, '(a)') 'warning: '//trim(record%warning)
          return
        end if
      end do
    end associate
  end subroutine watch_walls

  !> The oil's thickness profile over the tank, in bins of profile_bin from x = 0.
  subroutine oil_profile(case, state, thickness)
    type(case_config), intent(in) :: case
    type(solver_state), intent(in) :: state
    real(dp), allocatable, intent(inout) :: thickness(:)
    real(wp), allocatable :: area(:)
    integer :: first, last
    if (.not. allocated(thickness)) &
      allocate (thickness(max(1, ceiling(case%scene%tank_length / case%output%profile_bin))))
    associate (p => state%particles)
      first = p%first(state%phases%spreading)
      last = p%last(state%phases%spreading)
      ! Each particle's area in the section: its volume over what its cell sweeps.
      area = p%mass(first:last) / p%density(first:last) &
             / real(section_measure(state%model%geometry, &
                                    real(p%pos(first:last, 1), dp) - case%scene%column_centre), wp)
      call thickness_profile(p%pos(first:last, 1), area, 0.0_dp, case%output%profile_bin, &
                             thickness)
    end associate
  end subroutine oil_profile

  !> Rows (time, bin centre, thickness) of the present profile, from its first to its
  !> last bin holding oil.
  subroutine store_profile(watch, case, state, record)
    type(run_observers), intent(inout) :: watch
    type(case_config), intent(in) :: case
    type(solver_state), intent(in) :: state
    type(run_record), intent(inout) :: record
    real(dp), allocatable :: grown(:, :)
    integer :: first, last, k, more
    call oil_profile(case, state, watch%thickness)
    first = findloc(watch%thickness > 0.0_dp, .true., dim=1)
    last = findloc(watch%thickness > 0.0_dp, .true., dim=1, back=.true.)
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
                                                watch%thickness(k)]
    end do
  end subroutine store_profile

  !> The particles now, as snapshot_<step>.vtk in the run directory.
  subroutine take_snapshot(state, record, status, message)
    type(solver_state), intent(in) :: state
    type(run_record), intent(in) :: record
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    character(len=32) :: name
    write (name, '(a,i7.7,a)') '/snapshot_', state%step, '.vtk'
    call write_snapshot(trim(record%directory)//trim(name), state%particles, &
                        state%step * state%time_step, status, message)
  end subroutine take_snapshot

  !> The state and what was recorded so far, to resume from. The checkpoint holds the
  !> series rows of the regular schedule only: the extra row of a final step that is not
  !> on it would not be in a longer run's series.
  subroutine take_checkpoint(watch, case, state, record, status, message)
    type(run_observers), intent(in) :: watch
    type(case_config), intent(in) :: case
    type(solver_state), intent(in) :: state
    type(run_record), intent(in) :: record
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    integer :: kept
    integer(i8) :: now
    kept = record%series_rows
    if (mod(state%step, case%output%series_every) /= 0 .and. &
        record%series(kept, 1) == state%step * state%time_step) kept = kept - 1
    call system_clock(now)
    call write_checkpoint(trim(record%directory)//'/'//checkpoint_file, watch%fingerprint, &
                          state, record%series(1:kept, :), &
                          record%profile(1:record%profile_rows, :), record%health, &
                          record%earlier_wall_time + seconds_since(watch, watch%clock_start, &
                                                                   now), status, message)
  end subroutine take_checkpoint

  subroutine progress_line(watch, state, record)
    type(run_observers), intent(inout) :: watch
    type(solver_state), intent(in) :: state
    type(run_record), intent(in) :: record
    real(dp) :: elapsed, remaining, pace
    integer(i8) :: clock_now
    character(len=160) :: line
    call system_clock(clock_now)
    elapsed = record%earlier_wall_time + seconds_since(watch, watch%clock_start, clock_now)
    ! From the pace of the last tenth of the run, not of the whole: on a shared machine
    ! the pace changes.
    remaining = seconds_since(watch, watch%progress_clock, clock_now) &
                * real(watch%total_steps - state%step, dp) &
                / real(max(state%step - watch%progress_step, 1), dp)
    pace = real(max(state%step - watch%progress_step, 1), dp) &
           / max(seconds_since(watch, watch%progress_clock, clock_now), tiny(1.0_dp))
    watch%progress_clock = clock_now
    watch%progress_step = state%step
    write (line, '(a,i3,a,i0,a,i0,a,f7.4,a,f7.4,a,f8.1,a,f8.1,a,f8.1,a)') '  ', &
      nint(100.0_dp * state%step / watch%total_steps), '%  step ', state%step, '/', &
      watch%total_steps, '  t = ', state%step * state%time_step, ' s  D = ', &
      record%series(record%series_rows, 2), ' m  ', pace, ' steps/s  elapsed ', elapsed, &
      ' s  left ', remaining, ' s'
    if (watch%progress_lines > 10) then
      ! On a terminal the line is redrawn in place; the last one ends it.
      watch%line_open = state%step < watch%total_steps
      if (watch%line_open) then
        write (output_unit, '(a)', advance='no') achar(13)//trim(line)
      else
        write (output_unit, '(a)') achar(13)//trim(line)
      end if
    else
      write (output_unit, '(a)') trim(line)
    end if
    flush (output_unit)
  end subroutine progress_line

  !> Seconds from the clock reading `since` to `now`, at the run's clock rate.
  pure real(dp) function seconds_since(watch, since, now)
    type(run_observers), intent(in) :: watch
    integer(i8), intent(in) :: since, now
    seconds_since = real(now - since, dp) / real(watch%clock_rate, dp)
  end function seconds_since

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

end module slick_observers
