"""The circular slick's validation (pyslick.studies.circular): the axisymmetric similarity solution
it compares with, its analysis of a run, and its section of docs/validation.md."""

import dataclasses
import math

import numpy as np
import pytest

from conftest import write_case
import pyslick
from pyslick import analysis, fay, studies
from pyslick.studies import circular, study


@pytest.mark.parametrize("froude", [0.6, 1.0, 1.3])
def test_the_similarity_solution_solves_the_shallow_water_equations(froude):
    # l = k1 (g' V t^2)^(1/4), u = r/(2t), h = h_N (1 - Fr^2/2 + (Fr^2/2)(r/l)^2) and the
    # front at u_N = dl/dt = Fr sqrt(g' h_N): mass h_t + (1/r)(r u h)_r = 0 and momentum
    # u_t + u u_r + g' h_r = 0 by finite differences, and the volume under h is V.
    reduced, volume = 1.4715, math.pi / 4
    k1 = circular.axisymmetric_k1(froude)

    def state(t, r):
        l = k1 * (reduced * volume * t**2) ** 0.25
        head = (l / (2 * t)) ** 2 / (froude**2 * reduced)
        return r / (2 * t), head * circular.axisymmetric_shape(froude, r / l), l

    t, dt, dr = 3.0, 1e-5, 1e-5
    r = np.linspace(0.1, 0.9, 9) * state(t, 0.0)[2]
    u, h, l = state(t, r)
    h_t = (state(t + dt, r)[1] - state(t - dt, r)[1]) / (2 * dt)
    flux = lambda rr: rr * state(t, rr)[0] * state(t, rr)[1]  # noqa: E731
    mass = h_t + (flux(r + dr) - flux(r - dr)) / (2 * dr) / r
    momentum = -r / (2 * t**2) + u / (2 * t) + reduced * (state(t, r + dr)[1] - state(t, r - dr)[1]) / (2 * dr)
    assert np.max(np.abs(mass)) < 1e-6 * np.max(np.abs(h_t))
    assert np.max(np.abs(momentum)) < 1e-6 * np.max(r / (2 * t**2))
    rr = np.linspace(0.0, l, 20001)
    under = np.trapezoid(2 * np.pi * rr * state(t, rr)[1], rr)
    assert under == pytest.approx(volume, rel=1e-6)


def test_fay_and_the_similarity_coefficients():
    assert circular.axisymmetric_k1(1.0) == pytest.approx(fay.coefficient("gravity_inertial"), abs=5e-3)
    assert circular.axisymmetric_k1(math.sqrt(2)) == pytest.approx(1.50, abs=5e-3)


def test_sections_of_the_document_are_kept_apart(tmp_path):
    path = tmp_path / "validation.md"
    path.write_text("# The floating slick against physics\n\nold text\n")
    studies.write_section("circular", ["# The circular slick", "", "rings"], path)
    sections = studies.read_sections(path)
    assert sections["floating"] == "# The floating slick against physics\n\nold text\n"
    assert sections["circular"] == "# The circular slick\n\nrings\n"
    studies.write_section("floating", ["# new floating"], path)
    sections = studies.read_sections(path)
    assert sections == {"floating": "# new floating\n", "circular": "# The circular slick\n\nrings\n"}
    assert path.read_text().index("new floating") < path.read_text().index("rings")
    with pytest.raises(ValueError, match="study must be one of floating, circular"):
        studies.write_section("square", [], path)


SMALL = """
&scene geometry = 'axisymmetric', tank_length = 4.5, column_centre = 0.5, spread_centre = 0.5,
  water = 'moving', water_depth = 1.5, particle_spacing = 0.1, symmetry = .true. /
&sph pressure_gradient = 'symmetric', renormalise_every = 0, density_diffusion = 0.1,
  av_alpha = 0.05, eos_b = 2.0e4, variable_smoothing = .false. /
&time time_step = 0.0, cfl_number = 0.1, end_time = 2.5 /
&output snapshot_every = 200, profile_every = 200 /
"""


@pytest.mark.slow
def test_the_analysis_of_a_small_circular_run(tmp_path):
    case = write_case(tmp_path, SMALL, "circular.nml")
    result = pyslick.run(pyslick.Case.load(case).replace(output_root=str(tmp_path / "runs")),
                         quiet=True, threads=1)
    assert circular.reached(result) == pytest.approx(2.5 / 0.8244, rel=1e-3)
    # The oil's rings hold the lattice's volume (the cylinder's, rounded up by part of a
    # row and column), less its small compression.
    volume, rest, cylinder = circular.oil_volume(result)
    assert cylinder == pytest.approx(math.pi / 4)
    assert rest == pytest.approx(cylinder, rel=0.03)
    assert volume == pytest.approx(rest, rel=0.01)
    assert analysis.spill_of(result).oil == rest
    rows = circular.axis_rows(result)
    assert len(rows) == len(list(result.directory.glob("snapshot_*.vtk"))) > 2
    assert all(math.isfinite(row.speed_axis) and math.isfinite(row.speed_bulk) for row in rows)
    assert all(0 <= row.density_bulk < 0.05 for row in rows)
    f = circular.fit(result, (1.0, 3.0))
    assert 0.2 < f.exponent_extent < 1.2 and 0.3 < f.k1_extent < 2.0
    assert circular.value_at(result, 5.0) is None
    # A run's end time is rounded to 0.1 ms: one that ends within 0.05 ms short of a time
    # has reached it (the dx = 0.01 m run to 5 t_f ends 20 us short of it).
    end = circular.reached(result)
    t_f = analysis.spill_of(result).t_f
    assert circular.reaches(result, end + 0.4e-4 / t_f)
    assert not circular.reaches(result, end + 0.6e-4 / t_f)
    assert circular.value_at(result, end + 0.4e-4 / t_f) == result.extent[-1]
    lines = circular.section({"circular-dx0.02": result}, tmp_path)
    text = "\n".join(lines)
    for heading in ("# The circular slick against physics", "## Convergence", "## The axis",
                    "## The thickness profile", "## Conservation and cost"):
        assert heading in text
    assert (tmp_path / "circular_spread.png").is_file()
    # The layer in particles: V / (pi (extent/2)^2) / dx, where the run got to.
    extent = circular.value_at(result, 2.0)
    mean = rest / (math.pi * extent**2 / 4)
    assert circular.mean_thickness(result, 2.0) == pytest.approx(mean, rel=1e-12)
    assert f"| circular-dx0.02 | {mean / 0.1:.1f} ({1000 * mean:.0f} mm) | " in text
    assert circular.mean_thickness(result, 5.0) is None
    # The shallow-water model of the release, and of the run's own layer at 2 t_f.
    t_f = analysis.spill_of(result).t_f
    model = analysis.shallow_water_of(result, 1.0)
    assert f"| shallow water, Fr = 1 (Fay's k1) | {2 * model.at(t_f):.3f} | " \
        f"{2 * model.at(2 * t_f):.3f} | {2 * model.at(5 * t_f):.3f} |" in text
    assert f"| circular-dx0.02 | {circular.value_at(result, 1.0, 'diameter'):.3f} | " \
        f"{circular.value_at(result, 2.0, 'diameter'):.3f} | - | - | - | - | - |" in text
    taken = circular.shallow_water_from(result, 1.0, factor=2.0, end=3.0)
    profile_times = np.unique(result.profile()["time"])
    assert taken.start_time in profile_times
    assert abs(taken.start_time - 2 * t_f) <= np.min(np.abs(profile_times - 2 * t_f)) + 1e-12
    assert taken.amount == pytest.approx(rest, rel=0.1)
    assert taken.time[-1] == pytest.approx(3 * t_f)
    assert circular.shallow_water_from(result, 1.0, factor=4.0, end=1.0) is None
    # The profiles against the model's layer at the same times (here 2 and 3 t_f).
    stored = np.unique(result.profile()["time"])
    near_two = float(stored[np.argmin(np.abs(stored - 2 * t_f))])
    layer = analysis.shallow_water_of(result, 1.0, profile_times=(near_two,))
    nodes, _ = layer.profiles[near_two]
    front = float(np.interp(near_two, result.time, result.extent)) / 2
    assert f"| {near_two / t_f:.2f} | {front:.3f}, {nodes[-1]:.3f} |" in text
    assert (tmp_path / "circular_profile_model.png").is_file()
    assert "| circular-dx0.02 | 0.1 | completed | 3.03 |" in text
    # A finer run that stopped before the fit window is reported as far as it went.
    keep = result.time <= 1.5 * 0.8244
    short = dataclasses.replace(result, time=result.time[keep], diameter=result.diameter[keep],
                                extent=result.extent[keep], status="unstable")
    text = "\n".join(circular.section({"circular-dx0.02": result, "circular-dx0.01": short},
                                      tmp_path))
    assert "| circular-dx0.01 | stopped at 1.50 t_f | - |" in text
    assert "## The lattice" in text and "## The tank" not in text
    # The tank's study when both its runs are there (here the same run twice).
    tank = "\n".join(circular.section({"circular-dx0.02": result, "circular-dx0.04": result,
                                       "circular-tank12-dx0.04": result}, tmp_path))
    assert "## The tank" in tank
    assert sum(line.startswith(("| circular-tank12-dx0.04 | completed | 3.03 |",
                                "| circular-dx0.04 | completed | 3.03 |"))
               for line in tank.split("## The tank")[1].splitlines()) == 2
    # The stiffness study when both its runs are there (here the same run twice).
    stiff = "\n".join(circular.section({"circular-dx0.02": result,
                                        "circular-b8e4-dx0.02": result}, tmp_path))
    assert "## The equation of state's stiffness" in stiff
    assert "## The equation of state's stiffness" not in text
    assert "| circular-b8e4-dx0.02 | 20000 | 11.8 | 3.03 |" in stiff
    assert "At 1 t_f: no observed order (circular-dx0.04 not run)." in text
    # Three resolutions whose extents approach a limit at first order, and three the same.
    scaled = {name: dataclasses.replace(result, extent=result.extent * factor)
              for name, factor in zip(circular.RESOLUTION, (0.8, 0.9, 0.95))}
    converging = "\n".join(circular._convergence(scaled))
    limit = circular.value_at(result, 1.0)
    assert f"At 1 t_f: observed order 1.00, extrapolated value {limit:.3f} m (Celik et al. " \
        "2008; fine GCI 6.6 %), the finest run -5.0 % off it.\n" in converging
    assert "asymptotic range" not in converging
    slow = {name: dataclasses.replace(result, extent=result.extent * factor)
            for name, factor in zip(circular.RESOLUTION, (0.8, 0.9, 0.9 + 0.1 / math.sqrt(2)))}
    assert "At 1 t_f: observed order 0.50" in "\n".join(circular._convergence(slow))
    assert "not yet in the asymptotic range" in "\n".join(circular._convergence(slow))
    same = "\n".join(circular._convergence({name: result for name in circular.RESOLUTION}))
    assert "At 1 t_f the three extents are the same." in same
    assert "At 5 t_f: no observed order (circular-dx0.02 did not reach it; circular-dx0.01 did " \
        "not reach it; circular-dx0.04 not run)." in text


def test_the_axis_flow_read_off_a_known_state(tmp_path, monkeypatch):
    # Water on a lattice of 0.05 m under a level of 1.5 m, hydrostatic, the two columns on
    # the axis moving down at 0.1 m/s with 250 Pa more than their depth's, the rest up at
    # 0.02 m/s: the axis's row reads those back (each 0.1 m band holds two rows, so the
    # bulk's median is their mean and the axis's excesses 250 -+ 245 Pa have median 250).
    case = write_case(tmp_path, SMALL, "circular.nml")
    result = pyslick.run(pyslick.Case.load(case).replace(output_root=str(tmp_path / "runs"),
                                                         end_time=0.01),
                         quiet=True, threads=1)
    (result.directory / "snapshot_0000001.vtk").touch()    # read as the state below
    r, y = np.meshgrid(np.arange(0.025, 1.0, 0.05), np.arange(0.025, 1.5, 0.05))
    r, y = r.ravel(), y.ravel()
    on_axis = r < circular.AXIS_BAND[1]
    velocity = np.zeros((r.size, 3))
    velocity[:, 1] = np.where(on_axis, -0.1, 0.02)
    fields = {"velocity": velocity, "density": np.full(r.size, 1000.0),
              "pressure": 1000 * 9.81 * (1.5 - y) + np.where(on_axis, 250.0, 0.0),
              "phase": np.full(r.size, 2.0), "mass": 1000 * 0.05**2 * 2 * np.pi * r}
    points = np.column_stack([r + 0.5, y, np.zeros(r.size)])
    monkeypatch.setattr(circular, "_snapshot", lambda path: (0.1, points, fields))
    [row] = circular.axis_rows(result)
    assert row.vz_water_axis == pytest.approx(-0.1)
    assert row.vz_water_bulk == pytest.approx(0.02)
    assert row.pressure_water_axis == pytest.approx(250.0)
    assert row.density_axis == 0 and row.oil_depth_axis == 0


def test_the_lattice_measure_on_a_known_lattice(tmp_path):
    # Water on a square lattice of spacing dx with 20 more particles a tenth of dx from
    # 20 of its points (40 of 120 paired), oil on a lattice of dx/2: the water's median
    # nearest-neighbour distance over dx is 1 and its 10 % quantile the pairs' 0.1; the
    # oil's are 0.5.
    case = write_case(tmp_path, SMALL.replace("end_time = 2.5", "end_time = 0.05"), "circular.nml")
    result = pyslick.run(pyslick.Case.load(case).replace(output_root=str(tmp_path / "runs")),
                         quiet=True, threads=1)
    dx = result.summary["case_values"]["particle_spacing"]
    for old in result.directory.glob("snapshot_*.vtk"):
        old.unlink()
    water = [(i * dx, j * dx) for i in range(10) for j in range(10)]
    water += [(water[k][0] + 0.1 * dx, water[k][1]) for k in range(0, 100, 5)]
    water = np.array(water)
    water[:, 0] += 2.0
    oil = np.array([(i * dx / 2, 5.0 + j * dx / 2) for i in range(6) for j in range(6)])
    points = np.vstack([oil, water])
    phase = np.array([1] * len(oil) + [2] * len(water))
    n = len(points)
    lines = ["# vtk DataFile Version 3.0", "pyslick moving particles at t =   4.1220000E-01 s",
             "ASCII", "DATASET POLYDATA", f"POINTS {n} double"]
    lines += [f"{x:.16E} {y:.16E} 0.0" for x, y in points]
    lines += [f"POINT_DATA {n}", "VECTORS velocity double"] + ["0.0 0.0 0.0"] * n
    lines += ["SCALARS phase int 1", "LOOKUP_TABLE default"] + [str(k) for k in phase]
    (result.directory / "snapshot_0000100.vtk").write_text("\n".join(lines) + "\n")
    [row] = circular.lattice_rows(result)
    assert row.time == pytest.approx(0.5, rel=1e-3)
    assert row.water_median == pytest.approx(1.0) and row.oil_median == pytest.approx(0.5)
    assert row.oil_low == pytest.approx(0.5) and row.water_low == pytest.approx(0.1)


def test_studies_reuse_the_runs_that_ended(tmp_path, monkeypatch):
    # A run that ended (completed, or stopped by the solver's checks) is read back, not
    # run again; a long run is left out unless asked for.
    case = write_case(tmp_path, SMALL.replace("end_time = 2.5", "end_time = 0.5"), "circular.nml")
    monkeypatch.setattr(circular, "CASE", case)
    monkeypatch.setattr(circular, "RUNS", [study.Run("small", {}, end_factor=0.5),
                                           study.Run("long", {}, end_factor=0.6, long=True)])
    first = circular.run_studies(tmp_path / "runs", threads=1)
    assert list(first) == ["small"] and first["small"].status == "completed"
    assert circular.reached(first["small"]) == pytest.approx(0.5, rel=1e-3)
    again = circular.run_studies(tmp_path / "runs", threads=1)
    assert again["small"].wall_time == first["small"].wall_time


def test_kernel_sums_against_the_lattice_sum():
    # On a square lattice of spacing dx beside the axis (radii (i + 1/2) dx), every area
    # dx^2: each sum is the lattice's own, sum over its points of dx^2 W (the images
    # continue the lattice across the axis, so the first column's is the same); a
    # first-column particle given twice the area adds dx^2 to its own sum twice, itself
    # and its image dx away: dx^2 (W(0) + W(dx)).
    from sph_reference import wendland_c2

    dx, h = 0.02, 0.026
    gx, gy = np.meshgrid((np.arange(12) + 0.5) * dx, np.arange(20) * dx)
    radius, height = gx.ravel(), gy.ravel()
    area = np.full(radius.size, dx**2)
    chosen = np.flatnonzero((radius < 5 * dx) & (height > 5 * dx) & (height < 14 * dx))
    offsets = np.arange(-4, 5) * dx
    w, _ = wendland_c2(np.hypot(*np.meshgrid(offsets, offsets)).ravel(), h)
    lattice = dx**2 * np.sum(w)
    assert lattice == pytest.approx(1.0, abs=0.02)
    sums = circular.kernel_sums(radius, height, area, h, "wendland_c2", chosen)
    assert np.allclose(sums, lattice, rtol=1e-12)
    first = chosen[radius[chosen] < dx][0]
    area[first] *= 2
    again = circular.kernel_sums(radius, height, area, h, "wendland_c2", np.array([first]))
    own, _ = wendland_c2(np.array([0.0, dx]), h)
    assert again[0] == pytest.approx(lattice + dx**2 * np.sum(own), rel=1e-12)


def test_the_profile_of_a_circular_slick_is_drawn_against_the_radius(tmp_path):
    case = write_case(tmp_path, SMALL.replace("end_time = 2.5", "end_time = 0.05")
                      .replace("profile_every = 200", "profile_every = 5"), "circular.nml")
    result = pyslick.run(case, quiet=True, threads=1)
    axes = result.plot_profile()
    assert axes.get_xlabel() == "radius $r$ from the axis (m)"
    profile = result.profile()
    curve = [line for line in axes.lines if line.get_label().startswith("t =")][0]
    rows = profile["time"] == profile["time"][0]
    np.testing.assert_array_equal(curve.get_xdata(), profile["x"][rows] - 0.5)
    # The first bin holding oil is the axis's: its centre within half a bin of r = 0.
    assert abs(curve.get_xdata().min()) <= 0.1 + 1e-12
