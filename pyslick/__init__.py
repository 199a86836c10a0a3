"""pyslick: SPH prediction of the oil slick diameter at the end of the gravity-inertial
spreading phase (after C.A.D. Fraga Filho's model), with a Fortran 2008 core.

The public surface::

    result = pyslick.run("cases/cr092.nml", cr=0.9)   # a Result
    result.diameter[-1], result.fay_diameter_final, result.plot()
    pyslick.load_result("runs/cr092")                 # a stored run
    pyslick.fay                                       # Fay's spreading laws
    pyslick.converge("cases/cr092.nml", [0.04, 0.02, 0.01])  # the answer +- its GCI
"""

from . import fay
from .case import Case, case_variables
from .errors import (CaseError, NoCheckpointError, OutputError, PyslickError, RunInterrupted,
                     SimulationError, UnfinishedRunError)
from .ladder import converge
from .result import Result, load_result
from .runner import run

__all__ = [
    "Case",
    "CaseError",
    "NoCheckpointError",
    "OutputError",
    "PyslickError",
    "Result",
    "RunInterrupted",
    "SimulationError",
    "UnfinishedRunError",
    "case_variables",
    "converge",
    "fay",
    "load_result",
    "run",
]
__version__ = "0.1.0"
