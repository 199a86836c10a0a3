"""A mirror-symmetric scene run by halves against a symmetry plane gives the full run."""

import numpy as np
import pytest

from conftest import run_executable, write_case
from pyslick.result import read_table

#: A 0.5 m column floating in 0.75 m of moving water, 4 m tank, dx = 0.05, 0.3 s.
SCENE = """
&scene tank_length = 4.0, column_centre = 2.0, spread_centre = 2.0, column_width = 0.5,
  column_height = 0.5, water = 'moving', water_depth = 0.75, particle_spacing = 0.05,
  symmetry = {symmetry} /
&sph pressure_gradient = 'symmetric', renormalise_every = 0, density_diffusion = 0.1,
  av_alpha = 0.05 /
&time time_step = 2.5e-4, end_time = 0.3 /
&output run_name = '{name}', progress = .false. /
"""


@pytest.mark.slow
def test_half_domain_matches_the_whole(executable, tmp_path):
    series, particles = {}, {}
    for name, symmetry in (("half", ".true."), ("whole", ".false.")):
        case = write_case(tmp_path, SCENE.format(symmetry=symmetry, name=name), f"{name}.nml")
        completed = run_executable(executable, case, tmp_path)
        assert completed.returncode == 0, completed.stderr
        series[name] = read_table(tmp_path / "runs" / name / "series.csv")
        particles[name] = read_table(tmp_path / "runs" / name / "particles.csv")
    half, whole = particles["half"], particles["whole"]
    # The half holds the whole's oil and water on its side of the plane (x > 2 m at t = 0),
    # and the plane's own particles (phase 4) instead of the left wall.
    for phase in (1, 2):
        assert np.sum(half["phase"] == phase) * 2 == np.sum(whole["phase"] == phase)
    assert np.sum(half["phase"] == 4) > 0 and np.sum(whole["phase"] == 4) == 0
    # The slick spreads alike: D(t) within a millimetre (0.15 % of D) all along.
    d_half, d_whole = series["half"]["diameter_m"], series["whole"]["diameter_m"]
    assert d_half.shape == d_whole.shape
    assert np.abs(d_half - d_whole).max() < 1e-3
    assert d_half[-1] > 0.6          # it did spread, from 0.45 m
    # No particle of the half crossed the plane.
    assert half["x_m"][half["fixed"] == 0].min() > 2.0
