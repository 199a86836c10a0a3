"""Levels of resolution of the moving water (&scene water_levels): the bands and their
lattices, the split of a particle that rises into a finer band, the pressure sum across
the levels' boundaries, and a tank at rest that stays at rest."""

from __future__ import annotations

import json
import math
import subprocess

import numpy as np
import pytest

from conftest import ROOT, field_of, particle_matrix, run_executable, write_case
from pyslick.result import read_table
import pyslick

#: An oil film on 1.2 m of water in three levels (dx, 2 dx, 4 dx) below 0.3 and 0.6 m.
LEVELS_TANK = """
&scene
  tank_length = 0.96
  tank_height = 1.4
  column_width = 0.96
  column_centre = 0.48
  column_height = 0.1
  water = 'moving'
  water_depth = 1.2
  particle_spacing = 0.02
  water_levels = 3
  level_depth = 0.3
/
&sph
  renormalise_every = 0
  density_diffusion = 0.1
  hydrostatic_split = 0.24
/
&time
  time_step = 1.0e-4
  end_time = 2.0
/
&output
  series_every = 100
  progress = .false.
/
"""


def _run(executable, tmp_path, text, name):
    case = write_case(tmp_path, text, f"{name}.nml")
    completed = run_executable(executable, case, tmp_path)
    assert completed.returncode == 0, completed.stderr
    return pyslick.load_result(tmp_path / "runs" / name)


def _edges(breaks, spacing, coarsening, plain):
    """slick_lattice's cell edges written again: between two breaks within `plain`,
    nint(length / spacing) equal cells; elsewhere the coarsest level's, nint(length /
    (spacing 2^coarsening)), each cut into 2^coarsening."""
    def nint(x):
        return max(1, math.floor(x + 0.5))
    b = sorted(set(breaks))
    edges = [b[0]]
    for low, high in zip(b, b[1:]):
        if plain[0] <= low and high <= plain[1]:
            cells = nint((high - low) / spacing)
        else:
            cells = 2**coarsening * nint((high - low) / (spacing * 2**coarsening))
        edges += [low + k * (high - low) / cells for k in range(1, cells)] + [high]
    return np.array(edges)


def _check_levels(p, tank_length, column, levels=3, dx=0.02, depth=1.2, height=0.1,
                  draft=0.085, tank_height=1.4):
    """Every water particle of level k (h = 1.3 dx 2^k) sits at the centre of a cell of
    level k's lattice (breaks: the tank's ends, the column's sides; the bottom, the
    column's base and top, the surface, the tank's top), its mass its density times the
    cell's area; returns each level's particles' (x, y)."""
    base = depth - draft
    water = p["phase"] == 2
    placed = {}
    for k in range(levels):
        s = dx * 2**k
        xe = _edges([0.0, tank_length, *column], s, levels - 1 - k, column)
        # The column's own rows above the oil's base; beside it, the water's.
        y_in = _edges([0.0, tank_height, base, base + height], s, levels - 1 - k,
                      (base, tank_height))
        y_out = _edges([0.0, tank_height, depth, base], s, levels - 1 - k, (base, tank_height))
        mine = water & np.isclose(p["smoothing_length"], 1.3 * s, rtol=1e-12)
        i = np.searchsorted(xe, p["x"][mine]) - 1
        assert np.allclose(p["x"][mine], (xe[i] + xe[i + 1]) / 2, rtol=0, atol=1e-12)
        area = np.empty(mine.sum())
        inside = (p["x"][mine] > column[0]) & (p["x"][mine] < column[1])
        for ye, rows in [(y_in, inside), (y_out, ~inside)]:
            j = np.searchsorted(ye, p["y"][mine][rows]) - 1
            assert np.allclose(p["y"][mine][rows], (ye[j] + ye[j + 1]) / 2, rtol=0, atol=1e-12)
            area[rows] = (xe[i + 1] - xe[i])[rows] * (ye[j + 1] - ye[j])
        assert np.allclose(p["mass"][mine], p["density"][mine] * area, rtol=1e-12)
        placed[k] = (p["x"][mine], p["y"][mine], y_out)
    # The lattices tile the water: its cells fill it but for the oil's draft.
    cells = (p["mass"][water] / p["density"][water]).sum()
    assert cells == pytest.approx(tank_length * depth - (column[1] - column[0]) * draft,
                                  rel=1e-10)
    return placed


def test_the_levels_are_laid_in_bands_on_their_own_lattices(executable, tmp_path):
    start = _run(executable, tmp_path, LEVELS_TANK.replace("end_time = 2.0", "end_time = 1.0e-4"),
                 "start")
    p = start.particles
    placed = _check_levels(p, 0.96, (0.0, 0.96))
    # The floors: the coarsest lattice's edges at or below 1.2 - 0.3 and 1.2 - 0.6 m; its
    # cells under the oil's base (1.115 m) 1.115 / 14 m high.
    coarse = 1.115 / 14
    floors = (coarse * 11, coarse * 7)
    for k, (low, high) in enumerate([(floors[0], 1.2), floors[::-1], (0.0, floors[1])]):
        x, y, _ = placed[k]
        assert len(y) > 0 and y.min() > low and y.max() < high
        assert np.allclose(np.diff(np.unique(x.round(9))), 0.02 * 2**k)
        assert np.allclose(np.diff(np.unique(y.round(9))), coarse / 2**(2 - k))
    assert sum(len(x) for x, _, _ in placed.values()) == (p["phase"] == 2).sum()
    # The column of oil stands in the finest band, its base at the draft 850 / 1000 x 0.1 m
    # under the surface, its cells 0.1 / 5 m high.
    oil = p["phase"] == 1
    assert p["y"][oil].min() == pytest.approx(1.115 + 0.01, abs=1e-12)
    assert (p["mass"][oil] / p["density"][oil]).sum() == pytest.approx(0.96 * 0.1, rel=1e-12)


#: The same water with a narrower column of oil: the levels start deeper under it (0.3 and
#: 0.6 m within 0.16 + 0.3 m of its centre, on the coarsest lattice 0.48-1.44 m) than
#: beyond it (0.2 and 0.4 m).
NEAR_AND_FAR = (LEVELS_TANK.replace("tank_length = 0.96", "tank_length = 1.92")
                .replace("column_width = 0.96", "column_width = 0.32")
                .replace("column_centre = 0.48", "column_centre = 0.96")
                .replace("level_depth = 0.3", "level_depth = 0.3\n  far_level_depth = 0.2")
                .replace("hydrostatic_split = 0.24", "hydrostatic_split = 0.14"))


def test_the_levels_start_deeper_under_the_column(executable, tmp_path):
    text = NEAR_AND_FAR.replace("time_step = 1.0e-4", "time_step = 1.0e-9").replace(
        "end_time = 2.0", "end_time = 1.0e-9")
    p = _run(executable, tmp_path, text, "near_far").particles
    placed = _check_levels(p, 1.92, (0.8, 1.12))
    coarse = 1.115 / 14
    for k, bands in placed.items():
        x, y, _ = placed[k]
        near = (x > 0.48) & (x < 1.44)
        # Near: below 11 and 7 coarse cells (0.3 and 0.6 m down); far: 12 and 10 (0.2, 0.4).
        for region, floors in [(near, (coarse * 11, coarse * 7)), (~near, (coarse * 12, coarse * 10))]:
            low, high = [(floors[0], 1.2), floors[::-1], (0.0, floors[1])][k]
            assert region.any() and y[region].min() > low and y[region].max() < high
    assert p["y"][p["phase"] == 1].min() == pytest.approx(1.115 + 0.01, abs=1e-12)


@pytest.mark.parametrize("layout", ["bands", "near_and_far"])
def test_the_pressure_sum_holds_the_water_at_rest_across_the_levels(executable, tmp_path,
                                                                     layout):
    # One step of 1e-6 s: v / dt is the acceleration at the start. Where the lattices
    # meet (floors at 0.88 and 0.56 m), a sum of h_ab = (h_a + h_b)/2 responds to the
    # water's pressure (3-6 kPa there) with +-25 m/s2 (docs/model.md); coupled, the
    # water from 0.3 to 0.95 m, both floors and their neighbourhoods, starts at rest to
    # 0.05 m/s2 (above it the split's blend, 0.96-1.12 m, moves the water of one
    # lattice alike by 0.18 m/s2).
    source = LEVELS_TANK if layout == "bands" else NEAR_AND_FAR
    text = source.replace("time_step = 1.0e-4", "time_step = 1.0e-6").replace(
        "end_time = 2.0", "end_time = 1.0e-6")
    p = _run(executable, tmp_path, text, "one_step").particles
    near = (p["fixed"] == 0) & (p["y"] > 0.3) & (p["y"] < 0.95)
    if layout == "near_and_far":
        # Beyond the column the split's blend (0.047-0.14 m deep) reaches to 1.06 m; the
        # column's edges (0.8 and 1.12 m) start the spreading, as they should.
        near = (p["fixed"] == 0) & (p["y"] > 0.3) & (p["y"] < 1.05) & (
            np.abs(p["x"] - 0.96) > 0.4)
    assert near.sum() > 300
    acceleration = np.hypot(p["vx"][near], p["vy"][near]) / 1.0e-6
    assert acceleration.max() < 0.05


@pytest.mark.slow
def test_a_tank_in_levels_stays_at_rest(executable, tmp_path):
    start = _run(executable, tmp_path, LEVELS_TANK.replace("end_time = 2.0", "end_time = 1.0e-4"),
                 "start")
    result = _run(executable, tmp_path, LEVELS_TANK, "levels")
    assert result.time[-1] == pytest.approx(2.0)
    p, initial = result.particles, start.particles
    moving = p["fixed"] == 0
    # Largest speed after 2 s under 1 % of sqrt(g h) of the 1.3 m of fluid.
    assert np.hypot(p["vx"], p["vy"])[moving].max() < 0.01 * np.sqrt(9.81 * 1.3)
    # No particle rose out of its band: none was split, and each phase keeps its mass.
    assert len(p["x"]) == len(initial["x"])
    for phase in (1, 2, 3):
        before = initial["mass"][initial["phase"] == phase].sum()
        after = p["mass"][p["phase"] == phase].sum()
        assert before > 0 and abs(after - before) <= 1e-12 * before


@pytest.mark.slow
def test_a_tank_of_rings_in_levels_stays_at_rest(executable, tmp_path):
    # The same film and water as rings about an axis 0.96 m from the wall: the levels'
    # lattices, their rings' masses and the images of each level beside the axis hold
    # it at rest as the planar tank.
    rings = (LEVELS_TANK.replace("tank_length = 0.96", "tank_length = 1.92")
             .replace("column_width = 0.96", "column_width = 1.92")
             .replace("column_centre = 0.48", "column_centre = 0.96")
             .replace("&scene", "&scene\n  geometry = 'axisymmetric'\n  symmetry = .true."))
    start = _run(executable, tmp_path, rings.replace("end_time = 2.0", "end_time = 1.0e-4"),
                 "start")
    result = _run(executable, tmp_path, rings.replace("end_time = 2.0", "end_time = 1.0"),
                  "levels")
    assert result.time[-1] == pytest.approx(1.0)
    p, initial = result.particles, start.particles
    water = initial["phase"] == 2
    radius = initial["x"] - 0.96
    # Each particle is its cell's ring in its level (h = 1.3 s): the cells' sections,
    # m / (2 pi r rho), fill the water's section but for the oil's draft (0.085 m).
    spacing = initial["smoothing_length"] / 1.3
    assert set(np.round(spacing[water] / 0.02, 6)) == {1.0, 2.0, 4.0}
    section = initial["mass"] / (initial["density"] * 2 * np.pi * radius)
    assert section[water].sum() == pytest.approx(0.96 * (1.2 - 0.085), rel=1e-8)
    moving = p["fixed"] == 0
    speed = np.hypot(p["vx"], p["vy"])[moving]
    # Largest speed after 1 s under 1 % of sqrt(g h) of the 1.3 m of fluid, at the axis too.
    assert speed.max() < 0.01 * np.sqrt(9.81 * 1.3)
    assert speed[(p["x"] - 0.96)[moving] < 0.1].max() < 0.01 * np.sqrt(9.81 * 1.3)
    for phase in (1, 2):
        before = initial["mass"][initial["phase"] == phase].sum()
        after = p["mass"][p["phase"] == phase].sum()
        assert before > 0 and abs(after - before) <= 1e-12 * before


def test_a_ring_split_into_the_finer_lattice_shares_its_mass_by_radius(probes):
    # A level-1 ring above its band, 0.05 m from the axis: its four daughters stand on
    # the finer lattice, each with the mass of its own ring of the finer cell (the same
    # section mass m / (2 pi r)); moved down below the band, they merge back into it.
    dx = 0.02
    x, y = np.array([0.05]), np.array([0.51])
    level = np.array([1], dtype=np.int32)
    mass = 1000.0 * (2 * dx)**2 * 2 * np.pi * x
    grown, (gx, gy, gvx, gvy, gmass, _, gh, glevel, _), _, _ = _change(
        probes, x, y, np.array([0.2]), np.array([-0.7]), mass, np.array([1000.0]), level,
        coarsen=False, rings=True)
    assert grown == 4 and np.all(glevel == 0)
    assert np.allclose(gmass, 1000.0 * dx**2 * 2 * np.pi * gx, rtol=1e-14)
    assert sorted(np.round(gx - x[0], 12)) == [-dx / 2] * 2 + [dx / 2] * 2
    assert gmass.sum() == pytest.approx(mass[0], rel=1e-15)
    # The axial momentum and the ring's centre of mass along the axis are kept.
    assert (gmass * gvy).sum() == pytest.approx(mass[0] * -0.7, rel=1e-15)
    assert np.average(gy, weights=gmass) == pytest.approx(y[0], abs=1e-15)
    left, (mx, my, mvx, mvy, mmass, mdensity, mh, mlevel, _), merges, lost = _change(
        probes, gx, gy - 0.3, gvx, gvy, gmass, np.full(4, 1000.0), glevel, rings=True)
    assert (left, merges, mlevel[0]) == (1, 1, 1)
    assert mx[0] == pytest.approx(x[0], abs=1e-15) and my[0] == pytest.approx(0.21, abs=1e-15)
    assert mmass[0] == pytest.approx(mass[0], rel=1e-15)
    assert (mvx[0], mvy[0]) == pytest.approx((0.2, -0.7), abs=1e-15)
    assert mdensity[0] == pytest.approx(1000.0, rel=1e-15)
    assert abs(lost) <= 1e-15 * 0.5 * mass[0] * (0.2**2 + 0.7**2)


def test_rings_merge_at_the_centre_of_their_section_mass(probes):
    # Four unequal level-0 rings below the band: the merged ring stands at the mean radius
    # weighted by m / r (its section's mass, which it keeps) and at their centre of mass
    # along the axis; mass, axial momentum and volume are kept.
    dx = 0.02
    x = np.array([0.300, 0.321, 0.299, 0.322])
    y = np.array([0.200, 0.201, 0.219, 0.222])
    density = np.array([1000.0, 1003.0, 998.0, 1001.0])
    mass = density * dx**2 * 2 * np.pi * x * np.array([1.0, 1.01, 0.99, 1.02])
    vy = np.array([1.0, -1.0, 0.5, 0.0])
    left, (gx, gy, _, gvy, gmass, gdensity, _, glevel, _), merges, _ = _change(
        probes, x, y, np.zeros(4), vy, mass, density, np.zeros(4, dtype=np.int32), rings=True)
    assert (left, merges, glevel[0]) == (1, 1, 1)
    section = mass / (2 * np.pi * x)
    assert gx[0] == pytest.approx(np.average(x, weights=section), rel=1e-14)
    assert gmass[0] / (2 * np.pi * gx[0]) == pytest.approx(section.sum(), rel=1e-14)
    assert gy[0] == pytest.approx(np.average(y, weights=mass), rel=1e-14)
    assert gmass[0] == pytest.approx(mass.sum(), rel=1e-14)
    assert gmass[0] * gvy[0] == pytest.approx((mass * vy).sum(), rel=1e-14)
    assert gmass[0] / gdensity[0] == pytest.approx((mass / density).sum(), rel=1e-14)


def test_a_particle_above_its_band_is_split_into_the_finer_lattice(probes):
    # Three levels (dx = 0.02 m; floors at 0.5 and 0.2 m): a level-1 particle at 0.55 m
    # (above its band) and a level-2 one at 0.3 m (above its band) are split, one of
    # each in their bands stays.
    dx = 0.02
    x = np.array([0.10, 0.20, 0.30, 0.40])
    y = np.array([0.55, 0.45, 0.30, 0.10])
    level = np.array([1, 1, 2, 2], dtype=np.int32)
    spacing = dx * 2.0**level
    mass = 1000.0 * spacing**2
    vx, vy = np.array([0.1, -0.2, 0.3, 0.4]), np.array([1.0, 2.0, -3.0, 0.5])
    h = 1.3 * spacing
    grown, (gx, gy, gvx, gvy, gmass, _, gh, glevel, gid), _, _ = _change(
        probes, x, y, vx, vy, mass, np.full(4, 1000.0), level, coarsen=False)
    assert grown == 4 + 3 + 3
    # Mass, momentum and kinetic energy kept exactly; centres of mass kept.
    assert gmass.sum() == pytest.approx(mass.sum(), rel=1e-14)
    for v, gv in ((vx, gvx), (vy, gvy)):
        assert (gmass * gv).sum() == pytest.approx((mass * v).sum(), rel=1e-14)
    assert (gmass * (gvx**2 + gvy**2)).sum() == pytest.approx((mass * (vx**2 + vy**2)).sum(),
                                                               rel=1e-14)
    assert sorted(gid) == list(range(1, 11))
    for k in (0, 2):
        daughters = np.array([k + 1] + list(range(5 + 3 * (k // 2), 8 + 3 * (k // 2))))
        d = np.isin(gid, daughters)
        assert d.sum() == 4
        assert np.all(glevel[d] == level[k] - 1) and np.allclose(gh[d], h[k] / 2, rtol=1e-15)
        assert np.allclose(gmass[d], mass[k] / 4, rtol=1e-15)
        offsets = sorted(zip((gx[d] - x[k]).round(12), (gy[d] - y[k]).round(12)))
        quarter = spacing[k] / 4
        assert np.allclose(offsets, [(-quarter, -quarter), (-quarter, quarter),
                                     (quarter, -quarter), (quarter, quarter)])
        assert np.average(gx[d], weights=gmass[d]) == pytest.approx(x[k], abs=1e-15)
    for k in (1, 3):
        kept = gid == k + 1
        assert kept.sum() == 1 and glevel[kept][0] == level[k] and gmass[kept][0] == mass[k]


def _change(probes, x, y, vx, vy, mass, density, level, dx=0.02, floors=(0.5, 0.2, 0.0),
            coarsen=True, rings=False):
    """probes.level_change: the particles after the split (or merge), their fields
    (x, y, vx, vy, mass, density, h, level, id), the merges and the energy they took;
    with `rings`, of rings about the axis x = 0."""
    h = 1.3 * dx * 2.0**level
    values = particle_matrix(probes, x=x, y=y, vx=vx, vy=vy, mass=mass, density=density,
                             smoothing_length=h)
    laid, labels, (count, merges), lost = probes.level_change(
        values, level, dx, np.array(floors), [int(coarsen), int(rings)])
    fields = [field_of(probes, laid, name)[:count]
              for name in ("x", "y", "vx", "vy", "mass", "density", "smoothing_length")]
    return count, fields + [labels[:count, 0], labels[:count, 1]], merges, lost


def test_four_particles_below_their_band_merge_into_one_of_the_coarser_level(probes):
    # Four level-0 particles about a cell of the level-1 lattice, 0.3 m below level 0's
    # floor (0.5 m), with unequal masses, densities and velocities; a fifth far from them
    # and two more just under the floor (within one coarse spacing of it) are kept.
    dx = 0.02
    x = np.array([0.300, 0.321, 0.299, 0.322, 0.600, 0.900, 0.920])
    y = np.array([0.200, 0.201, 0.219, 0.222, 0.200, 0.480, 0.480])
    level = np.zeros(7, dtype=np.int32)
    mass = 1000.0 * dx**2 * np.array([1.0, 1.01, 0.99, 1.02, 1.0, 1.0, 1.0])
    density = np.array([1000.0, 1003.0, 998.0, 1001.0, 1000.0, 1000.0, 1000.0])
    vx = np.array([0.1, 0.2, 0.3, 0.4, 0.0, 0.0, 0.0])
    vy = np.array([1.0, -1.0, 0.5, 0.0, 0.0, 0.0, 0.0])
    left, (gx, gy, gvx, gvy, gmass, gdensity, gh, glevel, gid), merges, lost = _change(
        probes, x, y, vx, vy, mass, density, level)
    assert merges == 1 and left == 4
    assert sorted(gid.tolist()) == [1, 5, 6, 7]
    merged = gid == 1
    group = slice(0, 4)
    total = mass[group].sum()
    # Mass, momentum, volume and the centre of mass kept (to round-off).
    assert gmass.sum() == pytest.approx(mass.sum(), rel=1e-14)
    assert gmass[merged][0] == pytest.approx(total, rel=1e-14)
    assert gmass[merged][0] * gvx[merged][0] == pytest.approx((mass * vx).sum(), rel=1e-14)
    assert gmass[merged][0] * gvy[merged][0] == pytest.approx((mass * vy).sum(), rel=1e-14)
    assert gx[merged][0] == pytest.approx(np.average(x[group], weights=mass[group]), rel=1e-14)
    assert gy[merged][0] == pytest.approx(np.average(y[group], weights=mass[group]), rel=1e-14)
    volume = (mass[group] / density[group]).sum()
    assert gmass[merged][0] / gdensity[merged][0] == pytest.approx(volume, rel=1e-14)
    assert glevel[merged][0] == 1
    assert gh[merged][0] == pytest.approx(2 * np.average(1.3 * dx * np.ones(4),
                                                         weights=mass[group]), rel=1e-14)
    # What the merge took: the kinetic energy of the members' motion about their mean.
    energy = 0.5 * (mass[group] * (vx[group]**2 + vy[group]**2)).sum()
    kept = 0.5 * total * (gvx[merged][0]**2 + gvy[merged][0]**2)
    assert lost == pytest.approx(energy - kept, rel=1e-12) and lost > 0
    for k in (4, 5, 6):
        assert glevel[gid == k + 1][0] == 0 and gmass[gid == k + 1][0] == mass[k]


def test_a_split_particle_merged_again_is_the_particle_it_was(probes):
    # A level-1 particle above its band is split into four; moved down 0.3 m as a block,
    # below level 0's band, the four merge back into it.
    dx = 0.02
    x, y = np.array([0.3]), np.array([0.51])
    level = np.array([1], dtype=np.int32)
    mass = np.array([1000.0 * (2 * dx)**2])
    grown, (gx, gy, gvx, gvy, gmass, _, _, glevel, _), _, _ = _change(
        probes, x, y, np.array([0.2]), np.array([-0.7]), mass, np.array([1000.0]), level,
        coarsen=False)
    assert grown == 4
    left, (mx, my, mvx, mvy, mmass, mdensity, mh, mlevel, mid), merges, lost = _change(
        probes, gx[:4], gy[:4] - 0.3, gvx[:4], gvy[:4], gmass[:4], np.full(4, 1000.0),
        glevel[:4])
    assert (left, merges, mid[0], mlevel[0]) == (1, 1, 1, 1)
    assert mx[0] == pytest.approx(0.3, abs=1e-15) and my[0] == pytest.approx(0.21, abs=1e-15)
    assert (mvx[0], mvy[0]) == pytest.approx((0.2, -0.7), abs=1e-15)
    assert mmass[0] == pytest.approx(mass[0], rel=1e-15)
    assert mh[0] == pytest.approx(1.3 * 2 * dx, rel=1e-15)
    assert mdensity[0] == pytest.approx(1000.0, rel=1e-15) and lost == pytest.approx(0, abs=1e-18)


def test_particles_that_cannot_make_a_group_are_kept(probes):
    # Three level-0 particles below the band (a group needs four) and four spread wider
    # than one spacing of level 1: none merges.
    dx = 0.02
    x = np.array([0.30, 0.32, 0.30, 0.60, 0.65, 0.70, 0.75])
    y = np.array([0.20, 0.20, 0.22, 0.20, 0.20, 0.20, 0.20])
    level = np.zeros(7, dtype=np.int32)
    left, fields, merges, lost = _change(probes, x, y, np.zeros(7), np.zeros(7),
                                        1000.0 * dx**2 * np.ones(7), np.full(7, 1000.0), level)
    assert (left, merges, lost) == (7, 0, 0.0)


def test_the_layer_criterion_refines_where_the_oil_layer_is_thin(probes):
    # particle_spacing 0.04 m (level 2), finest 0.01 m, N = 4: a layer 0.32 m thick from
    # the centre (x = 0) to 1.2 m, 0.12 m to 2 m, 0.04 m to 2.4 m, and a head 0.2 m thick
    # to 2.6 m; bins 0.08 m wide. 0.32 m >= 4 x 0.04 keeps level 2; 0.12 m needs level 1
    # (4 x 0.02 <= 0.12 < 4 x 0.04); 0.04 m level 0; the head is refined with the layer
    # behind it (no bin coarser than one nearer the centre), and beyond the oil the
    # levels step back up one a bin.
    s = 0.04
    rows = []
    for low, high, thickness in [(0.0, 1.2, 0.32), (1.2, 2.0, 0.12), (2.0, 2.4, 0.04),
                                 (2.4, 2.6, 0.2)]:
        for x in np.arange(low + s / 2, high, s):
            rows += [(x, 3.0 - thickness + (j + 0.5) * s) for j in range(round(thickness / s))]
    x, y = np.array(rows).T
    level = np.full(len(x), 2, dtype=np.int32)
    bins = 40
    bin_map = probes.layer_map(np.column_stack([x, y]), level, spacing=0.01, base=2,
                               layer_particles=4, surface=3.0, support_ratio=2.6, centre=0.0,
                               edges=np.arange(bins + 1) * 2 * s)
    bin_level, bin_floor = bin_map[:, 0].astype(int), bin_map[:, 1]
    centres = (np.arange(bins) + 0.5) * 2 * s
    expected = np.where(centres < 1.2, 2, np.where(centres < 2.0, 1, 0))
    beyond = centres > 2.6
    expected[beyond] = np.minimum(2, np.arange(1, beyond.sum() + 1))
    assert bin_level.tolist() == expected.tolist()
    # The water of a refined bin of level k down to (N + 2.6) spacings of level k + 1.
    refined = bin_level < 2
    assert np.allclose(bin_floor[refined], 3.0 - 6.6 * 0.01 * 2.0**(bin_level[refined] + 1),
                       rtol=1e-14)
    assert np.all(bin_floor[~refined] > 1e300)


#: The floating slick at dx = 0.08 m in two levels, the finer one 0.35 m deep beyond the
#: column (water rising under the column's edge is split) and the layer criterion (N = 4,
#: finest 0.04 m: a level below particle_spacing): from 0.2 s on the slick's outer part
#: is under 4 x 0.08 m thick and its oil, with the water under it, is split to 0.04 m;
#: water left below a refined bin's band is merged (the first at 0.24 s).
MERGING_FLOATING = dict(particle_spacing="0.08", far_level_depth="0.35",
                        water_levels="2, level_depth = 1.27, layer_particles = 4, "
                                     "finest_spacing = 0.04",
                        hydrostatic_split="0.14")


def _merging_floating(end_time: float, extra: str = "", **changes: str) -> str:
    from conftest import CASES

    text = (CASES / "floating_levels.nml").read_text()
    for name, value in {**MERGING_FLOATING, **changes}.items():
        lines = [line for line in text.splitlines() if line.strip().startswith(name + " =")]
        assert len(lines) == 1, name
        text = text.replace(lines[0].split("!")[0].rstrip(), f"  {name} = {value}")
    text = text.replace("end_time = 6.595", f"end_time = {end_time}")
    return text.replace("profile_every = 5000", "profile_every = 500, progress = .false." + extra)


@pytest.mark.parametrize("change, message", [
    ("water_levels = 5", "&scene: water_levels is out of range; allowed: 1 (uniform) to 4"),
    ("level_depth = 0.15", "&scene: level_depth is out of range; allowed: level_depth >= "
                           "the oil's draft plus a support of the second level"),
    ("tank_length = 1.0", "&scene: water_levels is out of range; the tank's width"),
    ("water_depth = 0.9", "&scene: water_levels is out of range; the deepest level is"),
    ("hydrostatic_split = 0.25", "&sph: hydrostatic_split is out of range; with water_levels "
                                 "> 1 allowed: 0 < hydrostatic_split <= the smaller of "
                                 "level_depth and far_level_depth less a support of the "
                                 "finest level, 0.248000 m"),
    ("hydrostatic_split = 0.0", "&sph: hydrostatic_split is out of range; with water_levels"),
    ("water = 'static'", "&scene: water_levels is out of range; levels of resolution "
                         "(water_levels > 1) are built for water = 'moving'"),
])
def test_levels_that_do_not_fit_are_refused(executable, tmp_path, change, message):
    name = change.split(" =")[0]
    text = "\n".join(line for line in LEVELS_TANK.splitlines()
                     if not line.strip().startswith(name + " ="))
    group = "&sph" if name == "hydrostatic_split" else "&scene"
    text = text.replace(group, f"{group}\n  {change}")
    if "static" in change:
        text = text.replace("  hydrostatic_split = 0.24\n", "")
    if "tank_height" not in change and "water_depth = 0.9" in change:
        text = text.replace("tank_height = 1.4", "tank_height = 1.1")
    case = write_case(tmp_path, text, "bad.nml")
    completed = run_executable(executable, case, tmp_path)
    assert completed.returncode == 5, completed.stderr
    lines = completed.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], lines
    assert "bad.nml" in lines[0]


@pytest.mark.parametrize("change, message", [
    ("layer_particles = 2", "&scene: layer_particles is out of range; allowed: 0 (off) or 3 to "
                            "100 particles across the oil layer, got 2"),
    ("layer_particles = 4, finest_spacing = 0.04", "&scene: finest_spacing is out of range; "
                                                   "allowed: particle_spacing / 2^k with k = 0 "
                                                   "to 3 (at most particle_spacing, "
                                                   "0.200000E-1 m), got 0.400000E-1"),
    ("layer_particles = 4, finest_spacing = 0.0075", "&scene: finest_spacing is out of range; "
                                                     "allowed: particle_spacing / 2^k"),
    ("layer_particles = 4, finest_spacing = 0.00125", "&scene: finest_spacing is out of range"),
    ("finest_spacing = 0.01", "&scene: layer_particles is out of range; a finest_spacing below "
                              "particle_spacing needs layer_particles of 3 to 100"),
    ("layer_particles = 4, finest_spacing = 0.01, water = 'static'",
     "&scene: layer_particles is out of range; the layer criterion (layer_particles > 0) is "
     "built for water = 'moving' and geometry = 'planar'"),
])
def test_a_layer_criterion_that_cannot_work_is_refused(executable, tmp_path, change, message):
    levels = "water_levels = 1, " if "static" in change else "water_levels = 3, "
    text = LEVELS_TANK.replace("water_levels = 3", levels + change)
    if "static" in change:
        text = text.replace("water = 'moving'\n", "")
    case = write_case(tmp_path, text, "bad.nml")
    completed = run_executable(executable, case, tmp_path)
    assert completed.returncode == 5, completed.stderr
    lines = completed.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and "bad.nml" in lines[0], lines


def test_the_layer_criterion_needs_the_hydrostatic_split(executable, tmp_path):
    text = (LEVELS_TANK.replace("water_levels = 3", "water_levels = 1, layer_particles = 4, "
                                "finest_spacing = 0.01")
            .replace("  hydrostatic_split = 0.24\n", ""))
    completed = run_executable(executable, write_case(tmp_path, text, "bad.nml"), tmp_path)
    assert completed.returncode == 5
    assert ("&sph: hydrostatic_split is out of range; the layer criterion (layer_particles > 0) "
            "needs hydrostatic_split > 0") in completed.stderr


def test_the_summary_series_and_snapshots_tell_each_level(executable, tmp_path):
    from pyslick.result import read_snapshot

    _run(executable, tmp_path, LEVELS_TANK.replace("end_time = 2.0", "end_time = 1.0e-3")
         .replace("series_every = 100", "series_every = 5, snapshot_every = 10"), "few")
    _, points, fields = read_snapshot(tmp_path / "runs" / "few" / "snapshot_0000010.vtk")
    assert np.bincount(fields["level"].astype(int)).tolist() == [816, 192, 84]
    # Each level's cells of water within 5 % of its spacing (1.115 / 14 m high under the
    # oil's base).
    spacing = 0.02 * 2.0 ** fields["level"]
    water = fields["phase"] == 2
    assert np.allclose(fields["mass"][water], (fields["density"] * spacing**2)[water], rtol=0.05)
    summary = json.loads((tmp_path / "runs" / "few" / "summary.json").read_text())
    # The oil and 12 rows of 48 in the finest level, 8 of 24 and 7 of 12 below.
    assert summary["particles_per_level"] == [240 + 12 * 48, 8 * 24, 7 * 12]
    series = read_table(tmp_path / "runs" / "few" / "series.csv")
    assert list(series)[-3:] == ["level_0_particles", "level_1_particles", "level_2_particles"]
    for level, count in enumerate((816, 192, 84)):
        assert np.all(series[f"level_{level}_particles"] == count)


@pytest.mark.slow
def test_the_layer_criterion_splits_the_thin_oil_and_keeps_each_phase_mass(executable,
                                                                           tmp_path):
    start = _run(executable, tmp_path, _merging_floating(1.0e-3), "start")
    run = _run(executable, tmp_path, _merging_floating(2.0, ", snapshot_every = 2000"),
               "layer")
    summary = run.summary
    assert summary["status"] == "completed"
    assert start.summary["particles_per_level"][0] == 0
    assert summary["particles_per_level"][0] > 100
    assert summary["level_splits"] > 25 and summary["level_merges"] > 5
    # (10.1 J on the scene's lattice, 9.x on the square one it replaced: some 2 % of the
    # slick's kinetic energy scale, rho_o h0^2 g'/2 per m.)
    assert 0 < summary["merge_kinetic_energy_lost_j"] < 12.0
    # Each split makes 2^dims particles of one, each merge the reverse.
    series = np.genfromtxt(tmp_path / "runs" / "layer" / "series.csv", delimiter=",",
                           names=True)
    moving = sum(series[f"level_{k}_particles"] for k in range(3))
    assert moving[-1] - moving[0] == 3 * (summary["level_splits"] - summary["level_merges"])
    # The time step is the finest level's from the start: half the one without it.
    plain = _run(executable, tmp_path, _merging_floating(
        1.0e-3, water_levels=MERGING_FLOATING["water_levels"].split(", layer")[0]), "plain")
    assert start.summary["time_step_s"] == pytest.approx(0.5 * plain.summary["time_step_s"],
                                                         rel=1e-12)
    from pyslick.result import read_snapshot
    snapshots = sorted((tmp_path / "runs" / "layer").glob("snapshot_*.vtk"))
    _, _, fields = read_snapshot(snapshots[-1])
    oil = fields["phase"] == 1
    assert (fields["level"][oil] == 0).sum() > 20          # the oil itself is split
    for phase in np.unique(start.particles["phase"]):
        assert run.particles["mass"][run.particles["phase"] == phase].sum() == pytest.approx(
            start.particles["mass"][start.particles["phase"] == phase].sum(), rel=1e-12)


@pytest.mark.slow
def test_the_circular_slick_in_levels_splits_its_rings_merges_and_keeps_each_phase_mass(
        tmp_path):
    # The shipped circular slick at dx = 0.08 m in two levels (its tank 6.08 m, a whole
    # number of the coarse spacing) to 4 s (4.9 t_f): rings drawn to the axis are split
    # and water sinking out of the top band is merged, each counted once.
    case = pyslick.Case.load(ROOT / "cases" / "circular.nml")
    common = dict(particle_spacing=0.08, tank_length=6.58, water_levels=2, quiet=True,
                  output_root=str(tmp_path))
    start = pyslick.run(case, end_time=1.0e-3, run_name="start", **common)
    run = pyslick.run(case, end_time=4.0, run_name="levels", **common)
    summary = run.summary
    assert summary["status"] == "completed"
    assert summary["ring_splits"] > 10 and summary["level_merges"] > 0
    # A ring split makes two particles of one, a level's split 2^dims, a merge one of 2^dims.
    grown = (sum(summary["particles_per_level"]) - sum(start.summary["particles_per_level"]))
    assert grown == summary["ring_splits"] + 3 * (summary["level_splits"]
                                                  - summary["level_merges"])
    # The oil and the water (the axis's images are copies of them).
    for phase in (1, 2):
        assert run.particles["mass"][run.particles["phase"] == phase].sum() == pytest.approx(
            start.particles["mass"][start.particles["phase"] == phase].sum(), rel=1e-12)


@pytest.mark.slow
def test_a_run_in_levels_resumes_to_the_bit_across_its_splits_and_merges(executable,
                                                                         tmp_path):
    # The floating slick of MERGING_FLOATING stopped at 0.6 s and resumed with end_time
    # raised to 1.2 s gives the series and particles of a run that went straight to 1.2 s.
    extra = ", checkpoint_every = 1000"
    straight = _merging_floating(1.2, extra).replace("&output", "&output run_name = 'straight'")
    assert run_executable(executable, write_case(tmp_path, straight, "straight.nml"),
                          tmp_path).returncode == 0
    first = write_case(tmp_path, _merging_floating(0.6, extra), "levels.nml")
    assert run_executable(executable, first, tmp_path).returncode == 0
    before = json.loads((tmp_path / "runs" / "levels" / "summary.json").read_text())
    again = write_case(tmp_path, _merging_floating(1.2, extra), "levels.nml")
    resumed = subprocess.run([str(executable), "--resume", str(again)], cwd=tmp_path,
                             capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    for name in ("series.csv", "particles.csv"):
        assert (tmp_path / "runs" / "levels" / name).read_bytes() == \
            (tmp_path / "runs" / "straight" / name).read_bytes(), name
    after = json.loads((tmp_path / "runs" / "levels" / "summary.json").read_text())
    whole = json.loads((tmp_path / "runs" / "straight" / "summary.json").read_text())
    for key in ("level_splits", "level_merges", "merge_kinetic_energy_lost_j"):
        assert after[key] == whole[key], key
    # It went on splitting and merging after the resume.
    assert after["level_splits"] > before["level_splits"]
    assert after["level_merges"] > before["level_merges"]
