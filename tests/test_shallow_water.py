"""The shallow-water model of a release (pyslick.shallow_water): its slumping phase against
the exact solution of the dam break with a front condition, its late times against the
similarity solutions the validation derives, and its bad input."""

import math

import numpy as np
import pytest

from pyslick import shallow_water
from pyslick.studies import circular, floating as validation

REDUCED = 9.81 * 0.15                 # the paper's oil on water, m/s2
T_F = math.sqrt(1.0 / REDUCED)        # Eq. 10 for the 1 m column, s


@pytest.mark.parametrize("froude", [0.7, 1.0, 1.3])
def test_a_planar_release_slumps_at_the_speed_of_the_dam_break_with_a_front_condition(froude):
    # Released from rest, a rarefaction joins the column (c0 = sqrt(g' H)) to a uniform
    # layer behind the front: u1 = 2 (c0 - c1) and u1 = Fr c1, so the front moves at
    # 2 Fr c0 / (2 + Fr) until the rarefaction's reflection from the centre catches it.
    c0 = math.sqrt(REDUCED)
    run = shallow_water.release(1.0, 0.5, REDUCED, froude, 0.4 / c0, axisymmetric=False)
    slumping = run.time > 0.1 / c0
    speed = np.polyfit(run.time[slumping], run.half_length[slumping], 1)[0]
    assert speed / c0 == pytest.approx(2 * froude / (2 + froude), rel=1e-3)
    assert run.front_thickness[-1] == pytest.approx((2 / (2 + froude)) ** 2, rel=2e-3)


@pytest.mark.slow
@pytest.mark.parametrize("froude", [1.0, 1.3])
def test_a_planar_release_tends_to_the_similarity_solution(froude):
    run = shallow_water.release(1.0, 0.5, REDUCED, froude, 2000 * T_F, axisymmetric=False,
                                cells=200)
    assert run.amount == pytest.approx(1.0, rel=1e-12)
    k1 = run.half_length[-1] / (REDUCED * run.amount * run.time[-1] ** 2) ** (1 / 3)
    assert k1 == pytest.approx(validation.planar_k1(froude), rel=5e-3)
    xi = 0.5 * (run.nodes[1:] + run.nodes[:-1]) / run.nodes[-1]
    shape = run.thickness / run.front_thickness[-1]
    inner = xi < 0.9
    assert np.max(np.abs(shape - validation.similarity_shape(froude, xi))[inner]) < 0.02


@pytest.mark.slow
@pytest.mark.parametrize("froude", [1.0, 1.3])
def test_an_axisymmetric_release_tends_to_the_similarity_solution(froude):
    # The approach is slow and oscillating (the bore the front sends back; Grundy & Rottman
    # 1985): within 2 % at 2e4 t_f and 0.5 % at 2e5 t_f.
    run = shallow_water.release(1.0, 0.5, REDUCED, froude, 2e5 * T_F, cells=200)
    assert run.amount == pytest.approx(math.pi / 4, rel=1e-12)
    k1 = run.half_length / (REDUCED * run.amount * run.time**2) ** 0.25
    expected = circular.axisymmetric_k1(froude)
    assert k1[-1] == pytest.approx(expected, rel=5e-3)
    late = run.time > 2e4 * T_F
    assert np.max(np.abs(k1[late] / expected - 1)) < 0.02
    assert run.exponent(1e5 * T_F, 2e5 * T_F) == pytest.approx(0.5, abs=0.01)


@pytest.mark.slow
def test_the_paper_column_is_resolved_by_its_default_cells():
    # What the validation quotes, the exponent over 2-8 t_f and D(5 t_f), changes by less
    # than 1e-3 from 200 to 400 cells.
    coarse, fine = (shallow_water.release(1.0, 0.5, REDUCED, 1.0, 8 * T_F, cells=n)
                    for n in (200, 400))
    assert fine.exponent(2 * T_F, 8 * T_F) == pytest.approx(coarse.exponent(2 * T_F, 8 * T_F),
                                                            abs=1e-3)
    assert fine.at(5 * T_F) == pytest.approx(coarse.at(5 * T_F), rel=1e-3)


@pytest.mark.parametrize("change, message", [
    ({"froude": 2.0}, "froude must lie in (0, 2)"),
    ({"height": 0.0}, "height and half_width must be positive"),
    ({"end_time": -1.0}, "end_time past start_time"),
])
def test_bad_input_is_refused(change, message):
    arguments = dict(height=1.0, half_width=0.5, reduced_gravity=REDUCED, froude=1.0,
                     end_time=1.0) | change
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        shallow_water.release(**arguments)


@pytest.mark.parametrize("axisymmetric", [True, False])
def test_the_similarity_solution_taken_up_as_a_state_stays_on_it(axisymmetric):
    # At t0 the similarity solution's layer (h quadratic in r/l, u = r/(2t) or 2x/(3t),
    # front at Fr): from it, the model's front keeps to l = k1 (g' V t^2)^(1/4) (or
    # (g' A t^2)^(1/3)) to 4 t0.
    froude, amount, t0 = 1.0, 1.0, 5.0
    power, k1, shape = ((0.25, circular.axisymmetric_k1(froude), circular.axisymmetric_shape)
                        if axisymmetric else
                        (1 / 3, validation.planar_k1(froude), validation.similarity_shape))
    law = lambda t: k1 * (REDUCED * amount * t**2) ** power  # noqa: E731
    rate = 0.5 if axisymmetric else 2 / 3
    length = law(t0)
    nodes = np.linspace(0.0, length, 301)
    middle = 0.5 * (nodes[1:] + nodes[:-1])
    head = (rate * length / t0) ** 2 / (froude**2 * REDUCED)
    thickness = head * shape(froude, middle / length)
    run = shallow_water.spread(nodes, thickness, rate * nodes / t0, t0, REDUCED, froude, 4 * t0,
                               axisymmetric=axisymmetric)
    assert run.amount == pytest.approx(amount, rel=1e-5)
    assert np.max(np.abs(run.half_length / law(run.time) - 1)) < 1e-3


@pytest.mark.parametrize("nodes, thickness", [
    ([0.1, 0.2, 0.3], [0.1, 0.1]),     # not from the symmetry line
    ([0.0, 0.2, 0.1], [0.1, 0.1]),     # not rising
    ([0.0, 0.1, 0.2], [0.1, 0.0]),     # an empty cell
    ([0.0, 0.1, 0.2], [0.1]),          # a thickness short
])
def test_a_bad_state_is_refused(nodes, thickness):
    with pytest.raises(ValueError, match="nodes must rise from 0"):
        shallow_water.spread(np.array(nodes), np.array(thickness), np.zeros(3), 0.0, REDUCED,
                             1.0, 1.0)


def test_the_layer_is_kept_at_the_times_asked_for():
    end = 3 * T_F
    run = shallow_water.release(1.0, 0.5, REDUCED, 1.0, end, profile_times=(T_F, end, 9 * T_F))
    assert sorted(run.profiles) == [T_F, end]       # the time past the end is not reached
    nodes, thickness = run.profiles[end]
    assert np.array_equal(nodes, run.nodes) and np.array_equal(thickness, run.thickness)
    nodes, thickness = run.profiles[T_F]
    assert 2 * np.pi * np.sum(np.diff(nodes**2) / 2 * thickness) == pytest.approx(np.pi / 4,
                                                                                 rel=1e-12)
    assert nodes[-1] == pytest.approx(run.at(T_F), rel=1e-9)
