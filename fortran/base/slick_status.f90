!> Status codes that travel up from any solver routine; the program turns them into its
!> exit status, the Python layer into exceptions. The table below is the one list of
!> them: Python reads it through slick_api (status_entry), the README shows it.
module slick_status
  implicit none
  private
  public :: status_ok, status_usage, status_missing_file, status_bad_syntax
  public :: status_bad_value, status_output_failed, status_unstable, status_no_bracket
  public :: status_interrupted, status_unfinished_run, status_count, status_codes
  public :: status_names, status_meanings

  integer, parameter :: status_ok = 0
  !> The command line was wrong (no case file given, an unknown option, --resume where
  !> there is no checkpoint).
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
  !> Calibration (Python): no restitution coefficient in [0, 1] reaches the target.
  integer, parameter :: status_no_bracket = 8
  !> Ctrl-C or SIGTERM stopped the run; what it had is written, marked as interrupted.
  integer, parameter :: status_interrupted = 9
  !> A fresh run would overwrite an unfinished one (a checkpoint, or a run that stopped).
  integer, parameter :: status_unfinished_run = 10

  integer, parameter :: status_count = 10
  integer, parameter :: status_codes(status_count) = [status_ok, status_usage, &
    status_missing_file, status_bad_syntax, status_bad_value, status_output_failed, &
    status_unstable, status_no_bracket, status_interrupted, status_unfinished_run]
  !> Names as Python's exceptions and the README use them.
  character(len=*), parameter :: status_names(status_count) = [character(len=16) :: &
    'ok', 'usage', 'missing_file', 'bad_syntax', 'bad_value', 'output_failed', 'unstable', &
    'no_bracket', 'interrupted', 'unfinished_run']
  character(len=*), parameter :: status_meanings(status_count) = [character(len=96) :: &
    'finished', &
    'usage: no case file, an unknown option, or --resume with no checkpoint to resume from', &
    'the case file does not exist or cannot be read', &
    'unknown group or variable, malformed namelist, value of the wrong type', &
    'a value outside what is allowed (the message says what is)', &
    'the run directory or a file in it cannot be written (or, in Python, read)', &
    'a health check failed: the run went unstable (the message names the check and a remedy)', &
    'calibrate: no CR in [0, 1] reaches the target (the message gives the reachable range)', &
    'interrupted by Ctrl-C or SIGTERM; results so far written, --resume goes on', &
    'the run directory holds an unfinished run: --resume goes on, --overwrite starts afresh']
end module slick_status
