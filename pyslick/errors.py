"""Exceptions, one per kind of failure, each carrying the solver's exit status."""

from __future__ import annotations


def _status_table() -> dict[str, tuple[int, str]]:
    """name -> (exit status, meaning), from the solver's one table (fortran/base/slick_status.f90)."""
    from . import _slick

    api = _slick.slick_api
    table = {}
    for k in range(1, int(api.status_table_size()) + 1):
        code, name, meaning = api.status_entry(k)
        table[name.decode().strip()] = (int(code), meaning.decode().strip())
    return table


#: Every exit status of slick_sph by name: (code, meaning).
STATUSES = _status_table()
STATUS_OK = STATUSES["ok"][0]
STATUS_USAGE = STATUSES["usage"][0]
STATUS_MISSING_FILE = STATUSES["missing_file"][0]
STATUS_BAD_SYNTAX = STATUSES["bad_syntax"][0]
STATUS_BAD_VALUE = STATUSES["bad_value"][0]
STATUS_OUTPUT_FAILED = STATUSES["output_failed"][0]
STATUS_UNSTABLE = STATUSES["unstable"][0]
STATUS_NO_BRACKET = STATUSES["no_bracket"][0]
STATUS_INTERRUPTED = STATUSES["interrupted"][0]
STATUS_UNFINISHED_RUN = STATUSES["unfinished_run"][0]


class PyslickError(Exception):
    """Base of every pyslick error; ``status`` is the matching executable exit status."""

    status = 1

    def __init__(self, message: str, status: int | None = None) -> None:
        super().__init__(message)
        if status is not None:
            self.status = status


class CaseError(PyslickError, ValueError):
    """The case file is missing, malformed, or holds a value outside what is allowed."""

    status = STATUS_BAD_VALUE


class OutputError(PyslickError, OSError):
    """The run directory or one of its files could not be written or read."""

    status = STATUS_OUTPUT_FAILED


class SimulationError(PyslickError, RuntimeError):
    """A health check of the solver failed: the run went unstable. The message names the
    step, the time, the particle, the check and a remedy."""

    status = STATUS_UNSTABLE


class RunInterrupted(PyslickError, KeyboardInterrupt):
    """Ctrl-C or SIGTERM stopped the run. Its results so far are in its run directory
    (summary status "interrupted") with a checkpoint; ``run(..., resume=True)`` goes on."""

    status = STATUS_INTERRUPTED


class NoCheckpointError(PyslickError, FileNotFoundError):
    """``run(..., resume=True)`` found no checkpoint in the run directory to go on from
    (a run writes one every ``checkpoint_every`` steps, and when it is interrupted)."""

    status = STATUS_USAGE


class UnfinishedRunError(PyslickError, FileExistsError):
    """A fresh run would replace an unfinished one in its run directory (an interrupted
    run, or one a health check stopped): ``run(..., resume=True)`` goes on from it,
    ``overwrite=True`` replaces it."""

    status = STATUS_UNFINISHED_RUN


def error_for_status(status: int, message: str) -> PyslickError:
    """The exception that reports a non-zero solver status."""
    if status in (STATUS_MISSING_FILE, STATUS_BAD_SYNTAX, STATUS_BAD_VALUE):
        return CaseError(message, status)
    if status == STATUS_OUTPUT_FAILED:
        return OutputError(message, status)
    if status == STATUS_UNSTABLE:
        return SimulationError(message, status)
    if status == STATUS_INTERRUPTED:
        return RunInterrupted(message, status)
    if status == STATUS_UNFINISHED_RUN:
        return UnfinishedRunError(message, status)
    return PyslickError(message, status)
