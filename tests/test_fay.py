"""Fay's laws against values computed by hand."""

import math

import pytest

from pyslick import fay

RHO_O, RHO_W = 850.0, 1000.0
V = math.pi / 4  # the paper's cylinder: 1 m high, 1 m across


def test_phase_end_time_eq10():
    # t_f = sqrt(1 / (9.81 * 0.15)) = sqrt(0.679578...) s
    assert fay.phase_end_time(1.0, RHO_O, RHO_W) == pytest.approx(0.8243656, rel=1e-7)


def test_gravity_inertial_diameter_at_phase_end():
    # At t_f, Delta g t_f^2 = h0 = 1 m, so D = 2 k1 (V h0)^(1/4) = 2.28 * (pi/4)^(1/4).
    t_f = fay.phase_end_time(1.0, RHO_O, RHO_W)
    d = fay.gravity_inertial_diameter(t_f, V, RHO_O, RHO_W)
    assert d == pytest.approx(2.28 * (math.pi / 4) ** 0.25, rel=1e-12)
    assert d == pytest.approx(2.1464, abs=5e-5)


def test_one_dimensional_gravity_inertial():
    # l = 1.5 (Delta g A t^2)^(1/3) with A = 1 m2 at t = 2 s: (0.15*9.81*4)^(1/3) = 1.80555
    assert fay.gravity_inertial_radius(2.0, 1.0, RHO_O, RHO_W, axisymmetric=False) == \
        pytest.approx(1.5 * (0.15 * 9.81 * 4) ** (1 / 3), rel=1e-12)


def test_gravity_viscous_and_transition():
    nu = 1.0e-6
    t1 = fay.inertial_viscous_transition(V, RHO_O, RHO_W, nu)
    # (1.45/1.14)^4 (0.785398 / (9.81 * 0.15 * 1e-6))^(1/3) = 2.6173 * 81.117
    assert t1 == pytest.approx(212.4, rel=2e-3)
    r1 = fay.gravity_inertial_radius(t1, V, RHO_O, RHO_W)
    r2 = fay.gravity_viscous_radius(t1, V, RHO_O, RHO_W, nu)
    assert r1 == pytest.approx(r2, rel=1e-12)


def test_surface_tension_regime_and_transition():
    nu, sigma = 1.0e-6, 0.02
    # r = 2.30 (sigma^2 t^3 / (rho_w^2 nu))^(1/4) at t = 1e4 s
    t = 1.0e4
    expected = 2.30 * (sigma**2 * t**3 / (RHO_W**2 * nu)) ** 0.25
    assert fay.surface_tension_radius(t, sigma, RHO_W, nu) == pytest.approx(expected, rel=1e-12)
    t2 = fay.viscous_tension_transition(V, RHO_O, RHO_W, nu, sigma)
    assert fay.gravity_viscous_radius(t2, V, RHO_O, RHO_W, nu) == pytest.approx(
        fay.surface_tension_radius(t2, sigma, RHO_W, nu), rel=1e-12)


def test_bad_densities_are_refused():
    with pytest.raises(ValueError):
        fay.buoyancy_fraction(0.0, RHO_W)
