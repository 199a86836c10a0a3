"""Any number of threads gives the same numbers, to the last bit."""

import json
import os
import sys
import subprocess

import pytest

from conftest import write_case

#: Coarse versions of the three kinds of scene: oil alone, oil on still water (fixed
#: partners), oil on moving water in a walled tank (two fluids and walls).
SCENES = {
    "oil": "&scene particle_spacing = 0.05 /\n&time time_step = 2.5e-4, end_time = 0.2 /",
    "still_water": "&scene particle_spacing = 0.05, water = 'static' /\n"
                   "&time time_step = 2.5e-4, end_time = 0.2 /",
    "moving_water": "&scene tank_length = 4.0, column_centre = 2.0, column_height = 0.5, "
                    "column_width = 0.5, water = 'moving', water_depth = 0.75, "
                    "particle_spacing = 0.05 /\n&sph renormalise_every = 0, "
                    "density_diffusion = 0.1 /\n&time time_step = 2.5e-4, end_time = 0.2 /",
}


@pytest.mark.parametrize("scene", sorted(SCENES))
def test_one_to_four_threads_agree_to_the_bit(executable, tmp_path, scene):
    case = write_case(tmp_path, SCENES[scene] + "\n&output progress = .false. /\n",
                      f"{scene}.nml")
    outputs = {}
    for threads in (1, 2, 3, 4):
        run = subprocess.run([str(executable), str(case)], cwd=tmp_path, capture_output=True,
                             text=True, timeout=600,
                             env={**os.environ, "OMP_NUM_THREADS": str(threads)})
        assert run.returncode == 0, run.stderr
        directory = tmp_path / "runs" / scene
        outputs[threads] = ((directory / "series.csv").read_bytes(),
                            (directory / "particles.csv").read_bytes())
    assert outputs[2] == outputs[1]
    assert outputs[3] == outputs[1]
    assert outputs[4] == outputs[1]


@pytest.mark.parametrize("given,seen", [(None, "passive"), ("active", "active")])
def test_threads_wait_passively_unless_told(executable, small_case, tmp_path, given, seen):
    # Spinning threads collapse on a shared machine; a policy the user gives stays.
    env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
    if given is not None:
        env["OMP_WAIT_POLICY"] = given
    run = subprocess.run([str(executable), str(small_case)], cwd=tmp_path,
                         capture_output=True, text=True, timeout=600, env=env)
    assert run.returncode == 0, run.stderr
    summary = json.loads((tmp_path / "runs" / "small" / "summary.json").read_text())
    assert summary["omp_wait_policy"] == seen
    # The Python package sets the same default before it loads the extension.
    code = ("import json, pyslick; r = pyslick.run('small.nml', quiet=True, "
            "output_root='py'); print(r.summary['omp_wait_policy'])")
    python = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                            text=True, timeout=600, env=env)
    assert python.stdout.strip() == seen, python.stderr
