"""Oil presets and the hand-off to Fay's later regimes."""

import subprocess
import sys

import numpy as np
import pytest

import pyslick
from conftest import run_executable, write_case
from pyslick import fay
from pyslick.handoff import continue_with_fay
from pyslick.oils import presets


def test_presets_follow_their_source():
    oils = presets()
    # Brent: 38.05 API (37.9-38.2), 2.86 mm2/s at 50 C.
    brent = oils["brent"]
    assert brent.density == pytest.approx(141.5 / (38.05 + 131.5) * 999.0, rel=1e-12)
    assert brent.viscosity == pytest.approx(2.86e-6 * brent.density, rel=1e-12)
    assert oils["paper_light"].density == 850.0
    assert oils["paper_light"].viscosity == pytest.approx(3.32e-3)
    assert all(o.density < 1000.0 for o in oils.values())


def test_a_case_can_name_an_oil(executable, tmp_path):
    case = write_case(tmp_path, "&fluid oil = 'arabian_light' /\n&time end_time = 0.01 /\n"
                      "&output progress = .false. /\n")
    assert run_executable(executable, case, tmp_path).returncode == 0
    values = pyslick.load_result(tmp_path / "runs" / "case").summary["case_values"]
    assert values["oil_density"] == pytest.approx(presets()["arabian_light"].density, rel=1e-15)
    # A value the file states wins over the preset's.
    case.write_text("&fluid oil = 'brent', oil_viscosity = 0.5 /\n&time end_time = 0.01 /\n")
    assert run_executable(executable, case, tmp_path).returncode == 0
    values = pyslick.load_result(tmp_path / "runs" / "case").summary["case_values"]
    assert values["oil_viscosity"] == 0.5
    assert values["oil_density"] == pytest.approx(presets()["brent"].density, rel=1e-15)


def test_unknown_oil(executable, tmp_path):
    case = write_case(tmp_path, "&fluid oil = 'whale' /\n")
    completed = run_executable(executable, case, tmp_path)
    assert completed.returncode == 5
    assert "oil = 'whale' is not allowed" in completed.stderr and "'brent'" in completed.stderr


def test_handoff_starts_from_the_sph_diameter(executable, small_case, tmp_path):
    assert run_executable(executable, small_case, tmp_path).returncode == 0
    result = pyslick.load_result(tmp_path / "runs" / "small")
    handoff = continue_with_fay(result, until=3600.0)
    assert handoff.time[0] == result.time[-1]
    assert handoff.diameter[0] == pytest.approx(result.diameter_final, rel=1e-12)
    assert np.all(np.diff(handoff.diameter) > 0)
    # After the start it follows Fay's gravity-viscous law, shifted in time.
    nu = 1e-3 / 1000.0
    tau = handoff.time[5] - handoff.start_time + handoff.virtual_start
    expected = 2 * fay.gravity_viscous_radius(tau, np.pi / 4, 850.0, 1000.0, nu)
    assert handoff.diameter[5] == pytest.approx(expected, rel=1e-12)


def test_handoff_refuses_a_run_that_did_not_complete(executable, small_case, tmp_path):
    assert run_executable(executable, small_case, tmp_path).returncode == 0
    summary = tmp_path / "runs" / "small" / "summary.json"
    summary.write_text(summary.read_text().replace('"completed"', '"interrupted"'))
    result = pyslick.load_result(tmp_path / "runs" / "small")
    with pytest.raises(pyslick.UnfinishedRunError, match='ended "interrupted" at t = 0.1000 s'):
        continue_with_fay(result)
    completed = subprocess.run([sys.executable, "-m", "pyslick", "handoff",
                                str(tmp_path / "runs" / "small")], capture_output=True, text=True)
    assert completed.returncode == 10
    assert completed.stderr.startswith("pyslick: error: ") and "Traceback" not in completed.stderr
