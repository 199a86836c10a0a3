"""Two moving fluids in one case: an oil layer at rest on a water layer stays at rest."""

import json

import numpy as np
import pytest

from conftest import CASES, run_executable, start_and_end, write_case
import pyslick


@pytest.mark.parametrize("interface", [0.0, 0.1])
def test_oil_layer_on_water_stays_at_rest(executable, tmp_path, interface):
    # With the interface diffusion too: across the interface it diffuses the pressure
    # less its hydrostatic part, which a tank at rest does not have.
    text = (CASES / "still_tank.nml").read_text().replace(
        "density_diffusion = 0.1", f"density_diffusion = 0.1, interface_diffusion = {interface}")
    assert f"interface_diffusion = {interface}" in text
    start = write_case(tmp_path, text.replace("end_time = 2.0", "end_time = 1.0e-4").replace(
        "&output", "&output run_name = 'start'"))
    assert run_executable(executable, start, tmp_path).returncode == 0
    completed = run_executable(executable, write_case(tmp_path, text, "still_tank.nml"), tmp_path)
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


DEEP_TANK = """
! 1.5 m of soft water (B = 2e4 Pa: 8 % denser at the bottom) under a film of oil, with
! the circular slick's scheme: the symmetric pressure sum and Wendland C2.
&scene
  tank_length = 0.4
  tank_height = 1.8
  column_width = 0.4
  column_centre = 0.2
  column_height = 0.04
  water = 'moving'
  water_depth = 1.5
  particle_spacing = 0.02
/
&sph
  kernel = 'wendland_c2'
  pressure_gradient = 'symmetric'
  renormalise_every = 0
  density_diffusion = 0.1
  av_alpha = 0.02
  eos_b = 2.0e4
  variable_smoothing = .false.
/
&time
  time_step = 1.0e-4
  end_time = {end}
/
&output
  series_every = 100
  run_name = '{name}'
/
"""


def test_deep_water_starts_in_the_balance_of_its_pressure_sum(executable, tmp_path):
    # The water starts from dP/dd = rho(P) g / M, M the lattice's kernel moment (the
    # symmetric sum over the lattice is M times the gradient): with u = 1 + P/B and
    # rho = rho0 u^(1/7), u^(6/7) = u_top^(6/7) + (6/7) rho0 (g / M) d / B, down each
    # column from its top water particle. Started from rho0 g d instead (7 % less at the
    # bottom), this tank settled: its water sank 0.4 mm in 0.5 s, rising and falling
    # at 0.03 m/s on average (a 3 m tank at 0.15 m/s, docs/model.md).
    from sph_reference import lattice_moment, wendland_c2

    start, end = start_and_end(executable, tmp_path, DEEP_TANK, 0.5)
    a = start.particles
    water = (a["phase"] == 2) & (a["x"] > 0.1) & (a["x"] < 0.3)
    moment = lattice_moment(1.3, wendland_c2)
    assert moment == pytest.approx(0.9739, abs=1e-4)
    b, g = 2.0e4, 9.81 / moment
    top = a["y"][water].max()
    top_pressure = a["pressure"][water & (a["y"] == top)]
    assert np.ptp(top_pressure) < 1e-9 * top_pressure[0]
    depth = top - a["y"][water]
    u = ((1 + top_pressure[0] / b) ** (6 / 7) + 6 / 7 * 1000.0 * g * depth / b) ** (7 / 6)
    expected = b * (u - 1)
    assert np.max(np.abs(a["pressure"][water] - expected)) < 1e-8 * expected.max()
    # And it stays there: the water's centre of mass and mean vertical velocity.
    p = end.particles
    w0, w1 = a["phase"] == 2, p["phase"] == 2
    centre0 = np.sum(a["mass"][w0] * a["y"][w0]) / a["mass"][w0].sum()
    centre1 = np.sum(p["mass"][w1] * p["y"][w1]) / p["mass"][w1].sum()
    assert abs(centre1 - centre0) < 0.05e-3
    assert abs(np.mean(p["vy"][w1])) < 0.005


BLOB_CASE = """
&scene water = 'moving', tank_length = 2.0, column_centre = 1.0, water_depth = 1.5,
  tank_height = 2.0, particle_spacing = 0.02 /
&sph kernel = 'wendland_c2', pressure_gradient = 'symmetric', renormalise_every = 0,
  negative_pressure = 'zero', laminar_viscosity = .false., av_alpha = 0.0, eos_b = 2.0e4,
  variable_smoothing = .false. /
&time end_time = 1.0 /
"""


@pytest.mark.parametrize("side", [1, 2, 4])
def test_oil_in_water_at_rest_is_buoyed_up(probes, tmp_path, side):
    # A square of oil particles deep in water at rest, both at the pressure of the water
    # column (the balance the scheme holds, dP/dd = rho(P) g / M), each particle's mass
    # its density times dx^2: the two-fluid forms give the oil (rho_w / rho_o - 1) g
    # upwards and leave the water around it at rest.
    from sph_reference import lattice_moment, wendland_c2

    case = write_case(tmp_path, BLOB_CASE)
    dx, b, g, gamma = 0.02, 2.0e4, 9.81, 7.0
    gx, gy = np.meshgrid((np.arange(40) + 0.5) * dx, (np.arange(60) + 0.5) * dx)
    x, y = gx.ravel(), gy.ravel()
    centre = (20 + 0.5 * (side % 2)) * dx, (30 + 0.5 * (side % 2)) * dx
    oil = ((np.abs(x - centre[0]) < side * dx / 2 + 1e-9)
           & (np.abs(y - centre[1]) < side * dx / 2 + 1e-9))
    assert oil.sum() == side**2
    rest = np.where(oil, 850.0, 1000.0)
    depth = 60 * dx - y
    u = (1 + (1 - 1 / gamma) * 1000.0 * g / lattice_moment(1.3, wendland_c2) * depth / b) \
        ** (1 / (1 - 1 / gamma))
    rho = rest * u ** (1 / gamma)
    order = np.argsort(np.where(oil, 1, 2), kind="stable")
    x, y, rho, oil = x[order], y[order], rho[order], oil[order]
    phase = np.where(oil, 1, 2).astype(np.int32)
    out = probes.sph_rates(str(case), phase, 0, x, y, 0 * x, 0 * y, rho * dx**2,
                           np.array(rho, order="F"), np.full(x.size, 1.3 * dx))
    assert out[5] == 0, out[6]
    ay = out[3]
    assert np.allclose(ay[oil], (1000.0 / 850.0 - 1) * g, rtol=5e-3)
    around = ~oil & (np.abs(x - centre[0]) < 0.2) & (np.abs(y - centre[1]) < 0.2)
    assert np.max(np.abs(ay[around])) < 0.02 * g
