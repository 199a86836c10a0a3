"""How fast the pair loops of the paper's scene can be on this machine: the solver's pair
passes against the fastest forms of the same work we could write.

    python benchmarks/pair_floor.py       # about two minutes; writes docs/pair_floor.md

Builds benchmarks/pair_floor.f90 against the solver's library (./build) with gfortran at
-O3 (as the solver is built: baseline x86-64), at -O3 -march=native, and at -O3
-march=native with the loops in single precision; runs each form `--repeats` times on
one thread, over the solver's neighbour list without a skin and with its default skin,
and keeps the median ns per pair and step in benchmarks/pair_floor.json. Each figure is
also scaled to the whole cr092 run (its pairs inside the support at the start, times its
steps) and set beside the solver's whole-run time from benchmarks/results.json.
"""

from __future__ import annotations

import argparse
import json
import os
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
# The solver's build (meson's build directory): its library and module files.
BUILD = ROOT.parent / "build"
# The paper's run: 2,500 particles for t_f = 0.8244 s at dt = 1.41e-4 s.
CR092_STEPS = 5847
# Issue 4's target for that run on one thread, in s.
TARGET_S = 1.0
# Lists without a skin (only the pairs inside the support) and with the solver's default.
SKINS = (0.0, 0.1)
# build: (gfortran flags, single precision?). Single precision rebuilds the loops with
# every real 4 bytes wide (twice the numbers per vector register): a bound on what giving
# up double precision could buy, not a proposal. The solver's passes keep the flags of
# its own build and run once.
BUILDS = {"-O3 (as the solver is built)": (["-O3"], False),
          "-O3 -march=native": (["-O3", "-march=native"], False),
          "-O3 -march=native, single precision": (["-O3", "-march=native"], True)}
WORKING = "integer, parameter :: wp = kind(1.0d0)"
FORMS = {
    "plain_half": "pressure, artificial viscosity, continuity; each pair once (the issue's "
                  "plain loop)",
    "all_full": "all of cr092's pair terms (Eq. 4 sums, Eqs. 1, 2, 6, laminar term, CSPM "
                "moments) over a full list (each pair from both sides), gather only, "
                "vectorised with !$omp simd",
    "solver": "the same terms by the solver's passes (evaluate_kernels, "
              "renormalise_density, compute_rates), one thread",
}


def compile_program(flags: list[str], single: bool, work: Path) -> Path:
    """pair_floor built against the solver's library, in double or single precision."""
    text = SOURCE.read_text()
    if WORKING not in text:
        raise RuntimeError(f"{SOURCE}: the kind line {WORKING!r} is gone")
    source = work / "pair_floor.f90"
    source.write_text(text.replace(WORKING, WORKING.replace("1.0d0", "1.0")) if single
                      else text)
    program = work / "pair_floor"
    subprocess.run(["gfortran", *flags, "-fopenmp", "-fopenmp-simd", "-J", str(work),
                    "-I", str(BUILD / "libslick.a.p"), str(source),
                    str(BUILD / "libslick.a"), "-o", str(program)], check=True)
    return program


def run_form(program: Path, form: str, skin: float, repeats: int) -> dict[str, dict]:
    """Median ns per pair inside the support and step, per loop the program prints."""
    runs: dict[str, list[float]] = {}
    counts: dict[str, tuple[int, int]] = {}
    for _ in range(repeats):
        output = subprocess.run([str(program), form, str(skin)], check=True,
                                capture_output=True, text=True,
                                env=dict(os.environ, OMP_NUM_THREADS="1")).stdout
        for line in output.splitlines():
            name, inside, listed, ns, _ = line.split()
            counts[name] = (int(inside), int(listed))
            runs.setdefault(name, []).append(float(ns))
    return {name: {"inside": counts[name][0], "listed": counts[name][1],
                   "ns_per_pair": statistics.median(values), "runs": values}
            for name, values in runs.items()}


def measure(repeats: int) -> dict:
    """Every build, list and form: {build: {skin: {form: record}}}."""
    results: dict = {}
    with tempfile.TemporaryDirectory() as work:
        for index, (build, (flags, single)) in enumerate(BUILDS.items()):
            directory = Path(work) / str(index)
            directory.mkdir()
            program = compile_program(flags, single, directory)
            for skin in SKINS:
                records = run_form(program, "loops", skin, repeats)
                if index == 0:
                    records.update(run_form(program, "solver", skin, repeats))
                results.setdefault(build, {})[str(skin)] = records
    return results


def solver_loop_time() -> float | None:
    """The solver's median one-thread cr092 loop time from benchmarks/run.py, in s."""
    path = ROOT / "results.json"
    if not path.is_file():
        return None
    record = json.loads(path.read_text()).get("paper@1")
    return statistics.median(record["loop_times"]) if record else None


def processor() -> str:
    """The processor's model name, as the kernel reports it."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "this processor"


def report(results: dict) -> str:
    """docs/pair_floor.md from the stored measurements."""
    lines = [
        "# The floor under the pair loops",
        "",
        "Written by `python benchmarks/pair_floor.py` from `benchmarks/pair_floor.json`. "
        "`benchmarks/pair_floor.f90` times the work one step of the paper's scene does over "
        "its pairs, in the solver's passes and in two other forms: 2,500 particles on the "
        "cr092 lattice (dx = 0.02 m, h = 1.3 dx, jittered by 10 % of dx), the solver's "
        "neighbour list without a skin (exact) or with the default skin of 0.1 of the "
        "support, on one thread, everything in cache, no list building and no O(N) work. "
        "Medians of the repeats, in ns per pair inside the support and step (a skin's "
        "extra pairs are part of the cost). \"cr092 pair work\" scales that to the whole "
        f"run (pairs at the start x {CR092_STEPS} steps): what these loops alone would "
        "cost, a lower bound for a solver built on them.",
        "",
    ]
    lines += [f"- `{name}`: {text}" for name, text in FORMS.items()]
    lines += [
        "",
        "| build | list | loop | ns per pair | cr092 pair work (s) |",
        "|---|---|---|---|---|",
    ]
    seconds = {}
    for build, lists in results["builds"].items():
        for skin, forms in lists.items():
            for name, record in forms.items():
                cost = record["ns_per_pair"] * 1e-9 * record["inside"] * CR092_STEPS
                seconds[(build, float(skin), name)] = cost
                listed = (f"skin {float(skin):g} ({record['listed']} pairs)" if float(skin)
                          else "exact")
                lines.append(f"| {build} | {listed} | `{name}` | "
                             f"{record['ns_per_pair']:.1f} | {cost:.2f} |")
    base = next(iter(results["builds"].values()))
    inside = base["0.0"]["solver"]["inside"]
    lines += ["", f"Pairs inside the support: {inside}."]
    for skin, label in (("0.1", "the solver's own list (skin 0.1)"), ("0.0", "an exact list")):
        ratio = base[skin]["solver"]["ns_per_pair"] / base[skin]["all_full"]["ns_per_pair"]
        lines.append(f"Over {label} the solver's passes take {ratio:.2f} times the time of "
                     "the vectorised full-list form.")
    solver = solver_loop_time()
    if solver:
        per_pair = solver * 1e9 / (inside * CR092_STEPS)
        extra = 100.0 * (base["0.1"]["solver"]["listed"] / inside - 1.0)
        lines.append(f"The solver itself runs cr092 in {solver:.2f} s on one thread "
                     f"(docs/benchmarks.md): {per_pair:.1f} ns per pair and step in the same "
                     "unit, with its list building, O(N) work and output included; its pair "
                     "passes alone take about three quarters of that (docs/performance.md). "
                     f"The skin adds {extra:.0f} % more pairs to the list.")
    double = min(s for (build, skin, name), s in seconds.items()
                 if name == "all_full" and "single" not in build)
    single = min((s for (build, skin, name), s in seconds.items()
                  if name == "all_full" and "single" in build), default=None)
    plain = min(s for (build, skin, name), s in seconds.items()
                if name == "plain_half" and "single" not in build)
    verdict = ("lies below what this hardware allows" if double > TARGET_S
               else "is within reach of these loops")
    lines += [
        "",
        f"Issue 4 asked for cr092 in {TARGET_S:.1f} s on one thread with all the physics the "
        f"case enables. The fastest form of those pair loops needs {double:.1f} s for its "
        "pair work alone in double precision"
        + (f" and {single:.1f} s in single precision" if single else "")
        + f"; the plain loop of pressure, viscosity and continuity needs {plain:.1f} s in "
        f"double precision. On this machine ({processor()}) the target {verdict}; "
        "docs/performance.md says why and what follows from it.",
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
        if not (BUILD / "libslick.a").is_file():
            print(f"pair_floor: no solver build in {BUILD}; build it first (README)",
                  file=sys.stderr)
            return 1
        results = {"builds": measure(args.repeats)}
        RESULTS.write_text(json.dumps(results, indent=1))
    DOC.write_text(report(results))
    print(DOC.read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
