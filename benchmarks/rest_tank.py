"""How still a deep tank at rest stays: tests/test_scaling.py's tank (0.2 m of oil 980 on
3 m of moving water, 1 m wide, dx = 0.04 m, the floating slick's numerics) for each
scheme given, to --end s, a snapshot every 0.25 s. Reports, in m/s, the rms speed of the
moving water and of the oil at 3 s (the time tests/test_shifting.py reads) and averaged
over the snapshots after 1 s, and the water's largest speed of all snapshots. Writes the
table to benchmarks/rest_tank.json (or --output).

    python benchmarks/rest_tank.py                        # ~5 min on one thread
    python benchmarks/rest_tank.py --scheme "shifting=4 hydrostatic_split=0.06"

Each --scheme is a set of case variables (NAME=VALUE, space-separated); the default
compares the case's split at 3 dx with and without shifting and the split at 1.5 dx.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

import pyslick  # noqa: E402
from pyslick.__main__ import _overrides  # noqa: E402
from pyslick.result import read_snapshot  # noqa: E402
from test_scaling import TANK_AT_REST  # noqa: E402

SCHEMES = ("hydrostatic_split=0.12", "hydrostatic_split=0.12 shifting=4",
           "hydrostatic_split=0.06 shifting=4")
SNAPSHOT_INTERVAL = 0.25   #: s
SETTLED = 1.0              #: s, the average's start
READ_AT = 3.0              #: s


def still(scheme: str, end: float, root: Path, threads: int) -> dict:
    """One run of the tank with `scheme`'s variables: its speeds (m/s)."""
    overrides = _overrides(scheme.split())
    name = "rest-" + "-".join(f"{k}{v}" for k, v in sorted(overrides.items()))
    root.mkdir(parents=True, exist_ok=True)
    case_path = root / f"{name}.nml"
    case_path.write_text(TANK_AT_REST.format(split=overrides.pop("hydrostatic_split", 0.12),
                                             name=name))
    probe = pyslick.run(str(case_path), quiet=True, threads=threads, end_time=1.0e-6,
                        run_name=name + "-step", output_root=str(root))
    steps = max(1, round(SNAPSHOT_INTERVAL / probe.summary["time_step_s"]))
    result = pyslick.run(str(case_path), quiet=True, threads=threads, end_time=end,
                         snapshot_every=steps, run_name=name, output_root=str(root),
                         **overrides)
    rows = []
    for path in sorted(Path(result.directory).glob("snapshot_*.vtk")):
        time, _, fields = read_snapshot(path)
        speed = np.hypot(fields["velocity"][:, 0], fields["velocity"][:, 1])
        water, oil = fields["phase"] == 2, fields["phase"] == 1
        rows.append((time, np.sqrt(np.mean(speed[water] ** 2)),
                     np.sqrt(np.mean(speed[oil] ** 2)), speed[water].max()))
    series = np.array(rows)
    at = np.argmin(np.abs(series[:, 0] - READ_AT))
    late = series[:, 0] > SETTLED
    return {"scheme": scheme, "status": result.status,
            "water_rms_at_3_s": float(series[at, 1]), "oil_rms_at_3_s": float(series[at, 2]),
            "water_rms_mean": float(series[late, 1].mean()),
            "oil_rms_mean": float(series[late, 2].mean()),
            "water_largest": float(series[:, 3].max()),
            "water_rms_series": [[float(t), float(w)] for t, w, *_ in series]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scheme", action="append", default=None,
                        help="case variables of one run, e.g. \"shifting=4 hydrostatic_split=0.06\"")
    parser.add_argument("--end", type=float, default=8.0, help="s")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--root", type=Path, default=Path("runs"))
    parser.add_argument("--output", type=Path, default=ROOT / "benchmarks" / "rest_tank.json")
    args = parser.parse_args()
    rows = [still(scheme, args.end, args.root, args.threads) for scheme in args.scheme or SCHEMES]
    print(f"| scheme | water at {READ_AT:g} s | oil at {READ_AT:g} s | water, after {SETTLED:g} s "
          f"| oil, after {SETTLED:g} s | water's largest |")
    print("| --- | --- | --- | --- | --- | --- |")
    for r in rows:
        print(f"| {r['scheme']} | {r['water_rms_at_3_s']:.4f} | {r['oil_rms_at_3_s']:.4f} | "
              f"{r['water_rms_mean']:.4f} | {r['oil_rms_mean']:.4f} | {r['water_largest']:.4f} |")
    args.output.write_text(json.dumps({"end_s": args.end, "runs": rows}, indent=1) + "\n")


if __name__ == "__main__":
    main()
