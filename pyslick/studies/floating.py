"""The floating slick against physics: the study of cases/floating.nml (its runs, and its
section of docs/validation.md with its figures, from pyslick.analysis's measures), which
``python -m pyslick validate`` (pyslick.studies) runs and writes.

Each study is a set of runs of the floating slick with some case variables changed; runs
go to ``<output_root>/validation/<run>/`` and a run whose directory already holds a
finished result of the same effective case is reused, so an interrupted validation goes
on where it stopped. Everything the document says is computed from the stored results:
exponents and Fay coefficients fitted over 2-8 t_f, the front's Froude number from the
thickness profiles, the observed order of the dx study, each phase's mass.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..analysis import (FIT_WINDOW, Fit, Front, Spill, case_value_in_words, fay_axisymmetric,
                       fay_planar, fit, fronts, planar_k1, plot_profile_against,
                       shallow_water_of, shallow_water_table, similarity_shape,
                       spill_of, time_against_error, value_at)
from ..convergence import grid_convergence
from ..result import Result
from .study import Run, Study, run_all

ROOT = Path(__file__).resolve().parent.parent.parent
CASE = ROOT / "cases" / "floating.nml"
#: The studies: name -> runs. The floating slick itself is run at dx = 0.02 m; the
#: studies that compare variants do so at dx = 0.04 m, where a run to 8 t_f takes
#: minutes rather than an hour (the 0.5 m column at dx = 0.02 m has the same particles
#: per column height). The dx = 0.01 m run (to 5 t_f, where the convergence is measured)
#: takes hours here: it runs only with --long, and the document uses it once finished.
COARSE = {"particle_spacing": 0.04}
STUDIES: dict[str, list[Run]] = {
    "main": [Run("floating")],
    "resolution": [Run("dx0.08", {"particle_spacing": 0.08}),
                   Run("dx0.04", COARSE),
                   Run("floating"),
                   Run("dx0.01", {"particle_spacing": 0.01}, end_factor=5.0, long=True)],
    "time step": [Run("dx0.04", COARSE),
                  Run("dt2-dx0.04", {**COARSE, "cfl_number": 0.05}, end_factor=5.0),
                  Run("dt4-dx0.04", {**COARSE, "cfl_number": 0.025}, end_factor=5.0)],
    "depth": [Run("depth1.5-dx0.04", {**COARSE, "water_depth": 1.5}),
              Run("dx0.04", COARSE),
              Run("depth4.5-dx0.04", {**COARSE, "water_depth": 4.5})],
    "other oils and spills": [
        Run("dx0.04", COARSE),
        Run("oil900-dx0.04", {**COARSE, "oil_density": 900.0}),
        Run("oil750-dx0.04", {**COARSE, "oil_density": 750.0}),
        Run("column0.5", {"column_width": 0.5, "column_height": 0.5, "water_depth": 1.5}),
    ],
    # An even number of columns (24 at dx = 1/24 m), so that the half's lattice is the
    # whole's right half particle for particle.
    "symmetry plane": [Run("half-dx1_24", {"particle_spacing": 1 / 24}, end_factor=5.0),
                       Run("whole-dx1_24", {"particle_spacing": 1 / 24, "symmetry": False},
                           end_factor=5.0)],
    # Past the window: a 40 m tank to 30 t_f, to see where Fay's regime begins.
    "late times": [Run("late-dx0.04", {**COARSE, "tank_length": 40.0, "column_centre": 20.0,
                                       "spread_centre": 20.0}, end_factor=30.0)],
}

def runs() -> list[Run]:
    """Every run of every study, once, cheapest first."""
    seen: dict[str, Run] = {}
    for study in STUDIES.values():
        for run in study:
            seen.setdefault(run.name, run)
    order = ["late-dx0.04", "floating", "dx0.08", "dx0.04", "depth1.5-dx0.04",
             "depth4.5-dx0.04", "column0.5", "oil750-dx0.04", "oil900-dx0.04",
             "half-dx1_24", "whole-dx1_24", "dt2-dx0.04", "dt4-dx0.04", "dx0.01"]
    return sorted(seen.values(), key=lambda r: order.index(r.name) if r.name in order else 99)


def run_studies(output_root: Path = ROOT / "runs", workers: int = 2,
                long: bool = False) -> dict[str, Result]:
    """Run (or reuse) every run, the long ones only if `long`; name -> Result of every
    finished run (a long run not yet finished is left out)."""
    return run_all(runs(), CASE, output_root, workers, long)


# ---- Analysis: everything the document says, from the stored results. ----

def _document(results: dict[str, Result], figures: Path) -> list[str]:
    """The floating slick's section of docs/validation.md, its figures into `figures`."""
    main = results["floating"]
    spill = spill_of(main)
    main_fit = fit(main)
    froudes = {"shallow water, Fr = 1": 1.0}
    front = fronts(main)
    if front:
        mean = float(np.mean([f.froude for f in front]))
        froudes[f"shallow water, Fr = {mean:.3f} (the floating run's front)"] = mean
    return (_spreading(results, spill, main_fit)
            + _shallow_water(results, spill, froudes, figures)
            + _front(main, spill, main_fit, front, figures) + _late(results)
            + _convergence(results) + _others(results) + _conservation(results))


def _spreading(results: dict[str, Result], spill: Spill, main_fit: Fit) -> list[str]:
    """The section's opening and D and the extent against Fay's laws."""
    lines = [
        "# The floating slick against physics",
        "",
        "Written by `python -m pyslick validate` from the runs it keeps in "
        "`runs/validation/` (reused when their case and the solver's build are unchanged). "
        "The floating slick is "
        "`cases/floating.nml`: the paper's oil column (1 m x 1 m, 850 kg/m3) floating in "
        "moving water 3 m deep, released at t = 0, spreading in a 16 m tank, run by halves "
        "against a symmetry plane at its axis (docs/model.md gives every equation and "
        f"setting). t_f = {spill.t_f:.4f} s (Eq. 10), g' = g (rho_w - rho_o)/rho_w = "
        f"{spill.reduced:.4f} m/s2, the slick's area A = {spill.area:.4f} m2 per m; the "
        f"Tait B of its runs {case_value_in_words(results, 'eos_b', 'Pa', '.0f')}, their "
        "hydrostatic split's depth "
        f"{case_value_in_words(results, 'hydrostatic_split', 'm', 'g', 0.0)}. "
        "Fay's "
        "laws are late-time asymptotes, so they are compared over "
        f"{FIT_WINDOW[0]:g}-{FIT_WINDOW[1]:g} t_f: the exponent of the half-length l = D/2 "
        "against t, and k1 of l = k1 (g' A t^2)^(1/3) by least squares. The extent is the "
        "width over which the oil is thicker than `extent_threshold` (column_height/50 = "
        "2 cm), measured like D.",
        "",
        "## Spreading against Fay's laws",
        "",
        "| run | dx (m) | D(t_f) (m) | extent(t_f) (m) | D(5 t_f) (m) | D(8 t_f) (m) | exponent (extent, D) | k1 (extent, D) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name in ("dx0.08", "dx0.04", "floating"):
        if name not in results:
            continue
        r = results[name]
        f = fit(r)
        d8 = f"{value_at(r, 8, 'diameter'):.3f}" if r.time[-1] >= 8 * spill_of(r).t_f * 0.999 else "-"
        lines.append(f"| {name} | {r.summary['case_values']['particle_spacing']:g} | "
                     f"{value_at(r, 1, 'diameter'):.3f} | {value_at(r, 1):.3f} | "
                     f"{value_at(r, 5, 'diameter'):.3f} | {d8} | {f.exponent_extent:.3f}, "
                     f"{f.exponent_diameter:.3f} | {f.k1_extent:.3f}, {f.k1_diameter:.3f} |")
    planar_tf = float(fay_planar(spill, spill.t_f))
    axisymmetric_tf = float(fay_axisymmetric(spill, spill.t_f))
    lines += [
        "",
        f"Fay's planar law (k1 = 1.5, the law of a 2D section) gives D(t_f) = {planar_tf:.3f} m, "
        f"the axisymmetric one (k1 = 1.14, the paper's comparison) {axisymmetric_tf:.3f} m. "
        f"Fitted over {main_fit.window[0]:g}-{main_fit.window[1]:.3g} t_f.",
        "",
        "![D(t) and the extent against Fay's laws](validation_spread.png)",
        "",
    ]
    return lines


def _shallow_water(results: dict[str, Result], spill: Spill, froudes: dict[str, float],
                   figures: Path) -> list[str]:
    """The runs against the shallow-water model of the same release, and the spread's
    figure."""
    _plot_spread(results, spill, figures / "validation_spread.png", froudes)
    resolution = {r.name: results[r.name] for r in STUDIES["resolution"] if r.name in results}
    return ["## The shallow-water model of the same release", "",
            "`pyslick.shallow_water` solves the layer's depth-averaged equations on deep, "
            "still water from the column at rest, its front at u_N = Fr sqrt(g' h_N) "
            "(Rottman & Simpson 1983; tests/test_shallow_water.py: its slumping at the dam "
            "break's exact speed, its late times the similarity solution of the next "
            "section). It is what hydrostatic spreading of this release does over the "
            "fitting window, the reference for an exponent over a finite window. It is "
            "hydrostatic from the first instant, where the square column is not, and its "
            "water is deep and still, where the runs' moves: before about 2 t_f it models "
            "the collapse rather than checks it.", ""] \
        + shallow_water_table(resolution, froudes) + [""]


def _front(main: Result, spill: Spill, main_fit: Fit, front: list[Front],
           figures: Path) -> list[str]:
    """The run's front against the similarity solution at its Froude number, and the
    profile's figure."""
    lines = ["## The front", "",
            "The similarity solution of a planar slick spreading as a layer on deep water "
            "(shallow water equations, u = 2x/(3t), h quadratic in x) has l = k1 (g' A "
            "t^2)^(1/3) with k1^3 = 27 Fr^2 / (24 - 4 Fr^2), Fr = u_N / sqrt(g' h_N) the "
            "front's Froude number: checked here by substitution (h = h_c + x^2/(9 g' "
            "t^2) from the momentum equation, h_N from the front condition, A from the "
            "area under h), and Fr = sqrt(2) gives Fay's 1.5. The run's own front: u_N "
            "from the extent's local power law, h_N the largest thickness over the outer "
            "fifth of the slick.", "",
            "| t / t_f | l (m) | u_N (m/s) | h_N (m) | Fr | k1 of the similarity solution |",
            "|---|---|---|---|---|---|"]
    for f in front:
        lines.append(f"| {f.time / spill.t_f:.2f} | {value_at(main, f.time / spill.t_f) / 2:.3f} | "
                     f"{f.speed:.3f} | {f.thickness:.3f} | {f.froude:.3f} | "
                     f"{planar_k1(f.froude):.3f} |")
    if front:
        froude = float(np.mean([f.froude for f in front]))
        lines += ["", f"Mean Fr over the window: {froude:.3f}, whose similarity k1 is "
                  f"{planar_k1(froude):.3f}, against the fitted k1 = {main_fit.k1_extent:.3f} "
                  f"({100 * (main_fit.k1_extent / planar_k1(froude) - 1):+.1f} %).", "",
                  "![The thickness profile against the similarity shape](validation_profile.png)",
                  ""]
        plot_profile_against(main, froude, similarity_shape, figures / "validation_profile.png")

    return lines


def _late(results: dict[str, Result]) -> list[str]:
    """Where Fay's regime begins: the late run's local exponents and front."""
    if "late-dx0.04" not in results:
        return []
    r = results["late-dx0.04"]
    spill = spill_of(r)
    end = r.time[-1] / spill.t_f
    windows = [(1, 2), (2, 4), (4, 8), (8, 16), (16, 30)]
    lines = ["## Late times", "",
             f"The floating slick at dx = 0.04 m in a 40 m tank to {end:.0f} t_f "
             f"(`late-dx0.04`; its oil reached a side wall at "
             f"{r.summary['wall_reached_s']:.2f} s)." if r.summary["wall_reached_s"] > 0 else
             f"The floating slick at dx = 0.04 m in a 40 m tank to {end:.0f} t_f "
             "(`late-dx0.04`; no front reached a wall).", "",
             "| window (t_f) | exponent (extent) | k1 (extent) | front speed u_N (m/s) | Fr | "
             "mean thickness / dx at its end |",
             "|---|---|---|---|---|---|"]
    spacing = r.summary["case_values"]["particle_spacing"]
    for window in windows:
        if window[1] > end * 1.0001:
            continue
        f = fit(r, window)
        near = fronts(r, window)
        speed = np.mean([x.speed for x in near]) if near else float("nan")
        froude = np.mean([x.froude for x in near]) if near else float("nan")
        thickness = spill.area / value_at(r, window[1]) / spacing
        lines.append(f"| {window[0]}-{window[1]} | {f.exponent_extent:.3f} | "
                     f"{f.k1_extent:.3f} | {speed:.3f} | {froude:.3f} | {thickness:.1f} |")
    return lines + ["", "The mean thickness is the oil's area over the extent. The front "
                    "keeps a roughly constant speed while the layer is more than about five "
                    "particles thick, then stops where it is two to three particles thick: "
                    "the layer is no longer resolved (a kernel needs about 2h = 2.6 dx of "
                    "fluid under the surface). This end is numerical, set by dx: a later "
                    "window needs a finer dx, and the 2-8 t_f window is where the dx = 0.02 m "
                    "run is still at least five particles thick.", ""]


def _time_against_error(results: dict[str, Result], limit: float) -> list[str]:
    # The paper's spill in the 16 m tank, 3 m deep: only the resolution, time step and
    # domain differ.
    same_spill = ("dx0.08", "dx0.04", "floating", "dx0.01", "dt2-dx0.04", "dt4-dx0.04",
                  "half-dx1_24", "whole-dx1_24")
    lines = ["", "Time against error at 5 t_f (the time loop to 5 t_f on the threads "
             "each run took, two one-thread runs sharing the two cores at once: "
             "runs to 8 t_f are counted 5/8 of theirs, the steps going in proportion to t; "
             "the error of the extent against the extrapolated value; * on the Pareto "
             "front):", "",
             "| run | dx (m) | domain | threads | loop to 5 t_f (s) | extent error |",
             "|---|---|---|---|---|---|"]
    for c in time_against_error(results, same_spill, limit):
        half = results[c.name].summary["case_values"].get("symmetry", True)
        lines.append(f"| {c.name}{' *' if c.on_front else ''} | {c.spacing:.3g} | "
                     f"{'half' if half else 'whole'} | {c.threads} | {c.seconds:.0f} | "
                     f"{100 * c.error:.1f} % |")
    return lines


def _convergence(results: dict[str, Result]) -> list[str]:
    lines = ["## Convergence", ""]
    names = [n for n in ("dx0.08", "dx0.04", "floating", "dx0.01") if n in results]
    lines += ["| run | dx (m) | end (t_f) | extent(5 t_f) (m) | D(5 t_f) (m) | loop time (s) |",
              "|---|---|---|---|---|---|"]
    for name in names:
        r = results[name]
        lines.append(f"| {name} | {r.summary['case_values']['particle_spacing']:g} | "
                     f"{r.time[-1] / spill_of(r).t_f:.0f} | {value_at(r, 5):.3f} | "
                     f"{value_at(r, 5, 'diameter'):.3f} | {r.summary['loop_time_s']:.0f} |")
    if len(names) >= 3:
        finest = names[-3:]
        spacing = results[finest[-1]].summary["case_values"]["particle_spacing"]
        e = [value_at(results[n], 5) for n in finest]
        d = [value_at(results[n], 5, "diameter") for n in finest]
        spacings = [results[n].summary["case_values"]["particle_spacing"] for n in finest]
        extent, diameter = grid_convergence(spacings, e), grid_convergence(spacings, d)
        lines += ["", f"dx {2 * spacing:g} -> {spacing:g} changes the extent at 5 t_f by "
                  f"{100 * (e[2] / e[1] - 1):+.1f} % and D by {100 * (d[2] / d[1] - 1):+.1f} %; "
                  f"the three finest (Celik et al. 2008): the extent {extent.note}; D "
                  f"{diameter.note}."]
        if "dx0.01" not in results:
            lines[-1] += (" The dx = 0.01 m run (to 5 t_f) takes hours here and runs with "
                          "`python -m pyslick validate --long`; it resumes from its "
                          "checkpoint when stopped.")
        if extent.extrapolated is not None and extent.extrapolated_error:
            limit = extent.extrapolated
            needed = spacing * (0.02 / extent.extrapolated_error) ** (1 / extent.order)
            finest_run = results[finest[-1]]
            loop = finest_run.summary["loop_time_s"] * (spacing / needed) ** 3
            end = finest_run.time[-1] / spill_of(finest_run).t_f
            lines += ["", f"The extrapolated extent at 5 t_f: {limit:.2f} m, "
                      f"which the dx = {spacing:g} m run misses by "
                      f"{100 * abs(limit - e[2]) / limit:.0f} %; a 2 % error would need dx = "
                      f"{needed:.2g} m, a time loop to {end:.0f} t_f of about {loop:.1e} s "
                      "(particles x steps go as dx^-3)."]
            if extent.order < 1:
                lines[-1] += (" With an order below one and the layer only a few particles "
                              "thick by 8 t_f (the late-time table), these runs are not yet "
                              "in the asymptotic range: the extrapolation is an estimate, not "
                              "a bound.")
            lines += _time_against_error(results, limit)
    steps = [n for n in ("dx0.04", "dt2-dx0.04", "dt4-dx0.04") if n in results]
    lines += ["", "Time step (dx = 0.04 m):", "",
              "| run | time step (s) | extent(5 t_f) (m) | D(5 t_f) (m) |", "|---|---|---|---|"]
    for name in steps:
        r = results[name]
        lines.append(f"| {name} | {r.summary['time_step_s']:.3e} | {value_at(r, 5):.3f} | "
                     f"{value_at(r, 5, 'diameter'):.3f} |")
    if len(steps) == 3:
        e = [value_at(results[n], 5) for n in steps]
        lines += ["", f"dt/4 changes the extent at 5 t_f by {100 * (e[2] / e[0] - 1):+.1f} %."]
    depth = [n for n in ("depth1.5-dx0.04", "dx0.04", "depth4.5-dx0.04") if n in results]
    lines += ["", "Depth (dx = 0.04 m, 8 t_f):", "",
              "| run | water depth (m) | extent(8 t_f) (m) | D(8 t_f) (m) | k1 (extent) |",
              "|---|---|---|---|---|"]
    for name in depth:
        r = results[name]
        lines.append(f"| {name} | {r.summary['case_values']['water_depth']:g} | "
                     f"{value_at(r, 8):.3f} | {value_at(r, 8, 'diameter'):.3f} | "
                     f"{fit(r).k1_extent:.3f} |")
    if "whole-dx1_24" in results:
        half, whole = results["half-dx1_24"], results["whole-dx1_24"]
        end = min(half.time[-1], whole.time[-1])
        t = np.linspace(0, end, 200)
        gap = np.abs(np.interp(t, half.time, half.extent) - np.interp(t, whole.time, whole.extent))
        lines += ["", "Symmetry plane: the half domain against the whole (dx = 1/24 m, 24 "
                  "columns of oil, to 5 t_f): "
                  f"the extents differ by at most {gap.max():.3f} m "
                  f"({100 * gap.max() / value_at(whole, 5):.1f} % of the extent at 5 t_f); "
                  f"D at 5 t_f {value_at(half, 5, 'diameter'):.3f} against "
                  f"{value_at(whole, 5, 'diameter'):.3f} m; loop times "
                  f"{half.summary['loop_time_s']:.0f} s and "
                  f"{whole.summary['loop_time_s']:.0f} s."]
    return lines + [""]


def _others(results: dict[str, Result]) -> list[str]:
    lines = ["## Other oils and spills", "",
             "At dx = 0.04 m (the 0.5 m column at dx = 0.02 m: the same particles per column "
             "height), against the paper's oil and column at dx = 0.04 m:", "",
             "| run | oil (kg/m3) | column (m) | t_f (s) | exponent (extent) | k1 (extent) | k1 / k1 of dx0.04 |",
             "|---|---|---|---|---|---|---|"]
    base = fit(results["dx0.04"]).k1_extent
    for name in ("dx0.04", "oil900-dx0.04", "oil750-dx0.04", "column0.5"):
        if name not in results:
            continue
        r = results[name]
        values = r.summary["case_values"]
        f = fit(r)
        lines.append(f"| {name} | {values['oil_density']:g} | {values['column_width']:g} x "
                     f"{values['column_height']:g} | {spill_of(r).t_f:.4f} | "
                     f"{f.exponent_extent:.3f} | {f.k1_extent:.3f} | {f.k1_extent / base:.3f} |")
    return lines + [""]


def _conservation(results: dict[str, Result]) -> list[str]:
    lines = ["## Conservation and the interface", ""]
    for name in ("floating",):
        r = results[name]
        p = r.particles
        oil, water = p["phase"] == r.spreading_phase, p["phase"] == r.phase_number("water")
        values = r.summary["case_values"]
        level = values["water_depth"]
        spacing = values["particle_spacing"]
        draft = values["oil_density"] / values["water_density"] * values["column_height"]
        deep = int(np.sum(oil & (p["y"] < level - draft - 2 * spacing)))
        lines += [f"The {name} run keeps {int(oil.sum())} oil and {int(water.sum())} water "
                  "particles of constant mass (each phase's mass is the sum of its "
                  "particles' and so constant to the last bit; tests/test_phases.py checks "
                  f"it to 1e-12). At its end {deep} oil particles lie more than two "
                  "particle spacings below the column's initial base; its densities stayed "
                  f"within {100 * r.summary['max_density_deviation']:.1f} % of rest, its "
                  f"Courant number under {r.summary['max_courant']:.2f}.", ""]
    return lines


def _plot_spread(results, spill, path, froudes: dict[str, float]):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axis = plt.subplots(figsize=(7, 4.5))
    for name, style in (("dx0.08", ":"), ("dx0.04", "--"), ("floating", "-")):
        if name not in results:
            continue
        r = results[name]
        label = f"dx = {r.summary['case_values']['particle_spacing']:g} m"
        axis.plot(r.time / spill.t_f, r.extent, style, color="C0", label=f"extent, {label}")
        axis.plot(r.time / spill.t_f, r.diameter, style, color="C1", label=f"D, {label}")
    end = 8.0
    if "late-dx0.04" in results:
        late = results["late-dx0.04"]
        end = late.time[-1] / spill.t_f
        axis.plot(late.time / spill.t_f, late.extent, "-", color="C2", linewidth=0.8,
                  label="extent, dx = 0.04 m, 40 m tank")
    t = np.linspace(0.1, end, 200) * spill.t_f
    axis.plot(t / spill.t_f, fay_planar(spill, t), color="k", label="Fay, planar (k1 = 1.5)")
    axis.plot(t / spill.t_f, fay_axisymmetric(spill, t), color="grey",
              label="Fay, axisymmetric (k1 = 1.14)")
    label, fr = list(froudes.items())[-1]
    model = shallow_water_of(results["floating"], fr, end)
    axis.plot(model.time / spill.t_f, 2 * model.half_length, "-.", color="0.4",
              label=f"D, {label}")
    axis.axvspan(*FIT_WINDOW, color="0.93")
    axis.set_xscale("log")
    axis.set_yscale("log")
    axis.set_xlim(0.1, 1.06 * end)
    # Minor labels on a log axis overlap; the decades and a few round values say enough.
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter
    axis.xaxis.set_minor_formatter(NullFormatter())
    axis.xaxis.set_major_locator(FixedLocator([0.1, 0.25, 0.5, 1, 2, 4, 8, 16, 30]))
    axis.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    axis.yaxis.set_minor_formatter(NullFormatter())
    axis.yaxis.set_major_locator(FixedLocator([1, 2, 4, 8, 16]))
    axis.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    axis.set_xlabel("t / t_f")
    axis.set_ylabel("slick width (m)")
    axis.legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)


STUDY = Study("floating", "the floating slick (cases/floating.nml)", run_studies, _document)
