"""pyslick: SPH prediction of the oil slick diameter at the end of the gravity-inertial
spreading phase (after C.A.D. Fraga Filho's model), with a Fortran 2008 core.

The public surface::

    result = pyslick.run("cases/cr092.nml", cr=0.9)   # a Result
    result.diameter[-1], result.fay_diameter_final, result.plot()
    pyslick.load_result("runs/cr092")                 # a stored run
    pyslick.fay                                       # Fay's spreading laws
"""

import os

# OpenMP threads sleep between parallel loops rather than spin, which on a shared machine
# makes two threads slower than one (docs/performance.md). libgomp reads this when the
# extension loads it, so it is set first; a value the user set stays.
os.environ.setdefault("OMP_WAIT_POLICY", "passive")

from . import fay  # noqa: E402
from .case import Case, case_variables  # noqa: E402
from .errors import CaseError, OutputError, PyslickError, RunInterrupted, SimulationError  # noqa: E402
from .result import Result, load_result  # noqa: E402
from .runner import run  # noqa: E402

__all__ = [
    "Case",
    "CaseError",
    "OutputError",
    "PyslickError",
    "Result",
    "RunInterrupted",
    "SimulationError",
    "case_variables",
    "fay",
    "load_result",
    "run",
]
__version__ = "0.1.0"
