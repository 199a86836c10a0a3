"""Nothing lost: checkpoints that restart bit-identically, runs interrupted by Ctrl-C or
SIGTERM that keep their results, and health checks that stop a run with a diagnosis."""

from __future__ import annotations

import json
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import pyslick
from conftest import HANG_GUARD, run_executable, write_case, yield_the_processor
from pyslick.result import read_table

#: Coarse paper scene, long enough (4,000 steps, a few seconds) to interrupt.
LONG_CASE = """
&scene particle_spacing = 0.05 /
&sph renormalise_every = {renormalise} /
&time time_step = 2.5e-4, end_time = {end_time}, integrator = '{integrator}' /
&output run_name = '{name}', series_every = 7, checkpoint_every = {checkpoint},
  progress = {progress} /
"""


def long_case(directory: Path, name: str, end_time: float = 1.0, integrator: str = "euler",
              renormalise: int = 1, checkpoint: int = 0, progress: bool = False) -> Path:
    text = LONG_CASE.format(name=name, end_time=end_time, integrator=integrator,
                            renormalise=renormalise, checkpoint=checkpoint,
                            progress=".true." if progress else ".false.")
    return write_case(directory, text, f"{name}.nml")


def outputs(directory: Path) -> tuple[bytes, bytes]:
    return (directory / "series.csv").read_bytes(), (directory / "particles.csv").read_bytes()


@pytest.mark.parametrize("integrator,renormalise", [("euler", 1), ("leapfrog", 3)])
def test_restart_from_checkpoint_is_bit_identical(executable, tmp_path, integrator,
                                                  renormalise):
    whole = long_case(tmp_path, "whole", 0.3, integrator, renormalise)
    assert run_executable(executable, whole, tmp_path).returncode == 0
    # Stop at 0.2 s with checkpoints every 333 steps (the last at step 666), then go on
    # to 0.3 s from there: 534 steps again, across neighbour-list rebuilds.
    part = long_case(tmp_path, "part", 0.2, integrator, renormalise, checkpoint=333)
    assert run_executable(executable, part, tmp_path).returncode == 0
    long_case(tmp_path, "part", 0.3, integrator, renormalise, checkpoint=333)
    resumed = subprocess.run([str(executable), "--resume", str(part)], cwd=tmp_path,
                             capture_output=True, text=True, timeout=HANG_GUARD)
    assert resumed.returncode == 0, resumed.stderr
    assert outputs(tmp_path / "runs" / "part") == outputs(tmp_path / "runs" / "whole")
    summary = json.loads((tmp_path / "runs" / "part" / "summary.json").read_text())
    assert summary["resumed_from_step"] == 666 and summary["status"] == "completed"


CIRCULAR_CASE = """
&scene geometry = 'axisymmetric', symmetry = .true., tank_length = 2.5, column_centre = 0.5,
  spread_centre = 0.5, column_height = 0.5, column_width = 0.5, water = 'moving',
  water_depth = 0.75, particle_spacing = 0.05 /
&sph renormalise_every = 0, density_diffusion = 0.1, variable_smoothing = .false. /
&time time_step = 2.5e-4, end_time = {end_time} /
&output run_name = '{name}', series_every = 7, checkpoint_every = {checkpoint} /
"""


@pytest.mark.slow
def test_the_circular_slick_restarts_bit_identically(executable, tmp_path):
    # Its axis images (which particle each mirrors) are part of the state.
    def case(name, end_time, checkpoint=0):
        return write_case(tmp_path, CIRCULAR_CASE.format(name=name, end_time=end_time,
                                                         checkpoint=checkpoint), f"{name}.nml")

    assert run_executable(executable, case("whole", 0.3), tmp_path).returncode == 0
    part = case("part", 0.2, checkpoint=333)
    assert run_executable(executable, part, tmp_path).returncode == 0
    case("part", 0.3, checkpoint=333)
    resumed = subprocess.run([str(executable), "--resume", str(part)], cwd=tmp_path,
                             capture_output=True, text=True, timeout=HANG_GUARD)
    assert resumed.returncode == 0, resumed.stderr
    assert outputs(tmp_path / "runs" / "part") == outputs(tmp_path / "runs" / "whole")


def test_python_resume_matches_the_executable(executable, tmp_path):
    whole = long_case(tmp_path, "whole", 0.15)
    assert run_executable(executable, whole, tmp_path).returncode == 0
    part = long_case(tmp_path, "part", 0.1, checkpoint=100)
    pyslick.run(part, quiet=True)
    long_case(tmp_path, "part", 0.15, checkpoint=100)
    result = pyslick.run(part, quiet=True, resume=True)
    assert outputs(result.directory) == outputs(tmp_path / "runs" / "whole")
    # Its speed is that of the steps since the resume, which its time loop measured.
    since = result.steps - result.summary["resumed_from_step"]
    assert 0 < since < result.steps
    assert result.particle_steps_per_second == pytest.approx(
        result.summary["particle_steps_per_second"], rel=1e-12)


@pytest.mark.slow
@pytest.mark.parametrize("signal_number", [signal.SIGINT, signal.SIGTERM])
def test_interrupted_run_keeps_its_results_and_resumes(executable, tmp_path, signal_number):
    case = long_case(tmp_path, "stopped", progress=True)
    process = subprocess.Popen([str(executable), str(case)], cwd=tmp_path,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               preexec_fn=yield_the_processor)
    # The first progress line comes at 10 % of the steps: the loop is running.
    assert "%" in process.stdout.readline() + process.stdout.readline() \
        + process.stdout.readline()
    process.send_signal(signal_number)
    stdout, stderr = process.communicate(timeout=HANG_GUARD)
    assert process.returncode == 9, stdout + stderr
    assert re.search(r"interrupted by SIG(INT|TERM).* at step \d+", stderr), stderr
    assert "Backtrace" not in stderr
    run_directory = tmp_path / "runs" / "stopped"
    summary = json.loads((run_directory / "summary.json").read_text())
    assert summary["status"] == "interrupted"
    stopped_at = summary["end_time_s"]
    assert 0.0 < stopped_at < 1.0
    series = (run_directory / "series.csv").read_text().splitlines()
    assert float(series[-1].split(",")[0]) == pytest.approx(stopped_at)
    assert not list(run_directory.glob("*.part"))
    # An interrupted run is not a finished one: sweeps run it again.
    from pyslick.batch import is_finished
    assert not is_finished(pyslick.Case.load(case), run_directory)

    resumed = subprocess.run([str(executable), "--resume", str(case)], cwd=tmp_path,
                             capture_output=True, text=True, timeout=HANG_GUARD)
    assert resumed.returncode == 0, resumed.stderr
    whole = long_case(tmp_path, "whole")
    assert run_executable(executable, whole, tmp_path).returncode == 0
    assert outputs(run_directory) == outputs(tmp_path / "runs" / "whole")


def test_python_command_reports_an_interruption(tmp_path):
    case = long_case(tmp_path, "stopped", progress=True)
    process = subprocess.Popen([sys.executable, "-m", "pyslick", "run", str(case)],
                               cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, preexec_fn=yield_the_processor)
    while "%" not in process.stdout.readline():
        pass
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=HANG_GUARD)
    assert process.returncode == 9, stderr
    assert "Traceback" not in stderr
    assert stderr.strip().splitlines()[-1].startswith("pyslick: error: ")
    assert "--resume" in stderr


@pytest.mark.parametrize("change,words", [
    ("", "no checkpoint to resume from"),
    ("av_alpha", "belongs to another case"),
    ("damage", "damaged"),
    ("shorter", "after end_time"),
    ("precision", "precision"),
    ("solver", "another build of the solver"),
])
def test_resume_refuses_what_it_cannot_continue(executable, tmp_path, change, words):
    case = long_case(tmp_path, "c", 0.05, checkpoint=100 if change else 0)
    assert run_executable(executable, case, tmp_path).returncode == 0
    checkpoint = tmp_path / "runs" / "c" / "checkpoint.bin"
    if change == "av_alpha":
        case.write_text(case.read_text() + "&sph av_alpha = 0.5 /\n")
    elif change == "damage":
        checkpoint.write_bytes(checkpoint.read_bytes()[:5000])
    elif change == "shorter":
        case.write_text(case.read_text().replace("end_time = 0.05", "end_time = 0.01"))
    elif change == "precision":
        # As a build of another precision (meson option precision) would have written it:
        # the precision's name stands after the 21-byte magic.
        data = bytearray(checkpoint.read_bytes())
        current = bytes(data[21:29]).decode().strip()
        data[21:29] = (b"single  " if current != "single" else b"double  ")
        checkpoint.write_bytes(bytes(data))
    elif change == "solver":
        # As another build of the solver (other sources or options) would have written it.
        digest = json.loads((tmp_path / "runs" / "c" / "summary.json").read_text())[
            "solver_digest"].encode()
        data = checkpoint.read_bytes()
        assert data.count(b"solver " + digest) == 1
        checkpoint.write_bytes(data.replace(digest, digest[::-1]))
    completed = subprocess.run([str(executable), "--resume", str(case)], cwd=tmp_path,
                               capture_output=True, text=True, timeout=HANG_GUARD)
    # No checkpoint: the command line asked for what is not there (usage, 2); one that
    # cannot be continued: a value not allowed (5).
    assert completed.returncode == (2 if change == "" else 5), completed.stderr
    assert words in completed.stderr and "Backtrace" not in completed.stderr
    # The finished run's results are still there.
    assert (tmp_path / "runs" / "c" / "summary.json").is_file()


HEALTH_FAILURES = [
    # (case additions, words of the diagnosis)
    ("&time time_step = 0.02 /", ["courant_limit", "reduce time_step", "time_step = 0"]),
    ("&checks density_tolerance = 1e-4 /", ["density_tolerance", "eos_b"]),
    ("&checks min_spacing_ratio = 0.99 /", ["clumping", "tensile instability", "particle "]),
    ("&checks min_neighbours = 60, max_neighbours = 100 /", ["min_neighbours", "flew apart"]),
    ("&checks max_neighbours = 5 /", ["max_neighbours", "variable_smoothing"]),
    ("&sph av_alpha = 0.0, renormalise_every = 0 /\n&time time_step = 0.01, end_time = 2.0 /\n"
     "&checks courant_limit = 1e6, density_tolerance = 1e6 /",
     ["reduce time_step"]),
]


@pytest.mark.parametrize("extra,words", HEALTH_FAILURES, ids=[f"check{k}" for k in
                                                             range(len(HEALTH_FAILURES))])
def test_health_checks_stop_with_a_diagnosis(executable, small_case, tmp_path, extra, words):
    case = write_case(tmp_path, small_case.read_text() + extra + "\n", "sick.nml")
    completed = run_executable(executable, case, tmp_path)
    assert completed.returncode == 7, completed.stdout + completed.stderr
    message = completed.stderr.strip()
    assert re.match(r"slick_sph: error: .*sick\.nml: unstable at step \d+ \(t = .* s\)", message)
    for word in words:
        assert word in message, message
    # What it computed is kept, marked unstable, with the diagnosis.
    directory = tmp_path / "runs" / "sick"
    summary = json.loads((directory / "summary.json").read_text())
    assert summary["status"] == "unstable" and summary["diagnosis"] in message
    step = int(re.search(r"unstable at step (\d+)", message).group(1))
    assert summary["steps"] == step
    time = read_table(directory / "series.csv")["time_s"]
    assert time[-1] < step * summary["time_step_s"] * (1 - 1e-9)  # to the last good step
    assert len(np.loadtxt(directory / "particles.csv", delimiter=",", skiprows=1)) == 100
    assert (directory / f"snapshot_{step:07d}.vtk").is_file()
    assert not list(directory.glob("*.part"))
    # Sweeps do not take it for a finished run, and Python raises with the same words.
    from pyslick.batch import is_finished

    assert not is_finished(pyslick.Case.load(case), directory)
    with pytest.raises(pyslick.SimulationError, match="unstable at step"):
        pyslick.run(case, quiet=True, output_root=str(tmp_path / "py"))
    assert pyslick.load_result(tmp_path / "py" / "sick").status == "unstable"


@pytest.mark.parametrize("blocked", ["snapshot_0000040.vtk", "checkpoint.bin"])
def test_a_file_that_cannot_be_written_mid_run_keeps_the_rest(executable, small_case,
                                                               tmp_path, blocked):
    # A directory in the way of the temporary file makes that one write fail at step 40.
    case = write_case(tmp_path, small_case.read_text() + "\n&output snapshot_every = 20, "
                      "checkpoint_every = 40 /\n", "blocked.nml")
    directory = tmp_path / "runs" / "blocked"
    (directory / f"{blocked}.part" / "in_the_way").mkdir(parents=True)
    completed = run_executable(executable, case, tmp_path)
    assert completed.returncode == 6, completed.stdout + completed.stderr
    message = completed.stderr.strip()
    assert re.fullmatch(rf"slick_sph: error: runs/blocked/{re.escape(blocked)}: cannot write: "
                        rf".*; the results to that step are in {re.escape(str(directory))}",
                        message), message
    summary = json.loads((directory / "summary.json").read_text())
    assert summary["status"] == "failed" and summary["steps"] == 40
    assert summary["diagnosis"] in message
    time = read_table(directory / "series.csv")["time_s"]
    assert time[-1] == pytest.approx(40 * summary["time_step_s"], rel=1e-12)
    assert len(np.loadtxt(directory / "particles.csv", delimiter=",", skiprows=1)) == 100
    from pyslick.batch import is_finished

    assert not is_finished(pyslick.Case.load(case), directory)
    assert pyslick.load_result(directory).status == "failed"
    py_directory = tmp_path / "py" / "blocked"
    (py_directory / f"{blocked}.part" / "in_the_way").mkdir(parents=True)
    with pytest.raises(pyslick.OutputError, match="results to that step are in"):
        pyslick.run(case, quiet=True, output_root=str(tmp_path / "py"))
    assert (py_directory / "series.csv").read_bytes() == (directory / "series.csv").read_bytes()


def test_time_step_zero_chooses_the_cfl_limit(small_case):
    result = pyslick.run(small_case, quiet=True, time_step=0.0)
    summary = result.summary
    assert summary["time_step_s"] == summary["stable_time_step_s"] > 0
    # cfl_number h0 / (c + sqrt(2 g H)) with h0 = 1.3 dx and c the sound speed of the
    # deepest particle, at 0.95 m under the top in hydrostatic Tait equilibrium:
    # c = c0 (rho / rho0)^3 and (rho / rho0)^6 = 1 + (6/7) rho0 g d / B.
    h0, c0 = 1.3 * 0.1, (7 * 0.85e5 / 850.0) ** 0.5
    c = c0 * (1 + 6 / 7 * 850.0 * 9.81 * 0.95 / 0.85e5) ** (1 / 2)
    assert summary["time_step_s"] == pytest.approx(0.25 * h0 / (c + (2 * 9.81) ** 0.5),
                                                   rel=1e-3)
    assert summary["max_courant"] < 0.3


@pytest.mark.slow
def test_interrupted_sweep_goes_on_from_its_checkpoints(tmp_path):
    import os

    case = long_case(tmp_path, "sweep", end_time=2.0)
    command = [sys.executable, "-m", "pyslick", "sweep", str(case), "--cr", "0.5", "0.9",
               "--output-root", str(tmp_path / "runs"), "--name", "s"]
    process = subprocess.Popen(command, cwd=tmp_path, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, start_new_session=True,
                               preexec_fn=yield_the_processor)
    runs = [tmp_path / "runs" / "s" / name for name in ("cr0.5", "cr0.9")]
    deadline = time.monotonic() + (HANG_GUARD or float("inf"))
    while not all((r / "case.nml.part").exists() for r in runs):
        assert time.monotonic() < deadline and process.poll() is None
        time.sleep(0.05)
    time.sleep(0.5)
    os.killpg(process.pid, signal.SIGINT)  # Ctrl-C reaches the whole process group
    _, stderr = process.communicate(timeout=HANG_GUARD)
    assert process.returncode == 130, stderr
    assert "the same command goes on" in stderr and "Traceback" not in stderr
    for r in runs:
        assert json.loads((r / "summary.json").read_text())["status"] == "interrupted"
        assert (r / "checkpoint.bin").is_file()

    again = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True, timeout=HANG_GUARD)
    assert again.returncode == 0, again.stderr
    for r, cr in zip(runs, (0.5, 0.9)):
        summary = json.loads((r / "summary.json").read_text())
        assert summary["status"] == "completed" and summary["resumed_from_step"] > 0
        whole = pyslick.run(case, quiet=True, cr=cr, run_name=f"whole{cr}",
                            output_root=str(tmp_path / "whole"))
        assert outputs(r) == outputs(whole.directory)


def test_resume_takes_the_overrides_of_the_run_it_continues(tmp_path):
    case = long_case(tmp_path, "c", 0.05)
    case.write_text(case.read_text().replace("run_name = 'c', ", ""))
    first = pyslick.run(case, quiet=True, checkpoint_every=100, cr=0.5)
    # checkpoint_every changes no result, so it does not rename the run.
    assert first.directory.name == f"{case.stem}-cr0.5"
    # A later end_time, in the same directory by its run name.
    longer = pyslick.run(case, quiet=True, resume=True, cr=0.5, end_time=0.1,
                         run_name=first.directory.name)
    assert longer.directory == first.directory
    assert longer.summary["resumed_from_step"] == 200
    assert longer.time[-1] == pytest.approx(0.1)
    fresh = pyslick.run(case, quiet=True, cr=0.5, end_time=0.1)
    assert fresh.directory.name == f"{case.stem}-cr0.5-end_time0.1"
    assert outputs(fresh.directory) == outputs(longer.directory)


def test_a_resume_with_nothing_to_resume_leaves_no_run_directory(executable, tmp_path):
    # The executable, the command line and Python: the same line and status, a named
    # exception in Python, and no empty run folder left behind by any of them.
    case = long_case(tmp_path, "c", 0.05, checkpoint=0)
    words = "runs/c/checkpoint.bin: no checkpoint to resume from"
    completed = subprocess.run([str(executable), "--resume", str(case)], cwd=tmp_path,
                               capture_output=True, text=True, timeout=HANG_GUARD)
    assert completed.returncode == 2 and words in completed.stderr
    completed = subprocess.run([sys.executable, "-m", "pyslick", "run", str(case), "--resume"],
                               cwd=tmp_path, capture_output=True, text=True, timeout=HANG_GUARD)
    assert completed.returncode == 2 and words in completed.stderr
    assert len(completed.stderr.strip().splitlines()) == 1
    with pytest.raises(pyslick.NoCheckpointError, match="no checkpoint to resume from") as raised:
        pyslick.run(case, resume=True, output_root=str(tmp_path / "runs"), run_name="c")
    assert raised.value.status == 2
    assert not (tmp_path / "runs").exists()


@pytest.mark.slow
def test_progress_tells_how_far_the_run_is(executable, tmp_path, capsys):
    # A run in this process publishes its step: the command line's stage lines read it
    # (percentage, pace, time left); the executable on a terminal redraws one line.
    from pyslick.__main__ import _stage
    from pyslick.runner import progress

    case = long_case(tmp_path, "p", 1.5)
    with _stage("the test run", every=0.3):
        pyslick.run(case, quiet=True, threads=1, output_root=str(tmp_path / "runs"))
    lines = capsys.readouterr().out.splitlines()
    assert progress() is None
    # (a line drawn after the last step, while the run writes its output, has no step)
    running = [line for line in lines if ": running, " in line and " % (step " in line]
    assert len(running) >= 2, lines
    assert re.search(r"running, \d+ s so far, \d+ % \(step \d+ of \d+\)$", running[0])
    assert re.search(r", \d+ % \(step \d+ of \d+, [\d.e+]+ steps/s, about \d+ s left\)$",
                     running[-1]), running
    # pyslick.run draws its own progress (the solver writes only the header, as
    # pyslick's): off a terminal a line at each tenth with the pace and the time left...
    drawn = long_case(tmp_path, "d", 1.5, progress=True)
    piped = subprocess.run([sys.executable, "-m", "pyslick", "run", str(drawn)], cwd=tmp_path,
                           capture_output=True, text=True, timeout=HANG_GUARD)
    assert piped.returncode == 0, piped.stderr
    lines = piped.stdout.splitlines()
    assert lines[0] == "pyslick: 400 oil and 0 water particles, 6000 steps", lines
    tenths = [line for line in lines if line.startswith(f"pyslick: {drawn}: ")]
    assert len(tenths) >= 5 and not any("slick_sph" in line for line in lines), lines
    assert re.search(r": \d+ % \(step \d+ of 6000, [\d.e+]+ steps/s, about \d+ s left\)$",
                     tenths[-1]), tenths
    # ... and on a terminal (a bare pseudo-terminal, no size) tqdm's bar, redrawn in place.
    barred = subprocess.run(["script", "-qec", f"{sys.executable} -m pyslick run {drawn} "
                             "--overwrite", "/dev/null"], cwd=tmp_path, capture_output=True,
                            timeout=HANG_GUARD)
    assert barred.returncode == 0, barred.stdout
    bar = [line for line in barred.stdout.decode().split("\n") if "step/s]" in line]
    assert len(bar) == 1 and bar[0].count("\r") >= 3, barred.stdout
    assert re.search(r"pyslick: d.nml: 100%\|.*\| 6000/6000 ", bar[0])
    # The executable through a pseudo-terminal (util-linux `script`): carriage returns,
    # one line.
    shown = long_case(tmp_path, "q", 0.2, progress=True)
    # (bytes: text mode would turn the carriage returns into newlines)
    terminal = subprocess.run(["script", "-qec", f"{executable} {shown}", "/dev/null"],
                              cwd=tmp_path, capture_output=True, timeout=HANG_GUARD)
    assert terminal.returncode == 0, terminal.stdout
    redrawn = [line for line in terminal.stdout.decode().split("\n") if " steps/s " in line]
    assert len(redrawn) == 1 and redrawn[0].count("\r") >= 50, redrawn
    assert "100%  step" in redrawn[0]


@pytest.mark.slow
def test_a_stage_of_worker_runs_tells_how_far_it_is(tmp_path, capsys):
    # A sweep's runs in worker processes report their steps to the parent: the stage
    # lines give the share of the steps done, the runs finished and the time left.
    from pyslick.__main__ import _stage
    from pyslick.batch import batch_progress
    from pyslick.sweep import sweep

    case = long_case(tmp_path, "w", 2.0)
    with _stage("the test sweep", every=0.5):
        sweep(case, (0.5, 0.9), output_root=str(tmp_path / "runs"), workers=2,
                      progress=False)
    lines = capsys.readouterr().out.splitlines()
    assert batch_progress() is None
    told = [line for line in lines if "runs finished" in line]
    assert told, lines
    assert all(re.search(r"running, \d+ s so far, \d+ % \([012] of 2 runs finished\), "
                         r"about \d+ s left$", line) for line in told), told
    shares = [int(re.search(r"(\d+) %", line).group(1)) for line in told]
    assert shares == sorted(shares) and 0 < shares[0] < 100, shares
