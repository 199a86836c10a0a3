"""Two moving fluids in one case: an oil layer at rest on a water layer stays at rest."""

import json

import numpy as np

from conftest import CASES, run_executable, write_case
import pyslick


def test_oil_layer_on_water_stays_at_rest(executable, tmp_path):
    start = write_case(tmp_path, (CASES / "still_tank.nml").read_text().replace(
        "end_time = 2.0", "end_time = 1.0e-4").replace("&output", "&output run_name = 'start'"))
    assert run_executable(executable, start, tmp_path).returncode == 0
    completed = run_executable(executable, CASES / "still_tank.nml", tmp_path)
    assert completed.returncode == 0, completed.stderr
    result = pyslick.load_result(tmp_path / "runs" / "still_tank")
    assert result.time[-1] == 2.0
    p = result.particles
    oil, water = p["phase"] == 1, p["phase"] == 2
    assert oil.sum() == 10 * 50 and water.sum() == 12 * 50
    # Largest speed under 1 % of sqrt(g h) of the layers (h = 0.2 + 0.24 m of fluid).
    speed = np.hypot(p["vx"], p["vy"])
    limit = 0.01 * np.sqrt(9.81 * 0.44)
    assert speed[oil | water].max() < limit
    # The interface stays flat within one particle spacing: the oil's lowest and the
    # water's highest centres stay within dx of where they started (0.25 and 0.23 m).
    assert abs(p["y"][oil].min() - 0.25) < 0.02 and abs(p["y"][water].max() - 0.23) < 0.02
    assert p["y"][oil].min() > p["y"][water].max()
    # Each phase keeps its mass (oil, water, the walls' particles).
    initial = pyslick.load_result(tmp_path / "runs" / "start").particles
    for phase in (1, 2, 3):
        before = initial["mass"][initial["phase"] == phase].sum()
        after = p["mass"][p["phase"] == phase].sum()
        assert before > 0 and abs(after - before) <= 1e-12 * before
    summary = json.loads((tmp_path / "runs" / "still_tank" / "summary.json").read_text())
    assert summary["oil_particles"] == 500 and summary["status"] == "completed"
