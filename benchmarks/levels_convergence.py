"""Convergence of the floating slick in levels of resolution: the same layout of levels
(the finest to --near m under the column and --far m beyond it, each coarser level as
deep again below) at several finest spacings, to 5 t_f. Reports each run's moving
particles and time loop, the extent (interpolated) at 1-5 t_f, D(t_f) and the front's
mean Froude number over 2-5 t_f; the change from each spacing to the next finer; with
three spacings in ratio 2 that change monotonically, the observed order, and where it
is at least 1/2 the Richardson value. Writes
the table to benchmarks/levels_convergence.json (or --output).

    python benchmarks/levels_convergence.py --dx 0.04 0.02 0.01     # ~1 h on one thread
    python benchmarks/levels_convergence.py --dx 0.04 0.02 0.01 --reuse
    python benchmarks/levels_convergence.py --set shifting=4 \
        --output benchmarks/levels_convergence_shifting.json      # another scheme

The runs are benchmarks/levels.py's (runs/levels-<dx>-<levels>-near<d>-far<d>/ under
--root); with --reuse a completed run there is read, not rerun.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

import levels  # noqa: E402
from pyslick.__main__ import _overrides  # noqa: E402
from pyslick.convergence import grid_convergence  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", type=float, nargs="+", default=[0.04, 0.02, 0.01],
                        help="finest spacings, m, coarsest first")
    parser.add_argument("--levels", type=int, default=3)
    parser.add_argument("--near", type=float, default=1.06, help="level_depth, m")
    parser.add_argument("--far", type=float, default=0.45, help="far_level_depth, m")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--root", type=Path, default=Path("runs"))
    parser.add_argument("--reuse", action="store_true")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="a case variable of every run (repeatable), e.g. --set shifting=4")
    parser.add_argument("--output", type=Path,
                        default=ROOT / "benchmarks" / "levels_convergence.json")
    args = parser.parse_args()
    overrides = _overrides(args.set)
    runs = []
    for dx in args.dx:
        result = levels.run(dx, args.levels, 5.0, args.threads, args.root, args.reuse,
                            args.far, args.near, overrides=overrides)
        row = levels.measures(result)
        del row["time_s"], row["extent_interpolated_m"]
        runs.append({"dx_m": dx, "status": result.status,
                     "solver_digest": result.summary.get("solver_digest"), **row})
    quantities = {f"extent {k} t_f (m)": (lambda r, k=k: r["extent_m"].get(k)) for k in levels.T_F}
    quantities["D(t_f) (m)"] = lambda r: r["diameter_t_f_m"]
    quantities["front Fr, 2-5 t_f"] = lambda r: r["froude_2_5"]
    table = {"levels": args.levels, "level_depth_m": args.near, "far_level_depth_m": args.far,
             "hydrostatic_split_m": levels.SPLIT, "overrides": overrides, "runs": runs,
             "orders": {}}
    print("| | " + " | ".join(f"dx {r['dx_m']:g} m" for r in runs) + " | changes | order | "
          "Richardson | GCI fine | asymptotic |")
    print("|---" * (len(runs) + 6) + "|")
    print("| moving particles | " + " | ".join(str(r["moving_particles"]) for r in runs)
          + " | | | | | |")
    print(f"| time loop (s), {args.threads} thread(s) | "
          + " | ".join(f"{r['loop_time_s']:.0f}" for r in runs) + " | | | | | |")
    for name, value in quantities.items():
        values = [value(r) for r in runs]
        if any(v is None for v in values):
            continue
        changes = [f"{(b / a - 1) * 100:+.1f} %" for a, b in zip(values, values[1:])]
        order = richardson = gci = asymptotic = None
        # Celik et al.'s order where the ladder converges monotonically; its extrapolated
        # value only where that order is at least 1/2 (below it the runs are not near
        # their limit).
        if len(values) == 3:
            ladder = grid_convergence([r["dx_m"] for r in runs], values)
            if ladder.extrapolated is not None:
                order = ladder.order
                if order >= 0.5:
                    richardson = ladder.extrapolated
                    gci, asymptotic = ladder.gci_fine, ladder.asymptotic
            table["orders"][name] = {"order": order, "richardson": richardson,
                                     "gci_fine": gci, "asymptotic": asymptotic,
                                     "verdict": ladder.verdict}
        print(f"| {name} | " + " | ".join(f"{v:.4f}" for v in values) + f" | "
              f"{', '.join(changes)} | {'' if order is None else f'{order:.2f}'} | "
              f"{'' if richardson is None else f'{richardson:.4f}'} | "
              f"{'' if gci is None else f'{100 * gci:.1f} %'} | "
              f"{'' if asymptotic is None else f'{asymptotic:.2f}'} |")
    args.output.write_text(json.dumps(table, indent=2) + "\n")


if __name__ == "__main__":
    main()
