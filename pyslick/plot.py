"""Figures drawn from results (matplotlib is imported only here, and only when used)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Sequence

import numpy as np

from .result import Result


def plot_diameter(results: Sequence[Result], ax=None, path: str | os.PathLike[str] | None = None):
    """Slick diameter D(t) (m against s) of each result against Fay's gravity-inertial
    curve of the first's geometry (the paper's Figure 6), with the end of the phase t_f
    (Eq. 10) of the first, and the paper's quoted values where the first is the paper's
    scene. Several results get a panel below with their differences from the first (in
    cm, or m where they reach a metre). Draws on `ax` (a new figure when None); saves to `path` (PNG, PDF, ... by its
    suffix) when given. Returns the axes of D(t)."""
    import matplotlib

    if ax is None and path is not None:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    differences = None
    if ax is None and len(results) > 1:
        _, (ax, differences) = plt.subplots(2, 1, figsize=(9.6, 5.4), sharex=True,
                                            height_ratios=[3, 1], constrained_layout=True)
    elif ax is None:
        _, ax = plt.subplots(figsize=(9.6, 4.2), constrained_layout=True)
    elif len(results) > 1:
        from mpl_toolkits.axes_grid1 import make_axes_locatable

        differences = make_axes_locatable(ax).append_axes("bottom", size="33%", pad=0.35,
                                                          sharex=ax)
    # CR moves D by centimetres: line styles keep overlapping curves apart.
    styles = ["-", "--", "-.", ":"]
    for k, result in enumerate(results):
        ended = "" if result.status == "completed" else \
            f" ({result.status} at {result.time[-1]:.3f} s)"
        ax.plot(result.time, result.diameter, ls=styles[k % len(styles)], lw=1.6 - 0.25 * (k % 4),
                label=f"{result.label}: D({result.time[-1]:.3g} s) = {result.diameter_final:.3f} m"
                f"{ended}")
    reference = results[0]
    t = np.linspace(0.0, reference.time[-1], 200)
    law = reference.fay_law
    ax.plot(t, reference.fay_diameter(t), "k--",
            label=f"Fay, {law} law{', Eq. 8' if law == 'axisymmetric' else ''}: "
                  f"{reference.fay_diameter_final:.3f} m")
    from . import paper

    if paper.is_paper_scene(reference):
        # The paper's quoted values at its t_f, for comparison (never used as results).
        ax.plot([paper.PHASE_END_TIME], [paper.TABLE2[0.92][0]], "o", color="C3", ms=5,
                label=f"paper: SPH, CR = 0.92, {paper.TABLE2[0.92][0]:.3f} m")
        ax.plot([paper.PHASE_END_TIME], [paper.TABLE2[0.92][1]], "s", mfc="none", color="k",
                ms=6, label=f"paper: Fay, {paper.TABLE2[0.92][1]:.4f} m")
    if differences is not None:
        apart = [result.diameter - np.interp(result.time, reference.time, reference.diameter)
                 for result in results]
        # CR moves D by centimetres, a model by metres.
        scale, unit = (100.0, "cm") if max(np.max(np.abs(d)) for d in apart) < 1.0 else (1.0, "m")
        for k, result in enumerate(results):
            differences.plot(result.time, scale * apart[k], ls=styles[k % len(styles)], lw=1.2)
        differences.set_ylabel(f"difference ({unit})", fontsize=8)
        differences.set_title(f"D minus D of {reference.label}", fontsize=8)
        differences.tick_params(labelsize=7)
        differences.grid(True, lw=0.4, alpha=0.5)
    t_f = reference.phase_end_time
    for axes in (ax, differences):
        if axes is not None:
            axes.axvline(t_f, color="0.6", lw=0.8, ls=":")
    ax.annotate(f"end of phase $t_f$ = {t_f:.3f} s", (t_f, ax.get_ylim()[0]),
                xytext=(-4, 6), textcoords="offset points", ha="right", fontsize=8, color="0.4")
    width = reference.summary.get("case_values", {}).get("column_width", 1.0)
    ax.annotate("Fay's law is for a release from a point (D = 0 at t = 0);\n"
                f"the column starts {width:g} m wide", (0.02, 0.97), xycoords="axes fraction",
                va="top", fontsize=7, color="0.35")
    ax.set_title("Oil slick diameter in the gravity-inertial phase")
    (differences if differences is not None else ax).set_xlabel("time $t$ (s)")
    ax.set_ylabel("slick diameter $D$ (m)")
    ax.grid(True, lw=0.4, alpha=0.5)
    # Beside the axes, not on them: no curve of any run is hidden behind it.
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        ax.figure.savefig(path, dpi=150, bbox_inches="tight")
    return ax


def plot_profile(results: Sequence[Result], ax=None, path: str | os.PathLike[str] | None = None):
    """The oil's thickness profile h(x) (m against m, from profile.csv) of each result at
    each time it was written, with the extent's threshold: the extent is the width over
    which h exceeds it; of a circular slick h(r) against the radius from its axis. Draws
    on `ax` (a new figure when None); saves to `path` when given. Returns the axes."""
    import matplotlib

    if ax is None and path is not None:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(9.6, 4.2), constrained_layout=True)
    colours = plt.get_cmap("viridis")
    styles = ["-", "--", "-.", ":"]
    radial = all(_axisymmetric(result) for result in results)
    for k, result in enumerate(results):
        profile = result.profile()
        # A circular slick's profile is h(r), r = x - column_centre (its axis).
        origin = result.summary["case_values"]["column_centre"] if radial else 0.0
        times = np.unique(profile["time"])
        for n, time in enumerate(times):
            rows = profile["time"] == time
            label = f"t = {time:.3g} s" + (f", {result.name}" if len(results) > 1 else "")
            ax.step(profile["x"][rows] - origin, profile["thickness"][rows], where="mid",
                    ls=styles[k % len(styles)], lw=1.2,
                    color=colours(n / max(1, len(times) - 1)), label=label)
    threshold = results[0].summary["case_values"]["extent_threshold"]
    ax.axhline(threshold, color="0.4", lw=0.8, ls=":")
    ax.annotate(f"extent threshold, {100 * threshold:.3g} cm", (0.99, threshold),
                xycoords=("axes fraction", "data"), xytext=(0, 3),
                textcoords="offset points", ha="right", fontsize=7, color="0.35")
    ax.set_title("Oil thickness profile")
    ax.set_xlabel("radius $r$ from the axis (m)" if radial else "$x$ (m)")
    if radial:
        ax.set_xlim(left=0.0)
    ax.set_ylabel("oil thickness $h$ (m)")
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.legend(fontsize=7, ncol=2 if len(ax.lines) > 8 else 1)
    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        ax.figure.savefig(path, dpi=150)
    return ax


def plot_models(results: dict[str, Result], path: str | os.PathLike[str]):
    """D(t) of several models (label -> result) against Fay's planar and axisymmetric
    gravity-inertial laws, with the extent of each slick on moving water, saved to `path`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import fay

    figure, ax = plt.subplots(figsize=(9.2, 4.4), constrained_layout=True)
    for label, result in results.items():
        line, = ax.plot(result.time, result.diameter, label=f"{label}: D")
        if result.summary.get("water") == "moving":
            ax.plot(result.time, result.extent, ls="--", color=line.get_color(),
                    label=f"{label}: extent")
    values = next(iter(results.values())).summary["case_values"]
    t = np.linspace(0.0, max(r.time[-1] for r in results.values()), 200)
    area = values["column_width"] * values["column_height"]
    for axisymmetric, style, name in ((False, "k-.", "Fay planar (k1 = 1.5)"),
                                      (True, "k:", "Fay axisymmetric (k1 = 1.14)")):
        amount = fay.cylinder_volume(values["column_width"], values["column_height"]) \
            if axisymmetric else area
        ax.plot(t, fay.gravity_inertial_diameter(t, amount, values["oil_density"],
                                                 values["water_density"], values["gravity"],
                                                 axisymmetric=axisymmetric), style, label=name)
    ax.set_xlabel("time $t$ (s)")
    ax.set_ylabel("slick diameter $D$ (m)")
    ax.set_title("Models of the paper's spill against Fay's laws")
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=150, bbox_inches="tight")
    plt.close(figure)


def _axisymmetric(result: Result) -> bool:
    """Whether the run is a circular slick (&scene geometry = 'axisymmetric')."""
    return result.summary["case_values"].get("geometry", "planar") == "axisymmetric"
