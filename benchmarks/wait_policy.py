"""How OpenMP threads should wait between the solver's parallel loops, on an idle and on a
busy machine: the time loop of cr092 (2,500 particles, 5,847 steps) on one thread, on two
threads that spin (OMP_WAIT_POLICY=active, libgomp's behaviour when the variable is
unset) and on two that sleep (passive, the solver's default). "Busy" runs as many
spinning Python processes as the machine has cores beside it, as two other runs would.
Configurations alternate within each repeat; medians of the repeats.

    python benchmarks/wait_policy.py [--repeats 3]

Prints a table (medians in s, particle-steps/s, against one thread) and writes it to
benchmarks/wait_policy.json.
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
RESULTS = ROOT / "benchmarks" / "wait_policy.json"
EXECUTABLE = ROOT / "build" / "slick_sph"
PARTICLES, STEPS = 2500, 5847
#: name -> (OMP_NUM_THREADS, OMP_WAIT_POLICY)
CONFIGURATIONS = {"1 thread": (1, "passive"), "2 threads, active": (2, "active"),
                  "2 threads, passive": (2, "passive")}


def loop_time(case: Path, threads: int, policy: str, work: Path) -> float:
    """The time loop of one run, in s, from the run's summary."""
    env = {**os.environ, "OMP_NUM_THREADS": str(threads), "OMP_WAIT_POLICY": policy}
    completed = subprocess.run([str(EXECUTABLE), str(case)], cwd=work, capture_output=True,
                               text=True, env=env)
    if completed.returncode != 0:
        sys.exit(f"{EXECUTABLE} {case}: {completed.stderr.strip()}")
    summary = json.loads((work / "runs" / case.stem / "summary.json").read_text())
    assert summary["omp_wait_policy"] == policy
    return float(summary["loop_time_s"])


def measure(case: Path, work: Path, repeats: int, busy: bool) -> dict[str, float]:
    load = []
    if busy:
        load = [subprocess.Popen([sys.executable, "-c", "while True: pass"])
                for _ in range(os.cpu_count() or 1)]
    try:
        times: dict[str, list[float]] = {name: [] for name in CONFIGURATIONS}
        for _ in range(repeats):
            for name, (threads, policy) in CONFIGURATIONS.items():
                times[name].append(loop_time(case, threads, policy, work))
    finally:
        for process in load:
            process.kill()
            process.wait()
    return {name: statistics.median(values) for name, values in times.items()}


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
    print("| machine | configuration | time loop (s) | particle-steps/s | against 1 thread |")
    print("| --- | --- | --- | --- | --- |")
    for condition, medians in results.items():
        for name, seconds in medians.items():
            print(f"| {condition} | {name} | {seconds:.2f} | {PARTICLES * STEPS / seconds:.3g} "
                  f"| {seconds / medians['1 thread']:.2f} |")
    RESULTS.write_text(json.dumps({"repeats": args.repeats, "cpu_count": os.cpu_count(),
                                   "loop_time_s": results}, indent=1) + "\n")


if __name__ == "__main__":
    main()
