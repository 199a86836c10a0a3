"""&sph shifting: each moving particle drifts at -A U h grad C, C = sum_b V_b W_ab and U
the largest speed of the moving particles, which carries particles from where they crowd
to where they are sparse, and not at a free surface. Against the sums' algebra on a
lattice: a perfect lattice drifts nowhere inside, a displaced particle drifts back
towards its site, the free surface's rows do not drift, the drift is in proportion to U
and nothing drifts where nothing moves; and a tank at rest stays at rest."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import assert_refused, run_executable, sph_rates, write_case

SHIFTING_CASE = """
&scene water = 'moving', tank_length = 2.0, column_centre = 1.0, water_depth = 1.2,
  tank_height = 2.0, particle_spacing = 0.02 /
&sph pressure_gradient = 'symmetric', renormalise_every = 0, eos_b = 2.0e4,
  variable_smoothing = .false., shifting = {shifting} /
&time end_time = 1.0 /
"""


def _drifts(probes, tmp_path, x, y, shifting, dx=0.02, speed=1.0):
    """The shifting's drift (m/s) of water particles at rest at (x, y), after one
    particle of oil alone far off moving at `speed` (m/s; the probes take the phases
    from 1)."""
    case = write_case(tmp_path, SHIFTING_CASE.format(shifting=shifting), f"s{shifting}.nml")
    phase = np.r_[1, np.full(x.size, 2)].astype(np.int32)
    rho = np.full(x.size, 1000.0)
    _, rates = sph_rates(probes, case, phase, x=np.r_[1.9, x], y=np.r_[1.9, y],
                         vx=np.r_[speed, np.zeros(x.size)],
                         mass=np.r_[850.0, rho] * dx**2, density=np.r_[850.0, rho],
                         smoothing_length=np.full(x.size + 1, 1.3 * dx))
    return rates[1:, 4:6]


def test_a_displaced_particle_drifts_back_and_the_lattice_stays(probes, tmp_path):
    dx = 0.02
    gx, gy = np.meshgrid((np.arange(30) + 0.5) * dx, (np.arange(30) + 0.5) * dx)
    x, y = gx.ravel().copy(), gy.ravel().copy()
    moved = np.argmin(np.hypot(x - 0.3, y - 0.3))
    x[moved] += 0.2 * dx
    y[moved] += 0.1 * dx
    drift = _drifts(probes, tmp_path, x, y, 4.0)
    speed = 4.0 * 1.0 * 1.3 * dx / dx  # A U h / dx, U = 1 m/s: |drift| per unit |grad C| dx
    back = -np.array([0.2, 0.1]) / np.hypot(0.2, 0.1)
    assert drift[moved] @ back > 0.9 * np.hypot(*drift[moved])
    assert 0.01 * speed < np.hypot(*drift[moved]) < speed
    # Far from it, from the free surface and from the walls-less sides, the lattice
    # does not drift.
    far = (np.hypot(x - 0.3, y - 0.3) > 3 * dx) & (np.minimum(gx, 0.6 - gx).ravel() > 3 * dx) \
        & (np.minimum(gy, 0.6 - gy).ravel() > 3 * dx)
    assert far.sum() > 400
    assert np.abs(drift[far]).max() < 1e-10 * speed
    # The top row (a free surface) does not drift at all, however C falls there.
    top = np.isclose(y, 29.5 * dx)
    assert np.all(drift[top] == 0.0)
    # Without shifting there is no drift.
    assert np.all(_drifts(probes, tmp_path, x, y, 0.0) == 0.0)
    # The drift goes with the largest speed, and where nothing moves nothing drifts.
    twice = _drifts(probes, tmp_path, x, y, 4.0, speed=2.0)
    assert np.allclose(twice, 2.0 * drift, rtol=1e-12, atol=1e-14 * speed)
    assert np.all(_drifts(probes, tmp_path, x, y, 4.0, speed=0.0) == 0.0)


def test_shifting_on_a_jittered_lattice_drifts_towards_order(probes, tmp_path):
    # Every particle moved at random by up to 0.15 dx: inside, the drifts point on the
    # whole back towards the particles' sites.
    dx = 0.02
    gx, gy = np.meshgrid((np.arange(30) + 0.5) * dx, (np.arange(30) + 0.5) * dx)
    jitter = np.random.default_rng(5).uniform(-0.15 * dx, 0.15 * dx, (2, gx.size))
    x, y = gx.ravel() + jitter[0], gy.ravel() + jitter[1]
    drift = _drifts(probes, tmp_path, x, y, 4.0)
    inner = (np.minimum(gx, 0.6 - gx).ravel() > 4 * dx) & (np.minimum(gy, 0.6 - gy).ravel() > 4 * dx)
    towards = -(drift[inner] * jitter.T[inner]).sum(axis=1)
    assert (towards > 0).mean() > 0.8


@pytest.mark.parametrize("text,words", [
    ("&sph shifting = 4.0 /", ["&sph", "shifting", "water = 'moving'"]),
    ("&scene water = 'moving', water_levels = 1, layer_particles = 4, finest_spacing = 0.01 / "
     "&sph shifting = 4.0, hydrostatic_split = 0.05 /", ["&sph", "shifting", "layer_particles = 0"]),
    ("&scene water = 'moving' / &sph shifting = -1.0 /", ["&sph", "shifting", "0 <= shifting"]),
])
def test_shifting_where_the_scene_cannot_take_it_is_refused(executable, tmp_path, text, words):
    assert_refused(executable, tmp_path, text, words)


@pytest.mark.slow
def test_a_deep_tank_at_rest_stays_at_rest_with_shifting(executable, tmp_path):
    # 0.2 m of oil 980 on 3 m of water (tests/test_scaling.py's tank, its split at 3 dx),
    # 3 s: with A = 4 the water's largest speed stays under 1 % of sqrt(g h) of the 3.2
    # m of fluid (0.025 m/s, 0.021 without shifting), its rms under twice the unshifted
    # one (0.0048 against 0.0034 m/s), and the oil stays where it floats.
    import pyslick
    from test_scaling import TANK_AT_REST

    speeds = {}
    for shifting in (0.0, 4.0):
        name = f"tank{shifting:g}"
        text = TANK_AT_REST.format(split=0.12, name=name).replace(
            "av_alpha = 0.02,", f"av_alpha = 0.02, shifting = {shifting},")
        completed = run_executable(executable, write_case(tmp_path, text, f"{name}.nml"), tmp_path)
        assert completed.returncode == 0, completed.stderr
        p = pyslick.load_result(tmp_path / "runs" / name).particles
        water = (p["fixed"] == 0) & (p["phase"] == 2)
        speed = np.hypot(p["vx"], p["vy"])
        speeds[shifting] = (speed[water].max(), np.sqrt(np.mean(speed[water] ** 2)))
        oil = p["phase"] == 1
        assert p["y"][oil].min() > 3.0 - 0.196 - 0.04
    assert speeds[4.0][0] < 0.01 * np.sqrt(9.81 * 3.2)
    assert speeds[4.0][1] < 2.0 * speeds[0.0][1]
