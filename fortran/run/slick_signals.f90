!> Interruption of a run by Ctrl-C (SIGINT) or SIGTERM. While a run holds the signals, they
!> do not kill the process: the time loop asks between steps whether one came, and then
!> writes the results it has, marked as interrupted (slick_signals.c does the C side).
module slick_signals
  use, intrinsic :: iso_c_binding, only: c_int
  implicit none
  private
  public :: catch_signals, release_signals, signal_requested, signal_name

  interface
    subroutine catch_signals() bind(c, name='slick_catch_signals')
    end subroutine catch_signals
    subroutine release_signals() bind(c, name='slick_release_signals')
    end subroutine release_signals
    integer(c_int) function c_signal_requested() bind(c, name='slick_signal_requested')
      import :: c_int
    end function c_signal_requested
  end interface

contains

  !> The signal received since catch_signals, or 0.
  integer function signal_requested()
    signal_requested = int(c_signal_requested())
  end function signal_requested

  pure function signal_name(signal_number) result(name)
    integer, intent(in) :: signal_number
    character(len=:), allocatable :: name
    select case (signal_number)
    case (2)
      name = 'SIGINT (Ctrl-C)'
    case (15)
      name = 'SIGTERM'
    case default
      name = 'a signal'
    end select
  end function signal_name

end module slick_signals
