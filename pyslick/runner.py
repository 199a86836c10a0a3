"""pyslick.run: one case through the Fortran solver, in this process."""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
import time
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
    shown = not quiet and case.get("progress", True)
    with tempfile.TemporaryDirectory(prefix="pyslick-") as scratch:
        # The solver checks the run name; the scratch file only needs a name of its own.
        path = case.write(Path(scratch) / f"{case.name.replace('/', '_')}.nml")
        with solver_lock, ProgressDisplay(case.label, shown) as display:
            # 0: the run chooses (OMP_NUM_THREADS if set, else the idle processors and
            # its size).
            api.set_threads(threads or 0)
            # The solver runs without the GIL (f2py threadsafe): other threads go on,
            # the display among them. It writes the run's header; the display its steps.
            status, message, directory = api.run(_c_text(path), _c_text(case.label),
                                                 QUIET if not shown else CALLER_DRAWS,
                                                 int(resume), int(overwrite))
            display.ended(completed=status == 0)
    if status != 0:
        if resume and status == STATUS_USAGE:
            # A run's only usage fault is a resume with nothing to resume from.
            raise NoCheckpointError(_text(message), int(status)) from None
        error = error_for_status(int(status), _text(message))
        raise (case.blame(error) if isinstance(error, CaseError) else error) from None
    # The files are the one way results come back: the same as the executable's.
    return load_result(_text(directory))


#: slick_api's `run`: no lines at all, or the header's without the progress lines.
QUIET, CALLER_DRAWS = 1, 2
#: Where standard output is not a terminal: a line at each tenth of the run, and one at
#: least every so many seconds.
LINE_EVERY_S = 20.0


def step_words(step: int, total: int, pace: float | None = None) -> str:
    """How far a run is, as the progress lines say it: ``40 % (step 1600 of 4000, 3.19e+03
    steps/s, about 1 s left)``, the pace (steps/s) and time left where a pace is known."""
    words = f"{100 * step / total:.0f} % (step {step} of {total}"
    if pace:
        words += f", {pace:.3g} steps/s, about {(total - step) / pace:.0f} s left"
    return words + ")"


class ProgressDisplay:
    """The progress of the run in progress in this process, drawn from another thread
    while it runs: a tqdm bar on a terminal or in a notebook (percentage, steps per second,
    time left); elsewhere (a file, a pipe) a line at each tenth of the run and at least
    every LINE_EVERY_S seconds, with the same figures."""

    def __init__(self, label: str, shown: bool, poll_s: float = 0.1) -> None:
        self.label, self.shown, self.poll_s = label, shown, poll_s
        self._ticks = contextlib.ExitStack()
        self._bar = None
        self._drawn = sys.stdout.isatty() or "ipykernel" in sys.modules
        self._tenth, self._last_line = 1, time.monotonic()
        self._paced: tuple[int, float] | None = None

    def __enter__(self) -> "ProgressDisplay":
        if self.shown:
            from .ticker import ticking

            self._ticks.enter_context(ticking(self.poll_s, self._draw))
        return self

    def ended(self, completed: bool) -> None:
        """The run returned: stop drawing; a completed run's bar shows its last step."""
        self._ticks.close()
        if self._bar is not None:
            if completed:
                self._bar.update(self._bar.total - self._bar.n)
            self._bar.close()
            self._bar = None

    def __exit__(self, *exc: object) -> None:
        self.ended(completed=False)

    def _draw(self) -> None:
        reached = progress()
        if reached is None:
            return
        step, total = reached
        if self._drawn:
            if self._bar is None:
                from tqdm.auto import tqdm

                # (a terminal that reports no width, as a bare pseudo-terminal does, gets
                # no bar from tqdm: give it the usual 80 by 24)
                sized = sys.stdout.isatty() and os.get_terminal_size().columns > 0
                # (the file's name: a bar's width is the terminal's)
                self._bar = tqdm(total=total, initial=step,
                                 desc=f"pyslick: {Path(self.label).name}", unit="step",
                                 file=sys.stdout,
                                 **({"dynamic_ncols": True} if sized
                                    else {"ncols": 80, "nrows": 24}))
            self._bar.update(step - self._bar.n)
            return
        now = time.monotonic()
        if self._paced is None:
            self._paced = (step, now)
        if 10 * step >= self._tenth * total or now - self._last_line >= LINE_EVERY_S:
            first, since = self._paced
            pace = (step - first) / (now - since) if step > first else None
            print(f"pyslick: {self.label}: {step_words(step, total, pace)}", flush=True)
            while 10 * step >= self._tenth * total:
                self._tenth += 1
            self._last_line = now


def progress() -> tuple[int, int] | None:
    """(step reached, steps in all) of the run in progress in this process, read while it
    runs (from another thread); None when none runs."""
    step, total = _api().progress()
    return (int(step), int(total)) if total > 0 else None
