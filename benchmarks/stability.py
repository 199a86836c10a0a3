"""Stability map of the paper's scene: which settings finish, which break, how and when.

    python benchmarks/stability.py          # every point (about 10 min on 2 cores)
    python benchmarks/stability.py --report-only

Each point runs the executable on cases/cr092.nml with some variables changed, one
OpenMP thread per run and one run per core, and records whether it finished, which health
check stopped it (slick_health) and when, D(t_f) and the extremes the checks saw. Points
are kept in benchmarks/stability.json, so an interrupted map resumes; docs/stability.md
and docs/stability_map.png are written from the stored points.

The sweeps: time step from a quarter of the paper's to four times it, CR from 0 to 1,
alpha from 0 to 1, Tait's B from a quarter to four times the paper's, resolution dx =
0.04, 0.02, 0.01 m (dt following dx), each under both gravity models; a dt-alpha grid for
the map; and the scene run to 10 t_f.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
import pyslick  # noqa: E402  (the editable install; rebuilds ./build when needed)

EXECUTABLE = Path(os.environ.get("SLICK_SPH", ROOT / "build" / "slick_sph"))
WORK = ROOT / "benchmarks" / "work" / "stability"
RESULTS = ROOT / "benchmarks" / "stability.json"
DOCS = ROOT / "docs"
PAPER = {"time_step": 1.41e-4, "restitution": 0.92, "av_alpha": 0.30, "eos_b": 0.85e5,
         "particle_spacing": 0.02}
T_F = 0.8244  # s, Eq. 10
GRAVITIES = ("full", "reduced")

# Words of each health check's message (fortran/run/slick_health.f90) and a short label.
CHECKS = [
    ("not finite", "non-finite"),
    ("smoothing length fell", "h <= 0"),
    ("off the rest density", "density"),
    ("courant_limit", "CFL"),
    ("viscous limit", "viscous"),
    ("behind plane", "left domain"),
    ("clumping", "clumping"),
    ("min_neighbours", "few neighbours"),
    ("max_neighbours", "many neighbours"),
]


def points() -> list[tuple[str, dict]]:
    """Every point of the map: (name, overrides)."""
    out = []
    for gravity in GRAVITIES:
        g = {"gravity_model": gravity}
        for factor in (0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0):
            out.append((f"dt{factor}-{gravity}", {**g, "time_step": PAPER["time_step"] * factor}))
        for cr in (0.0, 0.25, 0.5, 0.7, 0.92, 1.0):
            out.append((f"cr{cr}-{gravity}", {**g, "restitution": cr}))
        for alpha in (0.0, 0.05, 0.1, 0.3, 0.6, 1.0):
            out.append((f"alpha{alpha}-{gravity}", {**g, "av_alpha": alpha}))
        for factor in (0.25, 0.5, 1.0, 2.0, 4.0):
            out.append((f"b{factor}-{gravity}", {**g, "eos_b": PAPER["eos_b"] * factor}))
        for dx in (0.04, 0.02, 0.01):
            out.append((f"dx{dx}-{gravity}", {**g, "particle_spacing": dx,
                                              "time_step": PAPER["time_step"] * dx / 0.02}))
        out.append((f"long-{gravity}", {**g, "end_time": 10 * T_F, "series_every": 10}))
    # The long run under full gravity again without the check that stopped it: what the
    # check saved it from.
    out.append(("long-full-no-density-check", {"gravity_model": "full", "end_time": 10 * T_F,
                                               "series_every": 10, "density_tolerance": 100.0}))
    for factor in (0.5, 1.0, 2.0, 3.0, 4.0):
        for alpha in (0.0, 0.1, 0.3, 0.6, 1.0):
            out.append((f"grid-dt{factor}-alpha{alpha}",
                        {"time_step": PAPER["time_step"] * factor, "av_alpha": alpha}))
    return out


def run_point(name: str, overrides: dict) -> dict:
    case = pyslick.Case.load(ROOT / "cases" / "cr092.nml").replace(
        run_name=name, output_root=str(WORK / "runs"), progress=False, **overrides)
    path = case.write(WORK / f"{name}.nml")
    completed = subprocess.run([str(EXECUTABLE), str(path)], cwd=WORK, capture_output=True,
                               text=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
    record = {"name": name, "overrides": overrides, "status": completed.returncode}
    if completed.returncode == 0:
        summary = json.loads((WORK / "runs" / name / "summary.json").read_text())
        record.update({key: summary[key] for key in (
            "diameter_m", "end_time_s", "steps", "loop_time_s", "max_courant",
            "max_density_deviation", "min_pair_distance_m", "min_mean_neighbours",
            "max_mean_neighbours")})
        record["outcome"] = "finished"
        particles = (WORK / "runs" / name / "particles.csv").read_text().splitlines()[1:]
        masses = [float(line.split(",")[7]) for line in particles]
        record["particles"] = len(masses)
        record["mass"] = sum(masses)
    elif completed.returncode == 7:
        message = completed.stderr.strip().splitlines()[-1]
        record["message"] = message
        step = re.search(r"at step (\d+) \(t = +([0-9.Ee+-]+) s\)", message)
        record["failed_step"], record["failed_time"] = int(step[1]), float(step[2])
        record["outcome"] = next(label for words, label in CHECKS if words in message)
    else:
        raise RuntimeError(f"{name}: status {completed.returncode}: {completed.stderr}")
    print(f"  {name}: {record['outcome']}", flush=True)
    return record


def measure(results: dict) -> None:
    WORK.mkdir(parents=True, exist_ok=True)
    todo = [(n, o) for n, o in points() if n not in results]
    print(f"stability map: {len(todo)} of {len(points())} points to run")
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        for record in pool.map(lambda point: run_point(*point), todo):
            results[record["name"]] = record
            RESULTS.write_text(json.dumps(results, indent=1, sort_keys=True))


def cell(record: dict) -> str:
    if record["outcome"] == "finished":
        return f"finished, D = {record['diameter_m']:.3f} m"
    return (f"**{record['outcome']}** at t = {record['failed_time']:.3f} s "
            f"(step {record['failed_step']})")


def sweep_table(results: dict, prefix: str, label: str, values, fmt) -> list[str]:
    lines = [f"| {label} | full gravity | reduced gravity |", "| --- | --- | --- |"]
    for value in values:
        row = []
        for gravity in GRAVITIES:
            record = results.get(f"{prefix}{value}-{gravity}")
            row.append(cell(record) if record else "-")
        lines.append(f"| {fmt(value)} | {row[0]} | {row[1]} |")
    return lines


def draw_map(results: dict) -> Path:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    factors, alphas = (0.5, 1.0, 2.0, 3.0, 4.0), (0.0, 0.1, 0.3, 0.6, 1.0)
    figure, axes = plt.subplots(figsize=(7, 4.5))
    colours = {"finished": "tab:green"}
    for i, factor in enumerate(factors):
        for j, alpha in enumerate(alphas):
            record = results.get(f"grid-dt{factor}-alpha{alpha}")
            if record is None:
                continue
            ok = record["outcome"] == "finished"
            axes.scatter(i, j, s=900, marker="s", color=colours.get(record["outcome"],
                                                                  "tab:red"))
            text = (f"{record['diameter_m']:.2f} m" if ok else
                    f"{record['outcome']}\n{record['failed_time']:.2f} s")
            axes.annotate(text, (i, j), ha="center", va="center", fontsize=7,
                          color="white")
    axes.set_xticks(range(len(factors)), [f"{f:g}" for f in factors])
    axes.set_yticks(range(len(alphas)), [f"{a:g}" for a in alphas])
    axes.set_xlabel("time step / the paper's 1.41e-4 s")
    axes.set_ylabel("artificial viscosity alpha")
    axes.set_title("Paper's scene, full gravity, to t_f: green finished (D), red stopped")
    axes.set_xlim(-0.6, len(factors) - 0.4)
    axes.set_ylim(-0.6, len(alphas) - 0.4)
    figure.tight_layout()
    path = DOCS / "stability_map.png"
    figure.savefig(path, dpi=120)
    plt.close(figure)
    return path


def report(results: dict) -> None:
    finished = sum(r["outcome"] == "finished" for r in results.values())
    lines = [
        "# Stability map",
        "",
        "Generated by `python benchmarks/stability.py` from `benchmarks/stability.json`: "
        "the paper's scene (cases/cr092.nml: 2,500 particles, explicit Euler, CSPM, variable "
        "h, collisions) with one setting changed at a time, under the full gravity of Eq. 2 "
        "and the buoyancy-reduced gravity of Fay's law, to t_f = 0.8244 s unless stated. "
        "A run either finishes or is stopped by a health check (docs/model.md, "
        "`&checks`); the table gives the check and when. No run crashed.",
        "",
        f"{len(results)} runs: {finished} finished, {len(results) - finished} stopped by a "
        "check.",
        "",
        "![dt-alpha map](stability_map.png)",
        "",
        "## Time step (the paper's 1.41e-4 s times)",
        "",
        *sweep_table(results, "dt", "dt factor", (0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0),
                     lambda v: f"{v:g} ({v * PAPER['time_step']:.3g} s)"),
        "",
        "## Restitution coefficient CR",
        "",
        *sweep_table(results, "cr", "CR", (0.0, 0.25, 0.5, 0.7, 0.92, 1.0), lambda v: f"{v:g}"),
        "",
        "## Artificial viscosity alpha (Eq. 6)",
        "",
        *sweep_table(results, "alpha", "alpha", (0.0, 0.05, 0.1, 0.3, 0.6, 1.0),
                     lambda v: f"{v:g}"),
        "",
        "## Tait's B (the paper's 0.85e5 Pa times)",
        "",
        *sweep_table(results, "b", "B factor", (0.25, 0.5, 1.0, 2.0, 4.0),
                     lambda v: f"{v:g} ({v * PAPER['eos_b']:.3g} Pa)"),
        "",
        "## Resolution (dt = 1.41e-4 s x dx / 0.02 m)",
        "",
        *sweep_table(results, "dx", "dx (m)", (0.04, 0.02, 0.01), lambda v: f"{v:g}"),
        "",
        "## Long runs: to 10 t_f = 8.244 s",
        "",
        "| run | outcome | what the check saw, or the extremes of a finished run |",
        "| --- | --- | --- |",
    ]
    for name in ("long-full", "long-full-no-density-check", "long-reduced"):
        record = results.get(name)
        if record is None:
            continue
        if record["outcome"] == "finished":
            seen = (f"density within {100 * record['max_density_deviation']:.1f} %, Courant "
                    f"<= {record['max_courant']:.3f}, {record['particles']} particles of "
                    f"total mass {record['mass']:.6f} kg/m, mean neighbours >= "
                    f"{record['min_mean_neighbours']:.1f}")
        else:
            seen = re.search(r"\), (particle \d+: [^;]*)", record["message"])[1]
        lines.append(f"| {name} | {cell(record)} | {seen.replace('|', chr(92) + '|')} |")
    lines += ["", "## Every point", "",
              "| run | changed | outcome | D(t_f) (m) | max density dev. | max Courant | "
              "closest pair / dx | particles, total mass (kg/m) |",
              "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for name in sorted(results):
        r = results[name]
        changed = ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
                            for k, v in r["overrides"].items())
        if r["outcome"] == "finished":
            dx = r["overrides"].get("particle_spacing", PAPER["particle_spacing"])
            lines.append(f"| {name} | {changed} | finished | {r['diameter_m']:.4f} | "
                         f"{r['max_density_deviation']:.4f} | {r['max_courant']:.3f} | "
                         f"{r['min_pair_distance_m'] / dx:.2e} | "
                         f"{r['particles']}, {r['mass']:.6f} |")
        else:
            lines.append(f"| {name} | {changed} | {r['outcome']} at step {r['failed_step']} "
                         f"(t = {r['failed_time']:.4f} s) | - | - | - | - | - |")
    kept = findings()
    (DOCS / "stability.md").write_text("\n".join(lines) + "\n\n" + kept)
    draw_map(results)
    print(f"wrote {DOCS / 'stability.md'}")


# What the map shows is written by hand below this marker in docs/stability.md, from the
# measured points; a rerun keeps it.
MARKER = "<!-- findings: written by hand, kept by reruns -->"


def findings() -> str:
    path = DOCS / "stability.md"
    text = path.read_text() if path.is_file() else ""
    return text[text.index(MARKER):] if MARKER in text else MARKER + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--report-only", action="store_true")
    args = parser.parse_args()
    results = json.loads(RESULTS.read_text()) if RESULTS.is_file() else {}
    if not args.report_only:
        measure(results)
    report(results)


if __name__ == "__main__":
    main()
