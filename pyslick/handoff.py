"""The hand-off the paper argues for: the SPH diameter at the end of the gravity-inertial
phase as the initial condition of Fay's later regimes.

Fay's gravity-viscous law r = k2 (Delta g V^2 tau^(3/2) / nu^(1/2))^(1/6) is started at the
virtual time tau_0 at which it gives the SPH radius, so that r(t_f) = D_SPH(t_f) / 2, and
then runs on in tau = t - t_f + tau_0. Past Fay's own gravity-viscous to surface tension
transition (in tau) the surface tension-viscous law takes over, continuously there by the
transition's definition. Times in s, lengths in m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import fay
from .result import Result

#: Net spreading coefficient (N/m) assumed when none is given: an order of magnitude for
#: crude oil on sea water, not a measured property of any oil here. Set your own.
DEFAULT_SPREADING_COEFFICIENT = 0.02


@dataclass
class Handoff:
    start_time: float        #: s, t_f: where the SPH part ends
    start_diameter: float    #: m, D_SPH(t_f)
    virtual_start: float     #: s, tau_0 of the gravity-viscous law
    tension_time: float      #: s, t at which the surface tension regime takes over
    time: np.ndarray         #: s, t >= t_f
    diameter: np.ndarray     #: m, Fay's later regimes from the SPH diameter


def _spill(result: Result) -> tuple[float, dict, float, float]:
    """Volume (m3), densities, water kinematic viscosity (m2/s) and g (m/s2) of a run."""
    case = result.summary["case_values"]
    volume = fay.cylinder_volume(case["column_width"], case["column_height"])
    props = dict(oil_density=case["oil_density"], water_density=case["water_density"])
    return volume, props, case["water_viscosity"] / case["water_density"], case["gravity"]


def continue_with_fay(result: Result, until: float = 3.0 * 3600.0, points: int = 400,
                      spreading_coefficient: float = DEFAULT_SPREADING_COEFFICIENT) -> Handoff:
    """D(t) from the end of `result` (t_f) to `until` by Fay's later regimes. A run that
    did not complete ends before t_f: UnfinishedRunError."""
    if result.status != "completed":
        from .errors import UnfinishedRunError

        raise UnfinishedRunError(
            f"{result.directory}: the run ended \"{result.status}\" at t = "
            f"{result.time[-1]:.4f} s, before its end time: the handoff starts from a "
            "completed run (--resume it first, or run it again)")
    volume, props, nu, g = _spill(result)
    t_f, d_f = float(result.time[-1]), result.diameter_final
    delta = fay.buoyancy_fraction(**props)
    # Invert the gravity-viscous law for the time at which it gives radius d_f / 2.
    tau_0 = ((d_f / 2 / fay.coefficient("gravity_viscous")) ** 6 * np.sqrt(nu) / (delta * g * volume**2)) ** (2 / 3)
    tau_tension = fay.viscous_tension_transition(volume, kinematic_viscosity=nu, gravity=g,
                                                 surface_tension=spreading_coefficient, **props)
    time = np.geomspace(t_f, max(until, t_f * 1.001), points)
    tau = time - t_f + tau_0
    radius = np.where(
        tau < tau_tension,
        fay.gravity_viscous_radius(tau, volume, kinematic_viscosity=nu, gravity=g, **props),
        fay.surface_tension_radius(tau, spreading_coefficient, props["water_density"], nu))
    return Handoff(t_f, d_f, float(tau_0), float(tau_tension - tau_0 + t_f), time, 2 * radius)


def fay_alone(result: Result, time: np.ndarray,
              spreading_coefficient: float = DEFAULT_SPREADING_COEFFICIENT) -> np.ndarray:
    """Fay's own three-regime diameter from t = 0 for the same spill, for comparison, m."""
    volume, props, nu, g = _spill(result)
    t1 = fay.inertial_viscous_transition(volume, kinematic_viscosity=nu, gravity=g, **props)
    t2 = fay.viscous_tension_transition(volume, kinematic_viscosity=nu, gravity=g,
                                        surface_tension=spreading_coefficient, **props)
    radius = np.select(
        [time < t1, time < t2],
        [fay.gravity_inertial_radius(time, volume, gravity=g, **props),
         fay.gravity_viscous_radius(time, volume, kinematic_viscosity=nu, gravity=g, **props)],
        fay.surface_tension_radius(time, spreading_coefficient, props["water_density"], nu))
    return 2 * radius


def plot_handoff(result: Result, handoff: Handoff, path=None, ax=None):
    """The SPH part and its continuation on one log-log figure, with Fay's own curve."""
    import matplotlib

    if ax is None and path is not None:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    keep = result.time > 0
    ax.loglog(result.time[keep], result.diameter[keep], label="SPH (gravity-inertial)")
    ax.loglog(handoff.time, handoff.diameter, label="Fay's later regimes from the SPH diameter")
    everything = np.geomspace(result.time[keep][0], handoff.time[-1], 400)
    ax.loglog(everything, fay_alone(result, everything), "k--", lw=0.8, label="Fay alone")
    ax.axvline(handoff.start_time, color="0.6", lw=0.8, ls=":")
    ax.set_xlabel("time $t$ (s)")
    ax.set_ylabel("slick diameter $D$ (m)")
    ax.set_title("From SPH to Fay's gravity-viscous and surface tension regimes")
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    ax.legend(fontsize=8)
    if path is not None:
        ax.figure.savefig(path, dpi=150)
    return ax
