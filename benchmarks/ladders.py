"""The README's first table: each model's answer with its error bar, from a resolution
ladder of the shipped case run by `pyslick.converge` (Celik et al. 2008's procedure).
For each model in MODELS it runs (or reuses, under --root) the ladder and copies its
convergence.json to benchmarks/ladders/<model>.json; `table` makes the README's table
from those files, and tests/test_readme.py checks the README against it.

    python benchmarks/ladders.py                 # every model; hours (each slick's 0.02 m run ~1 h)
    python benchmarks/ladders.py --models cr092 cr092_reduced
    python benchmarks/ladders.py --table         # the table from the stored files only
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
STORED = ROOT / "benchmarks" / "ladders"


@dataclass(frozen=True)
class Model:
    """One row of the table: a shipped case, its overrides and its ladder."""

    name: str
    description: str
    case: str
    spacings: tuple[float, ...]
    end_time_in_t_f: float | None = None
    overrides: dict = field(default_factory=dict)


MODELS = (
    Model("cr092", "the paper's method: the column on a rigid plane at water level, full g "
          "(Eq. 2)", "cases/cr092.nml", (0.04, 0.02, 0.01)),
    Model("cr092_reduced", "the paper's method under the buoyancy-reduced gravity of Fay's law",
          "cases/cr092.nml", (0.04, 0.02, 0.01), overrides={"gravity_model": "reduced"}),
    Model("floating", "the floating slick: oil on moving water, a 2D section",
          "cases/floating.nml", (0.08, 0.04, 0.02), 5.0),
    Model("floating_unshifted", "the floating slick without the particle shifting",
          "cases/floating.nml", (0.08, 0.04, 0.02), 5.0, overrides={"shifting": 0.0}),
    Model("floating_levels", "the floating slick, its water in three levels of resolution",
          "cases/floating_levels.nml", (0.08, 0.04, 0.02), 5.0),
    Model("circular", "the circular slick: the same spill from a cylinder, in rings about "
          "the axis", "cases/circular.nml", (0.08, 0.04, 0.02), 5.0),
)
#: The quantities the table shows, each as value +- GCI where its ladder converges.
SHOWN = ("D(t_f)", "extent(5 t_f)")


def run(model: Model, root: Path, workers: int) -> Path:
    """Run (or reuse) `model`'s ladder under `root`; store its convergence.json."""
    sys.path.insert(0, str(ROOT))
    from pyslick.ladder import converge

    ladder = converge(ROOT / model.case, model.spacings, output_root=str(root),
                      workers=workers, end_time_in_t_f=model.end_time_in_t_f,
                      **model.overrides)
    STORED.mkdir(exist_ok=True)
    stored = STORED / f"{model.name}.json"
    shutil.copyfile(ladder.directory / "convergence.json", stored)
    return stored


def cell(quantity: dict | None) -> str:
    """value +- GCI (order p) for a converging ladder; the finest value and the verdict
    otherwise."""
    if quantity is None:
        return "-"
    fine = quantity["values"][-1]
    if quantity["verdict"] == "monotone":
        return (f"{fine:.2f} +- {100 * quantity['gci_fine']:.1f} % (p {quantity['order']:.2f}, "
                f"converged {quantity['extrapolated']:.2f})")
    if quantity["verdict"] == "oscillatory":
        return f"{fine:.2f} +- {100 * quantity['gci_fine']:.1f} % (oscillatory: a band)"
    return f"{fine:.2f} ({quantity['verdict']}: no error bar)"


def table() -> list[str]:
    """The README's table from the stored ladders (a model not yet run is left out)."""
    lines = ["| model | case | ladder dx (m) | D(t_f) (m) | extent at 5 t_f (m) | Fay's law of "
             "its geometry, D(t_f) |", "|---|---|---|---|---|---|"]
    for model in MODELS:
        path = STORED / f"{model.name}.json"
        if not path.is_file():
            continue
        stored = json.loads(path.read_text())
        overrides = "".join(f", `{k} = '{v}'`" for k, v in model.overrides.items())
        lines.append(f"| {model.description} | `{model.case}`{overrides} | "
                     + " / ".join(f"{s:g}" for s in stored["spacings_m"]) + " | "
                     + " | ".join(cell(stored["quantities"].get(q)) for q in SHOWN)
                     + f" | {stored['fay']['law']}: {stored['fay']['diameter_t_f_m']:.2f} m |")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--models", nargs="+", choices=[m.name for m in MODELS],
                        default=[m.name for m in MODELS])
    parser.add_argument("--root", type=Path, default=Path("runs/ladders"),
                        help="where the runs are kept (default runs/ladders)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--table", action="store_true",
                        help="print the table from the stored files; run nothing")
    args = parser.parse_args()
    if not args.table:
        for model in MODELS:
            if model.name in args.models:
                print(f"ladders: {model.name}: {run(model, args.root, args.workers)}",
                      flush=True)
    print("\n".join(table()))


if __name__ == "__main__":
    main()
