"""The shallow-water model of a release: the reference a spreading run's exponent over a
finite window is set against.

Fay's laws and the similarity solutions are late-time asymptotes; how close a slick of
finite size is to them over, say, 2-8 t_f depends on how it started. This module solves
the depth-averaged equations of a layer of reduced gravity g' on deep, still water,
released at rest from a column of thickness H and half-width (or radius) R,

    dh/dt + (1/r^k) d(r^k h u)/dr = 0,    du/dt + u du/dr = -g' dh/dr,

k = 0 planar, 1 axisymmetric, with the front moving at u_N = Fr sqrt(g' h_N) (the
gravity-current front condition of Benjamin 1968, used for lock releases by Rottman &
Simpson 1983 and Huppert & Simpson 1980). Its late-time limit is the similarity solution
whose k1 the validation derives (planar k1^3 = 27 Fr^2 / (24 - 4 Fr^2), axisymmetric k1^4
= 16 Fr^2 / (pi (4 - Fr^2))), approached slowly and, on rings, oscillating (Grundy &
Rottman 1985). tests/test_shallow_water.py checks the slumping against the dam break's
exact speed, both limits to 0.5 %, and the similarity state kept to 1e-3 when taken up
as a start.

The scheme is Lagrangian: cells of fixed volume between nodes that move with the flow,
node 0 on the symmetry line, the last node the front; pressure g' h^2 / 2 per unit
density and a von Neumann-Richtmyer viscosity for the bore a slower front sends back;
symplectic Euler in time. Units SI: m, s, m/s2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass
class Spreading:
    """A shallow-water release: the front's distance from the centre and its thickness
    at each stored time, and the last profile."""

    start_time: float           #: s, of the state it started from
    time: np.ndarray            #: s, the stored times after it
    half_length: np.ndarray     #: m, the front's radius (or half-length)
    front_thickness: np.ndarray  #: m, h_N, the outermost cell's
    nodes: np.ndarray           #: m, the nodes at the end (the cells lie between them)
    thickness: np.ndarray       #: m, the cells' thickness at the end
    velocity: np.ndarray        #: m/s, the nodes' velocity at the end
    amount: float               #: m3 (axisymmetric) or m2 (planar, both halves)
    #: The layer at each time asked for (s): (its nodes, m, and its cells' thickness, m).
    profiles: dict[float, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)

    def exponent(self, start: float, end: float) -> float:
        """The power of t fitted to the front's half-length over start <= t <= end (s),
        by least squares in log-log, as the runs' fits."""
        inside = (self.time >= start) & (self.time <= end)
        return float(np.polyfit(np.log(self.time[inside]), np.log(self.half_length[inside]),
                                1)[0])

    def at(self, time: float) -> float:
        """The front's half-length at `time` (s), m."""
        return float(np.interp(time, self.time, self.half_length))


def release(height: float, half_width: float, reduced_gravity: float, froude: float,
            end_time: float, axisymmetric: bool = True, cells: int = 400,
            courant: float = 0.25, samples: int = 2000,
            profile_times: tuple[float, ...] = ()) -> Spreading:
    """The layer released at rest from a column `height` thick and `half_width` in radius
    (or half-width), spreading under `reduced_gravity` g' with its front at Fr = `froude`,
    up to `end_time` (s); `cells` cells of equal width at the start, a time step of
    `courant` times the smallest cell's crossing time by the wave, `samples` stored times
    spaced evenly in log t from the first step on, and the layer at each of
    `profile_times` (s)."""
    if not (height > 0 and half_width > 0):
        raise ValueError("height and half_width must be positive")
    nodes = np.linspace(0.0, half_width, cells + 1)
    return spread(nodes, np.full(cells, float(height)), np.zeros(cells + 1), 0.0,
                  reduced_gravity, froude, end_time, axisymmetric, courant, samples,
                  profile_times)


def spread(nodes: np.ndarray, thickness: np.ndarray, velocity: np.ndarray, start_time: float,
           reduced_gravity: float, froude: float, end_time: float, axisymmetric: bool = True,
           courant: float = 0.25, samples: int = 2000,
           profile_times: tuple[float, ...] = ()) -> Spreading:
    """The layer from a given state at `start_time` (s): `nodes` (m, rising from 0 on the
    symmetry line to the front), the cells' `thickness` between them (m) and the nodes'
    `velocity` (m/s; the first is taken as 0, the last as the front's), up to `end_time`
    (s) as release() does; the stored times spaced evenly in log(t - start_time)."""
    nodes = np.array(nodes, dtype=float)
    velocity = np.array(velocity, dtype=float)
    thickness = np.asarray(thickness, dtype=float)
    if not (reduced_gravity > 0 and end_time > start_time >= 0):
        raise ValueError("reduced_gravity must be positive and end_time past start_time")
    if not 0 < froude < 2:
        raise ValueError("froude must lie in (0, 2): at 2 the front outruns the layer")
    if (nodes[0] != 0 or np.any(np.diff(nodes) <= 0) or np.any(thickness <= 0)
            or len(thickness) != len(nodes) - 1 or len(velocity) != len(nodes)):
        raise ValueError("nodes must rise from 0, with one positive thickness between "
                         "each two and one velocity at each")
    power = 1 if axisymmetric else 0
    velocity[0] = 0.0
    volume = _areas(nodes, power) * thickness      # per radian, or per metre of one half
    amount = float(volume.sum()) * (2 * math.pi if axisymmetric else 2.0)
    g = reduced_gravity
    asked = {float(t) for t in profile_times if start_time < t <= end_time}
    sampled = start_time + np.geomspace(1e-3, 1.0, samples) * (end_time - start_time)
    stored = np.union1d(sampled, sorted(asked))
    samples = len(stored)
    times, lengths, fronts, profiles = [], [], [], {}
    t, next_sample = start_time, 0
    while next_sample < samples:
        thickness = volume / _areas(nodes, power)
        width = np.diff(nodes)
        celerity = np.sqrt(g * thickness)
        dt = courant * float(np.min(width / (celerity + np.abs(velocity[1:]) +
                                             np.abs(velocity[:-1]))))
        dt = min(dt, stored[next_sample] - t) if stored[next_sample] > t else dt
        # Pressure per unit density, g' h^2 / 2, and the viscosity of compressing cells.
        compression = np.minimum(np.diff(velocity), 0.0)
        pressure = 0.5 * g * thickness**2 + thickness * (2.0 * compression**2 -
                                                         0.2 * celerity * compression)
        # Each inner node's share of its two cells, pushed by their pressure difference
        # across its ring (r^k), the depth-integrated momentum's discrete form.
        share = 0.5 * (volume[:-1] + volume[1:])
        velocity[1:-1] -= dt * nodes[1:-1] ** power * np.diff(pressure) / share
        velocity[-1] = froude * celerity[-1]
        nodes = nodes + dt * velocity
        t += dt
        if t >= stored[next_sample] * (1 - 1e-12):
            times.append(t)
            lengths.append(nodes[-1])
            fronts.append(volume[-1] / _areas(nodes[-2:], power)[0])
            if float(stored[next_sample]) in asked:
                profiles[float(stored[next_sample])] = (nodes.copy(),
                                                        volume / _areas(nodes, power))
            next_sample += 1
    return Spreading(start_time, np.array(times), np.array(lengths), np.array(fronts), nodes,
                     volume / _areas(nodes, power), velocity, amount, profiles)


def _areas(nodes: np.ndarray, power: int) -> np.ndarray:
    """Each cell's extent: its width (planar) or its area per radian, (r1^2 - r0^2) / 2."""
    return np.diff(nodes ** (power + 1)) / (power + 1)
