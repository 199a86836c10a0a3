"""PySPH's own 2D dam break (pysph.examples.dam_break_2d, scheme 'wcsph') at a given
spacing, fixed time step and number of steps, without output; run by benchmarks/peers.py
with the interpreter of PySPH's virtual environment, so it imports PySPH and not pyslick.

    python peer_pysph.py DX DT STEPS OUTPUT_DIR

Prints one JSON line: the solve time in s (the time loop only: set-up, code generation
and compilation excluded), the steps taken, the particles of each array, and whether
every position stayed finite.
"""

import json
import sys
import time

import numpy as np
from pysph.examples.dam_break_2d import DamBreak2D


def main() -> int:
    dx, dt, steps, output = float(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
    app = DamBreak2D(output_dir=output)
    # A fixed step (no adaptive step, no damping of the first steps), as slick_sph takes.
    app.setup(["--dx", repr(dx), "--timestep", repr(dt), "--tf", repr((steps - 0.5) * dt),
               "--no-adaptive-timestep", "--n-damp", "0", "--disable-output", "-q",
               "--scheme", "wcsph", "-d", output])
    start = time.perf_counter()
    app.solver.solve(False)
    solve = time.perf_counter() - start
    fluid = next(pa for pa in app.particles if pa.name == "fluid")
    print(json.dumps({
        "solve_s": solve, "steps": int(app.solver.count),
        "particles": {pa.name: int(pa.get_number_of_particles()) for pa in app.particles},
        "finite": bool(np.isfinite(fluid.x).all() and np.isfinite(fluid.y).all()),
        "integrator": type(app.solver.integrator).__name__,
    }))
    return 0


if __name__ == "__main__":
    sys.exit(main())
