"""The floating slick's analysis: the similarity relation, the fits, and the paper's
workflow with the three models."""

import contextlib
import math
from pathlib import Path

import numpy as np
import pytest

from conftest import SMALL_CASE, write_case
import pyslick
from pyslick import analysis
from pyslick.studies import floating as validation, study
from pyslick.result import Result
from pyslick.convergence import grid_convergence


def test_similarity_coefficient_by_substitution():
    # The planar similarity solution, substituted back: u = 2x/(3t), h = h_c + x^2/(9 g t^2)
    # satisfies h_t + (u h)_x = 0 only with the area fixed, and the front condition
    # u_N = Fr sqrt(g h_N) then gives l = k1 (g A t^2)^(1/3) with k1^3 = 27 Fr^2/(24 - 4 Fr^2).
    g, area = 1.4715, 1.0
    for froude in (0.9, 1.19, math.sqrt(2)):
        k1 = analysis.planar_k1(froude)
        length = lambda t: k1 * (g * area * t**2) ** (1 / 3)  # noqa: E731
        for t in (1.0, 3.0):
            l = length(t)
            h_n = (2 * l / (3 * t)) ** 2 / (froude**2 * g)
            h_c = h_n - l**2 / (9 * g * t**2)
            x = np.linspace(0, l, 20001)
            h = h_c + x**2 / (9 * g * t**2)
            # Half the slick holds half the area.
            assert np.trapezoid(h, x) == pytest.approx(area / 2, rel=1e-6)
            assert h_c > 0
        # The shape the document compares with is h / h_N of this solution.
        xi = np.array([0.0, 0.5, 1.0])
        assert analysis.similarity_shape(froude, xi)[-1] == pytest.approx(1.0)
    assert analysis.planar_k1(math.sqrt(2)) == pytest.approx(1.5)
    assert analysis.planar_k1(1.19) == pytest.approx(1.28, abs=0.005)


def fake_result(k1=1.2, exponent=2 / 3, tmp_path=None):
    """A Result whose extent and D follow l = k1 (g' A t^2)^(1/3) t^(exponent - 2/3)."""
    t_f = 0.8244
    t = np.linspace(0.01, 8 * t_f, 400)
    g = 9.81 * 0.15
    half = k1 * (g * 1.0 * t**2) ** (1 / 3) * (t / t_f) ** (exponent - 2 / 3)
    values = {"symmetry": False, "oil_density": 850.0, "water_density": 1000.0,
              "gravity": 9.81, "column_height": 1.0, "column_width": 1.0,
              "spread_centre": 8.0}
    particles = {"phase": np.ones(100), "mass": np.full(100, 850.0 * 0.01)}
    return Result(name="fake", directory=Path(tmp_path or "."), time=t, diameter=2 * half,
                  left_front=8 - half, right_front=8 + half, extent=2 * half,
                  particles=particles, oil_particles=100, steps=400,
                  fay_diameter_final=0.0, wall_time=0.0,
                  summary={"case_values": values})


@pytest.mark.parametrize("k1,exponent", [(1.5, 2 / 3), (0.9, 0.8)])
def test_fit_recovers_exponent_and_coefficient(k1, exponent):
    fitted = analysis.fit(fake_result(k1, exponent))
    assert fitted.exponent_extent == pytest.approx(exponent, abs=1e-9)
    assert fitted.exponent_diameter == pytest.approx(exponent, abs=1e-9)
    if exponent == 2 / 3:
        assert fitted.k1_extent == pytest.approx(k1, rel=1e-9)
    assert fitted.window == (2.0, 8.0)


def test_observed_order():
    # Errors 0.4, 0.1, 0.025 against a limit of 1: second order.
    assert grid_convergence([0.04, 0.02, 0.01], [1.4, 1.1, 1.025]).order == pytest.approx(2.0)


@pytest.mark.parametrize("order", [0.5, 1.0, 2.0])
def test_the_ladder_recovers_the_limit_of_a_power_law(order):
    # u(h) = 3 - 0.7 h^p at h = 0.04, 0.02, 0.01: the limit 3, and the spacing with a
    # relative error of 1 % solves 0.7 h^p = 0.03.
    from pyslick.ladder import RunCost, target_for

    spacings = (0.04, 0.02, 0.01)
    u = grid_convergence(spacings, [3 - 0.7 * h**order for h in spacings])
    assert u.extrapolated == pytest.approx(3.0, rel=1e-12)
    runs = tuple(RunCost(h, "", 1.0, 1.0 / h, 1.0, None) for h in spacings)
    assert target_for("u", u, runs, 0.01).spacing_m == pytest.approx(
        (0.03 / 0.7) ** (1 / order), rel=1e-9)


def test_time_against_error_scales_resumed_runs_and_finds_the_pareto_front():
    def run(spacing, loop, steps, resumed, extent_scale):
        r = fake_result(tmp_path=None)
        r.extent = r.extent * extent_scale
        r.summary = {**r.summary, "steps": steps, "resumed_from_step": resumed,
                     "loop_time_s": loop, "threads": 1,
                     "case_values": {**r.summary["case_values"], "particle_spacing": spacing}}
        return r
    # To 8 t_f in 88 s: 5 t_f in 55 s. Resumed at step 300 of 400, 20 s for the last 100
    # steps: 80 s for all 400, 50 s to 5 t_f (the fake's t_f is 0.8244 s rounded).
    runs = {"coarse": run(0.04, 88.0, 400, 0, 0.8), "resumed": run(0.02, 20.0, 400, 300, 0.9),
            "slow": run(0.02, 200.0, 400, 0, 0.7), "fine": run(0.01, 400.0, 400, 0, 0.99)}
    assert analysis.loop_to(runs["coarse"], 5.0) == pytest.approx(55.0, rel=1e-4)
    assert analysis.loop_to(runs["resumed"], 5.0) == pytest.approx(50.0, rel=1e-4)
    limit = analysis.value_at(fake_result(), 5)
    costs = analysis.time_against_error(runs, ("coarse", "resumed", "slow", "fine", "none"),
                                          limit)
    assert [c.name for c in costs] == ["resumed", "coarse", "slow", "fine"]
    assert [c.error for c in costs] == pytest.approx([0.1, 0.2, 0.3, 0.01])
    # Slower and worse than "resumed": "coarse" and "slow" are off the front.
    assert [c.on_front for c in costs] == [True, False, False, True]


@pytest.mark.parametrize("long", [False, True])
def test_runs_of_hours_run_only_when_asked(monkeypatch, tmp_path, long):
    # Every run but the long one has finished; nothing is run unless --long asks, and an
    # unfinished long run is left out of the document's results.
    import pyslick.batch

    long_names = {r.name for r in validation.runs() if r.long}
    assert long_names == {"dx0.01"}
    monkeypatch.setattr(pyslick.batch, "is_finished",
                        lambda case, directory: directory.name not in long_names)
    submitted = []

    class Pool:
        def submit(self, function, groups, name, source, threads):
            submitted.append(name)
            raise SystemExit("stop here: the schedule is what this test checks")

    @contextlib.contextmanager
    def local_pool(workers, runs):
        yield Pool()

    monkeypatch.setattr(pyslick.batch, "local_pool", local_pool)
    monkeypatch.setattr(study, "load_result", lambda directory: directory.name)
    if long:
        with pytest.raises(SystemExit):
            validation.run_studies(tmp_path, long=True)
        assert submitted == ["dx0.01"]
    else:
        results = validation.run_studies(tmp_path)
        assert submitted == []
        assert "dx0.01" not in results and "floating" in results


FLOATING_SMALL = """
&scene tank_length = 16.0, column_centre = 8.0, spread_centre = 8.0, water = 'moving',
  water_depth = 1.5, particle_spacing = 0.1, symmetry = .true. /
&sph pressure_gradient = 'symmetric', renormalise_every = 0, density_diffusion = 0.1,
  av_alpha = 0.05, eos_b = 2.0e4 /
&time time_step = 0.0, cfl_number = 0.1 /
"""


CIRCULAR_SMALL = FLOATING_SMALL.replace(
    "&scene tank_length = 16.0, column_centre = 8.0, spread_centre = 8.0,",
    "&scene geometry = 'axisymmetric', tank_length = 8.5, column_centre = 0.5, "
    "spread_centre = 0.5,").replace("eos_b = 2.0e4 /", "eos_b = 2.0e4, variable_smoothing = .false. /")


@pytest.mark.slow
def test_paper_workflow_with_four_models(tmp_path):
    from pyslick.sweep import slick_run, sweep, write_model_comparison

    small = write_case(tmp_path, SMALL_CASE, "small.nml")
    floating_case = write_case(tmp_path, FLOATING_SMALL, "floating.nml")
    full = sweep(small, (0.7, 0.92), output_root=tmp_path / "runs", name="full", workers=1,
                 progress=False)
    reduced = sweep(small, (0.7, 0.92), output_root=tmp_path / "runs", name="reduced",
                    workers=1, progress=False, gravity_model="reduced")
    floating = slick_run("floating", tmp_path / "runs", threads=1, case=floating_case)
    assert floating.time[-1] == pytest.approx(0.8244, abs=1e-3)   # t_f of Eq. 10
    assert slick_run("floating", tmp_path / "runs", case=floating_case).wall_time == floating.wall_time
    circular_case = write_case(tmp_path, CIRCULAR_SMALL, "circular.nml")
    circular = slick_run("circular", tmp_path / "runs", threads=1, case=circular_case)
    assert circular.summary["case_values"]["geometry"] == "axisymmetric"
    assert circular.time[-1] == pytest.approx(0.8244, abs=1e-3)
    assert (tmp_path / "runs" / "paper-circular" / "circular" / "summary.json").is_file()
    with pytest.raises(ValueError, match="name must be one of floating, circular"):
        slick_run("square", tmp_path / "runs")
    files = write_model_comparison(full, reduced, floating, circular, tmp_path / "runs" / "models")
    table = (tmp_path / "runs" / "models" / "table2.md").read_text()
    assert "floating: D (m)" in table and "Fay planar (m)" in table
    assert "circular: D (m)" in table and "circular: extent (m)" in table
    assert "CR acts only at the tank's walls" in table
    # Eq. 10's t_f in the heading, not the last step's time a CFL step past it.
    assert "t_f = 0.8244 s (Eq. 10; g' = 1.4715 m/s2)" in table
    rows = [line for line in table.splitlines() if line.startswith("| 0.")]
    assert len(rows) == 2
    # The planar law at t_f: 2 x 1.5 (A h0)^(1/3) = 3 m for any density (g Delta t_f^2 = h0),
    # here at the run's last step, a fraction of a step past t_f.
    cells = rows[0].split("|")
    assert float(cells[8]) == pytest.approx(3.0, rel=2e-3)
    # The axisymmetric law at t_f, 2 x 1.14 (g' V t_f^2)^(1/4) = 2.146 m, beside the
    # circular slick's own D.
    assert float(cells[9]) == pytest.approx(2.146, rel=2e-3)
    assert float(cells[6]) == pytest.approx(circular.diameter_final, abs=1e-4)
    assert all(path.is_file() for path in files)


@pytest.mark.slow
def test_the_shallow_water_table_and_figure_of_a_small_planar_run(tmp_path):
    # The floating section's table and figure: the model of the run's release at Fr = 1
    # and at another Fr, then the run, as far as it went.
    case = write_case(tmp_path, FLOATING_SMALL.replace("cfl_number = 0.1 /",
                                                       "cfl_number = 0.1, end_time = 2.5 /"),
                      "floating.nml")
    result = pyslick.run(pyslick.Case.load(case).replace(output_root=str(tmp_path / "runs")),
                         quiet=True, threads=1)
    froudes = {"shallow water, Fr = 1": 1.0, "shallow water, Fr = 1.2": 1.2}
    text = "\n".join(analysis.shallow_water_table({"floating": result}, froudes))
    t_f = analysis.spill_of(result).t_f
    model = analysis.shallow_water_of(result, 1.0)
    assert not model.start_time and model.amount == pytest.approx(1.0)   # the 1 m column
    assert f"| shallow water, Fr = 1 | {2 * model.at(t_f):.3f} | {2 * model.at(2 * t_f):.3f} |" \
        in text
    faster = analysis.shallow_water_of(result, 1.2)
    assert faster.at(5 * t_f) > model.at(5 * t_f)
    assert f"| floating | {analysis.value_at(result, 1, 'diameter'):.3f} | " \
        f"{analysis.value_at(result, 2, 'diameter'):.3f} | - | - | - | - | - |" in text
    validation._plot_spread({"floating": result}, analysis.spill_of(result),
                            tmp_path / "spread.png", froudes)
    assert (tmp_path / "spread.png").is_file()
