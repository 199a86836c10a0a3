"""The time integrators converge at their order on a smooth problem, and the neighbour
list's skin changes nothing but round-off."""

import numpy as np
import pytest

from conftest import run_executable, write_case
import pyslick

#: A 10 x 10 block falling freely while its hydrostatic start pressure makes it expand:
#: smooth motion (no planes, no artificial viscosity, whose switch at v.x = 0 is not
#: smooth, no CSPM density step).
SMOOTH = """
&scene particle_spacing = 0.1, column_centre = 10.0 /
&sph av_alpha = 0.0, renormalise_every = 0, neighbour_skin = {skin} /
&time time_step = {dt}, end_time = 0.04, integrator = '{integrator}' /
&boundary plane_count = 0 /
&output run_name = '{name}', progress = .false. /
"""


def positions(executable, directory, integrator, dt, skin=0.1):
    name = f"{integrator}-{dt:g}-{skin:g}"
    case = write_case(directory, SMOOTH.format(integrator=integrator, dt=dt, skin=skin,
                                               name=name), f"{name}.nml")
    completed = run_executable(executable, case, directory)
    assert completed.returncode == 0, completed.stderr
    p = pyslick.load_result(directory / "runs" / name).particles
    return np.concatenate([p["x"], p["y"]])


@pytest.mark.parametrize("integrator,order", [("euler", 1), ("symplectic_euler", 1),
                                              ("leapfrog", 2)])
def test_observed_order_in_time(executable, tmp_path, integrator, order):
    steps = [4e-4, 2e-4, 1e-4]
    reference = positions(executable, tmp_path, integrator, 1.25e-5)
    errors = [np.abs(positions(executable, tmp_path, integrator, dt) - reference).max()
              for dt in steps]
    observed = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(observed > order - 0.25) and np.all(observed < order + 0.35), observed


def test_results_do_not_depend_on_the_skin(executable, tmp_path):
    # The skin decides how often the list is rebuilt and how many pairs beyond the support
    # it holds (each adds exactly zero); only the order of sums may change, by round-off.
    base = positions(executable, tmp_path, "euler", 2e-4, skin=0.0)
    for skin in (0.05, 0.3, 1.0):
        other = positions(executable, tmp_path, "euler", 2e-4, skin=skin)
        assert np.allclose(other, base, rtol=0, atol=1e-12)
