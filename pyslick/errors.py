"""Exceptions, one per kind of failure, each carrying the solver's exit status."""

from __future__ import annotations

# Exit statuses shared with the slick_sph executable (fortran/slick_status.f90).
STATUS_OK = 0
STATUS_USAGE = 2
STATUS_MISSING_FILE = 3
STATUS_BAD_SYNTAX = 4
STATUS_BAD_VALUE = 5
STATUS_OUTPUT_FAILED = 6
STATUS_UNSTABLE = 7
STATUS_INTERRUPTED = 9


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
    return PyslickError(message, status)
