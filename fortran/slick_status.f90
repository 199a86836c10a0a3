!> Status codes that travel up from any solver routine; the program turns them into its
!> exit status, the Python layer into exceptions. Documented in README.md.
module slick_status
  implicit none
  private
  public :: status_ok, status_usage, status_missing_file, status_bad_syntax
  public :: status_bad_value, status_output_failed, status_unstable, status_interrupted

  integer, parameter :: status_ok = 0
  !> The command line was wrong (no case file given).
  integer, parameter :: status_usage = 2
  !> The case file does not exist or cannot be read.
  integer, parameter :: status_missing_file = 3
  !> Unknown group or variable, malformed namelist, or a value of the wrong type.
  integer, parameter :: status_bad_syntax = 4
  !> A value of the right type outside what is allowed.
  integer, parameter :: status_bad_value = 5
  !> An output directory or file could not be written.
  integer, parameter :: status_output_failed = 6
  !> A health check of the state failed (slick_health): the run went unstable.
  integer, parameter :: status_unstable = 7
  !> Ctrl-C or SIGTERM stopped the run; what it had is written, marked as interrupted.
  integer, parameter :: status_interrupted = 9
end module slick_status
