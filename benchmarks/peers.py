"""pyslick against PySPH 1.0b2 on one machine, in one run, one thread each: pyslick's cr092
(the paper's 2,500 oil particles, 5,847 steps of 1.41e-4 s, all the paper's physics) and
PySPH's own 2D dam break (pysph.examples.dam_break_2d, its WCSPH scheme) at a spacing that
gives it about as many fluid particles, the same fixed time step and the same number of
steps. The two alternate within each repeat; medians of the repeats.

    python benchmarks/peers.py [--repeats 3]

The first call makes PySPH's own virtual environment in benchmarks/work/pysph-venv and
installs PySPH 1.0b2 there from PyPI (about five minutes: it compiles); later calls reuse
it. PySPH generates and compiles its loops when a case is set up, so its time is the
solve alone; pyslick's is the time loop of its summary (set-up and output excluded alike).
Prints both times, particle-steps/s and the ratio, and writes benchmarks/peers.json, from
which benchmarks/run.py puts the table in docs/benchmarks.md.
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
RESULTS = ROOT / "benchmarks" / "peers.json"
PEER_VENV = ROOT / "benchmarks" / "work" / "pysph-venv"
PEER_SCRIPT = ROOT / "benchmarks" / "peer_pysph.py"
EXECUTABLE = ROOT / "build" / "slick_sph"
PYSPH = "pysph==1.0b2"
DT, STEPS = 1.41e-4, 5847
#: PySPH's column is 1 m x 2 m: this spacing gives 36 x 71 = 2,556 fluid particles.
PEER_DX = 0.028284
ONE_THREAD = {"OMP_NUM_THREADS": "1", "OMP_WAIT_POLICY": "passive"}


def peer_python() -> Path:
    """The interpreter of PySPH's environment, made and filled on the first call."""
    python = PEER_VENV / "bin" / "python"
    if python.is_file() and subprocess.run([str(python), "-c", "import pysph"],
                                           capture_output=True).returncode == 0:
        return python
    print(f"installing {PYSPH} into {PEER_VENV} (once; it compiles for a few minutes)")
    subprocess.run([sys.executable, "-m", "venv", "--clear", str(PEER_VENV)], check=True)
    subprocess.run([str(python), "-m", "pip", "install", "-q", PYSPH], check=True)
    return python


def pysph_run(python: Path, work: Path) -> dict:
    env = {**os.environ, **ONE_THREAD}
    completed = subprocess.run([str(python), str(PEER_SCRIPT), repr(PEER_DX), repr(DT),
                                str(STEPS), str(work / "pysph")], capture_output=True,
                               text=True, env=env, cwd=work)
    if completed.returncode != 0:
        sys.exit(f"PySPH's dam break failed:\n{completed.stderr.strip()}")
    return json.loads(completed.stdout.strip().splitlines()[-1])


def pyslick_run(work: Path) -> dict:
    case = work / "cr092.nml"
    case.write_text((ROOT / "cases" / "cr092.nml").read_text()
                    + "\n&output progress = .false. /\n")
    env = {**os.environ, **ONE_THREAD}
    completed = subprocess.run([str(EXECUTABLE), str(case)], capture_output=True, text=True,
                               env=env, cwd=work)
    if completed.returncode != 0:
        sys.exit(f"{EXECUTABLE} {case}: {completed.stderr.strip()}")
    return json.loads((work / "runs" / "cr092" / "summary.json").read_text())


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="alternating runs of each")
    args = parser.parse_args()
    if not EXECUTABLE.is_file():
        sys.exit(f"{EXECUTABLE} is missing: build it first (bash scripts/setup.sh)")
    python = peer_python()
    peer, ours, summary = [], [], {}
    with tempfile.TemporaryDirectory() as directory:
        work = Path(directory)
        pysph_run(python, work)  # code generation and compilation, outside the timings
        for repeat in range(args.repeats):
            record = pysph_run(python, work)
            peer.append(record["solve_s"])
            summary = pyslick_run(work)
            ours.append(summary["loop_time_s"])
            print(f"repeat {repeat + 1}: PySPH {peer[-1]:.2f} s, pyslick {ours[-1]:.2f} s")
    fluid = record["particles"]["fluid"]
    walls = sum(n for name, n in record["particles"].items() if name != "fluid")
    result = {
        "pysph": {"version": PYSPH.split("==")[1], "case": "pysph.examples.dam_break_2d, "
                  f"scheme wcsph, {record['integrator']}, dx = {PEER_DX} m",
                  "fluid_particles": fluid, "wall_particles": walls, "steps": record["steps"],
                  "finite": record["finite"], "solve_s": peer,
                  "median_s": statistics.median(peer),
                  "particle_steps_per_second": fluid * record["steps"] / statistics.median(peer)},
        "pyslick": {"case": "cases/cr092.nml", "precision": summary["precision"],
                    "moving_particles": summary["moving_particles"], "steps": summary["steps"],
                    "loop_s": ours, "median_s": statistics.median(ours),
                    "particle_steps_per_second": summary["moving_particles"] * summary["steps"]
                    / statistics.median(ours)},
        "threads": 1, "repeats": args.repeats,
    }
    result["ratio"] = result["pysph"]["median_s"] / result["pyslick"]["median_s"]
    RESULTS.write_text(json.dumps(result, indent=2) + "\n")
    p, s = result["pysph"], result["pyslick"]
    print(f"PySPH {p['version']} dam break, {fluid} fluid + {walls} wall particles, "
          f"{p['steps']} steps: {p['median_s']:.2f} s ({p['particle_steps_per_second']:.3g} "
          "particle-steps/s)")
    print(f"pyslick cr092, {s['moving_particles']} particles, {s['steps']} steps: "
          f"{s['median_s']:.2f} s ({s['particle_steps_per_second']:.3g} particle-steps/s)")
    print(f"pyslick is {result['ratio']:.2f}x faster (medians of {args.repeats}, one thread)")
    print(f"wrote {RESULTS}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
