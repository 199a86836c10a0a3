"""What the studies measure from stored results (pyslick.result): the spill a run's case
describes, power-law fits of D(t) and of the extent with Fay's k1, the front's Froude
number from the thickness profiles, the shallow-water model of a release, the observed
order and Richardson extrapolation of a resolution study, time against error, and
profiles against a similarity shape. Shared by the floating and circular studies."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import fay, shallow_water
from .result import Result

#: Where Fay's laws are compared: t_f of Eq. 10 times these.
FIT_WINDOW = (2.0, 8.0)


def planar_k1(froude: float) -> float:
    """Fay's planar coefficient of the shallow-water similarity solution whose front moves
    at u_N = Fr sqrt(g' h_N): l = k1 (g' A t^2)^(1/3), k1^3 = 27 Fr^2 / (24 - 4 Fr^2)."""
    return (27 * froude**2 / (24 - 4 * froude**2)) ** (1 / 3)


def similarity_shape(froude: float, xi: np.ndarray) -> np.ndarray:
    """h / h_N of that solution at x / l = xi: 1 - Fr^2/4 + Fr^2/4 xi^2."""
    return 1 - froude**2 / 4 + froude**2 / 4 * xi**2


@dataclass
class Spill:
    """What a run's case says of its spill."""

    t_f: float            #: s, Eq. 10
    reduced: float        #: m/s2, g' = g (rho_w - rho_o) / rho_w
    area: float           #: m2 per m, the whole slick's oil (both halves; a planar run's)
    volume: float         #: m3, the cylinder whose section is the column
    half: bool            #: run by halves
    oil: float            #: the oil the run has at rest density: m2 per m, or m3 of rings


def spill_of(result: Result) -> Spill:
    values = result.summary["case_values"]
    oil = result.particles["phase"] == result.spreading_phase
    half = bool(values["symmetry"])
    rings = values.get("geometry", "planar") == "axisymmetric"
    # The oil at rest density (masses are constant; the lattice may round the column's
    # half up: this is the oil the run has). A circular slick's masses are its rings'.
    at_rest = float(np.sum(result.particles["mass"][oil]) / values["oil_density"])
    area = at_rest * (2 if half else 1) if not rings else float("nan")
    delta = fay.buoyancy_fraction(values["oil_density"], values["water_density"])
    return Spill(t_f=fay.phase_end_time(values["column_height"], values["oil_density"],
                                        values["water_density"], values["gravity"]),
                 reduced=values["gravity"] * delta, area=area,
                 volume=fay.cylinder_volume(values["column_width"], values["column_height"]),
                 half=half, oil=at_rest if rings else area)


@dataclass
class Fit:
    exponent_extent: float
    exponent_diameter: float
    k1_extent: float
    k1_diameter: float
    window: tuple[float, float]   #: in t_f, as far as the run reached


def fit(result: Result, window: tuple[float, float] = FIT_WINDOW, axisymmetric: bool = False) -> Fit:
    """Exponents of D(t) and of the extent and Fay's k1 fitted to them over `window`
    (in t_f, up to the end of the run) by least squares: l = D/2 = k1 (g' A t^2)^(1/3)
    with A the run's oil, or, `axisymmetric`, k1 (g' V t^2)^(1/4) with V its rings'."""
    spill = spill_of(result)
    t = result.time
    inside = (t >= window[0] * spill.t_f) & (t <= window[1] * spill.t_f * (1 + 1e-9))
    values = []
    for series in (result.extent, result.diameter):
        values += power_law(t[inside], series[inside] / 2, spill.reduced, spill.oil,
                            axisymmetric)
    return Fit(values[0], values[2], values[1], values[3],
               (window[0], min(window[1], float(t[-1] / spill.t_f))))


def power_law(time: np.ndarray, half_length: np.ndarray, reduced: float, amount: float,
              axisymmetric: bool) -> list[float]:
    """[exponent, k1] of a half-length (m) against time (s): the power of t by least squares
    in log-log, and Fay's k1 of l = k1 (g' A t^2)^(1/3), or k1 (g' V t^2)^(1/4), by least
    squares in l (g' in m/s2, the amount A in m2 or V in m3)."""
    power = 0.25 if axisymmetric else 1 / 3
    scale = (reduced * amount * time**2) ** power
    exponent = np.polyfit(np.log(time), np.log(half_length), 1)[0]
    return [float(exponent), float(np.sum(half_length * scale) / np.sum(scale**2))]


def shallow_water_of(result: Result, froude: float, end: float = FIT_WINDOW[1],
                     profile_times: tuple[float, ...] = ()) -> shallow_water.Spreading:
    """The shallow-water model (pyslick.shallow_water) of a run's release: its column, its
    g', the front at `froude`, to `end` t_f, with its layer at `profile_times` (s)."""
    values = result.summary["case_values"]
    spill = spill_of(result)
    return shallow_water.release(values["column_height"], values["column_width"] / 2,
                                 spill.reduced, froude, end * spill.t_f,
                                 axisymmetric=values.get("geometry") == "axisymmetric",
                                 profile_times=profile_times)


#: The times (t_f) of the shallow-water table, and its two windows.
SHALLOW_TIMES = (1.0, 2.0, 5.0, 8.0)
SHALLOW_WINDOWS = ((2.0, 5.0), FIT_WINDOW)


def shallow_water_table(runs: dict[str, Result], froudes: dict[str, float]) -> list[str]:
    """D at SHALLOW_TIMES, its exponent over each of SHALLOW_WINDOWS and its k1 over the
    last, of the shallow-water model at each of `froudes` (label -> Fr) and of `runs`
    (label -> run, all of one spill), as rows of a table."""
    any_run = next(iter(runs.values()))
    spill = spill_of(any_run)
    axisymmetric = any_run.summary["case_values"].get("geometry") == "axisymmetric"
    header = ("| | " + " | ".join(f"D({t:g} t_f) (m)" for t in SHALLOW_TIMES) + " | "
              + " | ".join(f"exponent of D {a:g}-{b:g} t_f" for a, b in SHALLOW_WINDOWS)
              + f" | k1 of D {SHALLOW_WINDOWS[-1][0]:g}-{SHALLOW_WINDOWS[-1][1]:g} t_f |")
    lines = [header, "|---|" + "---|" * (len(SHALLOW_TIMES) + len(SHALLOW_WINDOWS) + 1)]
    for label, froude in froudes.items():
        model = shallow_water_of(any_run, froude)
        cells = [f"{2 * model.at(t * spill.t_f):.3f}" for t in SHALLOW_TIMES]
        for a, b in SHALLOW_WINDOWS:
            cells.append(f"{model.exponent(a * spill.t_f, b * spill.t_f):.3f}")
        inside = (model.time >= SHALLOW_WINDOWS[-1][0] * spill.t_f)
        k1 = power_law(model.time[inside], model.half_length[inside], spill.reduced,
                       model.amount, axisymmetric)[1]
        lines.append(f"| {label} | " + " | ".join(cells) + f" | {k1:.3f} |")
    for label, r in runs.items():
        reach = float(r.time[-1] / spill_of(r).t_f)
        cells = [f"{value_at(r, t, 'diameter'):.3f}" if t <= reach * (1 + 1e-6) else "-"
                 for t in SHALLOW_TIMES]
        for window in SHALLOW_WINDOWS:
            enough = reach >= window[1] * 0.999
            f = fit(r, window, axisymmetric) if enough else None
            cells.append(f"{f.exponent_diameter:.3f}" if f else "-")
        cells.append(f"{f.k1_diameter:.3f}" if f else "-")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines


@dataclass
class Front:
    time: float      #: s
    speed: float     #: m/s, u_N
    thickness: float  #: m, h_N
    froude: float    #: u_N / sqrt(g' h_N)


def fronts(result: Result, window: tuple[float, float] = FIT_WINDOW) -> list[Front]:
    """The front's speed, thickness and Froude number at each stored profile in `window`:
    u_N from the extent's local power law (fitted over t +- t_f/2), h_N the largest
    thickness over the outer fifth of the slick (the head; the similarity solution's
    thickness rises to the nose)."""
    spill = spill_of(result)
    profile = result.profile()
    centre = result.summary["case_values"]["spread_centre"]
    out = []
    for time in np.unique(profile["time"]):
        if not window[0] * spill.t_f <= time <= window[1] * spill.t_f * (1 + 1e-9):
            continue
        near = np.abs(result.time - time) <= 0.5 * spill.t_f
        slope = np.polyfit(np.log(result.time[near]), np.log(result.extent[near]), 1)[0]
        half_length = float(np.interp(time, result.time, result.extent)) / 2
        speed = slope * half_length / time
        rows = profile["time"] == time
        distance = np.abs(profile["x"][rows] - centre)
        head = (distance > 0.8 * half_length) & (distance <= half_length)
        if not np.any(head):
            continue
        thickness = float(profile["thickness"][rows][head].max())
        out.append(Front(float(time), float(speed), thickness,
                         float(speed / math.sqrt(spill.reduced * thickness))))
    return out


def case_value_in_words(results: dict[str, Result], name: str, unit: str, form: str,
                        before: float | None = None) -> str:
    """A case variable of a study's runs in words: its one value, or the values they have
    (`before`: its value in runs from before the variable existed)."""
    values = sorted({float(r.summary["case_values"].get(name, before))
                     for r in results.values()})
    return f" {unit}, ".join(format(v, form) for v in values) + f" {unit}"


def table_cell(value: float | None, digits: int = 3) -> str:
    """A number for a Markdown table of a study, "-" for one not measured (None or NaN)."""
    return "-" if value is None or not math.isfinite(value) else f"{value:.{digits}f}"


def value_at(result: Result, factor: float, series: str = "extent") -> float:
    """The run's extent (or D) at `factor` t_f, m."""
    spill = spill_of(result)
    return float(np.interp(factor * spill.t_f, result.time, getattr(result, series)))


def fay_planar(spill: Spill, t: np.ndarray) -> np.ndarray:
    """Fay's one-dimensional law as a diameter, 2 x 1.5 (g' A t^2)^(1/3), m."""
    return 2 * fay.coefficient("gravity_inertial", axisymmetric=False) * (
        spill.reduced * spill.area * np.asarray(t) ** 2) ** (1 / 3)


def fay_axisymmetric(spill: Spill, t: np.ndarray) -> np.ndarray:
    """Fay's axisymmetric law for the column's cylinder, 2 x 1.14 (g' V t^2)^(1/4), m."""
    return 2 * fay.coefficient("gravity_inertial") * (spill.reduced * spill.volume
                                                      * np.asarray(t) ** 2) ** 0.25


def loop_to(result: Result, factor: float) -> float:
    """The time loop (s) to `factor` t_f of a run with a fixed time step: its steps, and
    so about its time, go in proportion to t. A resumed run's loop is of the steps since
    its checkpoint, and is scaled to all of them."""
    end = result.time[-1] / spill_of(result).t_f
    steps = int(result.summary["steps"])
    since = steps - int(result.summary.get("resumed_from_step", 0))
    return result.summary["loop_time_s"] * (steps * factor / end) / since


@dataclass(frozen=True)
class Cost:
    """One run's time loop to 5 t_f against its extent's relative error there."""
    name: str
    spacing: float      #: m
    threads: int
    seconds: float      #: s, the time loop to 5 t_f
    error: float        #: |extent - extrapolated| / extrapolated
    on_front: bool      #: no other run is both faster and more accurate


def time_against_error(results: dict[str, Result], names: tuple[str, ...],
                       limit: float) -> list[Cost]:
    """The runs `names` that have results, fastest first, their extent at 5 t_f against
    the extrapolated `limit` (m), with the Pareto front (the runs no other beats in
    both)."""
    costs, best = [], float("inf")
    rows = sorted((loop_to(results[n], 5.0), abs(value_at(results[n], 5) - limit) / limit, n)
                  for n in names if n in results)
    for seconds, error, name in rows:
        r = results[name]
        costs.append(Cost(name, r.summary["case_values"]["particle_spacing"],
                          r.summary["threads"], seconds, error, error < best))
        best = min(best, error)
    return costs


def plot_profile_against(result: Result, froude: float, shape, path: Path,
                         coordinate: str = "x") -> None:
    """Each profile in the fit window as h / h_N against `coordinate` / l (h_N its own
    front's), with the similarity shape `shape(froude, xi)`, saved to `path`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    spill = spill_of(result)
    profile = result.profile()
    centre = result.summary["case_values"]["spread_centre"]
    figure, axis = plt.subplots(figsize=(6, 4))
    for front in fronts(result):
        rows = profile["time"] == front.time
        half_length = float(np.interp(front.time, result.time, result.extent)) / 2
        xi = np.abs(profile["x"][rows] - centre) / half_length
        axis.plot(xi, profile["thickness"][rows] / front.thickness, ".", ms=3,
                  label=f"t = {front.time / spill.t_f:.1f} t_f")
    xi = np.linspace(0, 1, 50)
    if math.isfinite(froude):
        axis.plot(xi, shape(froude, xi), "k", label=f"similarity, Fr = {froude:.2f}")
    axis.set_xlabel(f"{coordinate} / l")
    axis.set_ylabel("h / h_N")
    axis.set_xlim(0, 1.2)
    axis.legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)
