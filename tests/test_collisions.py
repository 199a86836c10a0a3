"""Particle-plane collisions (Eqs. 7-8) against hand-computed cases."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import field_of, particle_matrix

FLOOR = ([0.0], [0.0], [0.0], [1.0])               # y = 0, fluid above
CORNER = ([0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [0.0, 1.0])  # x = 0 and y = 0


def collide(probes, x, y, vx, vy, planes, restitution, radius):
    values = particle_matrix(probes, x=x, y=y, vx=vx, vy=vy)
    px, py, nx, ny = (np.array(v, dtype=float) for v in planes)
    count = probes.collide(values, np.column_stack([px, py]), np.column_stack([nx, ny]),
                           restitution, radius)
    return (*(field_of(probes, values, name) for name in ("x", "y", "vx", "vy")), count)


def test_floor_impact_by_hand(probes):
    # d = -0.005, r = 0.01, CR = 0.5: Eq. 8 moves the centre by 1.5 * 0.015 = 0.0225;
    # Eq. 7 turns vy = -2 into +1; vx is untouched.
    x, y, vx, vy, count = collide(probes, [0.3], [-0.005], [0.7], [-2.0], FLOOR, 0.5, 0.01)
    assert count == 1
    assert y[0] == pytest.approx(-0.005 + 1.5 * 0.015, abs=1e-15)
    assert (x[0], vx[0], vy[0]) == (0.3, 0.7, pytest.approx(1.0, abs=1e-15))


def test_two_plane_corner_by_hand(probes):
    # Inside both planes' radius at once (the paper's Figure 2): each plane reflects its
    # own component; CR = 0.8, r = 0.01.
    x, y, vx, vy, count = collide(probes, [-0.002], [0.004], [-1.0], [-3.0], CORNER, 0.8, 0.01)
    assert count == 2
    assert x[0] == pytest.approx(-0.002 + 1.8 * 0.012, abs=1e-15)
    assert y[0] == pytest.approx(0.004 + 1.8 * 0.006, abs=1e-15)
    assert vx[0] == pytest.approx(0.8, abs=1e-15)
    assert vy[0] == pytest.approx(2.4, abs=1e-15)


def test_oblique_plane(probes):
    # Plane through the origin with normal (1, 1)/sqrt 2; CR = 1 mirrors the normal part.
    s = np.sqrt(0.5)
    planes = ([0.0], [0.0], [1.0], [1.0])
    x, y, vx, vy, _ = collide(probes, [-0.01], [0.0], [-1.0], [0.0], planes, 1.0, 0.0)
    d = -0.01 * s
    assert x[0] == pytest.approx(-0.01 - 2 * d * s, abs=1e-15)
    assert y[0] == pytest.approx(-2 * d * s, abs=1e-15)
    assert (vx[0], vy[0]) == (pytest.approx(0.0, abs=1e-15), pytest.approx(1.0, abs=1e-15))


def test_leaving_particle_keeps_velocity(probes):
    x, y, vx, vy, count = collide(probes, [0.0], [0.004], [0.5], [1.5], FLOOR, 0.9, 0.01)
    assert count == 1
    assert y[0] == pytest.approx(0.004 + 1.9 * 0.006)
    assert (vx[0], vy[0]) == (0.5, 1.5)


def test_particle_clear_of_planes_untouched(probes):
    x, y, vx, vy, count = collide(probes, [0.5], [0.5], [-9.0], [-9.0], CORNER, 0.9, 0.01)
    assert count == 0 and (x[0], y[0], vx[0], vy[0]) == (0.5, 0.5, -9.0, -9.0)


@given(st.floats(0.0, 1.0), st.integers(0, 2**31 - 1))
@settings(max_examples=50, deadline=None)
def test_no_centre_left_outside_a_box(probes, restitution, seed):
    # A unit box of four planes; particles thrown anywhere within a step's reach.
    rng = np.random.default_rng(seed)
    n = 200
    x, y = rng.uniform(-0.3, 1.3, (2, n))
    vx, vy = rng.normal(0, 5, (2, n))
    box = ([0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0],
           [1.0, -1.0, 0.0, 0.0], [0.0, 0.0, 1.0, -1.0])
    radius = 0.01
    x, y, vx, vy, _ = collide(probes, x, y, vx, vy, box, restitution, radius)
    assert np.all((x >= 0) & (x <= 1) & (y >= 0) & (y <= 1))
