"""Two builds of slick_sph side by side on the same machine, in one run: the time loop of
cr092 (the paper's 2,500 particles, 5,847 steps), of a 1e5-particle version of it (30
steps), of the circular slick (cases/circular.nml at dx = 0.04 m to 1 t_f: rings, the
axis's images, two fluids, the interface diffusion and the hydrostatic split) and of
cases/still_tank.nml (oil on moving water in a walled tank: the planar two-fluid and wall
loops), on one and two threads, runs of the two builds alternating, medians of repeats.

    python benchmarks/compare.py OLD_SLICK_SPH [NEW_SLICK_SPH] [--repeats 5]
    python benchmarks/compare.py --commit REV     # builds REV's executable first
    python benchmarks/compare.py --commit REV --threads 1 --cases cr092,"still tank"

NEW defaults to ./build/slick_sph. With --commit, REV is checked out into a temporary
work tree and built there (meson, the same options as this build), so the comparison is
with the code as it was, each build running its own revision's case files. Prints a table (medians in s, particle-steps/s, new/old) and
writes it to benchmarks/compare.json (or --output).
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
RESULTS = ROOT / "benchmarks" / "compare.json"
PAPER_DT, PAPER_DX = 1.41e-4, 0.02


def cases(directory: Path, root: Path = ROOT) -> dict[str, Path]:
    """name -> case file, written into `directory` from the case files of the tree `root`
    (a build runs its own revision's scenes: an older one may not know a newer variable)."""
    directory.mkdir(parents=True, exist_ok=True)
    dx = 1.0 / 316
    dt = PAPER_DT * dx / PAPER_DX
    large = directory / "scale1e5.nml"
    large.write_text(f"&scene particle_spacing = {dx!r} /\n"
                     f"&time time_step = {dt!r}, end_time = {30.5 * dt!r} /\n"
                     "&output progress = .false., series_every = 1000000 /\n")
    paper = directory / "cr092.nml"
    paper.write_text((root / "cases" / "cr092.nml").read_text()
                     + "\n&output progress = .false. /\n")
    circular = directory / "circular.nml"
    circular.write_text((root / "cases" / "circular.nml").read_text()
                        + "\n&scene particle_spacing = 0.04 /\n&time end_time = 0.8244 /\n"
                        "&output progress = .false., profile_every = 0 /\n")
    tank = directory / "still_tank.nml"
    tank.write_text((root / "cases" / "still_tank.nml").read_text()
                    + "\n&output progress = .false. /\n")
    return {"cr092": paper, "1e5 particles": large, "circular dx 0.04": circular,
            "still tank": tank}


def run_summary(executable: Path, case: Path, threads: int, work: Path) -> dict:
    """The summary of one run (its time loop, loop_time_s, in s)."""
    completed = subprocess.run([str(executable), str(case)], cwd=work, capture_output=True,
                               text=True, env={**os.environ, "OMP_NUM_THREADS": str(threads)})
    if completed.returncode != 0:
        sys.exit(f"{executable} {case}: {completed.stderr.strip()}")
    return json.loads((work / "runs" / case.stem / "summary.json").read_text())


def build_commit(revision: str, directory: Path) -> Path:
    """slick_sph of `revision`, built with meson in a work tree under `directory`."""
    tree = directory / "tree"
    subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), revision],
                   check=True, capture_output=True)
    subprocess.run(["meson", "setup", str(tree / "build"), str(tree), "-Dbuildtype=release",
                    "-Db_ndebug=if-release"], check=True, capture_output=True)
    subprocess.run(["ninja", "-C", str(tree / "build"), "slick_sph"], check=True,
                   capture_output=True)
    return tree / "build" / "slick_sph"


def one_case(name: str, threads: int, builds: dict[str, Path], scenes: dict[str, dict],
             repeats: int, work: Path) -> dict:
    """One case on `threads` threads: the builds alternating, `repeats` runs each."""
    times = {label: [] for label in builds}
    for _ in range(repeats):
        for label, executable in builds.items():
            summary = run_summary(executable, scenes[label][name], threads, work)
            times[label].append(float(summary["loop_time_s"]))
    medians = {label: statistics.median(t) for label, t in times.items()}
    print(f"{name:16s} {threads} thread(s): old {medians['old']:.3f} s, "
          f"new {medians['new']:.3f} s, new/old {medians['new'] / medians['old']:.3f}",
          flush=True)
    return {"case": name, "threads": threads, "particles": summary["moving_particles"],
            "steps": summary["steps"], "times": times, "medians": medians}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("old", nargs="?", type=Path, help="the build to compare against")
    parser.add_argument("new", nargs="?", type=Path, default=ROOT / "build" / "slick_sph")
    parser.add_argument("--commit", help="build this revision as the old build")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--threads", default="1,2",
                        help="thread counts, comma-separated (default 1,2)")
    parser.add_argument("--cases", help="only these cases, comma-separated")
    parser.add_argument("--output", type=Path, default=RESULTS,
                        help=f"where the table goes (default {RESULTS.relative_to(ROOT)})")
    args = parser.parse_args()
    if (args.old is None) == (args.commit is None):
        parser.error("give OLD_SLICK_SPH or --commit REV")
    with tempfile.TemporaryDirectory(prefix="pyslick-compare-") as scratch:
        work = Path(scratch)
        try:
            old = build_commit(args.commit, work) if args.commit else args.old.resolve()
            builds = {"old": old, "new": args.new.resolve()}
            scenes = {"old": cases(work / "old", work / "tree" if args.commit else ROOT),
                      "new": cases(work / "new")}
            threads = [int(t) for t in args.threads.split(",")]
            names = args.cases.split(",") if args.cases else list(scenes["new"])
            rows = [one_case(name, count, builds, scenes, args.repeats, work)
                    for name in names for count in threads]
        finally:
            if args.commit:
                subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force",
                                str(work / "tree")], capture_output=True)
    for case in {row["case"] for row in rows} if threads == [1, 2] else ():
        one, two = (next(r for r in rows if r["case"] == case and r["threads"] == t)
                    for t in (1, 2))
        for label in ("old", "new"):
            print(f"{case}: two threads {one['medians'][label] / two['medians'][label]:.2f}x "
                  f"({label})")
    args.output.write_text(json.dumps({"old": str(builds["old"]) if not args.commit else args.commit,
                                       "new": str(builds["new"]), "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
