"""The result of a run, in memory or read back from its run directory."""

from __future__ import annotations

import csv
import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import OutputError

#: The unit suffixes of the solver's CSV headers (x_m, vx_m_s, density_kg_m3, mass_kg_m,
#: pressure_pa, time_s), longest first: a column's field name is its header without it.
UNIT_SUFFIXES = ("_kg_m3", "_kg_m", "_m_s", "_pa", "_m", "_s")


def field_name(header: str) -> str:
    """A CSV column's field name: its header without the unit (x_m -> x; fixed -> fixed)."""
    for suffix in UNIT_SUFFIXES:
        if header.endswith(suffix):
            return header[:-len(suffix)]
    return header


def read_table(path: Path) -> dict[str, np.ndarray]:
    """A CSV file the solver writes, as arrays by the column's header name."""
    with path.open(newline="") as stream:
        header = next(csv.reader(stream))
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {name: data[:, k] for k, name in enumerate(header)}


@dataclass
class Result:
    """A finished run.

    Arrays are in SI units: ``time`` in s; ``diameter``, ``left_front``, ``right_front``
    and ``extent`` in m (one entry per stored step); ``particles`` maps each column of
    particles.csv, by its header's name without the unit (field_name: x, vx, density...), to the
    final state of every particle (m, m/s, kg/m3, Pa, m, kg per metre of section), the
    in the order of the scene as built: the oil first (``oil_particles`` of them), then
    the water (still or moving) and the tank's wall particles; ``particles["phase"]``
    tells which: a number of ``phases`` (``phase_number``), ``spreading_phase`` the oil's.
    """

    name: str
    directory: Path
    time: np.ndarray
    diameter: np.ndarray
    left_front: np.ndarray
    right_front: np.ndarray
    extent: np.ndarray  #: m, the slick's extent from its thickness profile, per stored step
    particles: dict[str, np.ndarray]
    oil_particles: int
    steps: int
    fay_diameter_final: float  #: m, Fay's gravity-inertial diameter at the final time (fay_law)
    wall_time: float  #: s, of the solver's time loop and output
    status: str = "completed"
    summary: dict[str, Any] = field(default_factory=dict)
    #: m, the extent where the thickness profile, linear between its bins' centres,
    #: crosses the threshold, per stored step (None for a run stored before it was kept)
    extent_interpolated: np.ndarray | None = None

    @property
    def phases(self) -> list[str]:
        """The run's phase table by name, in order: particles["phase"] k is the k-th
        (a run stored before summary.json named them: the oil, then its water)."""
        return list(self.summary.get("phases", ["oil", "water"]))

    @property
    def spreading_phase(self) -> int:
        """particles["phase"] of the oil, the phase whose spreading D measures."""
        return int(self.summary.get("spreading_phase", 1))

    def phase_number(self, name: str) -> int:
        """particles["phase"] of the phase `name` ('oil', 'water', 'wall', ...)."""
        try:
            return self.phases.index(name) + 1
        except ValueError:
            raise ValueError(f"{self.directory}: no phase {name!r}; the run has "
                             f"{', '.join(self.phases)}") from None

    @property
    def diameter_final(self) -> float:
        """Slick diameter at the final time, in m."""
        return float(self.diameter[-1])

    @property
    def extent_final(self) -> float:
        """The slick's extent at the final time, in m: the width over which the oil's
        thickness exceeds ``&output extent_threshold``, measured like the diameter."""
        return float(self.extent[-1])

    def profile(self) -> dict[str, np.ndarray]:
        """The oil's thickness profiles of profile.csv: arrays ``time`` (s), ``x`` (m, the
        bins' centres) and ``thickness`` (m), one row per bin and profile."""
        rows = read_table(self.directory / "profile.csv")
        return {"time": rows["time_s"], "x": rows["x_m"], "thickness": rows["thickness_m"]}

    @property
    def warning(self) -> str:
        """The solver's warning (a time step above the stability limit), or ''."""
        return str(self.summary.get("warning", ""))

    @property
    def particle_steps_per_second(self) -> float:
        """Moving particles (oil, and water when it moves) times steps over the time
        loop's wall time (1/s); of a resumed run, the steps since it was resumed (its
        time loop is theirs)."""
        loop = float(self.summary.get("loop_time_s", self.wall_time))
        moving = int(self.summary.get("moving_particles", self.oil_particles))
        steps = self.steps - int(self.summary.get("resumed_from_step", 0))
        return moving * steps / max(loop, 1e-12)

    @property
    def scene(self) -> str:
        """What the run models: 'rigid plane' (the paper's oil on a plane at water level),
        'floating slick' (oil on moving water, a planar section) or 'circular slick' (on
        moving water, axisymmetric)."""
        if self.summary.get("water") != "moving":
            return "rigid plane"
        geometry = self.summary.get("case_values", {}).get("geometry", "planar")
        return "circular slick" if geometry == "axisymmetric" else "floating slick"

    @property
    def label(self) -> str:
        """The model in a few words for legends: the scene, and on the rigid plane its CR
        and gravity model (which act only there)."""
        if self.scene != "rigid plane":
            return f"SPH, {self.scene}"
        restitution = self.summary.get("restitution")
        gravity = self.summary.get("gravity_model", "?")
        return (f"SPH, CR = {restitution:.2f}, {gravity} g" if restitution is not None
                else f"SPH, {self.name}")

    @property
    def phase_end_time(self) -> float:
        """t_f, the end of the gravity-inertial phase (the paper's Eq. 10) for this run's
        column, oil, water and gravity, in s; whatever end_time the run was given."""
        from . import fay

        case = self.summary.get("case_values", {})
        return fay.phase_end_time(case["column_height"], case["oil_density"],
                                  case["water_density"], case["gravity"])

    @property
    def fay_law(self) -> str:
        """The Fay law the run is compared with: 'planar' (a floating slick's 2D section)
        or 'axisymmetric' (the circular slick, and the paper's rigid plane, as the paper
        compares it)."""
        return str(self.summary.get("fay_law", "axisymmetric"))

    def fay_diameter(self, time: np.ndarray | None = None, law: str | None = None) -> np.ndarray:
        """Fay's gravity-inertial diameter at `time` (default: the run's times), in m, by
        `law` ('planar': 2 x 1.5 (g' A t^2)^(1/3), A the column's section; 'axisymmetric':
        Eq. 8 for the cylinder of the column; default the run's fay_law), for this run's
        oil, water, gravity and column (pyslick.fay)."""
        from . import fay

        law = law or self.fay_law
        if law not in ("planar", "axisymmetric"):
            raise ValueError(f"fay_diameter: law must be 'planar' or 'axisymmetric', not {law!r}")
        case = self.summary.get("case_values", {})
        axisymmetric = law == "axisymmetric"
        amount = (fay.cylinder_volume(case["column_width"], case["column_height"]) if axisymmetric
                  else case["column_width"] * case["column_height"])
        return fay.gravity_inertial_diameter(
            self.time if time is None else np.asarray(time), volume=amount,
            oil_density=case["oil_density"], water_density=case["water_density"],
            gravity=case["gravity"], axisymmetric=axisymmetric)

    def __repr__(self) -> str:
        return (f"Result(name={self.name!r}, status={self.status!r}, "
                f"t_end={self.time[-1]:.4g} s, D={self.diameter_final:.4f} m, "
                f"extent={self.extent_final:.4f} m, particles={len(self.particles['x'])} "
                f"({self.oil_particles} oil), steps={self.steps}, "
                f"directory={str(self.directory)!r})")

    def plot(self, ax=None, path: str | os.PathLike[str] | None = None):
        """D(t) of this run against Fay's curve; see pyslick.plot.plot_diameter."""
        from .plot import plot_diameter

        return plot_diameter([self], ax=ax, path=path)

    def plot_profile(self, ax=None, path: str | os.PathLike[str] | None = None):
        """The oil's thickness profile h(x) at each time profile.csv holds; see
        pyslick.plot.plot_profile."""
        from .plot import plot_profile

        return plot_profile([self], ax=ax, path=path)


_VTK_NUMBER = re.compile(r"[-+]?\d+\.\d+E[-+]\d+")


def read_snapshot(path: str | os.PathLike[str]) -> tuple[float, np.ndarray, dict[str, np.ndarray]]:
    """(time in s, positions (n, 3) in m, fields by name) of one of a run's VTK snapshots
    (snapshot_<step>.vtk: velocity in m/s, density in kg/m3, pressure in Pa, mass in kg
    (per m of the section's depth in a planar scene, the ring's in the circular one),
    phase)."""
    lines = Path(path).read_text().splitlines()
    time = float(re.search(r"t =\s*(\S+)", lines[1]).group(1))
    count = int(lines[4].split()[1])
    points = np.array([[float(v) for v in _VTK_NUMBER.findall(line)]
                       for line in lines[5:5 + count]])
    fields, k = {}, 5 + count
    while k < len(lines):
        words = lines[k].split()
        if words and words[0] == "VECTORS":
            fields[words[1]] = np.array([[float(v) for v in _VTK_NUMBER.findall(line)]
                                         for line in lines[k + 1:k + 1 + count]])
            k += 1 + count
        elif words and words[0] == "SCALARS":
            fields[words[1]] = np.array([float(v) for v in lines[k + 2:k + 2 + count]])
            k += 2 + count
        else:
            k += 1
    return time, points, fields


def load_result(directory: str | os.PathLike[str]) -> Result:
    """Read a finished run directory (the solver's series.csv, particles.csv,
    summary.json and case.nml). Raises OutputError when the run is missing or unfinished."""
    import f90nml

    directory = Path(directory)
    summary_path = directory / "summary.json"
    if not directory.is_dir():
        raise OutputError(f"{directory}: no such directory (a run directory, e.g. runs/cr092)")
    if not summary_path.is_file():
        raise OutputError(f"{directory}: no finished run here (summary.json is missing)")
    try:
        summary = json.loads(summary_path.read_text())
        series = read_table(directory / "series.csv")
        state = read_table(directory / "particles.csv")
        case = f90nml.read(directory / "case.nml")
    except (OSError, ValueError, StopIteration, KeyError) as error:
        raise OutputError(f"{directory}: cannot read the run: {error}") from error
    summary["case_values"] = {name: value for group in case.values() for name, value in group.items()}
    return Result(
        name=summary["run_name"],
        directory=directory,
        time=series["time_s"],
        diameter=series["diameter_m"],
        left_front=series["left_front_m"],
        right_front=series["right_front_m"],
        extent=series["extent_m"],
        particles={field_name(header): values for header, values in state.items()},
        oil_particles=int(summary["oil_particles"]),
        steps=int(summary["steps"]),
        fay_diameter_final=float(summary["fay_diameter_m"]),
        wall_time=float(summary["wall_time_s"]),
        status=summary["status"],
        summary=summary,
        extent_interpolated=series.get("extent_interpolated_m"),
    )
