"""A study of docs/validation.md: a set of runs of one shipped case, each with some case
variables changed and run to its own end time in t_f, in ``<output_root>/validation/<run>/``
(a finished run of the same effective case is reused); its analysis and its section of
the document are its module's (floating: the floating slick; circular: the circular
slick; spills: every oil and spill); pyslick.studies runs them and writes the document."""

from __future__ import annotations

import os
from collections.abc import Callable
from concurrent.futures import as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import fay
from ..case import Case
from ..result import Result, load_result


@dataclass(frozen=True)
class Run:
    """One run of a study: its name and the case variables it changes."""

    name: str
    overrides: dict[str, Any] = field(default_factory=dict)
    end_factor: float = 8.0         #: end time in t_f of its own oil and column
    long: bool = False              #: hours: run only when asked (validate --long)


#: A run's end time is its end_factor t_f rounded to this many decimals of a second, so
#: a run may end up to half of 10^-END_TIME_DECIMALS s short of end_factor t_f.
END_TIME_DECIMALS = 4


def case_of(run: Run, output_root: Path, source: Path) -> Case:
    """The case of one run: `source` (a shipped case) with the run's changes, to its end
    time in t_f of its own oil and column."""
    base = Case.load(source)
    overrides = dict(run.overrides)
    height = overrides.get("column_height", base.get("column_height", 1.0))
    oil = overrides.get("oil_density", base.get("oil_density", 850.0))
    overrides["end_time"] = round(run.end_factor * fay.phase_end_time(height, oil, base.get("water_density", 1000.0)), END_TIME_DECIMALS)
    # Checkpoints, so that an interrupted validation goes on where its runs stopped.
    return base.replace(run_name=run.name, output_root=str(output_root / "validation"),
                        progress=False, checkpoint_every=5000, **overrides)


@dataclass(frozen=True)
class Study:
    """One section of docs/validation.md: its name (``validate --study NAME``), what it
    validates, how its runs are run or reused (output_root, workers, long -> run name ->
    result; the runs of hours only if long) and its section from their results (results,
    the document's directory for its figures -> lines)."""

    name: str
    about: str
    run: Callable[[Path, int, bool], dict[str, Result]]
    document: Callable[[dict[str, Result], Path], list[str]]


def run_all(runs: list[Run], source: Path, output_root: Path, workers: int = 2,
            long: bool = False) -> dict[str, Result]:
    """Run (or reuse) `runs` of the shipped case `source` into ``<output_root>/validation/``,
    `workers` at a time, the long ones only if `long`; name -> Result of every run that
    has a result. A run the solver's checks stopped keeps its series to the stop, marked
    with why (its status), and is reported as such."""
    from ..batch import is_finished, local_pool, run_one
    from ..errors import SimulationError

    every = {run.name: run for run in runs}
    cases = {name: case_of(run, output_root, source) for name, run in every.items()}
    directory = output_root / "validation"

    def ended(name: str) -> bool:
        stored = directory / name
        return is_finished(cases[name], stored) or (
            (stored / "summary.json").is_file() and not (stored / "checkpoint.bin").is_file()
            and load_result(stored).status in ("unstable", "failed"))

    todo = [name for name in cases if not ended(name) and (long or not every[name].long)]
    if todo:
        workers = max(1, min(workers, len(todo)))
        # The cores shared among the runs at once; the results do not depend on it.
        threads = max(1, (os.cpu_count() or 1) // workers)
        with local_pool(workers, len(todo)) as pool:
            futures = {pool.submit(run_one, dict(cases[name].groups), name, str(source),
                                   threads): name
                       for name in todo}
            for future in as_completed(futures):
                try:
                    future.result()
                    print(f"validation: {futures[future]} finished", flush=True)
                except SimulationError as error:
                    print(f"validation: {futures[future]} stopped: {error}", flush=True)
    return {name: load_result(directory / name) for name in cases
            if not every[name].long or ended(name)}

