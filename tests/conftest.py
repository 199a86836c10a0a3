"""Shared fixtures: the executable, the extension, and small case files."""

from __future__ import annotations

import os
import signal
import subprocess
from pathlib import Path

import numpy as np
import pytest

# Importing the editable install rebuilds ./build (executable included) when a source
# changed, so the tests never run a stale slick_sph.
import pyslick  # noqa: F401

# A test run started in the background of a non-interactive shell starts with SIGINT
# ignored, and so would every solver it starts (an ignored signal stays ignored across
# exec, and the solver keeps it so): the interruption tests need Ctrl-C as a terminal
# gives it.
if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

ROOT = Path(__file__).resolve().parent.parent

#: s, how long a test waits for a process before it calls it hung: no limit unless
#: PYSLICK_HANG_GUARD_S sets one, since a loaded machine can take any time for a correct
#: run (a CI job's own time limit is the guard there).
HANG_GUARD = float(os.environ["PYSLICK_HANG_GUARD_S"]) if os.environ.get("PYSLICK_HANG_GUARD_S") \
    else None
EXECUTABLE = ROOT / "build" / "slick_sph"
CASES = ROOT / "cases"

#: A coarse version of the paper's scene: 10 x 10 particles, a tenth of the phase.
SMALL_CASE = """
&scene
  particle_spacing = 0.1
/
&time
  time_step = 5.0e-4
  end_time = 0.1
/
&boundary
  restitution = 0.92
/
&output
  progress = .false.
/
"""


@pytest.fixture(autouse=True)
def _work_in_tmp(tmp_path, monkeypatch):
    """Every test runs in its own temporary directory, so that run directories (runs/
    relative to the working directory) never land in the repository."""
    monkeypatch.chdir(tmp_path)


@pytest.fixture(scope="session")
def api():
    from pyslick import _slick

    return _slick.slick_api


@pytest.fixture(scope="session")
def probes():
    """The solver's parts one at a time (fortran/api/slick_probes.f90)."""
    from pyslick import _probes

    return _probes.slick_probes


#: The components of the vector fields by the names the probes' helpers take.
COMPONENTS = {"x": ("pos", 0), "y": ("pos", 1), "vx": ("vel", 0), "vy": ("vel", 1)}


def field_index(probes, name: str) -> int:
    """The 0-based column of field `name` in the probes' particle matrices: a real
    field of slick_particles' table, or a component of one ('x', 'y', 'vx', 'vy')."""
    field, component = COMPONENTS.get(name, (name, 0))
    first = int(probes.field_column(field))
    assert first > 0, f"the particle table has no field {field!r}"
    return first - 1 + component


def particle_matrix(probes, **fields) -> np.ndarray:
    """The particles as the probes take them: one row per particle, a column per real
    field (slick_particles' table), the named fields set and the others zero."""
    n = len(next(iter(fields.values())))
    values = np.zeros((n, int(probes.field_columns())), order="F")
    for name, column in fields.items():
        values[:, field_index(probes, name)] = column
    return values


def field_of(probes, values: np.ndarray, name: str) -> np.ndarray:
    """Column `name` of a probes' particle matrix (particle_matrix's names)."""
    return values[:, field_index(probes, name)]


def sph_rates(probes, case, phase, renormalise=0, **fields):
    """probes.sph_rates on particles given by field (particle_matrix's names): the
    particles after it (their density, renormalised with `renormalise`, and pressure)
    and the rates d rho/dt, a_x, a_y, dh/dt and the shifting's drift (m/s) in x and y,
    one column each."""
    values = particle_matrix(probes, **fields)
    rates, status, message = probes.sph_rates(str(case), np.asarray(phase, np.int32),
                                              renormalise, values)
    assert status == 0, message.decode().strip()
    return values, rates


@pytest.fixture(scope="session")
def precision() -> str:
    """The build's precision: 'double', 'single' or 'mixed'."""
    from pyslick import _slick

    return _slick.slick_api.build_info()[0].decode().strip()


#: Relative round-off of the particle fields in each precision.
FIELD_EPSILON = {"double": 2.2e-16, "single": 1.2e-7, "mixed": 1.2e-7}


@pytest.fixture(scope="session")
def executable() -> Path:
    if not EXECUTABLE.is_file():
        pytest.fail(f"{EXECUTABLE} is missing: run scripts/setup.sh first")
    return EXECUTABLE


def write_case(directory: Path, text: str, name: str = "case.nml") -> Path:
    path = directory / name
    path.write_text(text)
    return path


def yield_the_processor() -> None:
    """For a process a test interrupts mid-run (Popen's preexec_fn): the lowest priority,
    so that on a loaded machine it cannot run to its end before the test, reading its
    progress at normal priority, sends the signal; on an idle machine it changes
    nothing."""
    os.nice(19)


def run_executable(executable: Path, case: Path, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([str(executable), str(case)], cwd=cwd, capture_output=True,
                          text=True, timeout=HANG_GUARD)


def assert_refused(executable: Path, tmp_path: Path, text: str, words: list[str]) -> None:
    """The case `text` is refused with the bad-input status (5) in one line holding each
    of `words`, without a traceback."""
    completed = run_executable(executable, write_case(tmp_path, text), tmp_path)
    assert completed.returncode == 5, completed.stderr
    line = completed.stderr.strip()
    assert "\n" not in line and "Traceback" not in line
    for word in words:
        assert word in line, line


def start_and_end(executable: Path, tmp_path: Path, template: str, end: float):
    """The results of `template` (a case text with {end} and {name}) after its first step
    and at `end` (s), run by the executable in tmp_path."""
    import pyslick

    results = []
    for name, end_time in (("start", 1.0e-4), ("end", end)):
        case = write_case(tmp_path, template.format(end=end_time, name=name), f"{name}.nml")
        completed = run_executable(executable, case, tmp_path)
        assert completed.returncode == 0, completed.stderr
        results.append(pyslick.load_result(tmp_path / "runs" / name))
    return results


@pytest.fixture()
def small_case(tmp_path: Path) -> Path:
    return write_case(tmp_path, SMALL_CASE, "small.nml")


def pytest_collection_modifyitems(config, items):
    """The README's examples take minutes: they are slow too."""
    for item in items:
        if item.get_closest_marker("readme"):
            item.add_marker(pytest.mark.slow)
