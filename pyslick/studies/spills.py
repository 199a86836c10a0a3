"""Every oil and every spill: the floating slick (cases/floating.nml) for other oils and
columns, each in its own scales (its t_f of Eq. 10; its tank, depth, end time and sound
speed from its column and buoyancy velocity, slick_case's scaled_eos_b), at two
resolutions in particles per column height; its section of docs/validation.md.

Fay's laws have no constant per oil: D/h0 against t/t_f is the same for every oil and
every column once the water is deep enough. The study measures how far the model is from
that: the extent/h0 at t_f and at 5 t_f, k1 of the extent and the front's Froude number
over 2-6 t_f, per run, and their spread across the spills at each resolution.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..analysis import case_value_in_words, fit, fronts, spill_of, table_cell, value_at
from ..result import Result
from .study import Run, Study, run_all

ROOT = Path(__file__).resolve().parent.parent.parent
CASE = ROOT / "cases" / "floating.nml"
#: (oil density kg/m3, column height m) of each spill: the oils in the paper's 1 m
#: column, and the paper's oil in a smaller and a larger one (square columns, as the
#: paper's).
SPILLS = ((800.0, 1.0), (850.0, 1.0), (900.0, 1.0), (950.0, 1.0), (980.0, 1.0),
          (850.0, 0.25), (850.0, 2.0))
#: Particles per column height: the runs of the last take an hour or more each here
#: (validate --long).
RESOLUTIONS = (12.5, 25.0, 50.0)
#: The window (t_f) of k1 and the front's Froude number: every spill reaches it.
WINDOW = (2.0, 6.0)
#: Times (t_f) of the extent the document compares.
TIMES = (1.0, 5.0)


def run_name(oil: float, height: float, per_height: float) -> str:
    return f"spill-oil{oil:g}-h{height:g}-n{per_height:g}"


def runs() -> list[Run]:
    """Every run of the study, the coarsest first."""
    return [Run(run_name(oil, height, n),
                {"oil_density": oil, "column_height": height, "column_width": height,
                 "particle_spacing": height / n,
                 # About 40 thickness profiles to 8 t_f, for the front.
                 "profile_every": int(40 * n)},
                end_factor=8.0, long=n > 25)
            for n in RESOLUTIONS for oil, height in SPILLS]


def run_studies(output_root: Path = ROOT / "runs", workers: int = 2,
                long: bool = False) -> dict[str, Result]:
    """Run (or reuse) the study's runs, the finest only if `long`; name -> Result."""
    return run_all(runs(), CASE, output_root, workers, long)


def measures(result: Result) -> dict[str, float]:
    """What the study compares of one run: extent/h0 at TIMES, D/h0 at t_f, k1 and the
    exponent of the extent over WINDOW, the front's mean Froude number there, how far
    the run got (t_f) and its numerics (effective Mach number, B)."""
    spill = spill_of(result)
    height = result.summary["case_values"]["column_height"]
    reached = float(result.time[-1] / spill.t_f)
    # The extent where the profile crosses the threshold, not its bins' edges (2 dx: a
    # sixth of the column at N = 12.5).
    series = "extent" if result.extent_interpolated is None else "extent_interpolated"
    out = {f"extent_{t:g}": value_at(result, t, series) / height if reached >= t
           else float("nan") for t in TIMES}
    out["diameter_1"] = value_at(result, 1.0, "diameter") / height
    window = (WINDOW[0], min(WINDOW[1], reached))
    shape = fit(result, window) if reached > WINDOW[0] + 1 else None
    out["k1"] = shape.k1_extent if shape else float("nan")
    out["exponent"] = shape.exponent_extent if shape else float("nan")
    front = fronts(result, window)
    out["froude"] = float(np.mean([f.froude for f in front])) if front else float("nan")
    out["reached"] = reached
    out["mach"] = float(result.summary.get("effective_mach_number", float("nan")))
    out["eos_b"] = float(result.summary["case_values"]["eos_b"])
    return out


def spread(values: list[float]) -> float:
    """(largest - smallest) / mean of the finite values, NaN if fewer than two."""
    finite = [v for v in values if np.isfinite(v)]
    return (max(finite) - min(finite)) / float(np.mean(finite)) if len(finite) > 1 else float("nan")


def document(results: dict[str, Result], figures: Path) -> list[str]:
    """The study's section of docs/validation.md, its figure into `figures`."""
    lines = [
        "# Every oil and every spill", "",
        "Written by `python -m pyslick validate --study spills` from its runs in "
        "`runs/validation/spill-*`. Each run is `cases/floating.nml` with only its oil "
        "density, its (square) column and its particles per column height N changed: the "
        "tank (16 h0 long), the water's depth (3 h0), the end (8 t_f), the extent's "
        "threshold (h0/50), the time step (CFL) and the sound speed follow from the column "
        "and the oil (c0 = sqrt(Delta g h0) / 0.1, raised where the water at rest would be "
        "compressed more than 15 % at the bottom: the heavy oils' effective Mach number "
        "is lower), and the hydrostatic split's depth "
        f"({case_value_in_words(results, 'hydrostatic_split_in_dx', 'dx', 'g', 0.0)}) "
        "from the particle spacing. "
        f"k1 and the exponent of the extent's half-length over "
        f"{WINDOW[0]:g}-{WINDOW[1]:g} t_f, the front's Froude number its mean over the "
        "same window (pyslick.analysis).", "",
        "| oil (kg/m3) | h0 (m) | N | effective Mach | B (Pa) | reached (t_f) | "
        "D/h0 at t_f | extent/h0 at t_f | extent/h0 at 5 t_f | exponent | k1 | front Fr |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    table = {}
    for n in RESOLUTIONS:
        for oil, height in SPILLS:
            name = run_name(oil, height, n)
            if name not in results:
                continue
            m = table[name] = measures(results[name])
            stopped = "" if results[name].status == "completed" else f" ({results[name].status})"
            lines.append(f"| {oil:g} | {height:g} | {n:g} | {m['mach']:.3f} | {m['eos_b']:.0f} | "
                         f"{m['reached']:.2f}{stopped} | {table_cell(m['diameter_1'])} | "
                         f"{table_cell(m['extent_1'])} | {table_cell(m['extent_5'])} | "
                         f"{table_cell(m['exponent'])} | {table_cell(m['k1'])} | {table_cell(m['froude'])} |")
    lines += ["", "The spread across the spills at each resolution, (largest - smallest) / "
              "mean, of all of them, of the paper's oil in its three columns, and of the "
              "oils in the 1 m column (the target: within 5 % at the finest, shrinking with "
              "N; docs/model.md, 'The floating slick', and docs/convergence.md for what "
              "holds the heavy oils):", "",
              "| N | spills | extent/h0 at t_f | extent/h0 at 5 t_f | k1 | front Fr |",
              "|---|---|---|---|---|---|"]
    groups = {"all": SPILLS, "columns": [s for s in SPILLS if s[0] == 850.0],
              "oils": [s for s in SPILLS if s[1] == 1.0]}
    for n in RESOLUTIONS:
        for group, members in groups.items():
            rows = [table[run_name(oil, height, n)] for oil, height in members
                    if run_name(oil, height, n) in table]
            if len(rows) > 1:
                lines.append(f"| {n:g} | {group} ({len(rows)}) | " + " | ".join(
                    f"{100 * spread([r[key] for r in rows]):.1f} %"
                    for key in ("extent_1", "extent_5", "k1", "froude")) + " |")
    if table:
        _plot(results, figures / "validation_spills.png")
        lines += ["", "![D/h0 and extent/h0 against t/t_f](validation_spills.png)"]
    return lines + [""]


def _plot(results: dict[str, Result], path: Path) -> None:
    """D/h0 and the extent/h0 of every spill at its finest resolution run, against t/t_f."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, (top, bottom) = plt.subplots(2, 1, figsize=(6.8, 6.4), sharex=True,
                                         constrained_layout=True)
    for k, (oil, height) in enumerate(SPILLS):
        finest = [n for n in RESOLUTIONS if run_name(oil, height, n) in results]
        if not finest:
            continue
        result = results[run_name(oil, height, finest[-1])]
        t_f = spill_of(result).t_f
        label = f"oil {oil:g} kg/m3, h0 = {height:g} m, N = {finest[-1]:g}"
        top.plot(result.time / t_f, result.diameter / height, color=f"C{k}", label=label)
        extent = result.extent if result.extent_interpolated is None else result.extent_interpolated
        bottom.plot(result.time / t_f, extent / height, color=f"C{k}")
    top.set_ylabel("$D / h_0$")
    bottom.set_ylabel("extent / $h_0$")
    bottom.set_xlabel("$t / t_f$")
    top.set_title("The floating slick for other oils and columns, each in its own scales")
    for axes in (top, bottom):
        axes.grid(True, lw=0.4, alpha=0.5)
    top.legend(fontsize=7)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=150)
    plt.close(figure)


STUDY = Study("spills", "every oil and every spill (cases/floating.nml, pyslick.studies.spills)",
              run_studies, document)
