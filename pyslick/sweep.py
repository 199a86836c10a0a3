"""The batch CR sweep: one case over several restitution coefficients, in parallel, with
the paper's Table 2, Table 3 and Figure 6 written from the stored results.

Runs go to ``<output_root>/<sweep name>/cr<CR>/``; a run whose directory already holds a
finished result for the same effective case is not run again, so an interrupted sweep
resumes where it stopped. Workers are processes (the Fortran core keeps per-process
state, so one run per process at a time): local ones by default, or the workers of an
existing Dask distributed cluster given its scheduler address.
"""

from __future__ import annotations

import csv
import json
import os
import tempfile
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from multiprocessing import get_context
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

from . import paper
from .case import Case, effective_case, result_free_variables, solver_digest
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


def is_finished(case: Case, directory: Path) -> bool:
    """True when `directory` holds a finished run of exactly this case."""
    if not is_run_of(case, directory):
        return False
    return json.loads((directory / "summary.json").read_text()).get("status") == "completed"


def is_run_of(case: Case, directory: Path) -> bool:
    """True when `directory` holds a run of exactly this case by this build of the
    solver (summary.json's solver_digest), however it ended."""
    if not (directory / "summary.json").is_file() or not (directory / "case.nml").is_file():
        return False
    summary = json.loads((directory / "summary.json").read_text())
    if summary.get("solver_digest") != solver_digest():
        return False
    import f90nml

    with tempfile.TemporaryDirectory(prefix="pyslick-") as scratch:
        wanted = effective_case(case.write(Path(scratch) / "wanted.nml"), case.label)
    stored = f90nml.read(directory / "case.nml")
    return _plain(wanted) == _plain(stored, like=_plain(wanted))


def _plain(namelist, like: dict | None = None) -> dict:
    """The values of a namelist that decide its results. With `like`, a variable that
    `namelist` lacks (it was written before the variable existed) takes the solver's
    default, which is what that older run did."""
    free = result_free_variables()
    plain = {group: {k: (v.strip() if isinstance(v, str) else v) for k, v in values.items()
                     if k not in free}
             for group, values in namelist.items()}
    if like is not None:
        defaults = _solver_defaults()
        for group, values in like.items():
            for name in values:
                if name not in plain.get(group, {}) and name in defaults.get(group, {}):
                    plain.setdefault(group, {})[name] = defaults[group][name]
    return plain


def _solver_defaults() -> dict:
    """Every variable's value in a case file that sets none."""
    with tempfile.TemporaryDirectory(prefix="pyslick-") as scratch:
        empty = Path(scratch) / "empty.nml"
        empty.write_text("")
        return _plain(effective_case(empty, "defaults"))


def run_one(groups: dict, name: str, source: str | None, threads: int | None) -> str:
    """Worker: run one case in this process on `threads` threads; its run directory.
    A run that left a checkpoint (an interrupted sweep or validation) goes on from it."""
    from .errors import CaseError
    from .runner import run

    case = Case(groups, name=name, source=Path(source) if source else None)
    directory = Path(groups["output"]["output_root"]) / groups["output"]["run_name"]
    if (directory / "checkpoint.bin").is_file():
        try:
            return str(run(case, quiet=True, threads=threads, resume=True).directory)
        except CaseError:
            pass  # the checkpoint of another case: start afresh
    return str(run(case, quiet=True, threads=threads).directory)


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
    directory.mkdir(parents=True, exist_ok=True)

    pending, reused = [], []
    for restitution in restitutions:
        one = variant(case, restitution, directory)
        if is_finished(one, directory / run_name(restitution)):
            reused.append(restitution)
        else:
            pending.append((restitution, one))

    if pending and scheduler:
        _probe(scheduler)
    bar = _progress_bar(len(restitutions), progress, initial=len(reused))
    try:
        if pending:
            submit = _dask_submitter(scheduler) if scheduler else None
            for restitution in _execute(pending, workers, submit):
                bar(restitution)
    finally:
        bar(None)

    results = {cr: load_result(directory / run_name(cr)) for cr in restitutions}
    outcome = SweepResult(directory, results, reused)
    outcome.files = write_outputs(outcome)
    return outcome


def _execute(pending: list[tuple[float, Case]], workers: int | None,
             submit: Callable | None) -> Iterable[float]:
    """Run the pending cases; yield each CR as its run finishes."""
    cores = os.cpu_count() or 1
    if submit is not None:
        # A Dask worker runs one task per thread slot: one OpenMP thread each.
        yield from submit([(cr, (dict(c.groups), c.name, str(c.source) if c.source else None, 1))
                           for cr, c in pending])
        return
    workers = max(1, min(workers or cores, len(pending)))
    # More threads than cores in all make OpenMP spin against itself: share the cores.
    threads = max(1, cores // workers)
    jobs = [(cr, (dict(c.groups), c.name, str(c.source) if c.source else None, threads))
            for cr, c in pending]
    with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
        futures = {pool.submit(run_one, *arguments): cr for cr, arguments in jobs}
        for future in as_completed(futures):
            future.result()
            yield futures[future]


def _dask_submitter(address: str) -> Callable:
    def submit(jobs):
        from distributed import Client, as_completed as dask_completed

        try:
            client = Client(address, timeout="10s")
        except (OSError, TimeoutError) as error:
            raise _no_scheduler(address, error) from None
        with client:
            futures = {client.submit(run_one, *arguments, pure=False): cr
                       for cr, arguments in jobs}
            for future in dask_completed(futures):
                future.result()
                yield futures[future]

    return submit


def _probe(address: str) -> None:
    """Fail at once when nothing listens at a tcp:// address (the Dask client would retry
    for its whole timeout): before any progress bar."""
    import socket
    from urllib.parse import urlparse

    parsed = urlparse(address if "://" in address else f"tcp://{address}")
    if parsed.scheme == "tcp" and parsed.hostname and parsed.port:
        try:
            socket.create_connection((parsed.hostname, parsed.port), timeout=3).close()
        except OSError as error:
            raise _no_scheduler(address, error) from None


def _no_scheduler(address: str, error: Exception):
    from .errors import STATUS_USAGE, PyslickError

    return PyslickError(f"--scheduler {address}: no Dask scheduler answers there "
                        f"({type(error).__name__}: {error}); start one with `dask scheduler` "
                        "and `dask worker ADDRESS --nthreads 1`, or leave --scheduler out to "
                        "run on this machine", STATUS_USAGE)


def _progress_bar(total: int, enabled: bool, initial: int) -> Callable[[float | None], None]:
    """A function to call with each finished CR, and with None at the end."""
    if not enabled:
        return lambda _: None
    from tqdm import tqdm

    bar = tqdm(total=total, initial=initial, desc="sweep", unit="run")

    def update(restitution: float | None) -> None:
        if restitution is None:
            bar.close()
        else:
            bar.set_postfix_str(f"CR = {restitution:g} done")
            bar.update()

    return update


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
    from .runner import run

    if name not in SLICKS:
        raise ValueError(f"slick_run: name must be one of {', '.join(SLICKS)}, not {name!r}")
    source = Path(case) if case else Path(__file__).resolve().parent.parent / "cases" / f"{name}.nml"
    base = Case.load(source)
    t_f = fay.phase_end_time(base.get("column_height", 1.0), base.get("oil_density", 850.0),
                             base.get("water_density", 1000.0))
    one = base.replace(run_name=name, output_root=str(Path(output_root) / f"paper-{name}"),
                       end_time=round(t_f, 4), progress=False)
    directory = Path(output_root) / f"paper-{name}" / name
    if is_finished(one, directory):
        return load_result(directory)
    return run(one, quiet=True, threads=threads)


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
                     "fay_planar_m": planar, "fay_axisymmetric_m": floating.fay_diameter_final,
                     "paper_D_SPH_m": quoted[0], "paper_D_Fay_m": quoted[1]})
    headers = {"CR": "CR", "full_m": "rigid plane, full g (m)",
               "reduced_m": "rigid plane, reduced g (m)", "floating_m": "floating: D (m)",
               "floating_extent_m": "floating: extent (m)", "circular_m": "circular: D (m)",
               "circular_extent_m": "circular: extent (m)", "fay_planar_m": "Fay planar (m)",
               "fay_axisymmetric_m": "Fay axisymmetric (m)", "paper_D_SPH_m": "paper: D SPH (m)",
               "paper_D_Fay_m": "paper: D Fay (m)"}
    files = [_write_csv(directory / "table2.csv", rows)]
    (directory / "table2.md").write_text(
        f"Table 2 with the four models: D(t_f), t_f = {t_f:.4f} s (g' = {delta * values['gravity']:.4f} m/s2)\n\n"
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
