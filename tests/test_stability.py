"""Stress test: random coarse cases finish with physical values or stop with a diagnosis;
nothing crashes, hangs, breaks the scene's symmetry or leaves the tank."""

import re
import subprocess

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import HANG_GUARD, write_case
from pyslick.result import read_table


@pytest.mark.slow
@given(
    spacing=st.sampled_from([0.05, 0.1, 0.2]),
    time_step=st.floats(1e-4, 5e-3),
    restitution=st.floats(0.0, 1.0),
    alpha=st.floats(0.0, 1.0),
    gravity=st.sampled_from(["full", "reduced"]),
    kernel=st.sampled_from(["cubic_spline", "wendland_c2"]),
    integrator=st.sampled_from(["euler", "symplectic_euler", "leapfrog"]),
    renormalise=st.integers(0, 5),
    gradient=st.sampled_from(["cspm", "symmetric"]),
)
@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
def test_random_cases_finish_or_report_divergence(executable, tmp_path, spacing, time_step,
                                                  restitution, alpha, gravity, kernel,
                                                  integrator, renormalise, gradient):
    case = write_case(tmp_path, f"""
&scene particle_spacing = {spacing} /
&fluid gravity_model = '{gravity}' /
&sph kernel = '{kernel}', av_alpha = {alpha}, renormalise_every = {renormalise},
  pressure_gradient = '{gradient}' /
&time time_step = {time_step}, end_time = {max(0.2, 10 * time_step)}, integrator = '{integrator}' /
&boundary restitution = {restitution} /
&output progress = .false., run_name = 'stress' /
""", "stress.nml")
    # The examples share one run directory: each replaces the last, unstable ones too.
    completed = subprocess.run([str(executable), "--overwrite", str(case)], cwd=tmp_path,
                               capture_output=True, text=True, timeout=HANG_GUARD)
    output = completed.stdout + completed.stderr
    assert completed.returncode in (0, 7), output
    assert "Fortran runtime error" not in output and "Backtrace" not in output
    if completed.returncode == 0:
        series = read_table(tmp_path / "runs" / "stress" / "series.csv")
        assert all(np.all(np.isfinite(values)) for values in series.values())
        particles = read_table(tmp_path / "runs" / "stress" / "particles.csv")
        assert all(np.all(np.isfinite(values)) for values in particles.values())
        # Every particle is still there, none below the plane or beyond the side walls.
        side = round(1.0 / spacing)
        x = particles["x_m"]
        assert len(x) == side * side
        assert np.all(particles["y_m"] >= 0.5 - 1e-12)
        assert np.all((x >= 0) & (x <= 20))
        # The scene is its own mirror image about the column's centre (x = 10 m), and every
        # term of the scheme is symmetric in a pair: the centre of mass stays there, the
        # horizontal momentum zero and the two fronts mirror each other, to round-off. The
        # sums run in cell order, left to right, so mirrored particles round differently,
        # and a splashing run (a time step past the stable one) amplifies that: 3e-9 m and
        # 1e-7 of the momentum's scale were seen; an asymmetric term gives percents.
        mass, vx = particles["mass_kg_m"], particles["vx_m_s"]
        assert abs((mass * x).sum() / mass.sum() - 10.0) < 1e-6
        assert abs((mass * vx).sum()) < 1e-5 * (mass * np.abs(vx)).sum() + 1e-12
        assert abs((10.0 - x.min()) - (x.max() - 10.0)) < 1e-6
    else:
        # A documented failure: which step, which check, what to change; what it had
        # computed is kept, marked unstable.
        assert re.search(r"unstable at step \d+ \(t = ", completed.stderr), completed.stderr
        assert "; " in completed.stderr.splitlines()[-1]
        summary = (tmp_path / "runs" / "stress" / "summary.json").read_text()
        assert '"status": "unstable"' in summary
