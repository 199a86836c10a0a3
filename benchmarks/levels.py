"""Levels of resolution against one spacing: the floating slick (cases/floating.nml, the
hydrostatic split that levels need in both; or another slick case, --case) at one finest
spacing, once in uniform water
and once with the water in levels (&scene water_levels), to the same end, one run after
the other on the same threads. Reports each run's moving particles, time loop and
particle-steps/s, the extent (where the thickness profile crosses its threshold,
interpolated) at each t_f and its largest change at any stored time, D(t_f), and the
front's mean Froude number over 2-5 t_f; writes the table to benchmarks/levels.json (or
--output).

    python benchmarks/levels.py                      # dx 0.02 m, 3 levels, 5 t_f (~30 min)
    python benchmarks/levels.py --dx 0.04 --levels 2 --threads 2
    python benchmarks/levels.py --reuse              # the runs already in runs/levels-*
    python benchmarks/levels.py --same-step          # the levels at the uniform run's step
    python benchmarks/levels.py --case cases/circular.nml --dx 0.04 --levels 2 \
        --output benchmarks/levels_circular.json       # the circular slick (~15 min)

Runs go to runs/levels-<dx>-<levels>[-far<depth>]/ (runs/<case>-levels-... for another
case than the floating slick) under the working directory; with
--reuse a completed run there is read, not rerun (whatever build made it: remove a run's
directory to measure it again).
"""

from __future__ import annotations

import argparse
from typing import Any
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import pyslick  # noqa: E402
from pyslick import analysis  # noqa: E402
from pyslick.case import effective_case  # noqa: E402
from pyslick.errors import OutputError  # noqa: E402

CASE = ROOT / "cases" / "floating.nml"
SPLIT = 0.3          #: m, the hydrostatic split of both runs (the case's circular twin's)
T_F = (1, 2, 3, 4, 5)


def run(dx: float, levels: int, end: float, threads: int, root: Path, reuse: bool,
        far: float | None = None, near: float | None = None,
        time_step: float | None = None, case_path: Path = CASE,
        overrides: dict[str, Any] | None = None):
    """One run of the slick of `case_path`; its Result. `time_step` (s) fixes the step
    (by default from the case's CFL, force and viscous limits); `overrides` sets further
    case variables by name (as `--set NAME=VALUE`), each named in the run's name."""
    overrides = overrides or {}
    prefix = "" if case_path.resolve() == CASE else f"{case_path.stem}-"
    name = (f"{prefix}levels-{dx:g}-{levels}" + (f"-near{near:g}" if near and levels > 1 else "")
            + (f"-far{far:g}" if far and levels > 1 else "")
            + (f"-dt{time_step:.6e}" if time_step else "")
            + "".join(f"-{key}{value}" for key, value in sorted(overrides.items())))
    directory = root / name
    if reuse:
        try:
            result = pyslick.load_result(directory)
            if result.status == "completed":
                return result
        except OutputError:
            pass
    case = pyslick.Case.load(case_path)
    values = effective_case(case_path)
    t_f = pyslick.fay.phase_end_time(values["scene"]["column_height"],
                                     values["fluid"]["oil_density"],
                                     values["fluid"]["water_density"])
    extra = {"far_level_depth": far} if far and levels > 1 else {}
    if near and levels > 1:
        extra["level_depth"] = near
    if time_step:
        extra["time_step"] = time_step
    return pyslick.run(case, quiet=True, threads=threads, particle_spacing=dx,
                       water_levels=levels, hydrostatic_split=SPLIT,
                       end_time=round(end * t_f, 3), run_name=name, output_root=str(root),
                       **extra, **overrides)


def measures(result) -> dict:
    spill = analysis.spill_of(result)
    fronts = analysis.fronts(result, (2.0, 5.0))
    summary = result.summary
    interpolated = result.extent_interpolated
    return {
        "time_s": result.time.tolist(),
        "extent_interpolated_m": None if interpolated is None else interpolated.tolist(),
        "moving_particles": summary["moving_particles"],
        "particles_per_level": summary.get("particles_per_level"),
        "steps": summary["steps"],
        "loop_time_s": summary["loop_time_s"],
        "particle_steps_per_second": summary["particle_steps_per_second"],
        "threads": summary["threads"],
        "extent_m": {k: float(np.interp(k * spill.t_f, result.time, interpolated))
                     for k in T_F if k * spill.t_f <= result.time[-1] * (1 + 1e-9)},
        "diameter_t_f_m": analysis.value_at(result, 1, "diameter"),
        "froude_2_5": float(np.mean([f.froude for f in fronts])) if fronts else None,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", type=Path, default=CASE, help="the slick case (default "
                        "cases/floating.nml)")
    parser.add_argument("--dx", type=float, default=0.02, help="finest spacing, m")
    parser.add_argument("--levels", type=int, default=3, help="water_levels of the run in levels")
    parser.add_argument("--far", type=float, default=None,
                        help="far_level_depth of the run in levels, m (default level_depth)")
    parser.add_argument("--near", type=float, default=None,
                        help="level_depth of the run in levels, m (default the case's)")
    parser.add_argument("--end", type=float, default=5.0, help="end, in t_f")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--reuse", action="store_true")
    parser.add_argument("--same-step", action="store_true",
                        help="the run in levels takes the uniform run's time step, so that "
                             "only the layout differs (by default each its own CFL limit)")
    parser.add_argument("--output", type=Path, default=ROOT / "benchmarks" / "levels.json")
    args = parser.parse_args()
    root = Path("runs")
    uniform_run = run(args.dx, 1, args.end, args.threads, root, args.reuse,
                      case_path=args.case)
    uniform = measures(uniform_run)
    step = uniform_run.summary["time_step_s"] if args.same_step else None
    levels = measures(run(args.dx, args.levels, args.end, args.threads, root, args.reuse,
                          args.far, args.near, step, args.case))
    table = {"case": args.case.resolve().relative_to(ROOT).as_posix(), "dx_m": args.dx, "levels": args.levels, "level_depth_m": args.near,
             "far_level_depth_m": args.far,
             "end_t_f": args.end, "same_time_step": args.same_step,
             "hydrostatic_split_m": SPLIT, "uniform": uniform, "in_levels": levels,
             "speed_up": uniform["loop_time_s"] / levels["loop_time_s"]}
    print(f"| | uniform dx {args.dx:g} m | {args.levels} levels | change |")
    print("| --- | --- | --- | --- |")
    print(f"| moving particles | {uniform['moving_particles']} | {levels['moving_particles']} | "
          f"{levels['moving_particles'] / uniform['moving_particles']:.3f} |")
    print(f"| time loop (s), {args.threads} thread(s) | {uniform['loop_time_s']:.0f} | "
          f"{levels['loop_time_s']:.0f} | {1 / table['speed_up']:.3f} |")
    for k, value in uniform["extent_m"].items():
        other = levels["extent_m"].get(k)
        if other is not None:
            print(f"| extent at {k} t_f (m) | {value:.3f} | {other:.3f} | "
                  f"{(other / value - 1) * 100:+.1f} % |")
    # Unless --same-step, the runs' steps differ (each from its CFL limit): the levels'
    # extent at the uniform run's stored times, linear between its own rows.
    times = np.array(uniform["time_s"])
    times = times[times <= levels["time_s"][-1]]
    change = np.abs(np.interp(times, levels["time_s"], levels["extent_interpolated_m"])
                    / np.array(uniform["extent_interpolated_m"][:len(times)]) - 1)
    table["largest_extent_change"] = float(change.max())
    for run_table in (uniform, levels):
        del run_table["time_s"], run_table["extent_interpolated_m"]
    args.output.write_text(json.dumps(table, indent=2) + "\n")
    print(f"| largest change of the extent, any stored time | | | {change.max() * 100:.1f} % |")
    print(f"| D(t_f) (m) | {uniform['diameter_t_f_m']:.3f} | {levels['diameter_t_f_m']:.3f} | "
          f"{(levels['diameter_t_f_m'] / uniform['diameter_t_f_m'] - 1) * 100:+.1f} % |")
    if uniform["froude_2_5"] and levels["froude_2_5"]:
        print(f"| front Froude number, 2-5 t_f | {uniform['froude_2_5']:.3f} | "
              f"{levels['froude_2_5']:.3f} | "
              f"{(levels['froude_2_5'] / uniform['froude_2_5'] - 1) * 100:+.1f} % |")


if __name__ == "__main__":
    main()
