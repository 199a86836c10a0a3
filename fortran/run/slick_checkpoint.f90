!> Checkpoints: the whole state of a run at the end of a step, from which the run
!> continues exactly as if it had never stopped.
!>
!> "Exactly" needs more than the particles: the neighbour lists as last built (their pairs
!> in their order, their bands, and the positions they were built from, which decide the
!> next rebuild) and the series so far are stored too. A resumed run then adds the same
!> numbers in the same order and writes the same series.csv and particles.csv to the last
!> bit.
!>
!> The file (checkpoint.bin in the run directory) is unformatted stream, written under a
!> temporary name and renamed, so a crash while writing leaves the previous checkpoint.
!> It holds the effective case it belongs to and the build's precision; a checkpoint of
!> another case, or of a build of another precision, is refused.
module slick_checkpoint
  use slick_kinds, only: dp, dims, message_length, precision_name
  use slick_status, only: status_ok, status_bad_value, status_usage
  use slick_case, only: variable_count, variable_name, variable_is_free
  use slick_phases, only: interaction_count, max_phases, moving_phase_count
  use slick_particles, only: allocate_particles, allocate_half_steps, write_fields, read_fields
  use slick_integrator, only: solver_state, fit_work_space
  use slick_neighbours, only: restore_pairs
  use slick_health, only: health_record
  use slick_output, only: open_partial, finish
  implicit none
  private
  public :: write_checkpoint, read_checkpoint, require_checkpoint, case_fingerprint
  public :: checkpoint_file

  character(len=*), parameter :: checkpoint_file = 'checkpoint.bin'
  character(len=*), parameter :: magic = 'pyslick checkpoint v6'
  integer, parameter :: precision_length = 8

contains

  !> The effective case text (write_case's `name = value` lines) without the variables
  !> a resumed run may change: end_time, and those that change no result.
  pure function case_fingerprint(text) result(fingerprint)
    character(len=*), intent(in) :: text
    character(len=:), allocatable :: fingerprint
    integer :: start, finish, k
    character(len=:), allocatable :: line
    logical :: keep
    fingerprint = ''
    start = 1
    do while (start <= len(text))
      finish = index(text(start:), new_line('a'))
      if (finish == 0) then
        finish = len(text) + 1
      else
        finish = start + finish - 1
      end if
      line = adjustl(text(start:finish - 1))
      keep = index(line, '!') /= 1 .and. .not. names(line, 'end_time')
      do k = 1, variable_count
        if (variable_is_free(k) .and. names(line, trim(variable_name(k)))) keep = .false.
      end do
      if (keep) fingerprint = fingerprint//trim(line)//new_line('a')
      start = finish + 1
    end do

  contains

    pure logical function names(line, name)
      character(len=*), intent(in) :: line, name
      names = index(line, name//' =') == 1
    end function names

  end function case_fingerprint

  !> Write the state after state%step steps, with the series rows so far and the run's
  !> wall time so far (s, every session of it).
  subroutine write_checkpoint(path, fingerprint, state, series, profile, health, wall_time, &
                              status, message)
    character(len=*), intent(in) :: path, fingerprint
    type(solver_state), intent(in) :: state
    real(dp), intent(in) :: series(:, :), profile(:, :)
    type(health_record), intent(in) :: health
    real(dp), intent(in) :: wall_time
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    integer :: unit, ios, kind
    character(len=message_length) :: io_message
    character(len=precision_length) :: precision

    precision = precision_name
    call open_partial(path, unit, ios, io_message, binary=.true.)
    if (ios == 0) then
      associate (p => state%particles, pairs => state%pairs)
        write (unit, iostat=ios, iomsg=io_message) magic, precision, len(fingerprint), &
          fingerprint, p%count, p%moving, p%first, p%last, state%step, state%collisions, &
          state%splits, state%merges, state%ring_splits, state%merge_energy_lost, &
          size(series, 1), size(series, 2), state%time_step
        if (ios == 0) call write_fields(unit, p, ios, io_message)
        if (ios == 0) write (unit, iostat=ios, iomsg=io_message) pairs%bands, pairs%builds, &
          pairs%support_built, pairs%skin, pairs%pos_built
        do kind = 1, interaction_count
          if (ios /= 0) exit
          associate (b => pairs%block(kind))
            write (unit, iostat=ios, iomsg=io_message) b%count, b%i(1:b%count), &
              b%j(1:b%count), b%band_pair_start(1:pairs%bands + 1)
          end associate
        end do
        if (ios == 0) write (unit, iostat=ios, iomsg=io_message) series, size(profile, 1), &
          profile, health, wall_time
      end associate
    end if
    call finish(path, unit, ios, io_message, status, message)
  end subroutine write_checkpoint

  !> Restore `state` (built for the same case), the series and the profiles from a
  !> checkpoint taken at most `last_step` steps in. `rows` is how many series rows it
  !> held; `series` must have room for them. `profile` gets its profile_rows rows,
  !> `wall_time` the run's wall time up to the checkpoint (s).
  subroutine read_checkpoint(path, fingerprint, last_step, state, series, rows, profile, &
                             profile_rows, health, wall_time, status, message)
    character(len=*), intent(in) :: path, fingerprint
    integer, intent(in) :: last_step
    type(solver_state), intent(inout) :: state
    real(dp), intent(inout) :: series(:, :)
    integer, intent(out) :: rows
    real(dp), allocatable, intent(inout) :: profile(:, :)
    integer, intent(out) :: profile_rows
    type(health_record), intent(out) :: health
    real(dp), intent(out) :: wall_time
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    integer :: unit, ios, length, count, moving, columns, kind, m, bands
    integer :: first(max_phases), last(max_phases)
    character(len=len(magic)) :: header
    character(len=precision_length) :: precision
    character(len=:), allocatable :: stored
    character(len=message_length) :: io_message
    real(dp) :: time_step
    integer, allocatable :: i(:), j(:), band_pair_start(:)

    status = status_ok
    wall_time = 0.0_dp
    message = ''
    rows = 0
    profile_rows = 0
    open (newunit=unit, file=path, access='stream', form='unformatted', status='old', &
          action='read', iostat=ios, iomsg=io_message)
    if (ios /= 0) then
      call require_checkpoint(path, status, message)
      if (status == status_ok) then
        status = status_usage
        message = trim(path)//': the checkpoint cannot be read: '//trim(io_message)
      end if
      return
    end if
    read (unit, iostat=ios) header, precision, length
    if (ios /= 0 .or. header /= magic .or. length < 0 .or. length > 10000000) then
      call refuse('it is not a pyslick checkpoint of this version, or it is damaged')
      return
    end if
    if (precision /= precision_name) then
      call refuse('it was written by a build of '//trim(precision)//' precision, and this '// &
                  'build is of '//precision_name//' precision (meson option precision)')
      return
    end if
    allocate (character(len=length) :: stored)
    read (unit, iostat=ios) stored, count, moving, first, last, state%step, state%collisions, &
      state%splits, state%merges, state%ring_splits, state%merge_energy_lost, rows, columns, &
      time_step
    if (ios /= 0) then
      call refuse('it is damaged (too short)')
      return
    end if
    if (stored /= fingerprint) then
      call refuse('it belongs to another case or another build of the solver (the '// &
                  'effective cases differ beyond end_time and the variables that change no '// &
                  'result, or the solver_digest of summary.json does); remove it or start afresh')
      return
    end if
    ! A run that split or merged particles (the circular slick's rings, levels of
    ! resolution) holds other than its scene was built with: room for them, phase by phase.
    if (count /= state%particles%count .and. all(last - first >= -1) .and. &
        sum(last - first + 1) == count) call grow_to_stored()
    if (count /= state%particles%count .or. moving /= state%particles%moving .or. &
        time_step /= state%time_step .or. rows < 1 .or. columns /= size(series, 2)) then
      call refuse('its particles, time step or series do not fit this case')
      return
    end if
    if (state%step > last_step .or. rows > size(series, 1)) then
      ! The same case (the fingerprint matched) with an earlier end: nothing to continue.
      write (io_message, '(a,i0,a,es10.3,a)') 'it is at step ', state%step, ' (t = ', &
        state%step * time_step, ' s), after end_time; raise end_time to go on from it'
      call refuse(trim(io_message))
      return
    end if
    associate (p => state%particles, pairs => state%pairs)
      if (allocated(pairs%pos_built)) deallocate (pairs%pos_built)
      allocate (pairs%pos_built(count, dims))
      call read_fields(unit, p, ios, io_message)
      if (ios == 0) read (unit, iostat=ios, iomsg=io_message) bands, pairs%builds, &
        pairs%support_built, pairs%skin, pairs%pos_built
      if (ios == 0 .and. bands < 0) ios = -1
      do kind = 1, interaction_count
        if (ios /= 0) exit
        read (unit, iostat=ios, iomsg=io_message) m
        if (ios == 0 .and. m < 0) ios = -1
        if (ios /= 0) exit
        if (allocated(i)) deallocate (i, j, band_pair_start)
        allocate (i(m), j(m), band_pair_start(bands + 1))
        read (unit, iostat=ios, iomsg=io_message) i, j, band_pair_start
        if (ios == 0) call restore_pairs(kind, i, j, band_pair_start, pairs)
      end do
      if (ios == 0) read (unit, iostat=ios, iomsg=io_message) series(1:rows, :), profile_rows
      if (ios == 0 .and. profile_rows < 0) ios = -1
      if (ios == 0) then
        columns = size(profile, 2)
        deallocate (profile)
        allocate (profile(profile_rows, columns))
        read (unit, iostat=ios, iomsg=io_message) profile, health, wall_time
      end if
    end associate
    close (unit)
    if (ios /= 0) then
      call refuse('it is damaged (too short)')
      return
    end if

  contains

    !> Room for the particles the checkpoint holds, phase by phase, and the work space
    !> that goes with their count.
    subroutine grow_to_stored()
      integer :: phases
      logical :: halves
      phases = state%phases%count
      halves = allocated(state%particles%vel_half)
      call allocate_particles(state%particles, last(1:phases) - first(1:phases) + 1, &
                              moving_phase_count(state%phases))
      if (halves) call allocate_half_steps(state%particles)
      call fit_work_space(state)
    end subroutine grow_to_stored

    subroutine refuse(why)
      character(len=*), intent(in) :: why
      close (unit, iostat=ios)
      status = status_bad_value
      message = trim(path)//': cannot resume from this checkpoint: '//why
    end subroutine refuse

  end subroutine read_checkpoint

  !> status_usage, and a message that says how to make one, when `path` holds no
  !> checkpoint to resume from: checked before a resumed run creates its directory.
  subroutine require_checkpoint(path, status, message)
    character(len=*), intent(in) :: path
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    logical :: exists

    status = status_ok
    message = ''
    inquire (file=path, exist=exists)
    if (exists) return
    status = status_usage
    message = trim(path)//': no checkpoint to resume from (run with checkpoint_every > 0, '// &
              'or interrupt a run, to make one)'
  end subroutine require_checkpoint

end module slick_checkpoint
