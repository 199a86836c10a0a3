"""The circular slick (geometry = 'axisymmetric'): its continuity equation and images at
the axis against analytic fields, its artificial viscosity conserving and dissipating as
rings must, ring masses, and a still tank staying at rest."""

import numpy as np
import pytest

from conftest import field_of, particle_matrix, sph_rates, start_and_end, write_case
from sph_reference import cubic, lattice_moment

DX = 0.02
AXIS = 0.5

CIRCULAR = f"""
&scene
  geometry = 'axisymmetric'
  symmetry = .true.
  water = 'moving'
  tank_length = 3.0
  column_centre = {AXIS}
  spread_centre = {AXIS}
  particle_spacing = {DX}
/
&fluid
  gravity = 0.0
/
&sph
  pressure_gradient = 'symmetric'
  laminar_viscosity = .false.
  av_alpha = {{alpha}}
/
&time
  end_time = 1.0
/
"""


def block(columns=20, rows=30, first_column=0, slots=400):
    """Oil particles on a square lattice beside the axis (radii (i + 1/2) dx), then
    `slots` parked rows of the axis's image phase (4); masses those of their rings."""
    gx, gy = np.meshgrid((np.arange(columns) + first_column + 0.5) * DX,
                         (np.arange(rows) + 0.5) * DX + 1.0)
    r, z = gx.ravel(), gy.ravel()
    x = np.concatenate([r + AXIS, np.zeros(slots)])
    y = np.concatenate([z, np.full(slots, -5.0)])
    phase = np.concatenate([np.ones(r.size, np.int32), np.full(slots, 4, np.int32)])
    density = np.concatenate([np.full(r.size, 850.0), np.full(slots, 1000.0)])
    mass = density * DX**2 * 2 * np.pi * np.abs(x - AXIS)
    h = np.full(x.size, 1.3 * DX)
    return r, z, x, y, phase, density, mass, h


def rates(probes, case, x, y, phase, density, mass, h, vx, vy):
    _, got = sph_rates(probes, case, phase, x=x, y=y, vx=vx, vy=vy, mass=mass,
                       density=density, smoothing_length=h)
    return got[:, 0], got[:, 1], got[:, 2]


def odd_flux_first_column(a):
    """d rho/dt / rho of the first column (r = dx/2) for v_r = a r, summed over the
    lattice continued across the axis (its images) with r v_r carried there as the odd
    function a r |r| (cubic spline, h = 1.3 dx)."""
    h, r_a = 1.3 * DX, 0.5 * DX
    offsets = np.arange(-3, 4)
    rb, dz = (g.ravel() for g in np.meshgrid((offsets + 0.5) * DX, offsets * DX))
    g = lambda radius: a * radius * np.abs(radius)
    _, per_r = cubic(np.hypot(r_a - rb, dz), h)
    keep = (rb != r_a) | (dz != 0)
    return float(np.sum(DX**2 * (g(r_a) - g(rb[keep])) * (r_a - rb[keep]) * per_r[keep]) / r_a)


@pytest.mark.parametrize("field", ["radial expansion", "divergence-free", "vertical"])
def test_continuity_is_the_divergence_in_cylindrical_coordinates(probes, tmp_path, field):
    # d rho/dt = -rho (d v_r/dr + v_r/r + d v_z/dz): -2 a rho for v = (a r, 0), zero for
    # (a r, -2 a z) and for a uniform v_z; on every column from the second (dx 3/2 from
    # the axis; its images stand for the fluid beyond the axis). The first column reads
    # the radial part through the odd extension of r v_r that the energy's balance
    # across the axis asks for (the next test): about 1.45 times the true value with
    # this kernel, as the lattice sum says.
    case = write_case(tmp_path, CIRCULAR.format(alpha=0.0))
    r, z, x, y, phase, density, mass, h = block()
    a = 0.5
    vr, vz, expected = {"radial expansion": (a * r, 0 * z, -2 * a * 850.0),
                        "divergence-free": (a * r, -2 * a * (z - 1.3), 0.0),
                        "vertical": (0 * r, 0 * z + 1.0, 0.0)}[field]
    slots = x.size - r.size
    drho, _, _ = rates(probes, case, x, y, phase, density, mass, h,
                       np.concatenate([vr, np.zeros(slots)]), np.concatenate([vz, np.zeros(slots)]))
    # Away from the block's free edges (two supports), near the axis included.
    inner = (z > 1.1) & (z < 1.5) & (r < 0.3)
    scale = 2 * a * 850.0
    first = inner & (r < DX)
    assert first.sum() == np.sum((z > 1.1) & (z < 1.5) & (r < DX))
    assert np.all(np.abs(drho[: r.size][inner & ~first] - expected) < 0.02 * scale)
    radial_first = odd_flux_first_column(a) * 850.0
    # d v_z/dz = -2 a read through the lattice's moment, as on every column.
    vertical = 2 * a * 850.0 * lattice_moment(1.3)
    first_expected = {"radial expansion": radial_first,
                      "divergence-free": radial_first + vertical, "vertical": 0.0}[field]
    assert np.all(np.abs(drho[: r.size][first] - first_expected) < 1e-9 * scale)
    if field == "radial expansion":
        assert 1.3 < radial_first / expected < 1.6


def test_continuity_of_rings_is_blind_to_a_uniform_vertical_velocity(probes, tmp_path):
    # A uniform v_z moves the rings along the axis and changes no density, however the
    # particles lie: on a jittered lattice the rates are zero to round-off, beside the
    # axis too (there the planar weights of (r_a v_a - r_b v_b) gave w M_z / r_a, the
    # lattice's disorder divided by the radius).
    case = write_case(tmp_path, CIRCULAR.format(alpha=0.0))
    r, z, x, y, phase, density, mass, h = block()
    n, slots = r.size, x.size - r.size
    rng = np.random.default_rng(7)
    x[:n] = AXIS + r + rng.uniform(-0.2, 0.2, n) * DX
    y[:n] = z + rng.uniform(-0.2, 0.2, n) * DX
    mass[:n] = density[:n] * DX**2 * 2 * np.pi * (x[:n] - AXIS)
    vz = np.concatenate([np.full(n, 1.0), np.zeros(slots)])
    drho, _, _ = rates(probes, case, x, y, phase, density, mass, h, np.zeros(x.size), vz)
    # A radial expansion on the same lattice changes the densities by about 2 a rho.
    expanding, _, _ = rates(probes, case, x, y, phase, density, mass, h,
                            np.concatenate([0.5 * (x[:n] - AXIS), np.zeros(slots)]),
                            np.zeros(x.size))
    inner = (z > 1.1) & (z < 1.5) & (r < 0.3)
    assert abs(np.median(expanding[:n][inner]) + 850.0) < 0.05 * 850.0
    assert np.max(np.abs(drho[:n])) < 1e-9 * 850.0


def test_pressure_and_continuity_of_rings_keep_the_energy_across_the_axis(probes, tmp_path):
    # The pressure force is the adjoint of the continuity equation: for radial velocities
    # the rings' kinetic energy gains what their internal energy loses, sum_a m_a (v_a .
    # a_a + P_a / rho_a^2 d rho_a/dt) = 0 (m_a the ring's mass), beside the axis too: the
    # images carry r v_r across it as an odd function, as the symmetric pressure sum
    # requires. An oil layer under water, densities off rest so that the pressures
    # differ, no gravity and no viscosity, the first three columns moving. (With r v_r
    # carried as the even function it is, the rate was up to 24 times their work: the
    # energy the axis's jet grew from: docs/model.md, the circular slick's continuity.)
    case = write_case(tmp_path, CIRCULAR.format(alpha=0.0))
    r, z, x, y, phase, density, mass, h = block(columns=12, rows=16)
    n, slots = r.size, x.size - r.size
    water = z > 1.0 + 8 * DX
    phase[:n][water] = 2
    rng = np.random.default_rng(11)
    rest = np.where(water, 1000.0, 850.0)
    density[:n] = rest * (1 + rng.uniform(0.0, 0.02, n))
    mass[:n] = rest * DX**2 * 2 * np.pi * r
    near = r < 3 * DX
    vx = np.concatenate([np.where(near, rng.normal(0, 0.01, n), 0.0), np.zeros(slots)])
    after, got = sph_rates(probes, case, phase, x=x, y=y, vx=vx, mass=mass, density=density,
                           smoothing_length=h)
    p, rho = field_of(probes, after, "pressure"), field_of(probes, after, "density")
    drho, ax = got[:, 0], got[:, 1]
    kinetic = mass[:n] * vx[:n] * ax[:n]
    internal = mass[:n] * p[:n] / rho[:n] ** 2 * drho[:n]
    assert np.sum(np.abs(kinetic)) > 0
    assert abs(np.sum(kinetic + internal)) < 1e-10 * np.sum(np.abs(kinetic))


def test_density_diffusion_is_the_cylindrical_laplacian(probes, tmp_path):
    # At rest and without gravity the rates are the density diffusion's alone, delta h c
    # times a Laplacian of rho. The cylindrical Laplacian of r^2 is 4 and of z^2 is 2
    # (the meridian plane's gives 2 for both), so the rates of the two fields stand as 2 to
    # 1 wherever the support is whole; and the density it moves between rings, each ring's
    # volume times its rate, sums to zero.
    case = write_case(tmp_path, CIRCULAR.format(alpha=0.0).replace(
        "laminar_viscosity = .false.", "laminar_viscosity = .false., density_diffusion = 0.1"))
    r, z, x, y, phase, density, mass, h = block(columns=20, rows=30, first_column=3)
    n, slots = r.size, x.size - r.size
    still = np.zeros(x.size)
    out = {}
    for name, field in (("radial", r**2), ("vertical", (z - 1.3) ** 2)):
        rho = density.copy()
        rho[:n] = 850.0 * (1 + 1e-3 * field / 0.1**2)
        drho, _, _ = rates(probes, case, x, y, phase, rho, mass, h, still, still)
        out[name] = drho[:n]
        moved = mass[:n] / rho[:n] * drho[:n]
        assert abs(np.sum(moved)) < 1e-10 * np.sum(np.abs(moved))
    inner = (z > 1.15) & (z < 1.45) & (r > 0.13) & (r < 0.35)
    assert np.all(out["vertical"][inner] > 0)
    ratio = out["radial"][inner] / out["vertical"][inner]
    assert np.all(np.abs(ratio - 2.0) < 0.1), ratio.min()


def test_interface_diffusion_moves_pressure_between_the_fluids_and_across_the_axis(
        probes, tmp_path):
    # At rest and without gravity the rates are the interface diffusion's alone (no
    # density diffusion within a fluid here): it moves each particle's density by the
    # pressure difference over c^2 with its partners of the other fluid and with the
    # axis's images, and the volume it moves, each ring's volume times c^2 d rho/dt,
    # sums to zero (the images' share reaches the particles they mirror). An oil layer
    # under water at its rest density has no pressure difference to move: the density's
    # jump at the interface drives nothing.
    case = write_case(tmp_path, CIRCULAR.format(alpha=0.0).replace(
        "laminar_viscosity = .false.", "laminar_viscosity = .false., interface_diffusion = 0.1"))
    r, z, x, y, phase, density, mass, h = block(columns=12, rows=16)
    n, slots = r.size, x.size - r.size
    water = z > 1.0 + 8 * DX
    phase[:n][water] = 2
    rest = np.where(water, 1000.0, 850.0)
    mass[:n] = rest * DX**2 * 2 * np.pi * r
    still = np.zeros(x.size)
    at_rest = density.copy()
    at_rest[:n] = rest
    drho, _, _ = rates(probes, case, x, y, phase, at_rest, mass, h, still, still)
    assert np.all(drho[:n] == 0.0)
    rng = np.random.default_rng(5)
    rho = density.copy()
    rho[:n] = rest * (1 + rng.uniform(0.0, 0.02, n))
    drho, _, _ = rates(probes, case, x, y, phase, rho, mass, h, still, still)
    c2 = 7.0 * 0.85e5 / rest * (rho[:n] / rest) ** 6      # the Tait sound speed, squared
    moved = mass[:n] / rho[:n] * c2 * drho[:n]
    assert abs(np.sum(moved)) < 1e-10 * np.sum(np.abs(moved))
    # On the rows that have a particle of the other fluid within a support (two each
    # side of the interface) and the columns that have images within one (the first
    # two), and nowhere else.
    touched = (np.abs(z - (1.0 + 8 * DX)) < 2 * DX) | (r < 2 * DX)
    assert np.all(drho[:n][~touched] == 0.0)
    assert np.count_nonzero(drho[:n][touched]) > 0.9 * np.count_nonzero(touched)


def test_artificial_viscosity_of_rings_conserves_momentum_and_dissipates(probes, tmp_path):
    # Away from the axis (no images), at rest density and without gravity the rates are
    # Eq. 6's alone: on rings of mass 2 pi r m the forces of a pair are equal and
    # opposite along z, and their work is never positive.
    case = write_case(tmp_path, CIRCULAR.format(alpha=1.0))
    r, z, x, y, phase, density, mass, h = block(columns=15, rows=15, first_column=10)
    rng = np.random.default_rng(3)
    n = r.size
    vx = np.concatenate([rng.normal(0, 1, n), np.zeros(x.size - n)])
    vy = np.concatenate([rng.normal(0, 1, n), np.zeros(x.size - n)])
    _, ax, ay = rates(probes, case, x, y, phase, density, mass, h, vx, vy)
    ax, ay, ring = ax[:n], ay[:n], mass[:n]
    scale = np.sum(ring * np.hypot(ax, ay))
    assert scale > 0
    assert abs(np.sum(ring * ay)) < 1e-12 * scale
    work = np.sum(ring * (vx[:n] * ax + vy[:n] * ay))
    assert work < 0 and abs(work) > 1e-3 * scale


@pytest.mark.slow
def test_ring_masses_and_a_still_tank(executable, tmp_path):
    # The oil is the cylinder's own, and a tank at rest (an oil layer floating on water
    # out to the wall) stays at rest beside the axis as far from it.
    text = f"""
&scene
  geometry = 'axisymmetric'
  symmetry = .true.
  tank_length = 1.0
  tank_height = 1.0
  column_width = 1.0
  column_centre = 0.5
  spread_centre = 0.5
  column_height = 0.2
  water = 'moving'
  water_depth = 0.6
  particle_spacing = {DX}
/
&sph
  renormalise_every = 0
  density_diffusion = 0.1
  pressure_gradient = 'symmetric'
/
&time
  time_step = 1.0e-4
  end_time = {{end}}
/
&output
  series_every = 100
  run_name = '{{name}}'
/
"""
    start, still = start_and_end(executable, tmp_path, text, 0.5)
    initial = start.particles
    oil = initial["phase"] == 1
    # Rings of the lattice's 25 columns and 10 rows: pi (25 dx)^2 (10 dx) of oil.
    volume = np.sum(initial["mass"][oil] / initial["density"][oil])
    assert volume == pytest.approx(np.pi * 0.5**2 * 0.2, rel=1e-12)
    p = still.particles
    moving = (p["phase"] == 1) | (p["phase"] == 2)
    speed = np.hypot(p["vx"], p["vy"])[moving]
    radius = (p["x"] - 0.5)[moving]
    limit = 0.01 * np.sqrt(9.81 * 0.6)
    assert speed.max() < limit
    assert speed[radius < 0.1].max() < limit
    for phase in (1, 2):
        before = initial["mass"][initial["phase"] == phase].sum()
        after = p["mass"][p["phase"] == phase].sum()
        assert before > 0 and abs(after - before) <= 1e-12 * before
    assert still.status == "completed"


def test_a_ring_grown_past_two_cells_is_split_in_two(probes):
    # Meridian area m / (2 pi r rho): 1, 2.5 and 0.5 dx^2 at three radii; the second is
    # split into two halves at its radius, a quarter of its section's side above and
    # below, with new ids after the last; mass and momentum are kept.
    dx = 0.02
    r = np.array([0.05, 0.01, 0.30])
    area = np.array([1.0, 2.5, 0.5]) * dx**2
    density = np.array([850.0, 860.0, 870.0])
    mass = density * area * 2 * np.pi * r
    x, y = r + AXIS, np.array([1.0, 1.1, 1.2])
    vx, vy = np.array([0.1, -0.2, 0.3]), np.array([1.0, 2.0, 3.0])
    values = particle_matrix(probes, x=x, y=y, vx=vx, vy=vy, mass=mass, density=density,
                             smoothing_length=np.ones(x.size))
    grown, laid, gid = probes.ring_split(values, AXIS, dx)
    gx, gy, gvx, gvy, gmass = (field_of(probes, laid, name)
                               for name in ("x", "y", "vx", "vy", "mass"))
    assert grown == 4
    assert list(gid[:4]) == [1, 2, 3, 4]
    assert gmass[:4] == pytest.approx([mass[0], mass[1] / 2, mass[2], mass[1] / 2], rel=1e-15)
    assert gx[:4] == pytest.approx([x[0], x[1], x[2], x[1]], abs=1e-15)
    offset = 0.25 * np.sqrt(area[1])
    assert gy[:4] == pytest.approx([y[0], y[1] - offset, y[2], y[1] + offset], abs=1e-12)
    assert np.sum(gmass[:4]) == pytest.approx(np.sum(mass), rel=1e-15)
    assert np.sum(gmass[:4] * gvy[:4]) == pytest.approx(np.sum(mass * vy), rel=1e-15)
