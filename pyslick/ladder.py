"""A case at several particle spacings and the answer with its error bar: pyslick.converge
and ``python -m pyslick converge``. The runs go to ``<output_root>/<case>-convergence/``
(finished runs of the same case and build are reused; the others run side by side on the
idle cores, or on a Dask cluster); for each quantity the values per spacing and
pyslick.convergence's verdict, order, extrapolated value and GCI, each run's cost beside
its estimated error, and the spacing and cost a target error needs, in convergence.json,
convergence.md and convergence.png.

The quantities (QUANTITY_FORMS): D(t_f); the extent at each whole multiple K of t_f the
runs reach, ``extent(K t_f)``; with moving water, the front's Froude number averaged over
2-5 t_f, ``Froude(2-5 t_f)`` (runs to 5 t_f), and Fay's k1 of the extent fitted over
analysis.FIT_WINDOW, ``k1`` (runs past 3 t_f)."""

from __future__ import annotations

import json
import math
import os
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from . import analysis, fay
from .case import Case, solver_digest
from .convergence import Convergence, LadderError, grid_convergence
from .errors import CaseError
from .result import Result, load_result


@dataclass(frozen=True)
class RunCost:
    """One run of the ladder: where it is, what it cost and how far it is from the
    converged value (|f - f_ext| / |f_ext| of the ladder's first quantity where its
    ladder is monotone, else the finest run's GCI)."""

    spacing: float             #: m
    directory: str
    wall_time_s: float
    loop_time_s: float
    particle_steps: float      #: moving particles x steps
    estimated_error: float | None


@dataclass(frozen=True)
class Target:
    """The spacing and the time loop a target error of the ladder's first quantity
    needs: its error law e = e1 (h/h1)^p through the finest run, and its time loop's
    growth with 1/h fitted to the runs, loop = loop1 (h1/h)^cost_exponent. `spacing_m`
    is None (and `note` says why) when the ladder has no extrapolated value."""

    quantity: str
    target_error: float        #: a fraction of the converged value
    spacing_m: float | None
    loop_time_s: float | None
    cost_exponent: float | None
    note: str


@dataclass(frozen=True)
class Ladder:
    """A case's convergence study: the quantities' convergence and the runs' costs."""

    case: str
    spacings: tuple[float, ...]
    quantities: dict[str, Convergence]
    runs: tuple[RunCost, ...]
    directory: Path
    target: Target | None = None

    @property
    def primary(self) -> str:
        """The quantity the runs' errors and the target are of: the first."""
        return next(iter(self.quantities))


def _ladder_cases(case: Case, spacings: list[float], root: Path) -> list[Case]:
    """The case at each spacing: its levels (finest_spacing) and a time step it states
    (time_step > 0; 0 takes it from the CFL number) scaled with it, so that the finer runs
    are the same scheme at the same Courant number."""
    base = float(case.get("particle_spacing", 0.02))
    finest = case.get("finest_spacing", None)
    step = float(case.get("time_step", 0.0) or 0.0)
    cases = []
    for spacing in spacings:
        changes: dict[str, Any] = {"particle_spacing": spacing, "progress": False,
                                   "output_root": str(root), "run_name": f"dx{spacing:g}"}
        if finest is not None:
            changes["finest_spacing"] = float(finest) * spacing / base
        if step > 0:
            changes["time_step"] = step * spacing / base
        cases.append(case.replace(**changes))
    return cases


def _run_pending(cases: list[Case], workers: int, scheduler: str | None,
                 progress: bool) -> None:
    """Run the ladder's cases that have no finished run, one line as each ends."""
    from .batch import dask_submitter, execute, is_finished, probe_scheduler

    pending = [(float(c.get("particle_spacing")), c) for c in cases if not is_finished(
        c, Path(c.groups["output"]["output_root"]) / c.groups["output"]["run_name"])]
    say = print if progress else (lambda *_, **__: None)
    reused = len(cases) - len(pending)
    say(f"converge: {len(cases)} runs, {reused} reused, {len(pending)} to run "
        + (f"on the Dask cluster at {scheduler}" if scheduler else
           f"on {max(1, min(workers, len(pending) or 1))} local workers"), flush=True)
    if not pending:
        return
    if scheduler:
        probe_scheduler(scheduler)
    submit = dask_submitter(scheduler) if scheduler else None
    for done, spacing in enumerate(execute(pending, workers, submit), start=1):
        say(f"converge: dx = {spacing:g} m finished ({done} of {len(pending)})", flush=True)


#: The quantities a ladder can report, as patterns of their names (K a whole number).
QUANTITY_FORMS = ("D(t_f)", "extent(K t_f)", "Froude(2-5 t_f)", "k1")
#: The window (in t_f) of the front's Froude number, and the reach k1 needs past the fit
#: window's start.
FROUDE_WINDOW, K1_MARGIN = (2.0, 5.0), 1.0


def available_quantities(case: Case) -> list[str]:
    """The quantities `case`'s runs will have, from its effective values (its end time in
    t_f, its water), before any run."""
    values = case.effective()
    scene, fluid = values["scene"], values["fluid"]
    t_f = fay.phase_end_time(scene["column_height"], fluid["oil_density"],
                             fluid["water_density"], fluid["gravity"])
    reach = float(values["time"]["end_time"]) / t_f
    names = ["D(t_f)"] + [f"extent({k} t_f)" for k in
                          range(1, int(math.floor(reach * (1 + 1e-9))) + 1)]
    if str(scene["water"]).strip() == "moving":
        if reach >= FROUDE_WINDOW[1] * (1 - 1e-9):
            names.append(f"Froude({FROUDE_WINDOW[0]:g}-{FROUDE_WINDOW[1]:g} t_f)")
        if reach >= analysis.FIT_WINDOW[0] + K1_MARGIN:
            names.append("k1")
    return names


def quantities_of(results: list[Result], names: list[str]) -> dict[str, list[float]]:
    """Each of `names` (available_quantities) for every run of the ladder: D(t_f), the
    extent at K t_f (interpolated from the thickness profile where stored), the front's
    Froude number averaged over FROUDE_WINDOW, Fay's k1 of the extent (analysis.fit, the
    axisymmetric law for rings)."""
    spills = [analysis.spill_of(r) for r in results]
    values: dict[str, list[float]] = {}
    for name in names:
        if name == "D(t_f)":
            values[name] = [float(np.interp(s.t_f, r.time, r.diameter))
                            for r, s in zip(results, spills)]
        elif name.startswith("extent("):
            k = float(name[len("extent("):].split()[0])
            values[name] = [float(np.interp(k * s.t_f, r.time, r.extent_interpolated
                                            if r.extent_interpolated is not None else r.extent))
                            for r, s in zip(results, spills)]
        elif name.startswith("Froude("):
            froudes = []
            for r in results:
                fronts = analysis.fronts(r, FROUDE_WINDOW)
                froudes.append(float(np.mean([f.froude for f in fronts])) if fronts else math.nan)
            values[name] = froudes
        elif name == "k1":
            values[name] = [analysis.fit(r, axisymmetric=r.summary["case_values"].get(
                "geometry", "planar") == "axisymmetric").k1_extent for r in results]
    return values


def _chosen(case: Case, asked) -> list[str]:
    available = available_quantities(case)
    if not asked:
        return available
    asked = list(asked)
    unknown = [q for q in asked if q not in available]
    if unknown:
        raise CaseError(f"converge: --quantities: {unknown[0]!r} is not a quantity this case's "
                        f"runs have (they have: {', '.join(available)}; the forms: "
                        f"{', '.join(QUANTITY_FORMS)})")
    return asked


def plan(case: Case | str | os.PathLike[str], spacings, end_time_in_t_f: float | None = None,
         quantities=None, target_error: float | None = None,
         **overrides: Any) -> tuple[Case, list[float], list[str]]:
    """The ladder converge would run, checked before any run: the case with its
    overrides, the spacings and the quantities' names. Raises CaseError, in one line,
    for one spacing, spacings not decreasing, a quantity the runs will not have, or a
    target error outside (0, 1)."""
    spacings = [float(s) for s in spacings]
    try:
        grid_convergence(spacings, [1.0] * len(spacings))
    except LadderError as error:
        raise CaseError(f"converge: --spacings: {error}") from None
    if target_error is not None and not 0 < float(target_error) < 1:
        raise CaseError(f"converge: --target-error {target_error}: give a fraction of the "
                        "converged value between 0 and 1, e.g. 0.02")
    if not isinstance(case, Case):
        case = Case.load(case)
    if end_time_in_t_f is not None:
        overrides["end_time_in_t_f"] = end_time_in_t_f
        # The end asked for in t_f, not an end_time the file states (which would win).
        if "end_time" not in overrides:
            case = case.without("end_time")
    if overrides:
        case = case.replace(**overrides)
    return case, spacings, _chosen(case, quantities)


def converge(case: Case | str | os.PathLike[str], spacings, *, output_root: str = "runs",
             workers: int = 2, end_time_in_t_f: float | None = None, scheme_order: float = 1.0,
             quantities=None, target_error: float | None = None, scheduler: str | None = None,
             progress: bool = True, figure: bool = True, **overrides: Any) -> Ladder:
    """Run `case` at each of `spacings` (m, coarse to fine) with `overrides`, reusing
    finished runs (on `workers` local processes, or the Dask cluster at `scheduler`), and
    estimate each of `quantities` (default: all available_quantities; the first is the
    one the runs' errors and `target_error` are of) converged value and error (Celik et
    al. 2008; pyslick.convergence). `target_error` (a fraction) asks for the spacing and
    time loop that error needs. Writes convergence.json, convergence.md and (with
    `figure`) convergence.png in ``<output_root>/<case>-convergence/``. Raises CaseError
    before any run for a ladder that cannot be (one spacing, spacings not decreasing), a
    quantity the runs will not have, or a target error outside (0, 1)."""
    case, spacings, names = plan(case, spacings, end_time_in_t_f, quantities, target_error,
                                 **overrides)
    root = Path(output_root) / f"{case.name}-convergence"
    cases = _ladder_cases(case, spacings, root)
    _run_pending(cases, workers, scheduler, progress)
    results = [load_result(root / c.groups["output"]["run_name"]) for c in cases]
    values = quantities_of(results, names)
    measured = {name: grid_convergence(spacings, v, scheme_order) for name, v in values.items()}
    primary = measured[names[0]]
    runs = tuple(_cost(s, r, primary, i) for i, (s, r) in enumerate(zip(spacings, results)))
    target = None if target_error is None else target_for(names[0], primary, runs,
                                                          float(target_error))
    ladder = Ladder(case.name, tuple(spacings), measured, runs, root, target)
    _write(ladder, results, figure)
    return ladder


def target_for(name: str, quantity: Convergence, runs: tuple[RunCost, ...],
               target_error: float) -> Target:
    """The spacing and time loop at which `quantity`'s error would be `target_error`
    (Target), from its observed order and the runs' measured cost."""
    finest = runs[-1]
    spacing = loop = exponent = None
    inverse = np.log([1.0 / r.spacing for r in runs])
    loops = np.array([r.loop_time_s for r in runs])
    if np.all(np.isfinite(loops)) and np.all(loops > 0):
        exponent = float(np.polyfit(inverse, np.log(loops), 1)[0])
    error = quantity.extrapolated_error
    if quantity.verdict != "monotone" or error is None or not math.isfinite(quantity.order) \
            or quantity.order <= 0:
        note = (f"no prediction: {name} has no extrapolated value ({quantity.verdict} "
                "ladder), so its error at another spacing cannot be told")
    elif error == 0:
        note = f"{name} is the same at the two finest spacings: every spacing meets it"
    else:
        spacing = finest.spacing * (target_error / error) ** (1.0 / quantity.order)
        if exponent is not None:
            loop = finest.loop_time_s * (finest.spacing / spacing) ** exponent
        note = (f"{name} to {100 * target_error:g} %: dx = {spacing:.3g} m (the finest run's "
                f"error {100 * error:.2f} % at order {quantity.order:.2f})"
                + ("" if loop is None else f", a time loop of about {loop:.3g} s (the loop "
                   f"grows as (1/dx)^{exponent:.2f} over the ladder)"))
    return Target(name, target_error, spacing, loop, exponent, note)


def _cost(spacing: float, result: Result, quantity: Convergence, index: int) -> RunCost:
    summary = result.summary
    loop = float(summary.get("loop_time_s", math.nan))
    steps = float(summary.get("particle_steps_per_second", math.nan)) * loop
    value = quantity.values[index]
    if quantity.extrapolated is not None and quantity.extrapolated != 0:
        error = abs(value - quantity.extrapolated) / abs(quantity.extrapolated)
    else:
        error = quantity.gci_fine if index == len(quantity.values) - 1 else None
    return RunCost(spacing, str(result.directory), float(summary.get("wall_time_s", math.nan)),
                   loop, steps, error)


def fay_of(result: Result) -> dict[str, Any]:
    """Fay's law of the scene (the run's fay_law) and its D at t_f (Eq. 10), m."""
    t_f = analysis.spill_of(result).t_f
    return {"law": result.fay_law, "diameter_t_f_m": float(result.fay_diameter(t_f))}


def _jsonable(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    return value


def _write(ladder: Ladder, results: list[Result], figure: bool) -> None:
    ladder.directory.mkdir(parents=True, exist_ok=True)
    document = {
        "case": ladder.case, "spacings_m": list(ladder.spacings), "solver_digest": solver_digest(),
        "method": "Celik et al. 2008, J. Fluids Eng. 130, 078001 (pyslick.convergence)",
        "quantities": {name: asdict(c) for name, c in ladder.quantities.items()},
        "errors_of": ladder.primary,
        "fay": fay_of(results[-1]),
        "runs": [asdict(r) for r in ladder.runs],
        "target": None if ladder.target is None else asdict(ladder.target),
    }
    (ladder.directory / "convergence.json").write_text(json.dumps(_jsonable(document), indent=1))
    lines = [f"# {ladder.case}: convergence with the particle spacing", "",
             f"Spacings {', '.join(f'{s:g}' for s in ladder.spacings)} m; Celik et al. (2008)'s "
             "procedure (pyslick.convergence). GCI is a fraction of the finest value.", "",
             "| quantity | " + " | ".join(f"dx {s:g} m" for s in ladder.spacings)
             + " | verdict | order | extrapolated | GCI fine | GCI medium | asymptotic |",
             "| --- |" + " --- |" * (len(ladder.spacings) + 6)]
    for name, c in ladder.quantities.items():
        cells = [f"{v:.4f}" for v in c.values] + [
            c.verdict, analysis.table_cell(c.order, 2),
            analysis.table_cell(c.extrapolated, 4),
            "-" if c.gci_fine is None else f"{100 * c.gci_fine:.2f} %",
            "-" if c.gci_medium is None else f"{100 * c.gci_medium:.2f} %",
            analysis.table_cell(c.asymptotic, 3)]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines += ["", f"| dx m | wall s | loop s | particle-steps | {ladder.primary} error |",
              "| --- | --- | --- | --- | --- |"]
    for r in ladder.runs:
        error = "-" if r.estimated_error is None else f"{100 * r.estimated_error:.2f} %"
        lines.append(f"| {r.spacing:g} | {r.wall_time_s:.1f} | {r.loop_time_s:.1f} | "
                     f"{r.particle_steps:.3g} | {error} |")
    lines += [""] + [f"- {name}: {c.note}" for name, c in ladder.quantities.items()]
    if ladder.target is not None:
        lines += [f"- target: {ladder.target.note}"]
    (ladder.directory / "convergence.md").write_text("\n".join(lines) + "\n")
    if figure:
        _plot(ladder)


def _plot(ladder: Ladder) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    name = ladder.primary
    c = ladder.quantities[name]
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    left.plot(ladder.spacings, c.values, "o-", label=name)
    if c.extrapolated is not None:
        left.axhline(c.extrapolated, color="k", ls="--", label="extrapolated")
        band = abs(c.fine) * (c.gci_fine or 0.0)
        left.axhspan(c.fine - band, c.fine + band, color="0.85", label="fine GCI")
    left.set_xscale("log")
    left.set_xlabel("particle spacing dx (m)")
    left.set_ylabel(name)
    left.legend()
    errors = [r.estimated_error for r in ladder.runs]
    if all(e is not None and e > 0 for e in errors):
        right.loglog([r.loop_time_s for r in ladder.runs], errors, "o-")
        for r in ladder.runs:
            right.annotate(f"{r.spacing:g}", (r.loop_time_s, r.estimated_error))
        target = ladder.target
        if target is not None and target.loop_time_s is not None:
            right.loglog([target.loop_time_s], [target.target_error], "kx")
            right.annotate(f"{target.spacing_m:.3g} (predicted)",
                           (target.loop_time_s, target.target_error))
    right.set_xlabel("time loop (s)")
    right.set_ylabel(f"estimated error of {name}")
    fig.tight_layout()
    fig.savefig(ladder.directory / "convergence.png", dpi=120)
    plt.close(fig)
