!> How many OpenMP threads a run takes. A count the caller gives (pyslick.run's
!> `threads`) or OMP_NUM_THREADS stays as given. Without either, a run takes no more
!> threads than the processors that other work leaves idle at its start, nor more than
!> one per `particles_per_thread` particles: two threads fighting other runs for two
!> cores, or sharing a small case, run slower than one (docs/performance.md, "Threads on
!> a shared machine"). Results are the same for any count, so this changes only speed.
module slick_threads
  !$ use omp_lib, only: omp_get_max_threads, omp_get_num_procs, omp_set_num_threads
  use slick_kinds, only: i8
  implicit none
  private
  public :: request_threads, threads_for_run, automatic_thread_count, oversubscription

  !> A thread needs about a thousand particles of work to pay for its barriers
  !> (docs/benchmarks.md measures it).
  integer, parameter :: particles_per_thread = 1000

  integer :: requested = 0          !< threads the caller asked for; 0 = not asked
  integer :: environment_threads = 0  !< OMP_NUM_THREADS's count, read once; 0 = unset
  logical :: environment_read = .false.

contains

  !> The threads of the following runs; 0 lets each run choose (threads_for_run).
  subroutine request_threads(count)
    integer, intent(in) :: count
    requested = max(0, count)
  end subroutine request_threads

  !> Set the threads of a run of `particles` moving particles and say who chose them:
  !> 'caller', 'OMP_NUM_THREADS' or 'idle processors and size'; `idle`, the processors
  !> other work left idle at the start, and `warning`, when the threads given are more
  !> than those (oversubscription), else ''.
  subroutine threads_for_run(particles, threads, chosen_by, idle, warning)
    integer, intent(in) :: particles
    integer, intent(out) :: threads, idle
    character(len=*), intent(out) :: chosen_by, warning
    integer :: length, found
    threads = 1
    idle = 1
    warning = ''
    chosen_by = 'serial build'
    !$ if (.not. environment_read) then
    !$   call get_environment_variable('OMP_NUM_THREADS', length=length, status=found)
    !$   if (found == 0 .and. length > 0) environment_threads = omp_get_max_threads()
    !$   environment_read = .true.
    !$ end if
    !$ if (requested > 0) then
    !$   threads = requested
    !$   chosen_by = 'caller'
    !$ else if (environment_threads > 0) then
    !$   threads = environment_threads
    !$   chosen_by = 'OMP_NUM_THREADS'
    !$ end if
    !$ idle = max(1, omp_get_num_procs() - busy_processors())
    !$ if (chosen_by == 'serial build') then
    !$   threads = automatic_thread_count(omp_get_num_procs(), omp_get_num_procs() - idle, &
    !$                                    particles)
    !$   chosen_by = 'idle processors and size'
    !$ end if
    !$ warning = oversubscription(threads, idle)
    !$ call omp_set_num_threads(threads)
  end subroutine threads_for_run

  !> What a run given `threads` threads with `idle` processors idle at its start is told
  !> ('' when they fit): threads past the idle processors wait at every barrier for a
  !> core other work holds, and the run goes slower than on the idle ones alone.
  pure function oversubscription(threads, idle) result(warning)
    integer, intent(in) :: threads, idle
    character(len=:), allocatable :: warning
    character(len=64) :: counts
    warning = ''
    if (threads <= idle) return
    write (counts, '(i0,a,i0)') threads, ' threads on ', idle
    warning = trim(counts)//' processor(s) idle at the start: the threads past them wait '// &
              'at every barrier for a core, and the run may go slower than on the idle '// &
              'ones alone (give threads or OMP_NUM_THREADS <= the idle processors)'
  end function oversubscription

  !> Threads for `particles` particles on `processors` processors of which `busy` run
  !> other work: at least one, at most the idle processors and one per
  !> particles_per_thread particles.
  pure integer function automatic_thread_count(processors, busy, particles)
    integer, intent(in) :: processors, busy, particles
    automatic_thread_count = max(1, min(processors - busy, particles / particles_per_thread))
  end function automatic_thread_count

  !> Processors other work keeps busy: the fewest threads of other work found runnable
  !> in five looks 2 ms apart, so that a process passing by is not taken for a run.
  integer function busy_processors()
    integer, parameter :: looks = 5
    integer(i8) :: start, now, rate
    integer :: look
    busy_processors = huge(1)
    do look = 1, looks
      busy_processors = min(busy_processors, other_runnable())
      if (look == looks) exit
      call system_clock(start, rate)
      do
        call system_clock(now)
        if (now - start >= rate / 500) exit
      end do
    end do
  end function busy_processors

  !> Threads of other work runnable now: the kernel's count of runnable threads (the
  !> fourth field of /proc/loadavg, "runnable/total", this one included) less this one.
  !> The load averages would remember runs that have just ended. 0 where it is unknown.
  integer function other_runnable()
    integer :: unit, status, slash, start, runnable
    character(len=128) :: line
    other_runnable = 0
    open (newunit=unit, file='/proc/loadavg', action='read', status='old', iostat=status)
    if (status /= 0) return
    read (unit, '(a)', iostat=status) line
    close (unit)
    if (status /= 0) return
    ! "0.52 0.58 0.59 3/117 15451": the digits before the only slash (a list-directed
    ! read would stop at the slash).
    slash = index(line, '/')
    if (slash < 2) return
    start = index(line(:slash - 1), ' ', back=.true.) + 1
    read (line(start:slash - 1), *, iostat=status) runnable
    if (status == 0) other_runnable = max(0, runnable - 1)
  end function other_runnable

end module slick_threads
