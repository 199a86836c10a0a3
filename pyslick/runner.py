"""pyslick.run: one case through the Fortran solver, in this process."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

from .case import Case, _api, _c_text, _text, solver_lock
from .errors import STATUS_USAGE, CaseError, NoCheckpointError, error_for_status
from .result import Result, load_result


def run(case: Case | str | os.PathLike[str], *, quiet: bool = False, threads: int | None = None,
        resume: bool = False, overwrite: bool = False, **overrides: Any) -> Result:
    """Run a case and return its Result.

    `case` is a namelist file or a Case; keyword overrides set case variables by name
    (``cr=0.9`` or ``restitution=0.9``, ``time_step=1e-4``, ``output_root="runs"``...),
    and give the run its own directory name. The solver writes the run directory exactly
    as ``slick_sph`` does; progress lines go to standard output unless `quiet`.
    With `resume`, the run goes on from the checkpoint in its run directory (written
    every ``checkpoint_every`` steps, and when a run is interrupted) and gives the same
    numbers as a run that never stopped; ``end_time`` may be raised to run longer.
    A fresh run does not replace an unfinished run in its directory (interrupted, or
    stopped by a health check: UnfinishedRunError) unless `overwrite`; a completed one
    it replaces.
    Raises CaseError for bad input (or a checkpoint of another case), SimulationError
    when a health check fails, RunInterrupted on Ctrl-C or SIGTERM (after writing the
    results so far), OutputError when the run directory cannot be written,
    NoCheckpointError when `resume` finds no checkpoint. `threads` sets
    the OpenMP threads of this run; without it, OMP_NUM_THREADS if set, else the
    processors idle at the start, at most one per 1,000 moving particles (the summary's
    ``threads`` and ``threads_chosen_by`` say what the run took). Calls from several
    Python threads run one after another (the solver's state is per process); use
    processes (``pyslick.sweep``) for runs side by side.
    """
    if not isinstance(case, Case):
        case = Case.load(case)
    if overrides:
        case = case.replace(**overrides)
    api = _api()
    if resume and overwrite:
        raise CaseError(f"{case.label}: resume=True goes on from a run, overwrite=True "
                        "replaces it: give one")
    if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int)
                                or threads < 1):
        raise CaseError(f"{case.label}: threads={threads!r}: give a whole number >= 1")
    with tempfile.TemporaryDirectory(prefix="pyslick-") as scratch:
        # The solver checks the run name; the scratch file only needs a name of its own.
        path = case.write(Path(scratch) / f"{case.name.replace('/', '_')}.nml")
        with solver_lock:
            # 0: the run chooses (OMP_NUM_THREADS if set, else the idle processors and
            # its size).
            api.set_threads(threads or 0)
            # The solver runs without the GIL (f2py threadsafe): other threads go on.
            status, message, directory = api.run(_c_text(path), _c_text(case.label),
                                                 int(quiet), int(resume), int(overwrite))
    if status != 0:
        if resume and status == STATUS_USAGE:
            # A run's only usage fault is a resume with nothing to resume from.
            raise NoCheckpointError(_text(message), int(status)) from None
        error = error_for_status(int(status), _text(message))
        raise (case.blame(error) if isinstance(error, CaseError) else error) from None
    # The files are the one way results come back: the same as the executable's.
    return load_result(_text(directory))


def progress() -> tuple[int, int] | None:
    """(step reached, steps in all) of the run in progress in this process, read while it
    runs (from another thread); None when none runs."""
    step, total = _api().progress()
    return (int(step), int(total)) if total > 0 else None
