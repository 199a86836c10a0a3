"""Wall time of the circular slick at dx = 0.02 m to 5 t_f (cases/circular.nml with
end_time = 4.1218 s) on one and on two threads, the configurations alternating within
each repeat; medians of the repeats. Issue 14 asks for this figure.

    python benchmarks/circular_cost.py [--repeats 1]

About 20 min a repeat on this machine (2 cores). Run it on an otherwise idle machine:
the figure is a wall time. Prints a table and writes benchmarks/circular_cost.json
(docs/performance.md quotes it).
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
sys.path.insert(0, str(ROOT))
import pyslick  # noqa: E402  (the editable install; rebuilds ./build when needed)
from pyslick import fay  # noqa: E402

RESULTS = ROOT / "benchmarks" / "circular_cost.json"
EXECUTABLE = Path(os.environ.get("SLICK_SPH", ROOT / "build" / "slick_sph"))
END_FACTOR = 5.0          #: the run's end, in t_f


def one_run(case: Path, threads: int, work: Path) -> dict:
    """Run the case on `threads` threads; its summary's times and sizes."""
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    completed = subprocess.run([str(EXECUTABLE), str(case)], cwd=work, env=env,
                               capture_output=True, text=True)
    if completed.returncode != 0:
        sys.exit(f"{EXECUTABLE} {case}: {completed.stderr.strip()}")
    summary = json.loads((work / "runs" / case.stem / "summary.json").read_text())
    moving = summary["oil_particles"] + summary["water_particles"]
    return {"threads": summary["threads"], "wall_time_s": summary["wall_time_s"],
            "loop_time_s": summary["loop_time_s"], "steps": summary["steps"],
            "moving_particles": moving, "end_time_s": summary["end_time_s"],
            "particle_steps_per_second": summary["particle_steps_per_second"],
            "solver_digest": summary["solver_digest"]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=1)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as scratch:
        work = Path(scratch)
        end_time = round(END_FACTOR * fay.phase_end_time(1.0, 850.0, 1000.0), 4)
        case = pyslick.Case.load(ROOT / "cases" / "circular.nml").replace(
            end_time=end_time, run_name="circular_cost", output_root="runs", progress=False,
            snapshot_every=0, checkpoint_every=0)
        path = case.write(work / "circular_cost.nml")
        runs: dict[int, list[dict]] = {1: [], 2: []}
        for repeat in range(args.repeats):
            for threads in (1, 2):
                record = one_run(path, threads, work)
                runs[threads].append(record)
                print(f"repeat {repeat + 1}, {threads} thread(s): time loop "
                      f"{record['loop_time_s']:.1f} s, {record['steps']} steps", flush=True)
    table = {}
    for threads, records in runs.items():
        loop = statistics.median(r["loop_time_s"] for r in records)
        table[threads] = {"loop_time_s": loop,
                          "wall_time_s": statistics.median(r["wall_time_s"] for r in records),
                          "particle_steps_per_second": statistics.median(
                              r["particle_steps_per_second"] for r in records),
                          "runs": records}
    RESULTS.write_text(json.dumps({"end_t_f": END_FACTOR, "by_threads": table}, indent=1))
    print("| threads | wall time (s) | time loop (s) | particle-steps/s | against 1 thread |")
    print("| --- | --- | --- | --- | --- |")
    for threads, row in table.items():
        print(f"| {threads} | {row['wall_time_s']:.0f} | {row['loop_time_s']:.0f} | "
              f"{row['particle_steps_per_second']:.3g} | "
              f"{table[1]['loop_time_s'] / row['loop_time_s']:.2f} |")


if __name__ == "__main__":
    main()
