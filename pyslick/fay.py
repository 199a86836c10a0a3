"""Fay's spreading laws for an oil slick on calm water (Fay 1969, 1971).

All quantities in SI units: lengths in m, volumes in m3 (axisymmetric) or m2 per metre
of length (one-dimensional), times in s, densities in kg/m3, kinematic viscosity in m2/s,
surface tension in N/m. The axisymmetric laws give the radius r of a circular slick; the
one-dimensional laws give the half-length l of a slick spreading in a channel. Diameters
are 2 r (or 2 l).

The laws and their coefficients (Fay 1971: gravity-inertial k1 = 1.14 axisymmetric and
1.5 one-dimensional, gravity-viscous k2 = 1.45 and 1.5, surface tension-viscous k3 = 2.30
and 1.33) are written once, in the solver (fortran/scene/slick_fay.f90); these functions call
them, so that the solver's summary and Python agree to the last bit.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

STANDARD_GRAVITY = 9.81

_GRAVITY_INERTIAL, _GRAVITY_VISCOUS, _SURFACE_TENSION = 1, 2, 3


def _radius(law: int, axisymmetric: bool, time: ArrayLike, amount: float = 0.0,
            delta: float = 0.0, gravity: float = STANDARD_GRAVITY, nu: float = 0.0,
            sigma: float = 0.0, water_density: float = 0.0) -> np.ndarray:
    from . import _slick

    t = np.asarray(time, dtype=float)
    flat = np.ascontiguousarray(t.ravel())
    r, _ = _slick.slick_api.fay_radii(law, int(axisymmetric), flat, amount, delta, gravity, nu,
                                      sigma, water_density)
    return np.asarray(r).reshape(t.shape)


def coefficient(law: str, axisymmetric: bool = True) -> float:
    """Fay's coefficient of `law` ('gravity_inertial', 'gravity_viscous' or
    'surface_tension'), as the solver has it."""
    from . import _slick

    number = {"gravity_inertial": _GRAVITY_INERTIAL, "gravity_viscous": _GRAVITY_VISCOUS,
              "surface_tension": _SURFACE_TENSION}[law]
    return float(_slick.slick_api.fay_radii(number, int(axisymmetric), np.zeros(1), 0.0, 0.0,
                                            0.0, 0.0, 0.0, 0.0)[1])


def buoyancy_fraction(oil_density: float, water_density: float) -> float:
    """Delta_w = (rho_w - rho_o) / rho_w of the paper's Eq. 9 (dimensionless)."""
    if not (oil_density > 0 and water_density > 0):
        raise ValueError("densities must be positive")
    return (water_density - oil_density) / water_density


def cylinder_volume(diameter: float, height: float) -> float:
    """Volume of the cylindrical spill whose longitudinal section is diameter x height, m3."""
    return math.pi / 4.0 * diameter**2 * height


def phase_end_time(height: float, oil_density: float, water_density: float,
                   gravity: float = STANDARD_GRAVITY) -> float:
    """t_f = (h0 / (g Delta_w))**(1/2), the paper's Eq. 10, in s."""
    return math.sqrt(height / (gravity * buoyancy_fraction(oil_density, water_density)))


def gravity_inertial_radius(time: ArrayLike, volume: float, oil_density: float,
                            water_density: float, gravity: float = STANDARD_GRAVITY,
                            axisymmetric: bool = True) -> np.ndarray:
    """r = k1 (Delta g V t^2)^(1/4), or the 1D l = k1 (Delta g A t^2)^(1/3), in m."""
    delta = buoyancy_fraction(oil_density, water_density)
    return _radius(_GRAVITY_INERTIAL, axisymmetric, time, volume, delta, gravity)


def gravity_inertial_diameter(time: ArrayLike, volume: float, oil_density: float,
                              water_density: float, gravity: float = STANDARD_GRAVITY,
                              axisymmetric: bool = True) -> np.ndarray:
    """D = 2 k1 (Delta g V t^2)^(1/4), the paper's Eq. 8, in m."""
    return 2.0 * gravity_inertial_radius(time, volume, oil_density, water_density, gravity,
                                         axisymmetric)


def gravity_viscous_radius(time: ArrayLike, volume: float, oil_density: float,
                           water_density: float, kinematic_viscosity: float,
                           gravity: float = STANDARD_GRAVITY,
                           axisymmetric: bool = True) -> np.ndarray:
    """r = k2 (Delta g V^2 t^(3/2) / nu^(1/2))^(1/6), or the 1D
    l = k2 (Delta g A^2 t^(3/2) / nu^(1/2))^(1/4), in m; nu is the water's kinematic
    viscosity in m2/s."""
    delta = buoyancy_fraction(oil_density, water_density)
    return _radius(_GRAVITY_VISCOUS, axisymmetric, time, volume, delta, gravity,
                   kinematic_viscosity)


def surface_tension_radius(time: ArrayLike, surface_tension: float, water_density: float,
                           kinematic_viscosity: float, axisymmetric: bool = True) -> np.ndarray:
    """r = k3 (sigma^2 t^3 / (rho_w^2 nu))^(1/4), in m (the same form in 1D with k3 =
    1.33); sigma is the net spreading coefficient in N/m."""
    return _radius(_SURFACE_TENSION, axisymmetric, time, nu=kinematic_viscosity,
                   sigma=surface_tension, water_density=water_density)


def inertial_viscous_transition(volume: float, oil_density: float, water_density: float,
                                kinematic_viscosity: float,
                                gravity: float = STANDARD_GRAVITY) -> float:
    """Time where the axisymmetric gravity-inertial and gravity-viscous radii meet, s:
    t1 = (k2/k1)^4 (V / (g Delta nu))^(1/3)."""
    from . import _slick

    delta = buoyancy_fraction(oil_density, water_density)
    return float(_slick.slick_api.fay_transitions(volume, delta, gravity, kinematic_viscosity,
                                                  1.0, 1.0)[0])


def viscous_tension_transition(volume: float, oil_density: float, water_density: float,
                               kinematic_viscosity: float, surface_tension: float,
                               gravity: float = STANDARD_GRAVITY) -> float:
    """Time where the axisymmetric gravity-viscous and surface tension-viscous radii
    meet, s: equating the two laws gives
    t2 = (k2/k3)^2 (Delta g V^2)^(1/3) rho_w nu^(1/3) / sigma."""
    from . import _slick

    delta = buoyancy_fraction(oil_density, water_density)
    return float(_slick.slick_api.fay_transitions(volume, delta, gravity, kinematic_viscosity,
                                                  surface_tension, water_density)[1])
