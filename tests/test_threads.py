"""Any number of threads gives the same numbers, to the last bit."""

import json
import os
import sys
import subprocess

import pytest

import pyslick

from conftest import HANG_GUARD, write_case

#: Coarse versions of the kinds of scene: oil alone, oil on still water (fixed partners),
#: oil on moving water in a walled tank (two fluids and walls), the circular slick, and
#: moving water in two levels of resolution (the coupling where they meet).
SCENES = {
    "oil": "&scene particle_spacing = 0.05 /\n&time time_step = 2.5e-4, end_time = 0.2 /",
    "still_water": "&scene particle_spacing = 0.05, water = 'static' /\n"
                   "&time time_step = 2.5e-4, end_time = 0.2 /",
    "moving_water": "&scene tank_length = 4.0, column_centre = 2.0, column_height = 0.5, "
                    "column_width = 0.5, water = 'moving', water_depth = 0.75, "
                    "particle_spacing = 0.05 /\n&sph renormalise_every = 0, "
                    "density_diffusion = 0.1 /\n&time time_step = 2.5e-4, end_time = 0.2 /",
    "circular": "&scene geometry = 'axisymmetric', symmetry = .true., tank_length = 2.5, "
                "column_centre = 0.5, spread_centre = 0.5, column_height = 0.5, "
                "column_width = 0.5, water = 'moving', water_depth = 0.75, "
                "particle_spacing = 0.05 /\n&sph renormalise_every = 0, "
                "density_diffusion = 0.1, variable_smoothing = .false. /\n"
                "&time time_step = 2.5e-4, end_time = 0.2 /",
    "levels": "&scene tank_length = 4.0, column_centre = 2.0, column_height = 0.5, "
              "column_width = 0.5, water = 'moving', water_depth = 1.3, "
              "particle_spacing = 0.05, water_levels = 2, level_depth = 0.7, "
              "far_level_depth = 0.35 /\n&sph renormalise_every = 0, "
              "density_diffusion = 0.1, hydrostatic_split = 0.2 /\n"
              "&time time_step = 2.5e-4, end_time = 0.2 /",
}


@pytest.mark.slow
@pytest.mark.parametrize("scene", sorted(SCENES))
def test_one_to_four_threads_agree_to_the_bit(executable, tmp_path, scene):
    case = write_case(tmp_path, SCENES[scene] + "\n&output progress = .false. /\n",
                      f"{scene}.nml")
    outputs = {}
    for threads in (1, 2, 3, 4):
        run = subprocess.run([str(executable), str(case)], cwd=tmp_path, capture_output=True,
                             text=True, timeout=HANG_GUARD,
                             env={**os.environ, "OMP_NUM_THREADS": str(threads)})
        assert run.returncode == 0, run.stderr
        directory = tmp_path / "runs" / scene
        outputs[threads] = ((directory / "series.csv").read_bytes(),
                            (directory / "particles.csv").read_bytes())
    assert outputs[2] == outputs[1]
    assert outputs[3] == outputs[1]
    assert outputs[4] == outputs[1]


@pytest.mark.parametrize("processors,busy,particles,threads", [
    (2, 0, 2500, 2),       # cr092 on an idle machine
    (2, 0, 1024, 1),       # too small to share: two threads ran it slower than one
    (2, 1, 2500, 1),       # one core taken by other work
    (2, 5, 1_000_000, 1),  # more work than cores: still one thread
    (8, 0, 3000, 3),       # one thread per 1,000 particles
    (4, 1, 1_000_000, 3),
])
def test_threads_left_to_the_run_follow_the_idle_processors_and_the_size(
        probes, processors, busy, particles, threads):
    assert probes.thread_count(processors, busy, particles) == threads


@pytest.mark.parametrize("threads,idle,said", [(1, 1, False), (2, 2, False), (2, 1, True),
                                              (4, 1, True)])
def test_more_threads_than_idle_processors_are_said(probes, threads, idle, said):
    warning = probes.thread_warning(threads, idle).decode().strip()
    if said:
        assert warning.startswith(f"{threads} threads on {idle} processor(s) idle at the "
                                  "start")
        assert "OMP_NUM_THREADS <= the idle processors" in warning
    else:
        assert warning == ""


def test_a_run_says_how_many_processors_were_idle(small_case, tmp_path):
    # The summary says what the run found; a count of threads within it gives no warning.
    result = pyslick.run(small_case, quiet=True, threads=1)
    assert 1 <= result.summary["idle_processors"] <= os.cpu_count()
    assert result.summary["threads_warning"] == ""
    many = pyslick.run(small_case, quiet=True, threads=os.cpu_count() + 1, run_name="many")
    assert many.summary["threads_warning"].startswith(f"{os.cpu_count() + 1} threads on ")


def _summary_threads(executable, case, work, env):
    run = subprocess.run([str(executable), str(case)], cwd=work, capture_output=True,
                         text=True, timeout=HANG_GUARD, env=env)
    assert run.returncode == 0, run.stderr
    summary = json.loads((work / "runs" / "small" / "summary.json").read_text())
    return summary["threads"], summary["threads_chosen_by"]


@pytest.mark.slow
def test_a_thread_count_given_stays_and_none_given_follows_the_size(executable, small_case,
                                                                  tmp_path):
    # The small case has 100 particles, far under the 1,000 a thread needs.
    env = {k: v for k, v in os.environ.items() if k != "OMP_NUM_THREADS"}
    assert _summary_threads(executable, small_case, tmp_path, env) == (
        1, "idle processors and size")
    assert _summary_threads(executable, small_case, tmp_path,
                            {**env, "OMP_NUM_THREADS": "3"}) == (3, "OMP_NUM_THREADS")
    # pyslick.run(threads=N) holds for that run only; without it the run chooses again.
    code = ("import pyslick\n"
            "for t in (2, None):\n"
            "    r = pyslick.run('small.nml', quiet=True, output_root='py', threads=t)\n"
            "    print(r.summary['threads'], r.summary['threads_chosen_by'])")
    python = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                            text=True, timeout=HANG_GUARD, env=env)
    assert python.stdout.splitlines() == ["2 caller", "1 idle processors and size"], \
        python.stderr


def test_runs_from_two_python_threads_run_one_after_the_other(small_case, tmp_path):
    """The solver keeps module state: a run from a second Python thread waits for the one
    in progress, and both give what they give alone."""
    import threading
    import time

    import pyslick
    from pyslick.case import solver_lock

    finished: dict[str, float] = {}

    def run(name: str, cr: float, end: float) -> None:
        pyslick.run(small_case, quiet=True, threads=1, output_root=str(tmp_path / "runs"),
                    run_name=name, restitution=cr, end_time=end)
        finished[name] = time.monotonic()

    for name, cr, end in (("alone_long", 0.5, 1.0), ("alone_short", 1.0, 0.05)):
        run(name, cr, end)
    long = threading.Thread(target=run, args=("together_long", 0.5, 1.0))
    long.start()
    # The long run is in the solver once it has written its case file.
    while not (tmp_path / "runs" / "together_long" / "case.nml.part").exists() \
            and long.is_alive():
        time.sleep(0.001)
    assert solver_lock.locked()
    run("together_short", 1.0, 0.05)
    long.join()
    # Run side by side, the short run would end long before the long one.
    assert finished["together_short"] > finished["together_long"]
    runs = tmp_path / "runs"
    for suffix in ("long", "short"):
        for name in ("series.csv", "particles.csv"):
            assert ((runs / f"together_{suffix}" / name).read_bytes()
                    == (runs / f"alone_{suffix}" / name).read_bytes())
