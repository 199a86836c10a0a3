"""The D(t) figure says what each run is: its model, the end of its phase t_f (Eq. 10,
whatever end_time the run had), the paper's numbers only beside the paper's scene, and
differences between runs in a panel of their own that hides no curve."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pyslick import paper
from pyslick.result import Result

PAPER_VALUES = {"column_height": 1.0, "column_width": 1.0, "oil_density": 850.0,
                "water_density": 1000.0, "gravity": 9.81, "geometry": "planar"}


def _result(name: str, water: str, end: float, diameter_rate: float, geometry="planar",
            gravity_model="full", oil_density=850.0) -> Result:
    time = np.linspace(0.0, end, 41)
    values = dict(PAPER_VALUES, geometry=geometry, oil_density=oil_density)
    law = "planar" if water == "moving" and geometry == "planar" else "axisymmetric"
    return Result(name=name, directory=Path("."), time=time, diameter=1.0 + diameter_rate * time,
                  left_front=-0.5 - time, right_front=0.5 + time, extent=1.0 + time,
                  particles={}, oil_particles=100, steps=10, fay_diameter_final=2.0,
                  wall_time=1.0,
                  summary={"water": water, "restitution": 0.92, "gravity_model": gravity_model,
                           "fay_law": law, "case_values": values})


def _legend(ax) -> list[str]:
    return [text.get_text() for text in ax.get_legend().get_texts()]


def _vertical_lines(ax) -> list[float]:
    return [line.get_xdata()[0] for line in ax.lines
            if len(line.get_xdata()) == 2 and line.get_xdata()[0] == line.get_xdata()[1]]


def test_a_floating_run_past_its_phase_is_labelled_by_its_model_and_its_own_t_f():
    floating = _result("floating", "moving", end=1.0, diameter_rate=1.2)
    ax = floating.plot()
    labels = _legend(ax)
    assert labels[0].startswith("SPH, floating slick: D(1 s)")
    assert not any("CR =" in label or label.startswith("paper") for label in labels)
    assert any(label.startswith("Fay, planar law") for label in labels)
    t_f = np.sqrt(1.0 / (9.81 * 0.15))
    assert floating.phase_end_time == pytest.approx(t_f, rel=1e-12)
    assert _vertical_lines(ax) == [pytest.approx(t_f, rel=1e-12)]


def test_the_papers_numbers_stand_at_its_t_f_beside_its_scene_only():
    rigid = _result("cr092", "none", end=1.0, diameter_rate=6.0)
    ax = rigid.plot()
    markers = [line for line in ax.lines if line.get_label().startswith("paper")]
    assert [line.get_xdata()[0] for line in markers] == [paper.PHASE_END_TIME] * 2
    assert _legend(ax)[0].startswith("SPH, CR = 0.92, full g")
    heavy = _result("heavy", "none", end=1.0, diameter_rate=3.0, oil_density=950.0)
    assert not paper.is_paper_scene(heavy)
    assert not any(label.startswith("paper") for label in _legend(heavy.plot()))


def test_differences_between_runs_are_a_panel_named_by_the_first_run():
    from pyslick.plot import plot_diameter

    full = _result("full", "none", end=0.8244, diameter_rate=7.0)
    reduced = _result("reduced", "none", end=0.8244, diameter_rate=3.0, gravity_model="reduced")
    ax = plot_diameter([full, reduced])
    assert ax.child_axes == []       # no inset over the curves
    panels = [other for other in ax.figure.axes if other is not ax]
    assert len(panels) == 1
    panel = panels[0]
    assert panel.get_title() == "D minus D of SPH, CR = 0.92, full g"
    assert panel.get_ylabel() == "difference (m)"
    curve = panel.lines[1]
    np.testing.assert_allclose(curve.get_ydata(), -4.0 * reduced.time, atol=1e-12)
    close = _result("close", "none", end=0.8244, diameter_rate=7.01)
    panel = [other for other in plot_diameter([full, close]).figure.axes if other is not ax][-1]
    assert panel.get_ylabel() == "difference (cm)"
