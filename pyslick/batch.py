"""Running many cases, and reusing what is stored: a run directory holds a run of a case
when its effective case and the solver's build are the same (is_run_of), a finished one
when it also completed (is_finished); run_one runs a case in a worker process (going on
from a checkpoint it left); execute runs a batch on local processes or on the workers of
a Dask cluster, sharing the cores. The CR sweep (pyslick.sweep), the studies
(pyslick.studies) and calibrate use it.

Workers are processes: the Fortran core keeps per-process state, so one run per process
at a time.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from multiprocessing import get_context
from pathlib import Path
from typing import Callable, Iterable

from .case import Case, effective_case, result_free_variables, solver_digest
from .result import Result, load_result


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


#: In a worker of a local pool: the dict its parent reads the runs' progress from (run
#: directory -> (step, steps in all)), shared through a multiprocessing manager.
_reports: dict | None = None
#: In the parent, while a local pool runs: that dict and the number of runs it was given.
_watched: tuple[dict, int] | None = None
#: How often a worker copies its run's step into the shared dict, s.
REPORT_EVERY_S = 1.0


def _report_to(shared: dict) -> None:
    """A local pool's worker initializer: where run_one reports its run's progress."""
    global _reports
    _reports = shared


@contextmanager
def _reporting(key: str) -> Iterator[None]:
    """While a run runs in this worker, its step copied to the parent every
    REPORT_EVERY_S (runner.progress, which the solver publishes at each step); the
    whole run when it finishes, however it ended."""
    if _reports is None:
        yield
        return
    from .runner import progress
    from .ticker import ticking

    def report() -> None:
        reached = progress()
        if reached is not None:
            _reports[key] = reached

    try:
        with ticking(REPORT_EVERY_S, report):
            yield
    finally:
        _reports[key] = (1, 1)


def batch_progress() -> tuple[float, int, int] | None:
    """The local batch running in this process (a sweep's, a ladder's, a study's runs in
    worker processes): (the fraction of its runs' steps done, the runs finished, the
    runs), a run not yet started counting none of its steps; None when none runs."""
    if _watched is None:
        return None
    shared, runs = _watched
    reports = dict(shared)
    done = sum(step / total for step, total in reports.values())
    finished = sum(1 for step, total in reports.values() if step == total)
    return done / max(runs, 1), finished, runs


@contextmanager
def local_pool(workers: int, runs: int) -> Iterator[ProcessPoolExecutor]:
    """A pool of `workers` processes for `runs` runs whose progress batch_progress tells."""
    global _watched
    context = get_context("spawn")
    with context.Manager() as manager:
        shared = manager.dict()
        with ProcessPoolExecutor(max_workers=workers, mp_context=context,
                                 initializer=_report_to, initargs=(shared,)) as pool:
            _watched = (shared, runs)
            try:
                yield pool
            finally:
                _watched = None


def run_one(groups: dict, name: str, source: str | None, threads: int | None) -> str:
    """Worker: run one case in this process on `threads` threads; its run directory.
    A run that left a checkpoint (an interrupted sweep or validation) goes on from it."""
    from .errors import CaseError
    from .runner import run

    case = Case(groups, name=name, source=Path(source) if source else None)
    directory = Path(groups["output"]["output_root"]) / groups["output"]["run_name"]
    with _reporting(str(directory)):
        if (directory / "checkpoint.bin").is_file():
            try:
                return str(run(case, quiet=True, threads=threads, resume=True).directory)
            except CaseError:
                pass  # the checkpoint of another case: start afresh
        # The caller has found the stored run is not the one wanted (another case or
        # build), or not finished and without a checkpoint to go on from: it is replaced.
        return str(run(case, quiet=True, threads=threads, overwrite=True).directory)


def finished_result(case: Case, threads: int | None = None) -> Result:
    """The completed run of `case` in its run directory: the stored one when it is of
    this case and build, else run here (going on from a checkpoint it left)."""
    output = case.groups["output"]
    directory = Path(output["output_root"]) / output["run_name"]
    if not is_finished(case, directory):
        run_one(dict(case.groups), case.name, str(case.source) if case.source else None,
                threads)
    return load_result(directory)


def execute(pending: list[tuple[float, Case]], workers: int | None,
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
    with local_pool(workers, len(jobs)) as pool:
        futures = {pool.submit(run_one, *arguments): cr for cr, arguments in jobs}
        for future in as_completed(futures):
            future.result()
            yield futures[future]


def dask_submitter(address: str) -> Callable:
    def submit(jobs):
        from distributed import Client, as_completed as dask_completed

        try:
            client = Client(address, timeout="10s")
        except (OSError, TimeoutError) as error:
            raise no_scheduler(address, error) from None
        with client:
            futures = {client.submit(run_one, *arguments, pure=False): cr
                       for cr, arguments in jobs}
            for future in dask_completed(futures):
                future.result()
                yield futures[future]

    return submit


def probe_scheduler(address: str) -> None:
    """Fail at once when nothing listens at a tcp:// address (the Dask client would retry
    for its whole timeout): before any progress bar."""
    import socket
    from urllib.parse import urlparse

    parsed = urlparse(address if "://" in address else f"tcp://{address}")
    if parsed.scheme == "tcp" and parsed.hostname and parsed.port:
        try:
            socket.create_connection((parsed.hostname, parsed.port), timeout=3).close()
        except OSError as error:
            raise no_scheduler(address, error) from None


def no_scheduler(address: str, error: Exception):
    from .errors import STATUS_USAGE, PyslickError

    return PyslickError(f"--scheduler {address}: no Dask scheduler answers there "
                        f"({type(error).__name__}: {error}); start one with `dask scheduler` "
                        "and `dask worker ADDRESS --nthreads 1`, or leave --scheduler out to "
                        "run on this machine", STATUS_USAGE)


def progress_bar(total: int, enabled: bool, initial: int) -> Callable[[float | None], None]:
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
