"""pyslick.converge and ``python -m pyslick converge``: the case at several spacings, each
quantity's convergence equal to a computation by hand from the runs' own files, reused
runs, and a ladder that cannot be refused before any run."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import CASES
from pyslick import fay
from pyslick.convergence import grid_convergence


@pytest.mark.slow
def test_converge_gives_the_procedure_on_the_runs_own_series(tmp_path):
    import pyslick.ladder as ladder

    spacings = [0.1, 0.07, 0.05]
    study = ladder.converge(CASES / "cr092.nml", spacings, output_root=str(tmp_path),
                            figure=True, target_error=0.05, progress=False)
    root = tmp_path / "cr092-convergence"
    assert study.directory == root
    stored = json.loads((root / "convergence.json").read_text())
    # By hand: D at t_f (Eq. 10) from each run's series.csv, by its header's names.
    t_f = fay.phase_end_time(1.0, 850.0, 1000.0, 9.81)
    by_hand = []
    for spacing in spacings:
        path = root / f"dx{spacing:g}" / "series.csv"
        header = path.read_text().splitlines()[0].split(",")
        series = np.loadtxt(path, delimiter=",", skiprows=1)
        by_hand.append(float(np.interp(t_f, series[:, header.index("time_s")],
                                       series[:, header.index("diameter_m")])))
        # The time step scaled with the spacing: the same Courant number.
        summary = json.loads((root / f"dx{spacing:g}" / "summary.json").read_text())
        assert summary["time_step_s"] == pytest.approx(1.41e-4 * spacing / 0.02, rel=1e-12)
    diameter = stored["quantities"]["D(t_f)"]
    assert np.allclose(diameter["values"], by_hand, rtol=0, atol=1e-9)
    expected = grid_convergence(spacings, by_hand)
    for name in ("order", "extrapolated", "gci_fine", "gci_medium", "ratio"):
        got, want = diameter[name], getattr(expected, name)
        assert (got is None and want is None) or got == pytest.approx(want, rel=1e-9, abs=1e-12)
    assert diameter["verdict"] == expected.verdict
    assert stored["spacings_m"] == spacings and len(stored["runs"]) == 3
    # The target from D(t_f)'s order through the finest run's error.
    if expected.verdict == "monotone":
        assert stored["target"]["spacing_m"] == pytest.approx(
            0.05 * (0.05 / expected.extrapolated_error) ** (1 / expected.order), rel=1e-9)
    assert stored["errors_of"] == "D(t_f)"
    # Fay's law of the scene at Eq. 10's t_f (the rigid plane: the paper's axisymmetric).
    assert stored["fay"]["law"] == "axisymmetric"
    assert stored["fay"]["diameter_t_f_m"] == pytest.approx(
        float(fay.gravity_inertial_diameter(t_f, volume=np.pi / 4, oil_density=850,
                                            water_density=1000)), rel=1e-9)
    assert (root / "convergence.md").read_text().count("| D(t_f) |") == 1
    assert (root / "convergence.png").stat().st_size > 0
    # Again: the finished runs are reused, not run again.
    before = [(root / f"dx{s:g}" / "summary.json").stat().st_mtime_ns for s in spacings]
    ladder.converge(CASES / "cr092.nml", spacings, output_root=str(tmp_path), figure=False)
    assert before == [(root / f"dx{s:g}" / "summary.json").stat().st_mtime_ns for s in spacings]


@pytest.mark.parametrize("arguments,words", [
    (["--spacings", "0.02"], "--spacings: one spacing"),
    (["--spacings", "0.01", "0.02", "0.04"], "--spacings: spacings [0.01, 0.02, 0.04] are not "
     "decreasing"),
    (["--quantities", "extent(3 t_f)"], "'extent(3 t_f)' is not a quantity this case's runs "
     "have (they have: D(t_f), extent(1 t_f);"),
    (["--quantities", "D(t_f)", "k1"], "'k1' is not a quantity"),
    (["--target-error", "1.5"], "--target-error 1.5: give a fraction"),
])
def test_a_ladder_that_cannot_be_is_refused_before_any_run(tmp_path, arguments, words):
    completed = subprocess.run(
        [sys.executable, "-m", "pyslick", "converge", str(CASES / "cr092.nml"), *arguments,
         "--output-root", str(tmp_path)], capture_output=True, text=True)
    assert completed.returncode == 5, completed.stderr
    line = completed.stderr.strip()
    assert "\n" not in line and "Traceback" not in line and words in line, line
    assert completed.stdout == ""
    assert not any(tmp_path.iterdir())


def test_the_end_in_t_f_wins_over_the_end_time_a_case_states():
    import pyslick.ladder as ladder
    from pyslick.case import Case

    circular = Case.load(CASES / "circular.nml")      # it states end_time = 8 t_f
    assert circular.get("end_time") is not None
    case, _, names = ladder.plan(circular, [0.08, 0.04], end_time_in_t_f=5.0)
    assert case.get("end_time") is None and case.get("end_time_in_t_f") == 5.0
    assert names[-3:] == ["extent(5 t_f)", "Froude(2-5 t_f)", "k1"]


def test_the_quantities_follow_the_case_end_and_water():
    import pyslick.ladder as ladder
    from pyslick.case import Case

    floating = Case.load(CASES / "floating.nml")
    assert ladder.available_quantities(floating) == (
        ["D(t_f)"] + [f"extent({k} t_f)" for k in range(1, 9)] + ["Froude(2-5 t_f)", "k1"])
    # 3.5 t_f: past the k1 fit's start by a t_f, short of the Froude window's end.
    assert ladder.available_quantities(floating.replace(end_time_in_t_f=3.5)) == [
        "D(t_f)", "extent(1 t_f)", "extent(2 t_f)", "extent(3 t_f)", "k1"]
    assert ladder.available_quantities(Case.load(CASES / "cr092.nml")) == [
        "D(t_f)", "extent(1 t_f)"]


def test_the_target_spacing_and_cost_follow_the_error_and_cost_laws():
    from pyslick.ladder import RunCost, target_for

    # f(h) = 10 (1 - h): first order, converged value 10; a loop that grows as h^-3.
    spacings = [0.04, 0.02, 0.01]
    quantity = grid_convergence(spacings, [10 * (1 - h) for h in spacings])
    assert quantity.order == pytest.approx(1.0, rel=1e-9)
    runs = tuple(RunCost(h, "", 0.0, 5.0 * (0.01 / h) ** 3, 0.0, None) for h in spacings)
    target = target_for("D(t_f)", quantity, runs, 0.001)
    # The finest run's error is 1 %: a tenth of it needs a tenth of the spacing.
    assert target.spacing_m == pytest.approx(0.001, rel=1e-9)
    assert target.cost_exponent == pytest.approx(3.0, rel=1e-9)
    assert target.loop_time_s == pytest.approx(5.0 * 1000, rel=1e-9)
    assert "dx = 0.001 m" in target.note
    oscillating = grid_convergence(spacings, [1.0, 1.2, 1.1])
    refused = target_for("D(t_f)", oscillating, runs, 0.01)
    assert refused.spacing_m is None and "oscillatory" in refused.note


def test_a_missing_dask_scheduler_is_one_line(tmp_path):
    completed = subprocess.run(
        [sys.executable, "-m", "pyslick", "converge", str(CASES / "cr092.nml"), "--spacings",
         "0.1", "0.07", "--scheduler", "tcp://127.0.0.1:9", "--output-root", str(tmp_path)],
        capture_output=True, text=True, timeout=60)
    assert completed.returncode == 2, completed.stderr
    lines = completed.stderr.strip().splitlines()
    assert len(lines) == 1 and "no Dask scheduler answers" in lines[0], completed.stderr
