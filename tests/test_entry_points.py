"""The executable and pyslick.run give the same numbers; run directories are complete."""

import json
import re
import subprocess
import sys
import time

import numpy as np
import pytest

import pyslick
from conftest import run_executable, write_case
from pyslick.result import read_table


def test_executable_and_python_agree(executable, small_case, tmp_path, monkeypatch):
    completed = run_executable(executable, small_case, tmp_path)
    assert completed.returncode == 0, completed.stderr
    stored = pyslick.load_result(tmp_path / "runs" / "small")

    monkeypatch.chdir(tmp_path)
    result = pyslick.run(small_case, run_name="small_python", quiet=True)
    assert result.directory.name == "small_python"
    # Same code, same inputs: the in-memory arrays equal the executable's file to the
    # 17 digits it writes.
    np.testing.assert_array_equal(result.time, stored.time)
    np.testing.assert_allclose(result.diameter, stored.diameter, rtol=1e-15, atol=0)
    assert sorted(result.particles) == sorted(stored.particles) == sorted(
        ["x", "y", "vx", "vy", "density", "pressure", "smoothing_length", "mass", "fixed",
         "phase"])
    for name in result.particles:
        np.testing.assert_allclose(result.particles[name], stored.particles[name],
                                   rtol=1e-15, atol=1e-300)
    assert result.steps == stored.steps == 200
    assert result.diameter_final > result.diameter[0]


def test_run_directory_contents(executable, small_case, tmp_path):
    completed = run_executable(executable, small_case, tmp_path)
    assert completed.returncode == 0, completed.stderr
    directory = tmp_path / "runs" / "small"
    names = sorted(p.name for p in directory.iterdir())
    assert names == ["case.nml", "particles.csv", "profile.csv", "series.csv", "summary.json"]
    summary = json.loads((directory / "summary.json").read_text())
    assert summary["status"] == "completed"
    assert summary["oil_particles"] == 100 and summary["steps"] == 200
    assert summary["end_time_s"] == pytest.approx(0.1, rel=1e-12)
    series = read_table(directory / "series.csv")
    assert list(series) == ["time_s", "diameter_m", "left_front_m", "right_front_m", "extent_m",
                            "extent_interpolated_m"] and len(series["time_s"]) == 201
    np.testing.assert_allclose(np.diff(series["time_s"]), 5e-4, rtol=1e-9)
    assert summary["diameter_m"] == series["diameter_m"][-1]
    # D is twice the larger distance of the fronts from the centre (x = 10 m).
    assert np.allclose(series["diameter_m"], 2 * np.maximum(10 - series["left_front_m"],
                                                            series["right_front_m"] - 10))
    # The thickness profile of the final state, from particles.csv: the oil areas m/rho
    # summed in bins of 2 dx from x = 0, over the bin's width; and the extent from it.
    particles = read_table(directory / "particles.csv")
    profile = read_table(directory / "profile.csv")
    assert np.all(profile["time_s"] == series["time_s"][-1])
    width = 0.2
    bins = np.minimum((particles["x_m"] // width).astype(int), 99)
    thickness = np.bincount(bins, weights=particles["mass_kg_m"] / particles["density_kg_m3"],
                            minlength=100) / width
    nonzero = np.flatnonzero(thickness)
    np.testing.assert_allclose(profile["thickness_m"], thickness[nonzero[0]:nonzero[-1] + 1],
                               rtol=1e-12)
    np.testing.assert_allclose(profile["x_m"],
                               (np.arange(nonzero[0], nonzero[-1] + 1) + 0.5) * width)
    over = np.flatnonzero(thickness > 0.02)          # the threshold: column_height / 50
    assert series["extent_m"][-1] == pytest.approx(
        2 * max(10 - over[0] * width, (over[-1] + 1) * width - 10), rel=1e-12)
    # And where the profile, linear between the bins' centres, crosses the threshold.
    centres = (np.arange(100) + 0.5) * width
    edge = np.concatenate(([0.0], thickness, [0.0]))
    k, m = over[0] + 1, over[-1] + 1                 # in `edge`, padded by an empty bin
    left = centres[over[0]] - width * (edge[k] - 0.02) / (edge[k] - edge[k - 1])
    right = centres[over[-1]] + width * (edge[m] - 0.02) / (edge[m] - edge[m + 1])
    interpolated = series["extent_interpolated_m"][-1]
    assert interpolated == pytest.approx(2 * max(10 - left, right - 10), rel=1e-12)
    assert abs(interpolated - series["extent_m"][-1]) <= 2 * width
    result = pyslick.load_result(directory)
    assert result.extent_interpolated[-1] == interpolated
    # The effective case reads back as the same case.
    check = subprocess.run([str(executable), str(directory / "case.nml")], cwd=tmp_path / "runs",
                           capture_output=True, text=True)
    assert check.returncode == 0, check.stderr
    again = read_table(tmp_path / "runs" / "runs" / "small" / "series.csv")
    assert list(again) == list(series)
    for name in series:
        np.testing.assert_array_equal(again[name], series[name])


def test_python_overrides_get_their_own_directory(small_case, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    low = pyslick.run(small_case, cr=0.5, quiet=True)
    high = pyslick.run(small_case, cr=0.9, quiet=True)
    assert low.directory.name == "small-cr0.5" and high.directory.name == "small-cr0.9"
    assert low.summary["restitution"] == 0.5 and high.summary["restitution"] == 0.9
    assert low.diameter_final != high.diameter_final


def test_thickness_profile_of_the_column_at_rest(executable, small_case, tmp_path):
    # At t = 0 the 10 x 10 column of dx = 0.1 is 1 m thick over bins of 0.2 m; its edge
    # bins hold one column of particles (x = 9.55 and 10.45), so half of that; the area
    # under the profile is the column's, 1 m2 per m.
    short = write_case(tmp_path, small_case.read_text().replace("end_time = 0.1",
                                                               "end_time = 5.0e-4"), "short.nml")
    assert run_executable(executable, short, tmp_path).returncode == 0
    profile = read_table(tmp_path / "runs" / "short" / "profile.csv")
    series = read_table(tmp_path / "runs" / "short" / "series.csv")
    np.testing.assert_allclose(profile["x_m"], [9.5, 9.7, 9.9, 10.1, 10.3, 10.5], rtol=1e-12)
    np.testing.assert_allclose(profile["thickness_m"], [0.5, 1, 1, 1, 1, 0.5], rtol=2e-3)
    assert np.sum(profile["thickness_m"]) * 0.2 == pytest.approx(1.0, rel=2e-3)
    assert series["extent_m"][0] == pytest.approx(1.2, rel=1e-12)     # from 9.4 to 10.6 m


def test_progress_and_summary_printed(executable, small_case, tmp_path):
    text = small_case.read_text().replace("progress = .false.", "progress = .true.")
    small_case.write_text(text)
    completed = run_executable(executable, small_case, tmp_path)
    assert completed.returncode == 0
    assert completed.stdout.count("% ") == 10
    assert "diameter (Fay)" in completed.stdout and "particle-steps/s" in completed.stdout


def test_snapshots_for_paraview(executable, small_case, tmp_path):
    small_case.write_text(small_case.read_text().replace("&output", "&output\n  snapshot_every = 100"))
    assert run_executable(executable, small_case, tmp_path).returncode == 0
    snapshots = sorted((tmp_path / "runs" / "small").glob("snapshot_*.vtk"))
    assert [s.name for s in snapshots] == ["snapshot_0000100.vtk", "snapshot_0000200.vtk"]
    lines = snapshots[0].read_text().splitlines()
    assert lines[0] == "# vtk DataFile Version 3.0" and "POINTS 100 double" in lines


def test_divergence_is_reported_and_keeps_what_it_computed(executable, tmp_path):
    from conftest import write_case
    case = write_case(tmp_path, """
&scene particle_spacing = 0.1 /
&sph av_alpha = 0.0, renormalise_every = 0 /
&time time_step = 0.02, end_time = 2.0 /
""", "diverge.nml")
    completed = run_executable(executable, case, tmp_path)
    assert completed.returncode == 7, completed.stdout + completed.stderr
    # The health checks stop it with the step, the time, the check and a remedy.
    assert re.search(r"unstable at step \d+ \(t = +[0-9.E+-]+ s\)", completed.stderr), \
        completed.stderr
    assert "reduce time_step" in completed.stderr
    assert "exceeds the stability limit" in completed.stdout
    leftovers = sorted(p.name for p in (tmp_path / "runs" / "diverge").iterdir())
    assert [name for name in leftovers if not name.startswith("snapshot_")] == [
        "case.nml", "particles.csv", "profile.csv", "series.csv", "summary.json"]
    assert json.loads((tmp_path / "runs" / "diverge" / "summary.json").read_text())[
        "status"] == "unstable"
    with pytest.raises(pyslick.SimulationError):
        pyslick.run(case, quiet=True, output_root=str(tmp_path / "py"))


@pytest.mark.slow
def test_plot_command_draws_from_stored_results(executable, small_case, tmp_path):
    assert run_executable(executable, small_case, tmp_path).returncode == 0
    figure = tmp_path / "figure.png"
    completed = subprocess.run([sys.executable, "-m", "pyslick", "plot",
                                str(tmp_path / "runs" / "small"), "-o", str(figure)],
                               capture_output=True, text=True)
    assert completed.returncode == 0, completed.stderr
    assert figure.stat().st_size > 10_000


@pytest.mark.slow
def test_the_thickness_profile_is_drawn_from_profile_csv(executable, small_case, tmp_path):
    text = small_case.read_text().replace("&output", "&output\n  profile_every = 50")
    case = write_case(tmp_path, text, "small.nml")
    assert run_executable(executable, case, tmp_path).returncode == 0
    directory = tmp_path / "runs" / "small"
    completed = subprocess.run([sys.executable, "-m", "pyslick", "plot", "--profile",
                                str(directory)], capture_output=True, text=True)
    assert completed.returncode == 0, completed.stderr
    assert (directory / "profile.png").stat().st_size > 10_000
    # One curve per time profile.csv holds, each the file's thickness in its bins.
    result = pyslick.load_result(directory)
    profile = result.profile()
    times = np.unique(profile["time"])
    assert len(times) >= 3
    curves = [line for line in result.plot_profile().lines if line.get_label().startswith("t =")]
    assert len(curves) == len(times)
    for curve, time in zip(curves, times):
        rows = profile["time"] == time
        np.testing.assert_array_equal(curve.get_xdata(), profile["x"][rows])
        np.testing.assert_array_equal(curve.get_ydata(), profile["thickness"][rows])


def test_column_against_a_side_wall(executable, tmp_path):
    from conftest import CASES
    text = (CASES / "wall_column.nml").read_text().replace(
        "particle_spacing = 0.02", "particle_spacing = 0.05").replace(
        "time_step = 1.41e-4", "time_step = 3.0e-4\n  end_time = 0.3")
    case = tmp_path / "wall.nml"
    case.write_text(text)
    completed = run_executable(executable, case, tmp_path)
    assert completed.returncode == 0, completed.stderr
    result = pyslick.load_result(tmp_path / "runs" / "wall")
    assert result.oil_particles == 10 * 20
    # Nothing crosses the wall at x = 0; the front runs to the right.
    assert result.particles["x"].min() >= 0.025 * (1 - 1e-12)
    assert result.right_front[-1] > result.right_front[0] + 0.1
    assert result.left_front[-1] == pytest.approx(0.025, abs=0.02)


def test_static_water_particles(executable, small_case, tmp_path):
    small_case.write_text(small_case.read_text().replace(
        "particle_spacing = 0.1", "particle_spacing = 0.1\n  water = 'static'"))
    completed = run_executable(executable, small_case, tmp_path)
    assert completed.returncode == 0, completed.stderr
    result = pyslick.load_result(tmp_path / "runs" / "small")
    # 20 m / 0.1 columns by 0.5 m / 0.1 rows below the plane, none of them moving.
    assert result.summary["water_particles"] == 200 * 5
    fixed = slice(result.oil_particles, None)
    assert np.all(result.particles["vx"][fixed] == 0) and np.all(result.particles["vy"][fixed] == 0)
    assert np.all(result.particles["y"][fixed] < 0.5)
    assert np.all(result.particles["y"][: result.oil_particles] >= 0.5)


@pytest.mark.parametrize("setting", ["gravity_model = 'reduced'", "kernel = 'wendland_c2'",
                                     "integrator = 'symplectic_euler'", "integrator = 'leapfrog'",
                                     "pressure_gradient = 'symmetric'",
                                     "initial_pressure = 'zero'"])
def test_every_option_runs(small_case, tmp_path, monkeypatch, setting):
    monkeypatch.chdir(tmp_path)
    name, value = (part.strip().strip("'") for part in setting.split("="))
    base = pyslick.run(small_case, quiet=True)
    other = pyslick.run(small_case, quiet=True, **{name: value})
    assert other.summary["status"] == "completed"
    assert np.all(np.isfinite(other.diameter))
    assert other.diameter_final != base.diameter_final


def test_reduced_gravity_spreads_slower(small_case, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    full = pyslick.run(small_case, quiet=True)
    reduced = pyslick.run(small_case, quiet=True, gravity_model="reduced")
    assert reduced.diameter_final < full.diameter_final


def test_python_threads_run_while_the_solver_does(small_case, tmp_path, monkeypatch):
    # pyslick.run lets go of the GIL in the solver (f2py threadsafe): another Python
    # thread keeps running meanwhile.
    import threading
    import time

    monkeypatch.chdir(tmp_path)
    results = []
    worker = threading.Thread(target=lambda: results.append(pyslick.run(
        small_case, quiet=True, particle_spacing=0.04, time_step=2.5e-4, end_time=0.5)))
    ticks = 0
    start = time.perf_counter()
    worker.start()
    while worker.is_alive():
        ticks += 1
        time.sleep(0.001)
    elapsed = time.perf_counter() - start
    assert results and results[0].status == "completed"
    assert elapsed > 0.2, "the run was too short to tell"
    # With the GIL held by the solver the loop would stand still until the run ended.
    assert ticks > 0.3 * elapsed / 0.001


def test_a_front_reaching_a_side_wall_is_reported(executable, tmp_path):
    # A 1 m column in a 3 m tank: the fronts reach the side walls within 0.4 s.
    case = write_case(tmp_path, "&scene tank_length = 3.0, column_centre = 1.5, "
                      "particle_spacing = 0.1 /\n&time time_step = 5e-4, end_time = 0.6 /\n"
                      "&output progress = .true. /\n", "narrow.nml")
    completed = run_executable(executable, case, tmp_path)
    assert completed.returncode == 0, completed.stderr
    summary = json.loads((tmp_path / "runs" / "narrow" / "summary.json").read_text())
    assert 0.1 < summary["wall_reached_s"] < 0.6
    assert "reached the side wall" in summary["warning"] and "tank_length" in summary["warning"]
    assert "warning: the oil reached the side wall" in completed.stdout
    # In the paper's tank it does not happen by t_f.
    wide = write_case(tmp_path, "&scene particle_spacing = 0.1 /\n"
                      "&time time_step = 5e-4 /\n&output progress = .false. /\n", "wide.nml")
    assert run_executable(executable, wide, tmp_path).returncode == 0
    assert json.loads((tmp_path / "runs" / "wide" / "summary.json").read_text())[
        "wall_reached_s"] == -1.0


def test_executable_and_python_print_the_same_summary(executable, small_case, tmp_path):
    completed = run_executable(executable, small_case, tmp_path)
    assert completed.returncode == 0
    python = subprocess.run([sys.executable, "-m", "pyslick", "run", str(small_case), "--quiet"],
                            cwd=tmp_path, capture_output=True, text=True)
    assert python.returncode == 0, python.stderr

    def lines(text, program):
        body = text[text.index(f"{program}: finished"):].splitlines()
        # The times differ from run to run; everything else must not.
        return [line.replace(program, "PROGRAM") for line in body
                if not line.lstrip().startswith(("wall time", "time loop", "particle-steps"))]

    assert lines(completed.stdout, "slick_sph") == lines(python.stdout, "pyslick")
    # The results' directory is named in full, wherever the command ran.
    assert f"results in         {tmp_path / 'runs' / 'small'}" in completed.stdout
    assert "x Fay)" in completed.stdout and "water and walls" in completed.stdout


def test_a_fresh_run_leaves_no_stale_file(executable, small_case, tmp_path):
    directory = tmp_path / "runs" / "small"
    directory.mkdir(parents=True)
    stale = ["figure6.png", "figure6.pdf", "diameter.png", "profile.png", "handoff.png", "checkpoint.bin",
             "snapshot_0000100.vtk", "profile.csv"]
    for name in stale + ["notes.txt"]:
        (directory / name).write_text("old")
    # A completed run's directory: a fresh run replaces it.
    (directory / "summary.json").write_text('{\n  "status": "completed"\n}\n')
    assert run_executable(executable, small_case, tmp_path).returncode == 0
    names = {p.name for p in directory.iterdir()}
    assert not names & (set(stale) - {"profile.csv"})
    assert (directory / "profile.csv").read_text() != "old"
    assert "notes.txt" in names           # not the solver's: kept


@pytest.mark.parametrize("left, ended", [
    ({"summary.json": '{\n  "status": "interrupted"\n}\n', "checkpoint.bin": "state"},
     'a run that ended "interrupted"'),
    ({"summary.json": '{\n  "status": "unstable"\n}\n'}, 'a run that ended "unstable"'),
    ({"checkpoint.bin": "state"}, "the checkpoint of a run that did not finish")])
def test_a_fresh_run_does_not_replace_an_unfinished_one(executable, small_case, tmp_path, left,
                                                        ended):
    directory = tmp_path / "runs" / "small"
    directory.mkdir(parents=True)
    for name, text in left.items():
        (directory / name).write_text(text)
    completed = run_executable(executable, small_case, tmp_path)
    assert completed.returncode == 10
    assert completed.stderr.count("\n") == 1
    assert f"runs/small holds {ended}; --resume goes on from it" in completed.stderr
    assert "--overwrite replaces it" in completed.stderr
    # Nothing of it was touched: not the checkpoint's bytes, not the summary.
    assert {p.name: p.read_text() for p in directory.iterdir()} == left
    with pytest.raises(pyslick.UnfinishedRunError, match=ended):
        pyslick.run(small_case)
    assert {p.name: p.read_text() for p in directory.iterdir()} == left
    # Asked to, a fresh run replaces it.
    completed = subprocess.run([str(executable), "--overwrite", str(small_case)], cwd=tmp_path,
                               capture_output=True, text=True)
    assert completed.returncode == 0, completed.stderr
    assert json.loads((directory / "summary.json").read_text())["status"] == "completed"
    assert not (directory / "checkpoint.bin").exists()
    assert pyslick.run(small_case, overwrite=True).status == "completed"
    with pytest.raises(pyslick.CaseError, match="give one"):
        pyslick.run(small_case, resume=True, overwrite=True)



def test_a_stage_of_a_quiet_command_says_when_it_starts_and_ends(capsys):
    from pyslick.__main__ import _stage

    with _stage("the floating slick to t_f"):
        print("work")
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "pyslick: the floating slick to t_f: started"
    assert lines[1] == "work"
    assert re.fullmatch(r"pyslick: the floating slick to t_f: done in \d+ s", lines[2])


def test_a_long_stage_says_it_is_running_between_its_start_and_end(capsys):
    from pyslick.__main__ import _stage

    with _stage("the circular slick to t_f", every=0.05):
        time.sleep(0.32)
    lines = capsys.readouterr().out.splitlines()
    running = [line for line in lines if ": running, " in line]
    assert lines[0].endswith("started") and lines[-1].startswith(
        "pyslick: the circular slick to t_f: done in")
    assert 4 <= len(running) <= 7
    assert all(re.fullmatch(r"pyslick: the circular slick to t_f: running, \d+ s so far", line)
               for line in running)


def test_the_executable_and_python_end_with_the_same_lines(executable, small_case, tmp_path):
    """slick_sph and `python -m pyslick run` print the same end-of-run lines from the same
    numbers, the Fay law named; only the times, the speed and the paths differ."""
    def end_lines(command):
        completed = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True)
        assert completed.returncode == 0, completed.stderr
        lines = completed.stdout.splitlines()
        start = next(k for k, line in enumerate(lines) if "finished" in line)
        timed = ("wall time", "time loop", "particle-steps/s", "results in")
        return [line for line in lines[start + 1:] if not line.strip().startswith(timed)]

    solver = end_lines([str(executable), str(small_case)])
    python = end_lines([sys.executable, "-m", "pyslick", "run", str(small_case), "--quiet",
                        "--overwrite"])
    assert solver == python
    assert any(line.strip().startswith("diameter (Fay)") and line.endswith("(axisymmetric law)")
               for line in solver)



def test_a_run_shorter_than_its_pair_checks_reports_them_unmeasured(small_case, tmp_path):
    # The pair checks run every check_every (10) steps: 5 steps measure none of them.
    short = pyslick.run(small_case, quiet=True, end_time=2.5e-3)
    assert short.steps == 5
    assert short.summary["min_mean_neighbours"] is None
    assert short.summary["min_pair_distance_m"] is None
    assert short.summary["max_mean_neighbours"] is None
    full = pyslick.run(small_case, quiet=True)
    assert 4 < full.summary["min_mean_neighbours"] <= full.summary["max_mean_neighbours"] < 200
    assert 0 < full.summary["min_pair_distance_m"] < 0.1


def test_a_resumed_run_counts_the_wall_time_of_every_session(small_case, tmp_path):
    # 400 particles for 200 steps, then 10 more: the first session's loop is most of the
    # run's time, which a wall time of the second session alone would leave out.
    text = small_case.read_text().replace("&output", "&output\n  checkpoint_every = 50") \
        .replace("particle_spacing = 0.1", "particle_spacing = 0.05")
    case = write_case(tmp_path, text, "small.nml")
    first = pyslick.run(case, quiet=True)
    assert first.steps == 200
    # Longer, in the case file itself (the run directory stays), from the checkpoint of
    # step 200: the wall time is of both sessions, the loop time of the second alone.
    case.write_text(text.replace("end_time = 0.1", "end_time = 0.105"))
    resumed = pyslick.run(case, quiet=True, resume=True)
    assert resumed.summary["resumed_from_step"] == 200 and resumed.steps == 210
    assert resumed.summary["wall_time_s"] >= (first.summary["loop_time_s"]
                                              + resumed.summary["loop_time_s"])
