!> How far the run in progress is: the step it has reached of the steps it will take,
!> published at every step so that another thread of the caller (Python's progress bar,
!> the command line's stage lines) can read it while the solver runs; and whether the
!> progress lines go to a terminal, where one line is redrawn in place.
module slick_progress
  use, intrinsic :: iso_c_binding, only: c_int
  implicit none
  private
  public :: publish_progress, read_progress, output_is_terminal

  ! Written by the solver's thread, read by another: volatile, so that neither keeps a
  ! copy in a register. A torn read of two integers only shows a step late.
  integer, volatile, save :: current_step = 0, current_total = 0

  interface
    integer(c_int) function c_isatty(descriptor) bind(c, name='isatty')
      import :: c_int
      integer(c_int), value :: descriptor
    end function c_isatty
  end interface

contains

  !> The run has taken `step` of its `total` steps (0 of 0: no run in progress).
  subroutine publish_progress(step, total)
    integer, intent(in) :: step, total
    current_total = total
    current_step = step
  end subroutine publish_progress

  !> The step the run in progress has reached, and its steps in all.
  subroutine read_progress(step, total)
    integer, intent(out) :: step, total
    step = current_step
    total = current_total
  end subroutine read_progress

  !> True when standard output (descriptor 1) is a terminal.
  logical function output_is_terminal()
    output_is_terminal = c_isatty(1_c_int) == 1
  end function output_is_terminal
end module slick_progress
