"""The SPH rates written out pair by pair in numpy, O(N^2): the brute force the solver's
pair loops are held against (docs/model.md gives the equations)."""

from __future__ import annotations

import numpy as np

SIGMA_2D = 10 / (7 * np.pi)


def cubic(r, h):
    """W and (dW/dr)/r of the 2D cubic spline, support 2h."""
    q = r / h
    w = np.where(q < 1, 1 - 1.5 * q**2 + 0.75 * q**3, np.where(q < 2, 0.25 * (2 - q) ** 3, 0.0))
    dw_dq = np.where(q < 1, -3 * q + 2.25 * q**2, np.where(q < 2, -0.75 * (2 - q) ** 2, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        # dW/dq / r, and its limit -3/h at r = 0.
        per_r = np.where(r > 0, dw_dq / r, -3.0 / h)
    return SIGMA_2D / h**2 * w, SIGMA_2D / h**3 * per_r


def wendland_c2(r, h):
    """W and (dW/dr)/r of the 2D Wendland C2 kernel, support 2h."""
    q = np.minimum(r / h, 2.0)
    sigma = 7 / (4 * np.pi * h**2)
    return sigma * (1 - q / 2) ** 4 * (2 * q + 1), sigma * -5 * (1 - q / 2) ** 3 / h**2


def lattice_moment(ratio, kernel=cubic):
    """sum_b (x_b - x_a) dW_ab/dx_a over the nodes of the unit square lattice, h = ratio:
    the factor by which a pressure gradient summed on the lattice misses the true one."""
    offsets = np.arange(-int(np.ceil(2 * ratio)), int(np.ceil(2 * ratio)) + 1)
    gx, gy = (g.ravel().astype(float) for g in np.meshgrid(offsets, offsets))
    _, per_r = kernel(np.hypot(gx, gy), ratio)
    keep = (gx != 0) | (gy != 0)
    return float(np.sum(-gx[keep] ** 2 * per_r[keep]))


def rates(cloud, phase, moves, rest_density, viscosity, wall=None, b=0.85e5, gamma=7.0,
          alpha=0.3, beta=0.0, epsilon=0.01, gravity=9.81, cspm=True, laminar=True,
          floor=0.25, renormalise=False, diffusion=0.0, tension=True, smoothing_ratio=1.3):
    """(pressure, drho, ax, ay, dh, density) of the moving particles, as slick_probes'
    sph_rates returns them. phase[k] is a row of the per-phase arrays moves,
    rest_density, viscosity; wall[p] marks a fixed phase that acts as a wall (its
    particles stand in for the fluid beside them) rather than as still water. The wall's
    pressure and the diffusion's hydrostatic part take the gradient that holds the fluid
    at rest on the lattice: gravity over the lattice's moment without the CSPM division."""
    wall = np.zeros_like(moves) if wall is None else wall
    rest_gravity = gravity if cspm else gravity / lattice_moment(smoothing_ratio)
    x, y, vx, vy, mass, density, h = (np.asarray(v, dtype=float).copy() for v in cloud)
    n = x.size
    moving = moves[phase]
    rho0 = rest_density[phase]
    if renormalise:
        volume = mass / density
        numerator = np.zeros(n)
        denominator = np.zeros(n)
        for a in np.flatnonzero(moving):
            same = phase == phase[a]
            w, _ = cubic(np.hypot(x[a] - x, y[a] - y), 0.5 * (h[a] + h))
            numerator[a] = np.sum((mass * w)[same])
            denominator[a] = np.sum((volume * w)[same])
        density[moving] = numerator[moving] / denominator[moving]
    pressure = np.where(moving, b * ((density / rho0) ** gamma - 1), 0.0)
    if not tension:
        pressure = np.maximum(pressure, 0.0)
    sound = np.where(moving, np.sqrt(gamma * b / rho0 * (density / rho0) ** (gamma - 1)),
                     np.sqrt(gamma * b / rho0))
    volume = mass / density
    mu = viscosity[phase]
    nu = mu / density
    out = np.zeros((n, 6))
    for a in np.flatnonzero(moving):
        dx, dy = x[a] - x, y[a] - y
        dvx, dvy = vx[a] - vx, vy[a] - vy
        r = np.hypot(dx, dy)
        hab = 0.5 * (h[a] + h)
        _, f = cubic(r, hab)
        f[a] = 0.0
        vdx = dvx * dx + dvy * dy
        same = moving & (phase == phase[a])
        other = moving & (phase != phase[a])
        walls = ~moving & wall[phase]
        fixed = ~moving & ~wall[phase]
        # A wall particle has the density, sound speed and so the mass of particle a.
        rho_b = np.where(walls, density[a], density)
        m_b = np.where(walls, density[a] * volume, mass)
        c_b = np.where(walls, sound[a], sound)
        drho = np.where(same | fixed, mass * vdx * f, density[a] * volume * vdx * f)
        wall_pressure = np.maximum(pressure[a] + density[a] * rest_gravity * dy, 0.0)
        coefficient = np.select(
            [same, other, fixed, walls],
            [pressure[a] / density[a] ** 2 + pressure / density**2,
             (pressure[a] + pressure) / (density[a] * density),
             pressure[a] / density[a] ** 2 * (1 + (density[a] / density) ** 2),
             (pressure[a] + wall_pressure) / density[a] ** 2])
        if diffusion > 0:
            c = 0.5 * (sound[a] + sound)
            dynamic = (density - density[a]) - 0.5 * (density[a] + density) * rest_gravity * dy / c**2
            shape = -2 * diffusion * hab * c * f * r**2 / (r**2 + 0.01 * hab**2)
            drho = drho + np.where(same, shape * dynamic * volume, 0.0)
        chi = hab * np.minimum(vdx, 0) / (r**2 + epsilon * hab**2)
        viscous = (-alpha * 0.5 * (sound[a] + c_b) * chi + beta * chi**2) / (
            0.5 * (density[a] + rho_b))
        lam = np.zeros(n)
        if laminar:
            shape = 2 * r**2 * f / (r**2 + 0.01 * hab**2)
            harmonic = 2 * mu[a] * mu / np.maximum(mu[a] + mu, 1e-300)
            lam = np.where(other, harmonic * shape * volume / density[a],
                           nu[a] * volume * shape)
        px, py = np.sum(-m_b * coefficient * dx * f), np.sum(-m_b * coefficient * dy * f)
        fx = np.sum(-m_b * viscous * dx * f + lam * dvx)
        fy = np.sum(-m_b * viscous * dy * f + lam * dvy)
        if cspm:
            mx = max(np.sum(-volume * dx * dx * f), floor)
            my = max(np.sum(-volume * dy * dy * f), floor)
            px, py = px / mx, py / my
        out[a, 0] = np.sum(drho)
        out[a, 1] = fx + px
        out[a, 2] = fy + py - gravity
        out[a, 3] = -(h[a] / (2 * density[a])) * out[a, 0]
    return pressure * moving, out[:, 0], out[:, 1], out[:, 2], out[:, 3], density
