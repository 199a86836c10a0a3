"""CR calibration: the restitution coefficient for which the SPH diameter at the end of
the phase matches Fay's (or a given target), found with a bracketing root finder."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from scipy.optimize import brentq

from .batch import finished_result
from .case import Case
from .errors import STATUS_NO_BRACKET, PyslickError
from .result import Result
from .sweep import variant


class CalibrationError(PyslickError, ValueError):
    """No CR in [0, 1] reaches the target."""

    status = STATUS_NO_BRACKET


@dataclass
class Calibration:
    restitution: float             #: the calibrated CR
    diameter: float                #: m, D_SPH(t_f) at that CR
    target: float                  #: m
    tolerance: float               #: relative
    runs: dict[float, float] = field(default_factory=dict)  #: CR -> D_SPH(t_f), m, every run
    directory: Path | None = None

    @property
    def relative_error(self) -> float:
        return abs(self.diameter - self.target) / self.target


class _Converged(Exception):
    def __init__(self, restitution: float) -> None:
        self.restitution = restitution


def calibrate(case: Case | str | os.PathLike[str], *, target: float | None = None,
              tolerance: float = 0.005, output_root: str | os.PathLike[str] = "runs",
              name: str | None = None, max_runs: int = 20, **overrides: Any) -> Calibration:
    """Find CR in [0, 1] with abs(D_SPH(t_f) - target) <= tolerance * target.

    `target` defaults to Fay's diameter at the case's end time. The ends CR = 0 and 1 are
    run first (they bracket the root, or show that no CR reaches the target); then
    Brent's method, which stops at the first run within tolerance. Runs are stored in
    ``<output_root>/<name>/cr<CR>/`` and reused when present. Raises CalibrationError,
    with the range of diameters CR can reach, when the target is out of reach.
    """
    if not isinstance(case, Case):
        case = Case.load(case)
    if overrides:
        case = case.replace(**overrides)
    if not 0 < tolerance < 1:
        raise PyslickError(f"tolerance must lie in (0, 1), got {tolerance}", 2)
    directory = Path(output_root) / (name or f"calibrate-{case.name}")
    runs: dict[float, float] = {}
    fay_target: list[float] = []

    def diameter(restitution: float) -> float:
        restitution = round(float(restitution), 6)
        if restitution in runs:
            return runs[restitution]
        if len(runs) >= max_runs:
            raise PyslickError(f"calibration did not converge in {max_runs} runs", 8)
        result: Result = finished_result(variant(case, restitution, directory))
        if not fay_target:
            fay_target.append(result.fay_diameter_final)
        runs[restitution] = result.diameter_final
        return result.diameter_final

    low, high = diameter(0.0), diameter(1.0)
    goal = target if target is not None else fay_target[0]

    def misfit(restitution: float) -> float:
        value = diameter(restitution) - goal
        if abs(value) <= tolerance * goal:
            raise _Converged(round(float(restitution), 6))
        return value

    try:
        for end in (0.0, 1.0):
            misfit(end)
        if (low - goal) * (high - goal) > 0:
            raise CalibrationError(
                f"{case.label}: no CR in [0, 1] gives D = {goal:.4f} m at the end time: "
                f"CR = 0 gives {low:.4f} m and CR = 1 gives {high:.4f} m "
                f"(reachable about {min(low, high):.4f} to {max(low, high):.4f} m)")
        brentq(misfit, 0.0, 1.0, xtol=1e-4)
        # Brent's interval closed on a CR without any run inside the tolerance: D jumps
        # there (or the tolerance is below what one CR step resolves).
        best = min(runs, key=lambda cr: abs(runs[cr] - goal))
        raise CalibrationError(
            f"{case.label}: D(CR) crosses {goal:.4f} m near CR = {best:.4f} without a run "
            f"within {tolerance:.2%}: the closest is D = {runs[best]:.4f} m")
    except _Converged as done:
        best = done.restitution
    return Calibration(best, runs[best], goal, tolerance, dict(sorted(runs.items())), directory)
