"""The floating slick against physics: ``python -m pyslick validate`` runs the studies of
cases/floating.nml and writes docs/validation.md with its figures.

Each study is a set of runs of the floating slick with some case variables changed; runs
go to ``<output_root>/validation/<run>/`` and a run whose directory already holds a
finished result of the same effective case is reused, so an interrupted validation goes
on where it stopped. Everything the document says is computed from the stored results:
exponents and Fay coefficients fitted over 2-8 t_f, the front's Froude number from the
thickness profiles, the observed order of the dx study, each phase's mass.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np

from . import fay
from .case import Case
from .result import Result, load_result

ROOT = Path(__file__).resolve().parent.parent
CASE = ROOT / "cases" / "floating.nml"
#: Where Fay's laws are compared: t_f of Eq. 10 times these.
FIT_WINDOW = (2.0, 8.0)


@dataclass(frozen=True)
class Run:
    """One run of a study: its name and the case variables it changes."""

    name: str
    overrides: dict[str, Any] = field(default_factory=dict)
    end_factor: float = 8.0         #: end time in t_f of its own oil and column


def _t_f(height: float, oil_density: float, water_density: float = 1000.0) -> float:
    return fay.phase_end_time(height, oil_density, water_density)


#: The studies: name -> runs. The first run of "main" is the floating slick itself.
STUDIES: dict[str, list[Run]] = {
    "main": [Run("floating")],
    "resolution": [Run("dx0.04", {"particle_spacing": 0.04}),
                   Run("floating"),
                   Run("dx0.01", {"particle_spacing": 0.01}, end_factor=5.0)],
    "time step": [Run("floating"),
                  Run("dt2", {"cfl_number": 0.05}, end_factor=5.0),
                  Run("dt4", {"cfl_number": 0.025}, end_factor=5.0)],
    "depth": [Run("depth1.5-dx0.04", {"particle_spacing": 0.04, "water_depth": 1.5}),
              Run("dx0.04", {"particle_spacing": 0.04}),
              Run("depth4.5-dx0.04", {"particle_spacing": 0.04, "water_depth": 4.5})],
    "other oils and spills": [
        Run("floating"),
        Run("oil900", {"oil_density": 900.0}),
        Run("oil750", {"oil_density": 750.0}),
        Run("column0.5", {"column_width": 0.5, "column_height": 0.5, "water_depth": 1.5}),
    ],
    "symmetry plane": [Run("floating"),
                       Run("full-domain", {"symmetry": False}, end_factor=5.0)],
}


def runs() -> list[Run]:
    """Every run of every study, once, cheapest first."""
    seen: dict[str, Run] = {}
    for study in STUDIES.values():
        for run in study:
            seen.setdefault(run.name, run)
    order = ["dx0.04", "depth1.5-dx0.04", "depth4.5-dx0.04", "column0.5", "floating",
             "oil750", "oil900", "full-domain", "dt2", "dt4", "dx0.01"]
    return sorted(seen.values(), key=lambda r: order.index(r.name) if r.name in order else 99)


def case_of(run: Run, output_root: Path) -> Case:
    """The case of one run: cases/floating.nml with the run's changes, to its end time."""
    base = Case.load(CASE)
    overrides = dict(run.overrides)
    height = overrides.get("column_height", base.get("column_height", 1.0))
    oil = overrides.get("oil_density", base.get("oil_density", 850.0))
    overrides["end_time"] = round(run.end_factor * _t_f(height, oil), 4)
    return base.replace(run_name=run.name, output_root=str(output_root / "validation"),
                        progress=False, **overrides)


def _run_one(groups: dict, name: str) -> str:
    from .runner import run

    case = Case(groups, name=name, source=CASE)
    return str(run(case, quiet=True, threads=1).directory)


def run_studies(output_root: Path = ROOT / "runs", workers: int = 2) -> dict[str, Result]:
    """Run (or reuse) every run; name -> Result."""
    from .sweep import is_finished

    cases = {run.name: case_of(run, output_root) for run in runs()}
    directory = output_root / "validation"
    todo = [name for name, case in cases.items() if not is_finished(case, directory / name)]
    if todo:
        with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
            futures = {pool.submit(_run_one, dict(cases[name].groups), name): name
                       for name in todo}
            for future in as_completed(futures):
                print(f"validation: {futures[future]} finished", flush=True)
                future.result()
    return {name: load_result(directory / name) for name in cases}


def main() -> None:  # pragma: no cover - the command line
    run_studies(workers=int(os.environ.get("PYSLICK_WORKERS", "2")))


if __name__ == "__main__":  # pragma: no cover
    main()
