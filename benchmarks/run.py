"""Benchmarks of pyslick: speed, scaling, memory, what each optional piece costs, and run
time against error over time step, resolution and integrator.

    python benchmarks/run.py            # everything but dx = 0.005 (about 15 min here)
    python benchmarks/run.py --finest   # also dx = 0.005 (about 10 min more)

Every point runs the executable on a variant of cases/cr092.nml (the paper's scene) in
benchmarks/work/, with OMP_NUM_THREADS set, and keeps its summary in
benchmarks/results.json, so an interrupted run resumes. docs/benchmarks.md and
docs/benchmark_*.png are written from the stored results. Times are medians of the
repeats; the machine is noisy, so compare within one table.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
import pyslick  # noqa: E402  (the editable install; rebuilds ./build when needed)
from pyslick import analysis  # noqa: E402
from pyslick.convergence import grid_convergence  # noqa: E402

# SLICK_SPH names another build of the executable (a frozen copy, say).
EXECUTABLE = Path(os.environ.get("SLICK_SPH", ROOT / "build" / "slick_sph"))
WORK = ROOT / "benchmarks" / "work"
RESULTS = ROOT / "benchmarks" / "results.json"
DOCS = ROOT / "docs"
PAPER_DT, PAPER_DX = 1.41e-4, 0.02


def load() -> dict:
    return json.loads(RESULTS.read_text()) if RESULTS.is_file() else {}


def save(results: dict) -> None:
    RESULTS.write_text(json.dumps(results, indent=1, sort_keys=True))


def run_point(results: dict, name: str, threads: int = 1, repeats: int = 1,
              **overrides) -> dict:
    """Run (or reuse) one benchmark point; returns its record."""
    key = f"{name}@{threads}"
    if key in results and len(results[key]["loop_times"]) >= repeats:
        return results[key]
    case = pyslick.Case.load(ROOT / "cases" / "cr092.nml").replace(
        run_name=name, output_root=str(WORK / "runs"), progress=False, **overrides)
    path = case.write(WORK / f"{name}.nml")
    loops, rss = [], []
    for _ in range(repeats):
        completed = subprocess.run(
            ["/usr/bin/time", "-f", "%M", str(EXECUTABLE), str(path)], cwd=WORK,
            env=dict(os.environ, OMP_NUM_THREADS=str(threads)), capture_output=True, text=True)
        if completed.returncode == 7:
            # A diverged run is a result too: the stability limit of that setting.
            error = next(line for line in completed.stderr.splitlines()
                         if line.startswith("slick_sph: error:"))
            where = error[error.index(" at step ") + 1:error.index(";")]
            results[key] = {"name": name, "threads": threads, "overrides": overrides,
                            "diverged": where, "loop_times": [0.0] * repeats}
            save(results)
            print(f"  {key}: diverged", flush=True)
            return results[key]
        if completed.returncode != 0:
            raise RuntimeError(f"{name}: {completed.stderr}")
        rss.append(int(completed.stderr.strip().splitlines()[-1]))
        summary = json.loads((WORK / "runs" / name / "summary.json").read_text())
        loops.append(summary["loop_time_s"])
    series = np.loadtxt(WORK / "runs" / name / "series.csv", delimiter=",", skiprows=1, ndmin=2)
    # At most about 1000 points of D(t) are kept: enough for the curve errors.
    series = series[:: max(1, len(series) // 1000)]
    record = {
        "name": name, "threads": threads, "overrides": overrides,
        "loop_times": loops, "loop_time": statistics.median(loops),
        "max_rss_kb": max(rss), "particles": summary["oil_particles"] + summary["water_particles"],
        "oil_particles": summary["oil_particles"], "steps": summary["steps"],
        "diameter": summary["diameter_m"], "fay": summary["fay_diameter_m"],
        "time": series[:, 0].tolist(), "series": series[:, 1].tolist(),
        "builds": summary["neighbour_builds"],
    }
    record["particle_steps_per_second"] = record["oil_particles"] * record["steps"] / record["loop_time"]
    results[key] = record
    save(results)
    print(f"  {key}: {record['loop_time']:.3f} s, D = {record['diameter']:.4f} m", flush=True)
    return record


def bulk_diameters(record: dict) -> tuple[float, float] | None:
    """Twice the 99th and 90th percentiles of the oil particles' distance from the tank
    centre at t_f, in m, from the run's particles.csv: diameters of the bulk of the slick,
    which a few particles thrown ahead do not set (None when the file is gone)."""
    path = WORK / "runs" / record["name"] / "particles.csv"
    if not path.is_file():
        return None
    particles = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    distance = np.abs(particles[particles[:, 8] == 0, 0] - 0.5 * 20.0)
    return 2 * float(np.percentile(distance, 99)), 2 * float(np.percentile(distance, 90))


def curve_error(record: dict, reference: dict) -> float:
    """Largest |D(t) - D_ref(t)| over the run, the reference interpolated, in m."""
    return float(np.max(np.abs(np.asarray(record["series"])
                               - np.interp(record["time"], reference["time"], reference["series"]))))


def bulk_table(dts: list, dt_ref: dict, dxs: list, dx_ref: dict) -> list[str]:
    """D(t_f) beside the diameters of the bulk of the slick, with their errors."""
    # (D, D99, D90) of every run that finished and still has its particles.csv.
    measures = {}
    for r in dts + dxs:
        bulk = None if "diverged" in r else bulk_diameters(r)
        if bulk is not None:
            measures[r["name"]] = (r["diameter"], *bulk)
    lines = ["### The front against the bulk of the slick", "",
             "D(t_f) is set by the particle furthest out. D99 and D90 are twice the 99th and "
             "90th percentiles of the oil particles' distance from the tank centre at t_f "
             "(from each run's particles.csv): the span of the bulk of the slick. Errors "
             "against the reference of the study.", "",
             "| study | run | D(t_f) (m) | D99 (m) | D90 (m) | error D | error D99 | error D90 |",
             "|---|---|---|---|---|---|---|---|"]
    for study, rows, ref in (("time step", dts, dt_ref), ("resolution", dxs, dx_ref)):
        reference = measures.get(ref["name"])
        for r in rows:
            m = measures.get(r["name"])
            if m is None or reference is None:
                continue
            errors = [abs(a - b) for a, b in zip(m, reference)]
            lines.append(f"| {study} | {r['name']} | {m[0]:.4f} | {m[1]:.4f} | {m[2]:.4f} | "
                         f"{errors[0]:.4f} | {errors[1]:.4f} | {errors[2]:.4f} |")
    # Orders in dx of each measure, and the spread of the bulk over the time steps.
    coarse = [measures[r["name"]] for r in dxs if r is not dx_ref and r["name"] in measures]
    if len(coarse) >= 2 and dx_ref["name"] in measures:
        reference = measures[dx_ref["name"]]
        orders = []
        for index, label in enumerate(("D", "D99", "D90")):
            e = [abs(m[index] - reference[index]) for m in coarse]
            orders.append(f"{label} " + ", ".join(f"{np.log2(a / b):.2f}"
                                                  for a, b in zip(e, e[1:]) if b > 0))
        lines += ["", "Observed orders in dx: " + "; ".join(orders) + "."]
    lines += extrapolation(measures, dxs)
    fine = [measures[r["name"]] for r in dts if r["name"] in measures
            and r["overrides"]["time_step"] <= PAPER_DT / 2 * (1 + 1e-9)]
    if fine:
        d = [m[0] for m in fine]
        d90 = [m[2] for m in fine]
        lines += ["", f"Over the {len(fine)} runs at dt <= {PAPER_DT / 2:.3g} s (every "
                  f"integrator): D(t_f) spreads over {min(d):.3f}-{max(d):.3f} m, D90 over "
                  f"{min(d90):.3f}-{max(d90):.3f} m."]
    return lines + [""]


def extrapolation(measures: dict, dxs: list) -> list[str]:
    """Richardson extrapolation of D, D99 and D90 at t_f from the three finest spacings (dt
    follows dx): the converged value, each run's error against it, and what 1 % costs."""
    runs = [r for r in dxs if r["name"] in measures][-3:]
    if len(runs) < 3:
        return []
    spacing = runs[-1]["overrides"]["particle_spacing"]
    lines = ["", "Richardson extrapolation from the three finest spacings "
             f"({', '.join(r['name'] for r in runs)}; dt follows dx): the observed order, the "
             "converged value it points to, the finest run's error against it, and the "
             "spacing and time loop (particles x steps go as dx^-3) that a 1 % error needs.",
             "", "| measure | order | extrapolated (m) | error of the finest | dx for 1 % (m) | "
             "predicted loop (s) |", "|---|---|---|---|---|---|"]
    for index, label in enumerate(("D(t_f)", "D99", "D90")):
        values = [measures[r["name"]][index] for r in runs]
        c = grid_convergence([r["overrides"]["particle_spacing"] for r in runs], values)
        if c.extrapolated is None or not c.extrapolated_error:
            lines.append(f"| {label} | {c.verdict} | - | - | - | - |")
            continue
        order, limit = c.order, c.extrapolated
        needed = spacing * (0.01 / c.extrapolated_error) ** (1 / order)
        cost = runs[-1]["loop_time"] * (spacing / needed) ** 3
        lines.append(f"| {label} | {order:.2f} | {limit:.3f} | "
                     f"{100 * abs(values[-1] - limit) / limit:.1f} % | {needed:.2g} | "
                     f"{cost:.3g} |")
    return lines


def peers() -> list[str]:
    """The table of benchmarks/peers.json (written by benchmarks/peers.py), if it exists."""
    path = Path(__file__).resolve().parent / "peers.json"
    if not path.is_file():
        return []
    peer = json.loads(path.read_text())
    p, s = peer["pysph"], peer["pyslick"]
    return ["## Against PySPH (one thread, one run: `python benchmarks/peers.py`)", "",
            "| code | case | particles | steps | time loop (s), median of "
            f"{peer['repeats']} | particle-steps/s |", "|---|---|---|---|---|---|",
            f"| PySPH {p['version']} | {p['case']} | {p['fluid_particles']} fluid + "
            f"{p['wall_particles']} wall | {p['steps']} | {p['median_s']:.2f} "
            f"({', '.join(f'{t:.2f}' for t in p['solve_s'])}) | "
            f"{p['particle_steps_per_second']:.3g} |",
            f"| pyslick ({s['precision']}) | {s['case']}: the paper's scheme, explicit Euler | "
            f"{s['moving_particles']} oil | {s['steps']} | {s['median_s']:.2f} "
            f"({', '.join(f'{t:.2f}' for t in s['loop_s'])}) | "
            f"{s['particle_steps_per_second']:.3g} |", "",
            f"pyslick takes {1 / peer['ratio']:.3f} of PySPH's time ({peer['ratio']:.2f}x "
            "faster). PySPH's time is its solve alone (its code generation and compilation "
            "at set-up excluded), pyslick's the time loop of its summary. PySPH's tank walls "
            "are particles that enter the pair sums, pyslick's are planes; particle-steps "
            "count the fluid particles of both.", ""]


def throughput(results):
    print("throughput")
    return [run_point(results, "paper", threads=t, repeats=3) for t in (1, 2)]


def scaling(results):
    print("scaling")
    rows = []
    for side in (32, 100, 316, 1000):
        dx = 1.0 / side
        dt = PAPER_DT * dx / PAPER_DX
        for threads in (1, 2):
            rows.append(run_point(results, f"scale{side * side}", threads=threads, repeats=3,
                                  particle_spacing=dx, time_step=dt, end_time=30.5 * dt,
                                  series_every=1000000))
    return rows


SKIPS = {
    "baseline": {},
    "static water": {"water": "static"},
    "no laminar viscosity": {"laminar_viscosity": False},
    "no CSPM density": {"renormalise_every": 0},
    "CSPM density every 10 steps": {"renormalise_every": 10},
    "CSPM density every 30 steps": {"renormalise_every": 30},
    "constant h": {"variable_smoothing": False},
    "no CSPM gradient": {"pressure_gradient": "symmetric"},
    "neighbour list every step (skin 0)": {"neighbour_skin": 0.0},
    "skin 0.2": {"neighbour_skin": 0.2},
}


def skips(results):
    print("what each piece costs")
    return {label: run_point(results, "skip-" + label.replace(" ", "_").replace("(", "")
                             .replace(")", ""), **overrides) for label, overrides in SKIPS.items()}


def time_steps(results):
    print("time step and integrator")
    rows = []
    for integrator in ("euler", "symplectic_euler", "leapfrog"):
        for divisor in (1, 2, 4):
            rows.append(run_point(results, f"dt{divisor}-{integrator}", integrator=integrator,
                                  time_step=PAPER_DT / divisor))
    # The reference of the time-step study: leapfrog at an eighth of the paper's dt.
    rows.append(run_point(results, "dt8-leapfrog", integrator="leapfrog",
                          time_step=PAPER_DT / 8))
    return rows


def resolutions(results, finest: bool):
    print("resolution")
    rows = []
    for dx in (0.04, 0.02, 0.01) + ((0.005,) if finest else ()):
        rows.append(run_point(results, f"dx{dx}", particle_spacing=dx,
                              time_step=PAPER_DT * dx / PAPER_DX))
    return rows


def pareto(points):
    """The points no other point beats in both cost and error."""
    front = []
    for p in sorted(points, key=lambda p: (p["cost"], p["error"])):
        if not front or p["error"] < front[-1]["error"]:
            front.append(p)
    return front


def report(results, finest):
    paper = [results[f"paper@{t}"] for t in (1, 2)]
    lines = ["# Benchmarks", "",
             "Written by `python benchmarks/run.py` from `benchmarks/results.json` (and "
             "`benchmarks/peers.json`); each was measured on a machine of 2 cores, shared "
             "and noisy (results.json on an AMD EPYC, peers.json on an Intel Xeon): medians "
             "of the repeats, and compare within a table. Times are the solver's time loop "
             "(`loop_time_s` of `summary.json`), excluding set-up and output. "
             "Particle-steps per second = moving particles x steps / loop time.", ""]
    lines += ["## The paper's case (cr092: 2,500 particles, 5,847 steps, all physics)", "",
              "| threads | loop time (s), median of 3 | particle-steps/s | D(t_f) (m) |",
              "|---|---|---|---|"]
    for r in paper:
        lines.append(f"| {r['threads']} | {r['loop_time']:.3f} ({', '.join(f'{t:.2f}' for t in r['loop_times'])}) "
                     f"| {r['particle_steps_per_second']:.3e} | {r['diameter']:.4f} |")
    lines += ["", f"Speed-up with 2 threads: {paper[0]['loop_time'] / paper[1]['loop_time']:.2f}x. "
              "Any number of threads gives the same results to the last bit (the pair sums go "
              "by bands of cells; tested for 1 to 4 threads in tests/test_threads.py).", ""]

    lines += peers()
    lines += ["## Cost per particle-step from 1e3 to 1e6 particles", "",
              "The paper's scene at dx = 1/side, 30 steps of dt = 1.41e-4 dx/0.02; loop times are "
              "medians of 3 runs.", "",
              "| particles | threads | loop (s) | ns per particle-step | speed-up | max RSS (MB) | bytes per particle |",
              "|---|---|---|---|---|---|---|"]
    for side in (32, 100, 316, 1000):
        one = results.get(f"scale{side * side}@1")
        two = results.get(f"scale{side * side}@2")
        for r in (one, two):
            if r is None:
                continue
            ns = 1e9 / r["particle_steps_per_second"]
            speed = one["loop_time"] / r["loop_time"] if one else float("nan")
            lines.append(f"| {r['oil_particles']} | {r['threads']} | {r['loop_time']:.3f} | {ns:.0f} "
                         f"| {speed:.2f} | {r['max_rss_kb'] / 1024:.0f} | "
                         f"{r['max_rss_kb'] * 1024 / r['oil_particles']:.0f} |")
    lines += ["", "Bytes per particle are the peak resident memory of the whole process over "
              "the particle count, so the small runs are dominated by the fixed cost of the "
              "executable.", ""]

    base = results["skip-baseline@1"]
    lines += ["## What each optional piece costs and changes (cr092, 1 thread)", "",
              "| variant | loop (s) | cost vs baseline | D(t_f) (m) | D(t_f) change (m) | max abs(D(t) change) (m) |",
              "|---|---|---|---|---|---|"]
    for label in SKIPS:
        key = "skip-" + label.replace(" ", "_").replace("(", "").replace(")", "") + "@1"
        r = results.get(key)
        if r is None:
            continue
        if "diverged" in r:
            lines.append(f"| {label} | - | - | stopped {r['diverged']} | - | - |")
            continue
        lines.append(f"| {label} | {r['loop_time']:.2f} | {r['loop_time'] / base['loop_time']:.2f} | "
                     f"{r['diameter']:.4f} | {r['diameter'] - base['diameter']:+.4f} | "
                     f"{curve_error(r, base):.4f} |")
    lines += [""]

    points = []
    lines += ["## Run time against error", "",
              "Reference: the finest run of its study. Error of D(t_f), and of the whole curve "
              "(largest abs(D(t) - D_ref(t))).", "",
              "| study | run | loop (s) | D(t_f) (m) | error D(t_f) (m) | curve error (m) | D(t_f) - Fay (m) |",
              "|---|---|---|---|---|---|---|"]
    dts = [results[f"dt{d}-{i}@1"] for i in ("euler", "symplectic_euler", "leapfrog")
           for d in (1, 2, 4)]
    dt_ref = results["dt8-leapfrog@1"]
    dts.append(dt_ref)
    dxs = [results[k] for k in sorted(results) if k.startswith("dx") and "diverged" not in results[k]]
    dxs.sort(key=lambda r: -r["overrides"]["particle_spacing"])
    dx_ref = dxs[-1]
    for study, rows, ref in (("time step", dts, dt_ref), ("resolution", dxs, dx_ref)):
        for r in rows:
            if "diverged" in r:
                # A health check stopped it (fortran/run/slick_health.f90): no error to show.
                lines.append(f"| {study} | {r['name']} | - | - | - | - | stopped {r['diverged']} |")
                continue
            error, curve = abs(r["diameter"] - ref["diameter"]), curve_error(r, ref)
            lines.append(f"| {study} | {r['name']} | {r['loop_time']:.2f} | {r['diameter']:.4f} | "
                         f"{error:.4f} | {curve:.4f} | {r['diameter'] - r['fay']:+.4f} |")
            if r is not ref:
                points.append({"name": r["name"], "cost": r["loop_time"], "error": curve})
    order_lines = []
    for integrator in ("euler", "symplectic_euler", "leapfrog"):
        if any("diverged" in results[f"dt{d}-{integrator}@1"] for d in (1, 2, 4)):
            order_lines.append(f"{integrator}: - (a run was stopped)")
            continue
        e = [abs(results[f"dt{d}-{integrator}@1"]["diameter"] - dt_ref["diameter"])
             for d in (1, 2, 4)]
        order_lines.append(f"{integrator}: " + ", ".join(
            f"{np.log2(a / b):.2f}" for a, b in zip(e, e[1:]) if b > 0))
    if len(dxs) >= 3:
        e = [abs(r["diameter"] - dx_ref["diameter"]) for r in dxs[:-1]]
        order_lines.append("dx: " + ", ".join(f"{np.log2(a / b):.2f}" for a, b in zip(e, e[1:]) if b > 0))
    lines += ["", "Observed orders of convergence of D(t_f) (log2 of successive error ratios "
              "against the reference): " + "; ".join(order_lines) + ".", ""]
    front = pareto(points)
    lines += ["Pareto front (cheapest settings for a given curve error): " +
              ", ".join(f"{p['name']} ({p['cost']:.1f} s, {p['error']:.3f} m)" for p in front) + ".", ""]
    lines += bulk_table(dts, dt_ref, dxs, dx_ref)
    def saving(label: str) -> str:
        key = "skip-" + label.replace(" ", "_").replace("(", "").replace(")", "") + "@1"
        return f"{100 * (1 - results[key]['loop_time'] / base['loop_time']):.0f} % of the time"

    water = results["skip-static_water@1"]["loop_time"] / base["loop_time"]
    water_cost = f"{100 * (water - 1):.0f} %"

    lines += ["## Reading these numbers", "",
              "- D(t_f) is the extreme of the particle cloud: a few particles thrown ahead set "
              "it, which makes it a noisy functional; the span of the bulk of the slick (D90 "
              "above) varies far less over the time steps and has about half the error in dx. "
              "D(t_f) converges slowly in dt and dx and not monotonically; the curve errors are of the same size as the D(t_f) errors "
              "because the fronts separate late in the run.",
              "- CSPM density renormalisation is what keeps the paper's explicit Euler stable "
              "here: without it, or applied only every 30 steps, a particle's density falls "
              "to half the rest density and the density health check stops the run (the "
              "step is in the table; before the check existed, the runs became non-finite "
              "at steps 728 and 1744); every 10 steps runs and saves "
              f"{saving('CSPM density every 10 steps')}.",
              "- The laminar viscosity term (Reynolds number of order 1e5) changes D(t_f) by "
              "millimetres and costs little; still water particles cost "
              f"{water_cost} more time and change D(t_f) by decimetres, so they are no detail.",
              "- The neighbour list kept with a skin of 0.1 of the support is cheaper than "
              "rebuilding it every step; the differences in D are round-off amplified by "
              "thousands of steps of particle motion.", "",
              "## Recommended settings", "",
              "- Keep the paper's dt = 1.41e-4 s at dx = 0.02 m for comparison with the paper; "
              "at that dt, `integrator = 'leapfrog'` costs one rate evaluation per step like "
              "Euler (the times differ within this machine's noise) and its D(t) lies "
              "closer to the dt/8 reference (see the table), so it is the better choice for "
              "new work. D(t_f) itself has not converged in dt or dx at these resolutions: "
              "quote it with the spread of this table, not to four decimals.",
              "- Keep CSPM density renormalisation every step (the default): every 10 steps "
              f"saves {saving('CSPM density every 10 steps')} but shifts D(t_f) by centimetres, "
              "every 30 steps does not run to t_f.",
              "- `laminar_viscosity = .false.` is safe for this scene (millimetres) but saves "
              f"nothing measurable; `water = 'static'` changes the answer and costs {water_cost} "
              "more: choose it for the physics, not for speed.", ""]
    (DOCS / "benchmarks.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {DOCS / 'benchmarks.md'}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--finest", action="store_true", help="also run dx = 0.005")
    parser.add_argument("--report-only", action="store_true")
    args = parser.parse_args()
    WORK.mkdir(parents=True, exist_ok=True)
    results = load()
    if not args.report_only:
        throughput(results)
        skips(results)
        time_steps(results)
        resolutions(results, args.finest)
        scaling(results)
    report(results, args.finest)
    return 0


if __name__ == "__main__":
    sys.exit(main())
