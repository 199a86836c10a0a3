"""How fast the pair loops of the paper's scene can be on this machine: a floor for the
solver's speed, measured outside the solver.

    python benchmarks/pair_floor.py       # about a minute; writes docs/pair_floor.md

Compiles benchmarks/pair_floor.f90 with gfortran at -O3 (the solver's build, baseline
x86-64), at -O3 -march=native, and at -O3 -march=native in single precision, runs each build `--repeats` times, and keeps the median
ns per pair and step of each loop form in benchmarks/pair_floor.json. Each figure is then
scaled to the whole cr092 run (its pairs inside the support at the start, times its
steps) and set beside the solver's own time from benchmarks/results.json.
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent
SOURCE = ROOT / "pair_floor.f90"
RESULTS = ROOT / "pair_floor.json"
DOC = ROOT.parent / "docs" / "pair_floor.md"
# The paper's run: 2,500 particles for t_f = 0.8244 s at dt = 1.41e-4 s.
CR092_STEPS = 5847
# build: (gfortran flags, single precision?). Single precision rebuilds the same loops
# with every real 4 bytes wide (twice the numbers per vector register): a bound on what
# giving up double precision could buy, not a proposal.
BUILDS = {"-O3 (as the solver is built)": (["-O3", "-fopenmp-simd"], False),
          "-O3 -march=native": (["-O3", "-fopenmp-simd", "-march=native"], False),
          "-O3 -march=native, single precision": (["-O3", "-fopenmp-simd", "-march=native"],
                                                  True)}
DOUBLE = "integer, parameter :: dp = kind(1.0d0)"
FORMS = {
    "plain_half": "pressure, artificial viscosity, continuity; each pair once (the issue's "
                  "plain loop)",
    "all_full": "all of cr092's pair terms (Eq. 4 sums, Eqs. 1, 2, 6, laminar term, CSPM "
                "moments) over a full list (each pair from both sides), gather only, "
                "vectorised with !$omp simd",
}


def measure(flags: list[str], single: bool, repeats: int) -> dict[str, dict]:
    """Median ns per pair and step of each loop form for one build."""
    with tempfile.TemporaryDirectory() as work:
        program = Path(work) / "pair_floor"
        source = Path(work) / "pair_floor.f90"
        text = SOURCE.read_text()
        if DOUBLE not in text:
            raise RuntimeError(f"{SOURCE}: the kind line {DOUBLE!r} is gone")
        source.write_text(text.replace(DOUBLE, DOUBLE.replace("1.0d0", "1.0")) if single
                          else text)
        subprocess.run(["gfortran", *flags, "-J", work, str(source), "-o", str(program)],
                       check=True)
        runs: dict[str, list[float]] = {}
        pairs = 0
        for _ in range(repeats):
            output = subprocess.run([str(program)], check=True, capture_output=True,
                                    text=True).stdout
            for line in output.splitlines():
                name, count, ns, _ = line.split()
                pairs = int(count)
                runs.setdefault(name, []).append(float(ns))
    return {name: {"pairs": pairs, "ns_per_pair": statistics.median(values),
                   "runs": values} for name, values in runs.items()}


def solver_loop_time() -> float | None:
    """The solver's median one-thread cr092 loop time from benchmarks/run.py, in s."""
    path = ROOT / "results.json"
    if not path.is_file():
        return None
    record = json.loads(path.read_text()).get("paper@1")
    return statistics.median(record["loop_times"]) if record else None


def report(results: dict) -> str:
    lines = [
        "# The floor under the pair loops",
        "",
        "Written by `python benchmarks/pair_floor.py` from `benchmarks/pair_floor.json`. "
        "`benchmarks/pair_floor.f90` times, outside the solver, two forms of the work one "
        "step of the paper's scene does over its pairs: 2,500 particles on the cr092 lattice "
        "(dx = 0.02 m, h = 1.3 dx, jittered by 10 % of dx), exact neighbour lists (no skin, "
        "no list building, no O(N) work, everything in cache), the kernel computed in the "
        "loop. Medians of the repeats; ns per pair are per pair inside the support and step. "
        "\"cr092 pair work\" scales that to the whole run (pairs at the start x "
        f"{CR092_STEPS} steps), one thread: it is what these loops alone would cost, a lower "
        "bound for a solver built on them.",
        "",
        "| build | loop | what it computes | ns per pair | cr092 pair work (s) |",
        "|---|---|---|---|---|",
    ]
    for build, forms in results["builds"].items():
        for name, record in forms.items():
            seconds = record["ns_per_pair"] * 1e-9 * record["pairs"] * CR092_STEPS
            lines.append(f"| {build} | `{name}` | {FORMS[name]} | "
                         f"{record['ns_per_pair']:.1f} | {seconds:.2f} |")
    solver = solver_loop_time()
    lines += ["", f"Pairs inside the support: {results['pairs']}."]
    if solver:
        per_pair = solver * 1e9 / (results["pairs"] * CR092_STEPS)
        lines.append(f"The solver itself runs cr092 in {solver:.2f} s on one thread "
                     f"(docs/benchmarks.md): {per_pair:.1f} ns per pair and step in the same "
                     "unit, with its list building (a skin adds a fifth more pairs), O(N) "
                     "work and output included; its pair passes alone take about 80 % of "
                     "that (docs/performance.md).")
    seconds = {(build, name): record["ns_per_pair"] * 1e-9 * record["pairs"] * CR092_STEPS
               for build, forms in results["builds"].items() for name, record in forms.items()}
    double = min(s for (build, name), s in seconds.items()
                 if name == "all_full" and "single" not in build)
    single = min((s for (build, name), s in seconds.items()
                  if name == "all_full" and "single" in build), default=None)
    plain = min(s for (build, name), s in seconds.items()
                if name == "plain_half" and "single" not in build)
    lines += [
        "",
        "Issue 4 asked for cr092 in 1.0 s on one thread with all the physics the case "
        f"enables. The fastest form of those pair loops needs {double:.1f} s for its pair work "
        "alone in double precision"
        + (f" and still {single:.1f} s in single precision" if single else "")
        + f"; even the plain loop of pressure, viscosity and continuity needs {plain:.1f} s in "
        "double precision. "
        "On this machine (AMD EPYC of 2017: 128-bit floating-point units, so AVX2 runs at "
        "half width, no AVX-512) the target lies below what the hardware allows. See "
        "docs/performance.md for what follows from it.",
        "",
    ]
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--report-only", action="store_true")
    args = parser.parse_args()
    if args.report_only:
        results = json.loads(RESULTS.read_text())
    else:
        if shutil.which("gfortran") is None:
            print("pair_floor: gfortran not found on PATH", file=sys.stderr)
            return 1
        builds = {build: measure(flags, single, args.repeats)
                  for build, (flags, single) in BUILDS.items()}
        pairs = next(iter(next(iter(builds.values())).values()))["pairs"]
        results = {"builds": builds, "pairs": pairs}
        RESULTS.write_text(json.dumps(results, indent=1))
    DOC.write_text(report(results))
    print(DOC.read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
