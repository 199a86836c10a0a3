"""The paper's CR = 0.92 case end to end, with the executable."""

import json

import numpy as np
import pytest

from conftest import CASES, run_executable
from pyslick import fay
from pyslick.result import read_table


#: D(t_f) of cr092 in docs/results.md (the double-precision build), in m, and how far a
#: build may stray from it: the order of the sums (compiler, vectorisation) moves the
#: furthest particle's position by round-off amplified over 5,847 steps.
CR092_DIAMETER = 7.1836
TOLERANCE = {"double": 1e-3, "mixed": 1e-2, "single": 1e-2}


@pytest.mark.slow
def test_cr092_end_to_end(executable, tmp_path, precision):
    completed = run_executable(executable, CASES / "cr092.nml", tmp_path)
    assert completed.returncode == 0, completed.stderr
    directory = tmp_path / "runs" / "cr092"
    summary = json.loads((directory / "summary.json").read_text())
    t_f = fay.phase_end_time(1.0, 850.0, 1000.0)
    # 2,500 particles; fixed dt = 1.41e-4 s up to t_f of Eq. 10.
    assert summary["oil_particles"] == 2500 and summary["water_particles"] == 0
    assert summary["steps"] == int(np.ceil(t_f / 1.41e-4)) == 5847
    assert summary["end_time_s"] == pytest.approx(t_f, abs=1.41e-4)
    assert summary["warning"] == ""
    # Fay's diameter at the end time, Eq. 8 by hand: D = 2 k1 (Delta g V t^2)^(1/4) with
    # k1 = 1.14, Delta = 0.15 and V = pi/4 m3 (a 1 m x 1 m cylinder).
    t = summary["end_time_s"]
    assert summary["fay_diameter_m"] == pytest.approx(
        2 * 1.14 * (0.15 * 9.81 * np.pi / 4 * t**2) ** 0.25, rel=1e-12)
    series = read_table(directory / "series.csv")
    diameter, left, right = series["diameter_m"], series["left_front_m"], series["right_front_m"]
    assert len(diameter) == 5848
    assert diameter[0] == pytest.approx(0.98)  # the outermost centres of the column
    # The slick spreads, symmetric about the centre, and stays inside the tank.
    assert np.all(np.diff(diameter) > -1e-3)
    assert diameter[-1] == pytest.approx(CR092_DIAMETER, rel=TOLERANCE[precision])
    assert summary["diameter_m"] == diameter[-1]
    assert 10 - left[-1] == pytest.approx(right[-1] - 10, rel=0.05)
    assert 0.0 < left[-1] and right[-1] < 20.0
    particles = read_table(directory / "particles.csv")
    assert np.all(particles["y_m"] >= 0.5)  # no centre below the plane
