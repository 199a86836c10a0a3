"""The circular slick against physics: ``python -m pyslick validate --study circular`` runs
the studies of cases/circular.nml and writes their section of docs/validation.md.

The circular slick is the paper's cylinder spreading as a circle, an axisymmetric flow
run in its meridian plane (r, z), every particle a ring (docs/model.md). Its law is
Fay's axisymmetric one, l = D/2 = k1 (g' V t^2)^(1/4), V the cylinder's volume. The
studies: the resolution (dx 0.04 and 0.02 m to 8 t_f, 0.01 m to 5 t_f, the last a run of
about 75 minutes here that runs only with --long), another density ratio and
another volume, a tank twice as wide and B four times as stiff. Every figure the section
gives is computed here from the stored runs: the exponents and k1 of the extent and D,
the front's Froude number and the similarity solution's k1 and shape at it, the
shallow-water model of the same release and of each run's own layer
(pyslick.shallow_water), the observed order of the dx study, the axis against the bulk
and the particles' spacing from the snapshots, the oil's mass and volume.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import fay, shallow_water
from ..case import Case
from .. import analysis
from . import study
from ..analysis import (Fit, fronts, plot_profile_against,
                       spill_of, table_cell)
from ..convergence import grid_convergence
from ..result import Result, load_result, read_snapshot
from .study import Run, Study

ROOT = Path(__file__).resolve().parent.parent.parent
CASE = ROOT / "cases" / "circular.nml"
#: Where Fay's law is compared, in t_f; the 2-5 t_f window is the one every run reaches.
WINDOW = (2.0, 8.0)
SHORT_WINDOW = (2.0, 5.0)
#: The times of the D(t) table, in t_f.
TABLE_TIMES = (0.25, 0.5, 1.0, 2.0, 3.0, 5.0, 8.0)
#: The axis and the bulk it is compared with: radii (m) of the moving particles in each.
AXIS_BAND = (0.0, 0.12)
BULK_BAND = (0.3, 0.6)
#: Depths (m below the water level) where the axis's water flow is read: the top metre,
#: which the column's collapse and the refilling of its hollow move.
FLOW_DEPTHS = (0.2, 1.0)

#: The runs: the resolution study of the paper's spill, then another density ratio and
#: another volume (the 0.5 m column at dx = 0.02 m has as many particles per column
#: height as the 1 m column at 0.04 m, and is compared with it).
RUNS = [
    Run("circular-dx0.04", {"particle_spacing": 0.04}),
    Run("circular-dx0.02", {"particle_spacing": 0.02}),
    # To 5 t_f, the time of the convergence target: about 75 min on two cores (8 t_f: 2 h).
    Run("circular-dx0.01", {"particle_spacing": 0.01}, end_factor=5.0, long=True),
    Run("circular-oil900-dx0.04", {"particle_spacing": 0.04, "oil_density": 900.0}),
    Run("circular-column0.5", {"particle_spacing": 0.02, "column_width": 0.5,
                               "column_height": 0.5, "water_depth": 1.5, "tank_length": 3.5}),
    Run("circular-tank12-dx0.04", {"particle_spacing": 0.04, "tank_length": 12.5}),
    Run("circular-b8e4-dx0.02", {"particle_spacing": 0.02, "eos_b": 8.0e4}),
]
RESOLUTION = ("circular-dx0.04", "circular-dx0.02", "circular-dx0.01")
#: m, RESOLUTION's spacings, from RUNS.
RESOLUTION_SPACINGS = tuple(run.overrides["particle_spacing"] for name in RESOLUTION
                            for run in RUNS if run.name == name)
OTHERS = {"circular-oil900-dx0.04": "circular-dx0.04", "circular-column0.5": "circular-dx0.04"}
#: The domain study: the tank twice as wide (12 m in radius), against the 6 m one.
DOMAIN = ("circular-tank12-dx0.04", "circular-dx0.04")
#: The stiffness study: the case's B and four times it (the sound speed twice), at dx = 0.02 m.
STIFFNESS = ("circular-dx0.02", "circular-b8e4-dx0.02")


#: The snapshots, read once for the axis's table and the lattice's (a few at a time: the
#: finest run's are tens of MB each).
_snapshot = functools.lru_cache(maxsize=32)(read_snapshot)


def snapshot_every(spacing: float) -> int:
    """Steps between snapshots: about one per t_f/2 whatever the spacing (the step goes as
    dx, the particles as 1/dx^2)."""
    return int(round(1000 * (0.04 / spacing) ** 2))


def case_of(run: Run, output_root: Path) -> Case:
    """The case of one run: cases/circular.nml with the run's changes, to its end time,
    with snapshots for the axis and checkpoints to go on from."""
    case = study.case_of(run, output_root, CASE)
    return case.replace(run_name=run.name,
                        snapshot_every=snapshot_every(case.get("particle_spacing")))


def run_studies(output_root: Path = ROOT / "runs", long: bool = False,
                threads: int | None = None) -> dict[str, Result]:
    """Run (or reuse) every run, the long one only if `long`, one after the other on
    `threads` threads (None: the solver's choice); name -> Result of every run that has
    a result. A run that ended, completed or stopped by the solver's checks, is reused (its
    series up to the stop are part of what the section reports); an interrupted one goes
    on from its checkpoint."""
    from ..errors import SimulationError
    from ..batch import is_run_of, run_one

    directory = output_root / "validation"
    out = {}
    for one in RUNS:
        case = case_of(one, output_root)
        stored = directory / one.name
        ended = is_run_of(case, stored) and load_result(stored).status != "interrupted"
        if not ended:
            if one.long and not long:
                continue
            print(f"validation: running {one.name}", flush=True)
            try:
                run_one(dict(case.groups), one.name, str(CASE), threads)
            except SimulationError:
                pass   # the run keeps its results to its stop, marked with why
        out[one.name] = load_result(stored)
    return out


# ---- Analysis. ----

def axisymmetric_k1(froude: float) -> float:
    """Fay's axisymmetric coefficient of the shallow-water similarity solution whose front
    moves at u_N = Fr sqrt(g' h_N): l = k1 (g' V t^2)^(1/4), k1^4 = 16 Fr^2 / (pi (4 -
    Fr^2)) (u = r/(2t); Fr = 1 gives Fay's 1.14, sqrt 2 gives 1.50)."""
    return (16 * froude**2 / (math.pi * (4 - froude**2))) ** 0.25


def axisymmetric_shape(froude: float, xi: np.ndarray) -> np.ndarray:
    """h / h_N of that solution at r / l = xi: 1 - Fr^2/2 + Fr^2/2 xi^2."""
    return 1 - froude**2 / 2 + froude**2 / 2 * np.asarray(xi) ** 2


def t_f(result: Result) -> float:
    return spill_of(result).t_f


def fay_diameter(result: Result, t: np.ndarray) -> np.ndarray:
    """Fay's axisymmetric law for the run's oil, 2 x 1.14 (g' V t^2)^(1/4), m."""
    spill = spill_of(result)
    return 2 * fay.coefficient("gravity_inertial") * (spill.reduced * spill.oil
                                                      * np.asarray(t) ** 2) ** 0.25


def fit(result: Result, window: tuple[float, float] = WINDOW) -> Fit:
    """Exponents of the extent and of D, and k1 of l = k1 (g' V t^2)^(1/4) by least
    squares (V the run's oil), over `window` (t_f) up to the run's end."""
    return analysis.fit(result, window, axisymmetric=True)


def reached(result: Result) -> float:
    """How far the run went, in t_f."""
    return float(result.time[-1] / t_f(result))


def reaches(result: Result, factor: float) -> bool:
    """Whether the run went to `factor` t_f (its end time, rounded to
    study.END_TIME_DECIMALS, may fall that much short of the factor it ran to)."""
    return factor * t_f(result) <= result.time[-1] + 0.5 * 10.0**-study.END_TIME_DECIMALS


def value_at(result: Result, factor: float, series: str = "extent") -> float | None:
    """The extent (or D) at `factor` t_f, m; None past the run's end."""
    if not reaches(result, factor):
        return None
    return analysis.value_at(result, factor, series)


def froude(result: Result, window: tuple[float, float] = WINDOW) -> tuple[float, int]:
    """The front's mean Froude number over the profiles in `window`, and their number."""
    front = fronts(result, window)
    if not front:
        return float("nan"), 0
    return float(np.mean([f.froude for f in front])), len(front)


def shape_misfit(result: Result, window: tuple[float, float] = WINDOW) -> list[tuple[float, float]]:
    """(t / t_f, rms of h/h_N - the similarity shape at the run's mean Fr over 0.1 < r/l <
    0.8) of each profile in `window`; h_N of each profile's own front."""
    spill = spill_of(result)
    fr, _ = froude(result, window)
    profile = result.profile()
    centre = result.summary["case_values"]["spread_centre"]
    out = []
    for front in fronts(result, window):
        rows = profile["time"] == front.time
        half = float(np.interp(front.time, result.time, result.extent)) / 2
        xi = np.abs(profile["x"][rows] - centre) / half
        inside = (xi > 0.1) & (xi < 0.8)
        misfit = profile["thickness"][rows][inside] / front.thickness \
            - axisymmetric_shape(fr, xi[inside])
        out.append((front.time / spill.t_f, float(np.sqrt(np.mean(misfit**2)))))
    return out


@dataclass
class AxisRow:
    time: float                 #: t / t_f
    speed_axis: float           #: m/s, rms speed of the moving particles on the axis
    speed_bulk: float           #: m/s, and in the bulk
    density_axis: float         #: rms relative density deviation from the depth's median
    density_bulk: float
    oil_depth_axis: float       #: m, the deepest oil on the axis below the water level
    #: The kernel sums (kernel_sums) of the submerged oil on the axis, median and 90 %
    #: quantile, and the 90 % quantile of the water's there (nan: none there, or a
    #: snapshot without the particles' masses).
    sum_oil: float = math.nan
    sum_oil_high: float = math.nan
    sum_water_high: float = math.nan
    #: m/s, the mean vertical velocity of the water at FLOW_DEPTHS on the axis and in the
    #: bulk (a flow down the axis: negative on it), and Pa, the median of its pressure less
    #: the bulk water's median at the same depth (within 0.1 m): a ring of the axis whose
    #: density drifted shows as a pressure away from its neighbours'.
    vz_water_axis: float = math.nan
    vz_water_bulk: float = math.nan
    pressure_water_axis: float = math.nan


def kernel_sums(radius: np.ndarray, height: np.ndarray, area: np.ndarray, h: float,
                kernel: str, chosen: np.ndarray) -> np.ndarray:
    """S_a = sum_b A_b W(|x_a - x_b|, h) in the meridian plane for the particles `chosen`
    (indices), b every particle (radius, height in m; A its area there, m / (2 pi r rho),
    m2) and the mirror image of every one within a support of the axis, a itself
    included; the solver's kernel. About 1 where the particles' densities agree with
    their spacing (1.01 on the starting lattice with Wendland C2 at h = 1.3 dx); a
    particle whose density drifted low, its area too large for the room it has, raises
    its own and its neighbours' sums. Only for particles more than a support from the
    free surface and the walls, which the sum does not see."""
    from scipy.spatial import cKDTree
    from .._probes import slick_probes

    kind = int(slick_probes.kernel_number(kernel))
    near = radius < 2 * h
    points = np.vstack([np.column_stack([radius, height]),
                        np.column_stack([-radius[near], height[near]])])
    areas = np.concatenate([area, area[near]])
    if len(chosen) == 0:
        return np.empty(0)
    lists = cKDTree(points).query_ball_point(points[chosen], 2 * h)
    owner = np.repeat(np.arange(len(chosen)), [len(one) for one in lists])
    neighbour = np.concatenate([np.asarray(one, dtype=int) for one in lists])
    distance = np.hypot(*(points[neighbour] - points[np.asarray(chosen)[owner]]).T)
    w, _ = slick_probes.kernel_pairs(kind, 2, distance, np.full(len(distance), h))
    return np.bincount(owner, weights=areas[neighbour] * w, minlength=len(chosen))


def axis_rows(result: Result) -> list[AxisRow]:
    """The axis against the bulk at every snapshot: rms speed, rms density deviation (of
    each particle from the median density of its phase's bulk particles in its 0.1 m band
    of depth), how deep oil reaches on the axis (a jet down the axis carries it there),
    whether the densities on the axis still agree with the particles' spacing (the
    kernel sums of its submerged particles), and how the water near the top moves and
    presses on the axis against the bulk (a flow down the axis, a pressure short of the
    bulk's at the same depth)."""
    values = result.summary["case_values"]
    axis, level = values["column_centre"], values["water_depth"]
    h = values["smoothing_ratio"] * values["particle_spacing"]
    out = []
    for path in sorted(result.directory.glob("snapshot_*.vtk")):
        time, points, fields = _snapshot(path)
        phase = fields["phase"].astype(int)
        oil_phase, water_phase = result.spreading_phase, result.phase_number("water")
        moving = (phase == oil_phase) | (phase == water_phase)
        radius = points[:, 0] - axis
        on_axis = moving & (radius >= AXIS_BAND[0]) & (radius < AXIS_BAND[1])
        bulk = moving & (radius >= BULK_BAND[0]) & (radius < BULK_BAND[1])
        speed = np.hypot(*fields["velocity"][:, :2].T)
        band = np.floor(points[:, 1] / 0.1).astype(int)
        deviation = np.full(len(radius), np.nan)
        excess = np.full(len(radius), np.nan)
        for one in (oil_phase, water_phase):
            of_bulk = bulk & (phase == one)
            for depth in np.unique(band[of_bulk]):
                layer = of_bulk & (band == depth)
                here = (on_axis | bulk) & (phase == one) & (band == depth)
                deviation[here] = fields["density"][here] / np.median(fields["density"][layer]) - 1
                excess[here] = fields["pressure"][here] - np.median(fields["pressure"][layer])
        oil = on_axis & (phase == oil_phase)
        row = AxisRow(time / t_f(result), _rms(speed[on_axis]), _rms(speed[bulk]),
                      _rms(deviation[on_axis]), _rms(deviation[bulk]),
                      float(level - points[oil, 1].min()) if np.any(oil) else 0.0)
        below_level = level - points[:, 1]
        flowing = (phase == water_phase) & (below_level > FLOW_DEPTHS[0]) & (below_level < FLOW_DEPTHS[1])
        if np.any(flowing & on_axis) and np.any(flowing & bulk):
            row.vz_water_axis = float(np.mean(fields["velocity"][flowing & on_axis, 1]))
            row.vz_water_bulk = float(np.mean(fields["velocity"][flowing & bulk, 1]))
            row.pressure_water_axis = float(np.nanmedian(excess[flowing & on_axis]))
        submerged = on_axis & (points[:, 1] < level - 2 * h) & (points[:, 1] > 2 * h)
        if "mass" in fields and np.any(submerged):
            area = fields["mass"] / (2 * math.pi * radius * fields["density"])
            sums = kernel_sums(radius, points[:, 1], area, h, values["kernel"],
                               np.flatnonzero(submerged))
            of_oil, of_water = sums[phase[submerged] == 1], sums[phase[submerged] == 2]
            if of_oil.size:
                row.sum_oil = float(np.median(of_oil))
                row.sum_oil_high = float(np.quantile(of_oil, 0.9))
            if of_water.size:
                row.sum_water_high = float(np.quantile(of_water, 0.9))
        out.append(row)
    return out


@dataclass
class LatticeRow:
    time: float                 #: t / t_f
    water_median: float         #: the water's nearest-neighbour distance over dx: median
    water_low: float            #: and its 10 % quantile
    oil_median: float           #: the same of the oil (its rings thin as they spread)
    oil_low: float


def lattice_rows(result: Result) -> list[LatticeRow]:
    """How the particles keep their spacing, at every snapshot: each moving particle's
    distance to the nearest of its own phase, over dx (1 on the starting lattice). A
    kernel that lets particles pair shows it as a median near 0.4-0.5."""
    from scipy.spatial import cKDTree

    spacing = result.summary["case_values"]["particle_spacing"]
    out = []
    for path in sorted(result.directory.glob("snapshot_*.vtk")):
        time, points, fields = _snapshot(path)
        phase = fields["phase"].astype(int)
        values = []
        for one in (result.phase_number("water"), result.spreading_phase):
            own = points[phase == one, :2]
            distance, _ = cKDTree(own).query(own, k=2)
            nearest = distance[:, 1] / spacing
            values += [float(np.median(nearest)), float(np.quantile(nearest, 0.1))]
        out.append(LatticeRow(time / t_f(result), *values))
    return out


def _rms(values: np.ndarray) -> float:
    finite = values[np.isfinite(values)]
    return float(np.sqrt(np.mean(finite**2))) if finite.size else float("nan")


def oil_volume(result: Result) -> tuple[float, float, float]:
    """The oil's volume at the run's end, the sum of its rings' m / rho, the same at the
    oil's rest density (what the lattice placed: its mass over rho_o), and the cylinder's
    pi R^2 H, in m3."""
    p = result.particles
    oil = (p["phase"] == result.spreading_phase) & (p["fixed"] == 0)
    spill = spill_of(result)
    return float(np.sum(p["mass"][oil] / p["density"][oil])), spill.oil, spill.volume


# ---- The section of docs/validation.md. ----

def section(results: dict[str, Result], figures: Path) -> list[str]:  # noqa: C901
    """The circular slick's section of docs/validation.md from its runs."""
    base = results["circular-dx0.02"] if "circular-dx0.02" in results else next(iter(results.values()))
    spill = spill_of(base)
    lines = [
        "# The circular slick against physics",
        "",
        "Written by `python -m pyslick validate --study circular` from the runs it keeps in "
        "`runs/validation/` (`--long` adds the dx = 0.01 m run, to 5 t_f). The circular slick is "
        "`cases/circular.nml`: the paper's cylinder (1 m across, 1 m high, 850 kg/m3) "
        "floating in moving water 3 m deep, released at t = 0, spreading over a round tank "
        "6 m in radius, run in its meridian plane as rings about the axis (docs/model.md, "
        "\"The circular slick\"). Its law is Fay's axisymmetric one, l = D/2 = k1 (g' V "
        f"t^2)^(1/4), with V the oil the run has, {spill.oil:.4f} m3 at rest density (the "
        f"cylinder's {spill.volume:.4f} m3 at rest, which the lattice's rings fill: the oil at rest is "
        f"compressed by its own weight); t_f = {spill.t_f:.4f} s, g' = {spill.reduced:.4f} m/s2. D and the extent are diameters of the circle (the "
        "extent where the oil is thicker than 2 cm). Runs that stopped keep their results "
        "to the stop, and are reported as far as they went.",
        "",
        "## Spreading against Fay's axisymmetric law",
        "",
        "| run | dx (m) | status | reached (t_f) | "
        + " | ".join(f"D({t:g} t_f) (m)" for t in TABLE_TIMES) + " |",
        "|---|---|---|---|" + "---|" * len(TABLE_TIMES),
    ]
    fay_row = [float(fay_diameter(base, t * spill.t_f)) for t in TABLE_TIMES]
    for name in RESOLUTION:
        if name not in results:
            continue
        r = results[name]
        lines.append(f"| {name} | {r.summary['case_values']['particle_spacing']:g} | {r.status} | "
                     f"{reached(r):.2f} | "
                     + " | ".join(table_cell(value_at(r, t, "diameter")) for t in TABLE_TIMES) + " |")
    nominal = 2 * fay.coefficient("gravity_inertial") * (spill.reduced * spill.volume
                                                         * spill.t_f**2) ** 0.25
    lines += ["| Fay, k1 = 1.14 | | | | " + " | ".join(f"{v:.3f}" for v in fay_row) + " |", "",
              f"Fay's law for the nominal cylinder gives D(t_f) = {nominal:.3f} m (for the run's "
              f"oil {fay_row[TABLE_TIMES.index(1.0)]:.3f} m).", ""]
    lines += ["The fits, of the extent and of D, over 2-5 t_f and over 2-8 t_f (as far as the "
              "run went); the front's Froude number Fr = u_N / sqrt(g' h_N) over the profiles "
              "from 2 t_f (u_N from the extent's local power law, h_N the head's largest "
              "thickness), and the k1 of the axisymmetric similarity solution at it, k1^4 = "
              "16 Fr^2 / (pi (4 - Fr^2)) (derived here from the shallow-water equations with "
              "u = r/(2t): h/h_N = 1 - Fr^2/2 + (Fr^2/2)(r/l)^2; Fr = 1 gives Fay's 1.14, "
              "sqrt 2 gives 1.50).", "",
              "| run | window (t_f) | exponent (extent, D) | k1 (extent, D) | Fr (profiles) | similarity k1 at Fr | k1 of the extent against it |",
              "|---|---|---|---|---|---|---|"]
    for name in RESOLUTION:
        if name not in results:
            continue
        r = results[name]
        # 2-5 t_f and 2-8 t_f as far as the run went (a run stopped before 2.5 t_f has no
        # fit; one stopped before 5 t_f only the first).
        if reached(r) < 1.25 * SHORT_WINDOW[0]:
            lines.append(f"| {name} | stopped at {reached(r):.2f} t_f | - | - | - | - | - |")
            continue
        for window in (SHORT_WINDOW, WINDOW):
            if window is WINDOW and reached(r) <= SHORT_WINDOW[1] * 1.001:
                continue
            f = fit(r, window)
            fr, count = froude(r, window)
            similar = axisymmetric_k1(fr) if math.isfinite(fr) else float("nan")
            lines.append(f"| {name} | {f.window[0]:g}-{f.window[1]:.2f} | {f.exponent_extent:.3f}, "
                         f"{f.exponent_diameter:.3f} | {f.k1_extent:.3f}, {f.k1_diameter:.3f} | "
                         f"{table_cell(fr)} ({count}) | {table_cell(similar)} | "
                         f"{100 * (f.k1_extent / similar - 1):+.1f} % |")
    lines += _layer_in_particles(results)
    model_froude = _model_froude(results)
    lines += ["", "![D(t) and the extent against Fay's axisymmetric law](circular_spread.png)", ""]
    _plot_spread(results, figures / "circular_spread.png", model_froude)
    lines += _shallow_water(results, model_froude)

    lines += _convergence(results)
    lines += _axis(results)
    lines += _lattice(results)
    lines += _shape(results, figures, model_froude)
    lines += _others(results)
    lines += _domain(results)
    lines += _stiffness(results)
    lines += _conservation(results)
    return lines


#: When the layer's thickness is read, in t_f: the fit windows' ends and between.
LAYER_TIMES = (2.0, 3.0, 5.0, 8.0)


def mean_thickness(result: Result, factor: float) -> float | None:
    """The oil's mean thickness (m) at `factor` t_f: its volume at rest density over the
    extent's circle, V / (pi (extent/2)^2); None if the run did not get there."""
    extent = value_at(result, factor)
    return None if extent is None else spill_of(result).oil / (math.pi * (extent / 2) ** 2)


def _layer_in_particles(results: dict[str, Result]) -> list[str]:
    lines = ["", "The layer the fits see, in particles: the oil's mean thickness over the "
             "extent's circle, V / (pi (extent/2)^2), over dx. A kernel needs about 2h = "
             "2.6 dx of fluid under the surface; where the mean is below that, much of the "
             "extent is a film one or two particles thick, which the sums do not resolve: "
             "its spreading is set by dx more than by the layer's hydrostatics (the "
             "convergence below has the extent at 8 t_f against dx).", "",
             "| run | " + " | ".join(f"{t:g} t_f" for t in LAYER_TIMES) + " |",
             "|---|" + "---|" * len(LAYER_TIMES)]
    for name in (n for n in RESOLUTION if n in results):
        r = results[name]
        spacing = r.summary["case_values"]["particle_spacing"]
        cells = []
        for t in LAYER_TIMES:
            h = mean_thickness(r, t)
            cells.append("-" if h is None else f"{h / spacing:.1f} ({1000 * h:.0f} mm)")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return lines


def _model_froude(results: dict[str, Result]) -> dict[str, float]:
    """The fronts the shallow-water model is run with: Fay's (Fr = 1) and the front's mean
    Fr over 2-5 t_f of the finest run of the dx study that has one."""
    froudes = {"shallow water, Fr = 1 (Fay's k1)": 1.0}
    for name in reversed(RESOLUTION):
        if name in results and reached(results[name]) >= SHORT_WINDOW[1] * 0.999:
            fr, _ = froude(results[name], SHORT_WINDOW)
            if math.isfinite(fr):
                froudes[f"shallow water, Fr = {fr:.3f} ({name}, 2-5 t_f)"] = fr
                break
    return froudes


#: Where the shallow-water model takes up a run's own state, in t_f: late enough that
#: the layer is shallow, early in the fitting window.
HANDOVER = 3.0


def shallow_water_from(result: Result, froude: float, factor: float = HANDOVER,
                       end: float = WINDOW[1], profile_times: tuple[float, ...] = ()
                       ) -> shallow_water.Spreading | None:
    """The shallow-water model (pyslick.shallow_water) started from the run's own layer at
    the stored profile nearest `factor` t_f that has a snapshot at the same step, run to
    `end` t_f with its front at `froude` and its layer at `profile_times` (s); None if no
    profile has one. The cells are the profile's bins out to the last with oil (thickness
    at least 0.1 mm, so that none is empty), each node's velocity the mean radial velocity
    of the oil particles in the bins beside it (the snapshots hold no masses, so the mean
    is by particle)."""
    spill = spill_of(result)
    profile = result.profile()
    snapshots = {}
    for path in result.directory.glob("snapshot_*.vtk"):
        snapshots[path] = _snapshot(path)[0]
    times = np.unique(profile["time"])
    pairs = [(t, path) for t in times for path, ts in snapshots.items()
             if abs(ts - t) <= 1e-7 * max(t, 1.0)]   # the snapshot's header has 9 digits
    if not pairs:
        return None
    start, path = min(pairs, key=lambda pair: abs(pair[0] - factor * spill.t_f))
    if start >= end * spill.t_f:
        return None
    centre = result.summary["case_values"]["spread_centre"]
    rows = profile["time"] == start
    radius = profile["x"][rows] - centre
    thickness = profile["thickness"][rows]
    width = float(np.median(np.diff(radius)))
    inside = radius > -width / 2
    radius, thickness = radius[inside], thickness[inside]
    last = int(np.max(np.nonzero(thickness > 0)[0]))
    edges = np.concatenate([[0.0], radius[:last + 1] + width / 2])
    _, points, fields = _snapshot(path)
    oil = fields["phase"] == result.spreading_phase
    oil_radius, oil_speed = points[oil, 0] - centre, fields["velocity"][oil, 0]
    bin_of = np.digitize(oil_radius, edges) - 1
    speeds = np.array([oil_speed[bin_of == k].mean() if np.any(bin_of == k) else np.nan
                       for k in range(last + 1)])
    known = np.isfinite(speeds)
    middle = 0.5 * (edges[1:] + edges[:-1])
    speeds = np.interp(middle, middle[known], speeds[known])
    velocity = np.concatenate([[0.0], np.interp(edges[1:], middle, speeds)])
    return shallow_water.spread(edges, np.maximum(thickness[:last + 1], 1e-4), velocity,
                                float(start), spill.reduced, froude, end * spill.t_f,
                                profile_times=profile_times)


def _shallow_water(results: dict[str, Result], froudes: dict[str, float]) -> list[str]:
    runs = {name: results[name] for name in RESOLUTION if name in results}
    lines = ["## The shallow-water model of the same release", "",
            "`pyslick.shallow_water` solves the layer's depth-averaged equations on deep, "
            "still water from the column at rest, its front at u_N = Fr sqrt(g' h_N) "
            "(Rottman & Simpson 1983): tests/test_shallow_water.py has its slumping against "
            "the dam break's exact speed and its late times against the similarity solution "
            "above. It is what hydrostatic spreading of this release does over the windows "
            "the runs are fitted on, the reference for an exponent over a finite window. "
            "It is hydrostatic from the first instant, where the column, twice as high as "
            "its radius, is not, and its water is deep and still, where the runs' moves: "
            "before about 2 t_f it models the collapse rather than checks it.", ""] \
        + analysis.shallow_water_table(runs, froudes) + [""]
    label, fr = list(froudes.items())[-1]
    rows = []
    for name, r in runs.items():
        if not reaches(r, WINDOW[1]):
            continue
        model = shallow_water_from(r, fr)
        if model is None:
            continue
        spill = spill_of(r)
        inside = (r.time >= model.start_time) & (r.time <= WINDOW[1] * spill.t_f * (1 + 1e-9))
        run_exponent = np.polyfit(np.log(r.time[inside]), np.log(r.diameter[inside]), 1)[0]
        rows.append(f"| {name} | {model.start_time / spill.t_f:.2f} | "
                    f"{2 * model.half_length[0]:.3f}, "
                    f"{float(np.interp(model.start_time, r.time, r.diameter)):.3f} | "
                    + " | ".join(("-" if t * spill.t_f < model.start_time else
                                  f"{2 * model.at(t * spill.t_f):.3f}")
                                 + f", {value_at(r, t, 'diameter'):.3f}" for t in (5.0, WINDOW[1]))
                    + f" | {model.exponent(model.start_time, WINDOW[1] * spill.t_f):.3f}, "
                    f"{run_exponent:.3f} |")
    if rows:
        lines += [f"The same model taken up from each run's own layer at the stored profile "
                  f"nearest {HANDOVER:g} t_f that has a snapshot at its step (the profile's "
                  "bins as cells, the oil particles' mean radial velocity in each; "
                  f"{label.split(', ', 1)[1]}), to {WINDOW[1]:g} t_f, against the run: how "
                  "far the run's spreading after that is the hydrostatic spreading of its own "
                  "state.", "",
                  "| run | from (t_f) | D there: model, run (m) | D(5 t_f): model, run (m) | "
                  f"D({WINDOW[1]:g} t_f): model, run (m) | exponent of D to {WINDOW[1]:g} "
                  "t_f: model, run |", "|---|---|---|---|---|---|"] + rows + [""]
    return lines


#: Where the dx study compares the extent, in t_f: at the end of the gravity-inertial
#: phase, late in the window and at its end.
CONVERGENCE_TIMES = (1.0, 5.0, 8.0)


def _convergence(results: dict[str, Result]) -> list[str]:
    names = [n for n in RESOLUTION if n in results]
    lines = ["## Convergence", "",
             "The extent at "
             + ", ".join("t_f" if t == 1 else f"{t:g} t_f" for t in CONVERGENCE_TIMES)
             + " of each run that reached it, and its change "
             "from the next coarser run (the extent is read off the thickness profile's "
             "bins, 2 dx wide: one bin is 1-2 % of it at t_f):", "",
             "| run | dx (m) | reached (t_f) | "
             + " | ".join(f"extent({t:g} t_f) (m) | change" for t in CONVERGENCE_TIMES) + " |",
             "|---|---|---|" + "---|---|" * len(CONVERGENCE_TIMES)]
    extents = {t: [value_at(results[n], t) for n in names] for t in CONVERGENCE_TIMES}
    for k, name in enumerate(names):
        r = results[name]
        cells = []
        for t in CONVERGENCE_TIMES:
            e = extents[t]
            change = "-" if k == 0 or e[k] is None or e[k - 1] is None \
                else f"{100 * (e[k] / e[k - 1] - 1):+.1f} %"
            cells.append(f"{table_cell(e[k])} | {change}")
        lines.append(f"| {name} | {r.summary['case_values']['particle_spacing']:g} | "
                     f"{reached(r):.2f} | " + " | ".join(cells) + " |")
    lines.append("")
    for t in CONVERGENCE_TIMES:
        e = extents[t]
        if len(e) < 3 or any(v is None for v in e):
            why = [f"{n} did not reach it" for n, v in zip(names, e) if v is None] + \
                [f"{n} not run" for n in RESOLUTION if n not in results]
            lines += [f"At {t:g} t_f: no observed order ({'; '.join(why)}).", ""]
        elif e[0] == e[1] == e[2]:
            lines += [f"At {t:g} t_f the three extents are the same.", ""]
        elif (c := grid_convergence(RESOLUTION_SPACINGS, e)).extrapolated is None:
            lines += [f"At {t:g} t_f the three extents do not converge monotonically "
                      f"({c.verdict}): no observed order.", ""]
        else:
            limit, order = c.extrapolated, c.order
            lines += [f"At {t:g} t_f: observed order {order:.2f}, extrapolated value "
                      f"{limit:.3f} m (Celik et al. 2008; fine GCI {100 * c.gci_fine:.1f} %), "
                      f"the finest run {100 * (e[2] / limit - 1):+.1f} % off it."]
            if order < 1:
                lines[-1] += (" An order below one says the runs are not yet in the "
                              "asymptotic range: the value is an estimate, not a bound.")
            lines.append("")
            if t == 5.0:
                lines += _time_against_error(results, limit)
    return lines


def _time_against_error(results: dict[str, Result], limit: float) -> list[str]:
    lines = ["Time against error at 5 t_f: each run's time loop to 5 t_f as it ran in the "
             "study (on the threads shown, one run at a time; a run to 8 t_f "
             "is counted 5/8 of its loop, its time step being fixed), and its extent's "
             "error against Richardson's value (* on the Pareto front):", "",
             "| run | dx (m) | threads | loop to 5 t_f (s) | particle-steps/s | extent error |",
             "|---|---|---|---|---|---|"]
    for c in analysis.time_against_error(results, RESOLUTION, limit):
        lines.append(f"| {c.name}{' *' if c.on_front else ''} | {c.spacing:g} | {c.threads} | "
                     f"{c.seconds:.0f} | {results[c.name].particle_steps_per_second:.3g} | "
                     f"{100 * c.error:.1f} % |")
    return lines + [""]


def _axis(results: dict[str, Result]) -> list[str]:
    lines = ["## The axis", "",
             f"The moving particles on the axis (r < {AXIS_BAND[1]:g} m) against those of "
             f"the bulk ({BULK_BAND[0]:g} m < r < {BULK_BAND[1]:g} m) at each snapshot: rms "
             "speed, rms deviation of the density from the median of the bulk's particles of "
             "the same phase at the same depth (within 0.1 m), the depth below the water "
             "level of the deepest oil on the axis (the slick's own thickness there is under "
             "0.3 m after 2 t_f: oil deeper than that has been carried down), and the kernel "
             "sums S = sum_b A_b W_ab of the submerged particles on the axis (A the area "
             "in the meridian plane, m / (2 pi r rho)): 1.01 on the starting lattice, "
             "larger where densities drifted below what the particles' spacing gives them "
             "(oil: median and 90 % quantile; water: 90 % quantile); and the water "
             f"{FLOW_DEPTHS[0]:g}-{FLOW_DEPTHS[1]:g} m below the water level, where the "
             "column's hollow refills: its mean vertical velocity on the axis and in the "
             "bulk, and its pressure on the axis less the bulk's at the same depth (median).", "",
             "| run | t / t_f | speed, axis (m/s) | speed, bulk (m/s) | density, axis | density, bulk | deepest oil on the axis (m) | S of the oil | S of the oil, 90 % | S of the water, 90 % | water's v_z, axis (m/s) | water's v_z, bulk (m/s) | water's P, axis less bulk (Pa) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name in RESOLUTION:
        if name not in results:
            continue
        for row in axis_rows(results[name]):
            lines.append(f"| {name} | {row.time:.2f} | {row.speed_axis:.3f} | {row.speed_bulk:.3f} | "
                         f"{100 * row.density_axis:.2f} % | {100 * row.density_bulk:.2f} % | "
                         f"{row.oil_depth_axis:.2f} | {table_cell(row.sum_oil, 2)} | "
                         f"{table_cell(row.sum_oil_high, 2)} | {table_cell(row.sum_water_high, 2)} | "
                         f"{table_cell(row.vz_water_axis)} | {table_cell(row.vz_water_bulk)} | "
                         f"{table_cell(row.pressure_water_axis, 0)} |")
    return lines + [""]


def _lattice(results: dict[str, Result]) -> list[str]:
    lines = ["## The lattice", "",
             "Each moving particle's distance to the nearest particle of its own phase, over "
             "dx, at each snapshot (1 on the starting lattice; the oil's rings thin as they "
             "spread, so its spacing falls as the slick does). A kernel that lets particles "
             "pair shows a median near 0.4-0.5: the cubic spline did "
             "(docs/model.md, the circular slick's kernel), the Wendland C2 kernel of the case "
             "does not.",
             "", "| run | t / t_f | water: median | water: 10 % | oil: median | oil: 10 % |",
             "|---|---|---|---|---|---|"]
    for name in RESOLUTION:
        if name not in results:
            continue
        for row in lattice_rows(results[name]):
            lines.append(f"| {name} | {row.time:.2f} | {row.water_median:.2f} | "
                         f"{row.water_low:.2f} | {row.oil_median:.2f} | {row.oil_low:.2f} |")
    return lines + [""]


def _domain(results: dict[str, Result]) -> list[str]:
    if not all(name in results for name in DOMAIN):
        return []
    late = [t for t in TABLE_TIMES if t >= SHORT_WINDOW[0]]
    lines = ["## The tank", "",
             "The same spill at dx = 0.04 m in a tank twice as wide (12 m in radius, the "
             "wall twice as far), against the case's 6 m: how much the wall changes the "
             "spreading, and from when.", "",
             "| run | status | reached (t_f) | "
             + " | ".join(f"D({t:g} t_f) (m)" for t in late) +
             " | exponent of D, 2-5 t_f | exponent of D, 2-8 t_f | k1 of D, 2-8 t_f |",
             "|---|---|---|" + "---|" * len(late) + "---|---|---|"]
    for name in DOMAIN:
        r = results[name]
        short, whole = fit(r, SHORT_WINDOW), fit(r, WINDOW)
        lines.append(f"| {name} | {r.status} | {reached(r):.2f} | "
                     + " | ".join(table_cell(value_at(r, t, "diameter")) for t in late)
                     + f" | {short.exponent_diameter:.3f} | {whole.exponent_diameter:.3f} | "
                       f"{whole.k1_diameter:.3f} |")
    return lines + [""]


def _stiffness(results: dict[str, Result]) -> list[str]:
    if not all(name in results for name in STIFFNESS):
        return []
    times = (1.0, SHORT_WINDOW[1], WINDOW[1])
    lines = ["## The equation of state's stiffness", "",
             "The case's B against four times it (the sound speed twice; the water's c0 = "
             "sqrt(7 B / rho_w)) at dx = 0.02 m: how much the weak compressibility is part "
             "of the answer.", "",
             "| run | B (Pa) | water's c0 (m/s) | reached (t_f) | "
             + " | ".join(f"extent({t:g} t_f) (m)" for t in times) + " | "
             + " | ".join(f"D({t:g} t_f) (m)" for t in times)
             + " | exponent 2-8 t_f (extent, D) |",
             "|---|---|---|---|" + "---|" * (2 * len(times)) + "---|"]
    for name in STIFFNESS:
        r = results[name]
        values = r.summary["case_values"]
        c0 = math.sqrt(values["eos_gamma"] * values["eos_b"] / values["water_density"])
        f = fit(r, WINDOW)
        lines.append(f"| {name} | {values['eos_b']:g} | {c0:.1f} | {reached(r):.2f} | "
                     + " | ".join(table_cell(value_at(r, t)) for t in times) + " | "
                     + " | ".join(table_cell(value_at(r, t, "diameter")) for t in times)
                     + f" | {f.exponent_extent:.3f}, {f.exponent_diameter:.3f} |")
    return lines + [""]


def _shape(results: dict[str, Result], figures: Path, froudes: dict[str, float]) -> list[str]:
    name = "circular-dx0.02" if "circular-dx0.02" in results else RESOLUTION[0]
    r = results[name]
    fr, _ = froude(r)
    misfit = shape_misfit(r)
    lines = ["## The thickness profile", "",
             f"h(r) of {name} against the similarity shape h/h_N = 1 - Fr^2/2 + (Fr^2/2)(r/l)^2 "
             f"at the run's mean Fr = {table_cell(fr)} (h_N each profile's own head): the rms of "
             "the difference over 0.1 < r/l < 0.8.", "",
             "| t / t_f | rms of h/h_N - shape |", "|---|---|"]
    lines += [f"| {t:.2f} | {m:.3f} |" for t, m in misfit]
    lines += ["", "![The thickness profile against the similarity shape](circular_profile.png)", ""]
    plot_profile_against(r, fr, axisymmetric_shape, figures / "circular_profile.png", "r")
    return lines + _shape_against_model(r, name, froudes, figures)


#: Where the runs' layer is set against the shallow-water model's, in t_f.
MODEL_PROFILE_TIMES = (2.0, 3.0, 5.0, 8.0)


def _layer_figures(radius: np.ndarray, thickness: np.ndarray, front: float) -> tuple[float, ...]:
    """(mean h within 0.1 m of the axis, mean h over 0.2-0.8 of the front's radius, the
    head's largest h over its outer fifth), m, of a layer given at radii (m)."""
    def mean(inside):
        return float(np.mean(thickness[inside])) if np.any(inside) else float("nan")
    head = (radius > 0.8 * front) & (radius <= front)
    return (mean(radius < 0.1), mean((radius > 0.2 * front) & (radius < 0.8 * front)),
            float(np.max(thickness[head])) if np.any(head) else float("nan"))


def _shape_against_model(r: Result, name: str, froudes: dict[str, float],
                         figures: Path) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    spill = spill_of(r)
    label, fr = list(froudes.items())[-1]
    profile = r.profile()
    centre = r.summary["case_values"]["spread_centre"]
    stored = np.unique(profile["time"])
    times = sorted({float(stored[np.argmin(np.abs(stored - f * spill.t_f))])
                    for f in MODEL_PROFILE_TIMES if reaches(r, f)})
    model = analysis.shallow_water_of(r, fr, max(WINDOW[1], times[-1] / spill.t_f),
                                        profile_times=tuple(times))
    lines = ["The same profiles against the shallow-water model of the release (above; "
             f"{label.split(', ', 1)[1]}) at the same times: the front's radius "
             "(the run's extent / 2), the mean thickness within 0.1 m of the axis and over "
             "0.2-0.8 of the front's radius, and the head's largest over its outer fifth.", "",
             "| t / t_f | front (m): run, model | h at the axis (mm): run, model | "
             "h over 0.2-0.8 (mm): run, model | head h_N (mm): run, model |",
             "|---|---|---|---|---|"]
    figure, axis = plt.subplots(figsize=(7, 4))
    for k, time in enumerate(times):
        rows = profile["time"] == time
        radius = profile["x"][rows] - centre
        thickness = profile["thickness"][rows]
        front = float(np.interp(time, r.time, r.extent)) / 2
        nodes, cells = model.profiles[time]
        middle = 0.5 * (nodes[1:] + nodes[:-1])
        run_h = _layer_figures(radius, thickness, front)
        model_h = _layer_figures(middle, cells, float(nodes[-1]))
        lines.append(f"| {time / spill.t_f:.2f} | {front:.3f}, {nodes[-1]:.3f} | "
                     + " | ".join(f"{1000 * a:.1f}, {1000 * b:.1f}"
                                  for a, b in zip(run_h, model_h)) + " |")
        axis.plot(radius, thickness, ".", ms=3, color=f"C{k}",
                  label=f"{name}, t = {time / spill.t_f:.1f} t_f")
        axis.plot(np.append(middle, nodes[-1]), np.append(cells, cells[-1]), "-",
                  color=f"C{k}", lw=1)
    axis.set_xlabel("r (m)")
    axis.set_ylabel("h (m)")
    axis.set_ylim(0, 0.25)
    axis.set_title(f"Thickness: the run (dots) and the shallow-water model (lines), {label}",
                   fontsize=8)
    axis.legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(figures / "circular_profile_model.png", dpi=120)
    plt.close(figure)
    return lines + ["", "![The thickness profile against the shallow-water model]"
                    "(circular_profile_model.png)", ""]


def _others(results: dict[str, Result]) -> list[str]:
    lines = ["## Another density ratio and another volume", "",
             "Over 2-5 t_f of each spill's own t_f, against the paper's spill at the same "
             "particles per column height (dx = 0.04 m).", "",
             "| run | status | reached (t_f) | exponent of the extent | k1 of the extent | against the paper's spill |",
             "|---|---|---|---|---|---|"]
    for name, reference in OTHERS.items():
        if name not in results or reference not in results:
            continue
        f, g = fit(results[name], SHORT_WINDOW), fit(results[reference], SHORT_WINDOW)
        lines.append(f"| {name} | {results[name].status} | {reached(results[name]):.2f} | "
                     f"{f.exponent_extent:.3f} | {f.k1_extent:.3f} | "
                     f"{100 * (f.k1_extent / g.k1_extent - 1):+.1f} % |")
    return lines + [""]


def _conservation(results: dict[str, Result]) -> list[str]:
    lines = ["## Conservation and cost", "",
             "Each particle's ring mass is constant and a split halves it exactly, so each "
             "phase's mass is constant to round-off (tests/test_axisymmetric.py checks 1e-12, "
             "splits included). The oil's volume at the end, its rings' m / rho, against the "
             "same at rest density (the oil the lattice placed; the difference is the oil's "
             "mean density change) and the cylinder's; and each run's time loop as it ran "
             "here, the runs one after the other or beside others on two cores (a run's own "
             "speed on an idle machine is benchmarks/circular_cost.py's, in docs/performance.md):", "",
             "| run | oil volume at the end (m3) | at rest density (m3) | change | cylinder (m3) | time loop (s) | threads | particle-steps/s |",
             "|---|---|---|---|---|---|---|---|"]
    for name in RESOLUTION + tuple(OTHERS) + DOMAIN[:1]:
        if name not in results:
            continue
        r = results[name]
        volume, rest, cylinder = oil_volume(r)
        lines.append(f"| {name} | {volume:.4f} | {rest:.4f} | {100 * (volume / rest - 1):+.2f} % | "
                     f"{cylinder:.4f} | {_loop_time(r)} | {r.summary['threads']} | "
                     f"{r.particle_steps_per_second:.3g} |")
    return lines + [""]


def _loop_time(result: Result) -> str:
    """The time loop in s; of a resumed run, with the step it went on from (its time
    loop is the part since)."""
    resumed = int(result.summary.get("resumed_from_step", 0))
    loop = f"{result.summary['loop_time_s']:.0f}"
    return f"{loop} (from step {resumed:,})" if resumed else loop


def _plot_spread(results: dict[str, Result], path: Path, froudes: dict[str, float]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axis = plt.subplots(figsize=(7, 4.5))
    for name, style in zip(RESOLUTION, (":", "--", "-")):
        if name not in results:
            continue
        r = results[name]
        label = f"dx = {r.summary['case_values']['particle_spacing']:g} m"
        axis.plot(r.time / t_f(r), r.extent, style, color="C0", label=f"extent, {label}")
        axis.plot(r.time / t_f(r), r.diameter, style, color="C1", label=f"D, {label}")
    any_run = next(iter(results.values()))
    t = np.linspace(0.1, 8.0, 200) * t_f(any_run)
    axis.plot(t / t_f(any_run), fay_diameter(any_run, t), color="k",
              label="Fay, axisymmetric (k1 = 1.14)")
    label, fr = list(froudes.items())[-1]
    model = analysis.shallow_water_of(any_run, fr)
    axis.plot(model.time / t_f(any_run), 2 * model.half_length, "-.", color="0.4",
              label=f"D, {label}")
    axis.axvspan(*WINDOW, color="0.93")
    axis.set_xscale("log")
    axis.set_yscale("log")
    axis.set_xlim(0.1, 8.5)
    axis.set_ylim(0.8, 8.0)
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter
    for which, ticks in ((axis.xaxis, [0.1, 0.25, 0.5, 1, 2, 4, 8]), (axis.yaxis, [1, 2, 4, 8])):
        which.set_minor_formatter(NullFormatter())
        which.set_major_locator(FixedLocator(ticks))
        which.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    axis.set_xlabel("t / t_f")
    axis.set_ylabel("slick diameter (m)")
    axis.set_title("The circular slick")
    axis.legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)


def _run(output_root: Path, workers: int, long: bool) -> dict[str, Result]:
    """run_studies as pyslick.studies calls it: the runs one after the other, each on the
    solver's choice of threads (`workers` is the floating study's)."""
    return run_studies(output_root, long)


STUDY = Study("circular", "the circular slick (cases/circular.nml, pyslick.studies.circular)", _run,
              section)
