"""How many OpenMP threads a run should take and how they should wait between the solver's
parallel loops, on an idle and on a busy machine: the time loop of cr092 (2,500
particles, 5,847 steps) on one thread, on two threads that spin (OMP_WAIT_POLICY=active),
sleep at once (passive) or spin a while and then sleep (libgomp's default, and a shorter
spin), and with the solver's default (no OMP_NUM_THREADS: the run takes the processors
idle at its start, fortran/core/slick_threads.f90). "Busy" runs as many spinning Python
processes as the machine has cores beside it, as other runs would. Configurations
alternate within each repeat; medians of the repeats.

    python benchmarks/shared_machine.py [--repeats 3]

Prints a table (medians in s, particle-steps/s, against one thread) and writes it to
benchmarks/shared_machine.json.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "benchmarks" / "shared_machine.json"
EXECUTABLE = ROOT / "build" / "slick_sph"
PARTICLES, STEPS = 2500, 5847
#: name -> the environment of the run. libgomp spins GOMP_SPINCOUNT times (about 1e5 a
#: millisecond) before a waiting thread sleeps: 3e10 for OMP_WAIT_POLICY=active, 0 for
#: passive, 3e5 when neither is set; an explicit GOMP_SPINCOUNT overrides the policy.
#: Without OMP_NUM_THREADS the run chooses its threads (fortran/core/slick_threads.f90).
CONFIGURATIONS = {
    "1 thread": {"OMP_NUM_THREADS": "1"},
    "2 threads, active": {"OMP_NUM_THREADS": "2", "OMP_WAIT_POLICY": "active"},
    "2 threads, passive": {"OMP_NUM_THREADS": "2", "OMP_WAIT_POLICY": "passive"},
    "2 threads, spin 3e5 (libgomp's default)": {"OMP_NUM_THREADS": "2"},
    "2 threads, spin 3e3": {"OMP_NUM_THREADS": "2", "GOMP_SPINCOUNT": "3000"},
    "the default: the run chooses, spin 3e5": {},
}
CONTROLS = ("OMP_NUM_THREADS", "OMP_WAIT_POLICY", "GOMP_SPINCOUNT")


def loop_time(case: Path, settings: dict[str, str], work: Path) -> tuple[float, int]:
    """The time loop of one run, in s, and its threads, from the run's summary."""
    env = {k: v for k, v in os.environ.items() if k not in CONTROLS}
    env.update(settings)
    completed = subprocess.run([str(EXECUTABLE), str(case)], cwd=work, capture_output=True,
                               text=True, env=env)
    if completed.returncode != 0:
        sys.exit(f"{EXECUTABLE} {case}: {completed.stderr.strip()}")
    summary = json.loads((work / "runs" / case.stem / "summary.json").read_text())
    assert summary["omp_wait_policy"] == settings.get("OMP_WAIT_POLICY", "unset")
    return float(summary["loop_time_s"]), int(summary["threads"])


def measure(case: Path, work: Path, repeats: int, busy: bool) -> dict[str, dict]:
    load = []
    if busy:
        load = [subprocess.Popen([sys.executable, "-c", "while True: pass"])
                for _ in range(os.cpu_count() or 1)]
    try:
        times: dict[str, list[float]] = {name: [] for name in CONFIGURATIONS}
        threads: dict[str, list[int]] = {name: [] for name in CONFIGURATIONS}
        for _ in range(repeats):
            for name, settings in CONFIGURATIONS.items():
                seconds, count = loop_time(case, settings, work)
                times[name].append(seconds)
                threads[name].append(count)
    finally:
        for process in load:
            process.kill()
            process.wait()
    return {name: {"median_s": statistics.median(times[name]), "runs_s": times[name],
                   "threads": threads[name]} for name in CONFIGURATIONS}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=3, help="runs of each configuration")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as name:
        work = Path(name)
        case = work / "cr092.nml"
        case.write_text((ROOT / "cases" / "cr092.nml").read_text()
                        + "\n&output progress = .false. /\n")
        results = {condition: measure(case, work, args.repeats, condition == "busy")
                   for condition in ("idle", "busy")}
    print("| machine | configuration | threads | time loop (s) | particle-steps/s | "
          "against 1 thread |")
    print("| --- | --- | --- | --- | --- | --- |")
    for condition, rows in results.items():
        for name, row in rows.items():
            seconds = row["median_s"]
            print(f"| {condition} | {name} | {'/'.join(map(str, sorted(set(row['threads']))))} "
                  f"| {seconds:.2f} | {PARTICLES * STEPS / seconds:.3g} "
                  f"| {seconds / rows['1 thread']['median_s']:.2f} |")
    RESULTS.write_text(json.dumps({"repeats": args.repeats, "cpu_count": os.cpu_count(),
                                   "configurations": CONFIGURATIONS, "results": results},
                                  indent=1) + "\n")


if __name__ == "__main__":
    main()
