"""The CR sweep: one case over several restitution coefficients, in parallel, with the
paper's Table 2, Table 3 and Figure 6 written from the stored results, and the paper's
models side by side (the floating and circular slicks beside the rigid plane).

Runs go to ``<output_root>/<sweep name>/cr<CR>/``; a run whose directory already holds a
finished result for the same effective case is not run again, so an interrupted sweep
resumes where it stopped (pyslick.batch: local processes by default, or the workers of
an existing Dask distributed cluster given its scheduler address).
"""

from __future__ import annotations

import csv
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

from . import paper
from .batch import (dask_submitter, execute, finished_result, is_finished, probe_scheduler,
                    progress_bar)
from .case import Case
from .result import Result, load_result


@dataclass
class SweepResult:
    """Results of a sweep by CR, where its tables and figures were written, and which
    runs were reused rather than run."""

    directory: Path
    results: dict[float, Result]
    reused: list[float] = field(default_factory=list)
    files: list[Path] = field(default_factory=list)

    def table2_rows(self) -> list[dict[str, Any]]:
        return table2_rows(self.results)


def run_name(restitution: float) -> str:
    return f"cr{restitution:.4g}"


def variant(case: Case, restitution: float, directory: Path) -> Case:
    """The case of one run of the sweep."""
    return case.replace(cr=restitution, run_name=run_name(restitution),
                        output_root=str(directory))


def sweep(case: Case | str | os.PathLike[str],
          restitutions: Sequence[float] = paper.RESTITUTIONS, *,
          output_root: str | os.PathLike[str] = "runs", name: str | None = None,
          workers: int | None = None, scheduler: str | None = None,
          progress: bool = True, **overrides: Any) -> SweepResult:
    """Run `case` (a Case or namelist file, with optional overrides) once per CR in
    `restitutions`, then write Table 2, Table 3 and Figure 6 into the sweep directory.

    `workers` local processes run at once (default: the machine's cores); with
    `scheduler` (``tcp://host:port``) the runs go to that Dask cluster instead.
    """
    if not isinstance(case, Case):
        case = Case.load(case)
    if overrides:
        case = case.replace(**overrides)
    directory = Path(output_root) / (name or f"sweep-{case.name}")

    pending, reused = [], []
    for restitution in restitutions:
        one = variant(case, restitution, directory)
        # Every run checked before the first starts: a bad CR or override stops the sweep
        # at once, in the solver's words and status.
        one.check()
        if is_finished(one, directory / run_name(restitution)):
            reused.append(restitution)
        else:
            pending.append((restitution, one))

    if pending and scheduler:
        probe_scheduler(scheduler)
    # A sweep that fails before its first run leaves no empty directory behind.
    created = not directory.exists()
    directory.mkdir(parents=True, exist_ok=True)
    bar = progress_bar(len(restitutions), progress, initial=len(reused))
    try:
        if pending:
            submit = dask_submitter(scheduler) if scheduler else None
            for restitution in execute(pending, workers, submit):
                bar(restitution)
    except BaseException:
        if created and not any(directory.iterdir()):
            directory.rmdir()
        raise
    finally:
        bar(None)

    results = {cr: load_result(directory / run_name(cr)) for cr in restitutions}
    outcome = SweepResult(directory, results, reused)
    outcome.files = write_outputs(outcome)
    return outcome


def table2_rows(results: dict[float, Result]) -> list[dict[str, Any]]:
    """Table 2: D_SPH and D_Fay at the end time, their difference, the paper's beside."""
    rows = []
    for cr, result in sorted(results.items()):
        quoted = paper.TABLE2.get(round(cr, 4), (None, None, None))
        rows.append({
            "CR": cr,
            "D_SPH_m": result.diameter_final,
            "D_Fay_m": result.fay_diameter_final,
            "difference_m": result.fay_diameter_final - result.diameter_final,
            "paper_D_SPH_m": quoted[0],
            "paper_D_Fay_m": quoted[1],
            "paper_difference_m": quoted[2],
        })
    return rows


def table3_rows(results: dict[float, Result]) -> list[dict[str, Any]]:
    """Table 3: run time per CR on this machine beside the paper's CPU time."""
    rows = []
    for cr, result in sorted(results.items()):
        quoted = paper.TABLE3.get(round(cr, 4))
        rows.append({
            "CR": cr,
            "wall_time_s": result.wall_time,
            "steps": result.steps,
            "particle_steps_per_second": result.particle_steps_per_second,
            "paper_cpu_time_s": quoted,
            "paper_cpu_time": paper.hours_minutes_seconds(quoted) if quoted else None,
            "speed_up": quoted / result.wall_time if quoted else None,
        })
    return rows


def _write_csv(path: Path, rows: list[dict[str, Any]]) -> Path:
    with path.open("w", newline="") as stream:
        writer = csv.DictWriter(stream, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return path


def _cell(value: Any, digits: int) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.{digits}f}" if abs(value) < 1e5 else f"{value:.3e}"
    return str(value)


def markdown_table(rows: list[dict[str, Any]], headers: dict[str, str], digits: int = 4) -> str:
    lines = ["| " + " | ".join(headers.values()) + " |",
             "|" + "---|" * len(headers)]
    for row in rows:
        lines.append("| " + " | ".join(_cell(row[key], 2 if key == "CR" else digits)
                                       for key in headers) + " |")
    return "\n".join(lines) + "\n"


TABLE2_HEADERS = {
    "CR": "CR", "D_SPH_m": "D SPH (m)", "D_Fay_m": "D Fay (m)",
    "difference_m": "D Fay - D SPH (m)", "paper_D_SPH_m": "paper: D SPH (m)",
    "paper_D_Fay_m": "paper: D Fay (m)", "paper_difference_m": "paper: difference (m)",
}
TABLE3_HEADERS = {
    "CR": "CR", "wall_time_s": "wall time here (s)", "steps": "steps",
    "particle_steps_per_second": "particle-steps/s", "paper_cpu_time": "paper: CPU time",
    "speed_up": "paper time / time here",
}


def write_outputs(outcome: SweepResult) -> list[Path]:
    """Table 2 and Table 3 (CSV and Markdown) and Figure 6 (PNG and PDF)."""
    from .plot import plot_diameter

    directory = outcome.directory
    rows2, rows3 = table2_rows(outcome.results), table3_rows(outcome.results)
    first = next(iter(outcome.results.values()))
    gravity = first.summary.get("gravity_model", "")
    note = paper.FAY_NOTE.format(fay=paper.project_fay_diameter())
    files = [_write_csv(directory / "table2.csv", rows2),
             _write_csv(directory / "table3.csv", rows3)]
    (directory / "table2.md").write_text(
        f"Table 2: slick diameter at the end of the gravity-inertial phase "
        f"({gravity} gravity, t = {first.time[-1]:.4f} s)\n\n"
        + markdown_table(rows2, TABLE2_HEADERS) + f"\n{note}\n")
    (directory / "table3.md").write_text(
        "Table 3: run time per CR (this machine: wall time of the solver; paper: CPU time "
        "on an Intel i5-2450M)\n\n" + markdown_table(rows3, TABLE3_HEADERS, digits=3))
    files += [directory / "table2.md", directory / "table3.md"]
    results = [outcome.results[cr] for cr in sorted(outcome.results)]
    for suffix in ("png", "pdf"):
        path = directory / f"figure6.{suffix}"
        ax = plot_diameter(results, path=path)
        import matplotlib.pyplot as plt

        plt.close(ax.figure)
        files.append(path)
    return files


#: The slicks the paper workflow runs to t_f beside the rigid plane: name -> what it is.
SLICKS = {"floating": "the oil on moving water, a 2D section (cases/floating.nml)",
          "circular": "the same spill as a circular slick, axisymmetric (cases/circular.nml)"}


def slick_run(name: str, output_root: str | os.PathLike[str] = "runs",
              threads: int | None = None, case: str | os.PathLike[str] | None = None) -> Result:
    """The slick `name` of SLICKS (cases/<name>.nml, or `case`) to t_f of Eq. 10, in
    ``<output_root>/paper-<name>/<name>/``, reused when finished. CR acts only where a
    particle meets a plane, the tank's walls and bottom, which wall particles keep the
    fluid from and which the slick does not reach by t_f: one run serves every CR."""
    from . import fay

    if name not in SLICKS:
        raise ValueError(f"slick_run: name must be one of {', '.join(SLICKS)}, not {name!r}")
    source = Path(case) if case else Path(__file__).resolve().parent.parent / "cases" / f"{name}.nml"
    base = Case.load(source)
    t_f = fay.phase_end_time(base.get("column_height", 1.0), base.get("oil_density", 850.0),
                             base.get("water_density", 1000.0))
    one = base.replace(run_name=name, output_root=str(Path(output_root) / f"paper-{name}"),
                       end_time=round(t_f, 4), progress=False)
    return finished_result(one, threads)


def write_model_comparison(full: SweepResult, reduced: SweepResult, floating: Result,
                           circular: Result, directory: Path) -> list[Path]:
    """Table 2 of the four models (the rigid plane under full and reduced gravity, the
    floating slick, the circular slick) against Fay's planar and axisymmetric laws and the
    paper, and Figure 6 of the four at CR = 0.92."""
    from . import fay
    from .plot import plot_models

    directory.mkdir(parents=True, exist_ok=True)
    values = floating.summary["case_values"]
    t_f = floating.time[-1]
    delta = fay.buoyancy_fraction(values["oil_density"], values["water_density"])
    planar = 2 * float(fay.gravity_inertial_radius(t_f, values["column_width"] * values["column_height"],
                                                   values["oil_density"], values["water_density"],
                                                   values["gravity"], axisymmetric=False))
    rows = []
    for cr in sorted(full.results):
        quoted = paper.TABLE2.get(round(cr, 4), (None, None, None))
        rows.append({"CR": cr, "full_m": full.results[cr].diameter_final,
                     "reduced_m": reduced.results[cr].diameter_final,
                     "floating_m": floating.diameter_final,
                     "floating_extent_m": floating.extent_final,
                     "circular_m": circular.diameter_final,
                     "circular_extent_m": circular.extent_final,
                     "fay_planar_m": planar,
                     "fay_axisymmetric_m": float(floating.fay_diameter(t_f, "axisymmetric")),
                     "paper_D_SPH_m": quoted[0], "paper_D_Fay_m": quoted[1]})
    headers = {"CR": "CR", "full_m": "rigid plane, full g (m)",
               "reduced_m": "rigid plane, reduced g (m)", "floating_m": "floating: D (m)",
               "floating_extent_m": "floating: extent (m)", "circular_m": "circular: D (m)",
               "circular_extent_m": "circular: extent (m)", "fay_planar_m": "Fay planar (m)",
               "fay_axisymmetric_m": "Fay axisymmetric (m)", "paper_D_SPH_m": "paper: D SPH (m)",
               "paper_D_Fay_m": "paper: D Fay (m)"}
    files = [_write_csv(directory / "table2.csv", rows)]
    # The heading's t_f is Eq. 10's; the runs end on their last step, a CFL step past it.
    phase_end = fay.phase_end_time(values["column_height"], values["oil_density"],
                                   values["water_density"], values["gravity"])
    (directory / "table2.md").write_text(
        f"Table 2 with the four models: D(t_f), t_f = {phase_end:.4f} s (Eq. 10; g' = "
        f"{delta * values['gravity']:.4f} m/s2)\n\n"
        + markdown_table(rows, headers)
        + "\nThe rigid-plane models are the paper's method; the floating slick (the oil on "
          "moving water, cases/floating.nml) and the circular slick (the same spill "
          "spreading as a circle, cases/circular.nml) are one run each: CR acts only at "
          "the tank's walls and bottom, which the slicks do not reach by t_f. Fay planar "
          "is the law of a 2D section (k1 = 1.5, A = 1 m2 per m), to set against the "
          "floating slick; Fay axisymmetric the paper's comparison (k1 = 1.14, V = pi/4 "
          "m3), to set against the circular slick. "
          + paper.FAY_NOTE.format(fay=paper.project_fay_diameter()) + "\n")
    files.append(directory / "table2.md")
    for suffix in ("png", "pdf"):
        path = directory / f"figure6.{suffix}"
        plot_models({"rigid plane, full g": full.results[max(full.results)],
                     "rigid plane, reduced g": reduced.results[max(reduced.results)],
                     "floating": floating, "circular": circular}, path)
        files.append(path)
    return files
