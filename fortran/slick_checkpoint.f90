!> Checkpoints: the whole state of a run at the end of a step, from which the run
!> continues exactly as if it had never stopped.
!>
!> "Exactly" needs more than the particles: the neighbour list as last built (its pairs in
!> their order, and the positions it was built from, which decide the next rebuild) and
!> the diameter series so far are stored too. A resumed run then adds the same numbers in
!> the same order and writes the same series.csv and particles.csv to the last bit.
!>
!> The file (checkpoint.bin in the run directory) is unformatted stream, written under a
!> temporary name and renamed, so a crash while writing leaves the previous checkpoint.
!> It holds the effective case it belongs to; a checkpoint of another case is refused.
module slick_checkpoint
  use slick_kinds, only: dp, message_length
  use slick_status, only: status_ok, status_bad_value, status_missing_file
  use slick_integrator, only: solver_state
  use slick_neighbours, only: restore_pairs
  use slick_health, only: health_record
  use slick_output, only: open_partial, finish
  implicit none
  private
  public :: write_checkpoint, read_checkpoint, case_fingerprint, checkpoint_file

  character(len=*), parameter :: checkpoint_file = 'checkpoint.bin'
  character(len=*), parameter :: magic = 'pyslick checkpoint v1'
  ! Variables a resumed run may change: how long it runs and what it prints.
  character(len=*), parameter :: free_variables(4) = &
    [character(len=16) :: 'END_TIME', 'PROGRESS', 'CHECKPOINT_EVERY', '!']

contains

  !> The effective case text without the variables a resumed run may change.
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
      keep = .true.
      do k = 1, size(free_variables)
        if (index(line, trim(free_variables(k))) == 1) keep = .false.
      end do
      if (keep) fingerprint = fingerprint//trim(line)//new_line('a')
      start = finish + 1
    end do
  end function case_fingerprint

  !> Write the state after state%step steps, with the series rows 1..rows.
  subroutine write_checkpoint(path, fingerprint, state, time, diameter, left, right, health, &
                              status, message)
    character(len=*), intent(in) :: path, fingerprint
    type(solver_state), intent(in) :: state
    real(dp), intent(in) :: time(:), diameter(:), left(:), right(:)
    type(health_record), intent(in) :: health
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    integer :: unit, ios, m
    character(len=message_length) :: io_message

    call open_partial(path, unit, ios, io_message, binary=.true.)
    if (ios == 0) then
      m = state%pairs%count
      associate (p => state%particles, pairs => state%pairs)
        write (unit, iostat=ios, iomsg=io_message) magic, len(fingerprint), fingerprint, &
          p%count, p%mobile, state%step, state%collisions, size(time), state%time_step, &
          p%x, p%y, p%vx, p%vy, p%density, p%mass, p%smoothing_length, p%pressure, &
          p%sound_speed, m, pairs%moving, pairs%builds, pairs%support_built, pairs%skin, &
          pairs%i(1:m), pairs%j(1:m), pairs%x_built, pairs%y_built, time, diameter, left, &
          right, health
      end associate
    end if
    call finish(path, unit, ios, io_message, status, message)
  end subroutine write_checkpoint

  !> Restore `state` (built for the same case) and the series from a checkpoint taken
  !> at most `last_step` steps in. `rows` is how many series rows it held; the arrays
  !> must have room for them.
  subroutine read_checkpoint(path, fingerprint, last_step, state, time, diameter, left, &
                             right, rows, health, status, message)
    character(len=*), intent(in) :: path, fingerprint
    integer, intent(in) :: last_step
    type(solver_state), intent(inout) :: state
    real(dp), intent(inout) :: time(:), diameter(:), left(:), right(:)
    integer, intent(out) :: rows
    type(health_record), intent(out) :: health
    integer, intent(out) :: status
    character(len=*), intent(out) :: message
    integer :: unit, ios, length, count, mobile, m, moving, builds
    character(len=len(magic)) :: header
    character(len=:), allocatable :: stored
    character(len=message_length) :: io_message
    real(dp) :: time_step, support_built, skin
    integer, allocatable :: i(:), j(:)
    real(dp), allocatable :: x_built(:), y_built(:)

    status = status_ok
    message = ''
    rows = 0
    open (newunit=unit, file=path, access='stream', form='unformatted', status='old', &
          action='read', iostat=ios, iomsg=io_message)
    if (ios /= 0) then
      status = status_missing_file
      message = trim(path)//': no checkpoint to resume from (run with checkpoint_every > 0, '// &
                'or interrupt a run, to make one)'
      return
    end if
    read (unit, iostat=ios) header, length
    if (ios /= 0 .or. header /= magic .or. length < 0 .or. length > 10000000) then
      call refuse('it is not a pyslick checkpoint, or it is damaged')
      return
    end if
    allocate (character(len=length) :: stored)
    read (unit, iostat=ios) stored, count, mobile, state%step, state%collisions, rows, time_step
    if (ios /= 0) then
      call refuse('it is damaged (too short)')
      return
    end if
    if (stored /= fingerprint) then
      call refuse('it belongs to another case (the effective cases differ beyond '// &
                  'end_time, progress and checkpoint_every); remove it or start afresh')
      return
    end if
    if (count /= state%particles%count .or. mobile /= state%particles%mobile .or. &
        time_step /= state%time_step .or. rows < 1) then
      call refuse('its particles, time step or series do not fit this case')
      return
    end if
    if (state%step > last_step .or. rows > size(time)) then
      ! The same case (the fingerprint matched) with an earlier end: nothing to continue.
      write (io_message, '(a,i0,a,es10.3,a)') 'it is at step ', state%step, ' (t = ', &
        state%step * time_step, ' s), after end_time; raise end_time to go on from it'
      call refuse(trim(io_message))
      return
    end if
    associate (p => state%particles)
      read (unit, iostat=ios, iomsg=io_message) p%x, p%y, p%vx, p%vy, p%density, p%mass, &
        p%smoothing_length, p%pressure, p%sound_speed, m, moving, builds, support_built, skin
      if (ios == 0 .and. (m < 0 .or. moving < 0 .or. moving > m)) ios = -1
      if (ios == 0) then
        allocate (i(m), j(m), x_built(count), y_built(count))
        read (unit, iostat=ios, iomsg=io_message) i, j, x_built, y_built, time(1:rows), &
          diameter(1:rows), left(1:rows), right(1:rows), health
      end if
    end associate
    close (unit)
    if (ios /= 0) then
      call refuse('it is damaged (too short)')
      return
    end if
    call restore_pairs(i, j, moving, x_built, y_built, support_built, skin, builds, state%pairs)

  contains

    subroutine refuse(why)
      character(len=*), intent(in) :: why
      close (unit, iostat=ios)
      status = status_bad_value
      message = trim(path)//': cannot resume from this checkpoint: '//why
    end subroutine refuse

  end subroutine read_checkpoint

end module slick_checkpoint
