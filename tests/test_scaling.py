"""The moving water's numerics in the flow's own scales (slick_case's scaled_eos_b): the
sound speed from the buoyancy velocity sqrt(Delta g h0) and the Mach number, raised where
the water at rest would be compressed past max_compression; the tank and the end time
from the column, the hydrostatic split's depth from the particle spacing. Each value against its formula, computed here independently."""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import CASES, run_executable, write_case
from pyslick.case import effective_case

GAMMA, G, RHO_W = 7.0, 9.81, 1000.0


def _effective(tmp_path, oil_density=850.0):
    text = (CASES / "floating.nml").read_text()
    assert "oil_density = 850.0" in text
    case = write_case(tmp_path, text.replace("oil_density = 850.0", f"oil_density = {oil_density}"))
    return effective_case(case)


def _compression(b: float, depth: float) -> float:
    """rho/rho0 - 1 at `depth` in a Tait fluid at rest: dP/dd = rho g, rho = rho0 (1 +
    P/B)^(1/gamma), integrated in closed form."""
    power = 1.0 - 1.0 / GAMMA
    return (1.0 + power * RHO_W * G * depth / b) ** (1.0 / (GAMMA - 1.0)) - 1.0


def test_the_paper_oil_takes_its_sound_speed_from_the_mach_number(tmp_path):
    case = _effective(tmp_path)
    speed = math.sqrt(0.15 * G * 1.0) / 0.1
    assert case["sph"]["eos_b"] == pytest.approx(RHO_W * speed**2 / GAMMA, rel=1e-12)
    assert _compression(case["sph"]["eos_b"], 3.0) < 0.15
    assert case["scene"]["tank_length"] == 16.0 and case["scene"]["column_centre"] == 8.0
    assert case["time"]["end_time"] == pytest.approx(8 * math.sqrt(1.0 / (0.15 * G)),
                                                     rel=1e-12)


@pytest.mark.parametrize("oil_density", [950.0, 980.0])
def test_a_heavy_oil_gets_the_sound_speed_its_water_can_bear(tmp_path, oil_density):
    case = _effective(tmp_path, oil_density=oil_density)
    b = case["sph"]["eos_b"]
    delta = (RHO_W - oil_density) / RHO_W
    assert RHO_W * (math.sqrt(delta * G) / 0.1) ** 2 / GAMMA < b
    assert _compression(b, 3.0) == pytest.approx(0.15, rel=1e-12)


def test_another_column_scales_the_tank_depth_and_end(tmp_path):
    text = (CASES / "floating.nml").read_text().replace(
        "particle_spacing = 0.02", "particle_spacing = 0.04\n  column_height = 2.0")
    case = effective_case(write_case(tmp_path, text))
    assert case["scene"]["tank_length"] == 32.0 and case["scene"]["column_centre"] == 16.0
    assert case["scene"]["water_depth"] == 6.0
    assert case["time"]["end_time"] == pytest.approx(8 * math.sqrt(2.0 / (0.15 * G)),
                                                     rel=1e-12)
    # The buoyancy velocity grows as sqrt(h0), and so would c0; at 6 m the water's
    # compression bounds it.
    assert _compression(case["sph"]["eos_b"], 6.0) <= 0.15 * (1 + 1e-12)
    # The hydrostatic split reaches 3 particle spacings under the water level.
    assert case["sph"]["hydrostatic_split"] == pytest.approx(0.12, rel=1e-12)


def test_a_stated_split_is_kept_and_the_rigid_plane_has_none(tmp_path):
    stated = (CASES / "floating.nml").read_text().replace("&sph\n", "&sph\n  hydrostatic_split = 0.2\n")
    assert effective_case(write_case(tmp_path, stated))["sph"]["hydrostatic_split"] == 0.2
    assert effective_case(CASES / "cr092.nml")["sph"]["hydrostatic_split"] == 0.0


def test_a_stated_b_and_the_paper_scene_keep_their_values(tmp_path):
    stated = (CASES / "floating.nml").read_text().replace("&sph\n", "&sph\n  eos_b = 2.0e4\n")
    assert effective_case(write_case(tmp_path, stated, "stated.nml"))["sph"]["eos_b"] == 2.0e4
    paper = effective_case(CASES / "cr092.nml")
    assert paper["sph"]["eos_b"] == 0.85e5
    assert paper["scene"]["tank_length"] == 20.0 and paper["scene"]["column_centre"] == 10.0


def test_the_spills_study_changes_only_the_oil_the_column_and_its_resolution():
    from pyslick.studies import spills

    runs = spills.runs()
    assert len(runs) == len(spills.SPILLS) * len(spills.RESOLUTIONS)
    assert {r.name for r in runs if r.long} == {spills.run_name(o, h, 50.0)
                                                for o, h in spills.SPILLS}
    for run in runs:
        changes = run.overrides
        assert set(changes) == {"oil_density", "column_height", "column_width",
                                "particle_spacing", "profile_every"}
        assert changes["column_width"] == changes["column_height"]
        assert changes["column_height"] / changes["particle_spacing"] in spills.RESOLUTIONS
    assert spills.spread([1.0, 1.1, float("nan")]) == pytest.approx(0.1 / 1.05, rel=1e-14)
    assert math.isnan(spills.spread([1.0]))


#: A deep tank at rest: 0.2 m of oil 980 on 3 m of moving water, 1 m wide, the floating
#: slick's numerics (B from the compression's bound).
TANK_AT_REST = """
&scene tank_length = 1.0, column_width = 1.0, column_height = 0.2, water = 'moving',
  water_depth = 3.0, particle_spacing = 0.04 /
&fluid oil_density = 980.0 /
&sph pressure_gradient = 'symmetric', renormalise_every = 0, density_diffusion = 0.1,
  av_alpha = 0.02, hydrostatic_split = {split} /
&time time_step = 0.0, cfl_number = 0.1, end_time = 3.0 /
&output series_every = 1000, progress = .false., run_name = '{name}' /
"""


@pytest.mark.slow
def test_a_thinner_hydrostatic_split_settles_a_deep_tank_at_rest(executable, tmp_path):
    # Why cases/floating.nml takes the split at 3 dx (docs/model.md, "The floating slick"):
    # the pressure the sums keep below the split, rho g 2D/3, stirs water at rest. With
    # none the water moves at 0.028 m/s rms, with D = 0.3 m at 0.014 and with D = 3 dx =
    # 0.12 m at 0.0034, against the heavy oil's buoyancy velocity of 0.2-0.44 m/s.
    import pyslick

    rms = {}
    for split in (0.0, 0.3, 0.12):
        name = f"split{split:g}"
        case = write_case(tmp_path, TANK_AT_REST.format(split=split, name=name), f"{name}.nml")
        completed = run_executable(executable, case, tmp_path)
        assert completed.returncode == 0, completed.stderr
        p = pyslick.load_result(tmp_path / "runs" / name).particles
        water = (p["fixed"] == 0) & (p["phase"] == 2)
        rms[split] = float(np.sqrt(np.mean(p["vx"][water] ** 2 + p["vy"][water] ** 2)))
    assert rms[0.3] < 0.6 * rms[0.0]
    assert rms[0.12] < 0.4 * rms[0.3]
    assert rms[0.12] < 0.005
