"""Fuzzing the case reader and pyslick.run's arguments: whatever the input, one clear line
with a documented status or exception, never a crash, a traceback or stray output.

The reader is driven in-process through the extension's `check` (the executable's own
reader), so thousands of inputs cost seconds; a crash there would take pytest down."""

from __future__ import annotations

import math
import re
import subprocess

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import pyslick
from conftest import CASES, run_executable, write_case
from pyslick.case import _text, case_variables

PAPER_CASE = (CASES / "cr092.nml").read_bytes()
READER_STATUSES = {0, 3, 4, 5}
FUZZ = settings(max_examples=400, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture])


def check_bytes(api, tmp_path, data: bytes) -> tuple[int, str]:
    path = tmp_path / "fuzz.nml"
    path.write_bytes(data)
    status, message = api.check(str(path), "fuzz.nml")
    return int(status), _text(message)


def assert_clear(status: int, message: str) -> None:
    assert status in READER_STATUSES, (status, message)
    if status:
        assert message.startswith("fuzz.nml: ") and "\n" not in message.strip()
        assert message.isprintable(), message
    else:
        assert message.strip() == ""


@FUZZ
@given(data=st.binary(max_size=2000))
def test_random_bytes(api, tmp_path, data):
    assert_clear(*check_bytes(api, tmp_path, data))


@FUZZ
@given(cut=st.integers(0, len(PAPER_CASE)))
def test_truncated_paper_case(api, tmp_path, cut):
    assert_clear(*check_bytes(api, tmp_path, PAPER_CASE[:cut]))


@FUZZ
@given(position=st.integers(0, len(PAPER_CASE)), junk=st.binary(min_size=1, max_size=20))
def test_junk_inserted_into_the_paper_case(api, tmp_path, position, junk):
    data = PAPER_CASE[:position] + junk + PAPER_CASE[position:]
    assert_clear(*check_bytes(api, tmp_path, data))


NAMES = sorted(case_variables())
VALUES = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-10**30, 10**30).map(str),
    st.text(alphabet=st.characters(min_codepoint=32, max_codepoint=126), max_size=30),
    st.sampled_from(["NaN", "Inf", "-Inf", "+Infinity", "1e400", "-1e400", ".true.", "'x'",
                     "''", "1,2,3", "3*1.0", "1.0d0", "(1.0, 2.0)", "-0.0", "0"]),
)


@FUZZ
@given(name=st.sampled_from(NAMES), value=VALUES)
def test_any_value_for_any_variable(api, tmp_path, name, value):
    group = case_variables()[name]
    text = f"&{group}\n  {name} = {value}\n/\n"
    status, message = check_bytes(api, tmp_path, text.encode())
    assert_clear(status, message)
    if status:
        # The message names the group at fault: this one, or another whose default the
        # value took away (gravity = 0 leaves &time end_time without one); a value "/"
        # ends the group early, and what follows is then outside any group.
        assert re.search(r"&[a-z]+", message) or "outside any namelist group" in message


REAL_SIZES = ["tank_length", "tank_height", "column_width", "column_height",
              "particle_spacing", "oil_density", "water_density", "eos_b", "end_time",
              "particle_radius", "density_tolerance", "courant_limit"]


@pytest.mark.parametrize("name", REAL_SIZES)
@pytest.mark.parametrize("value", ["NaN", "Inf", "-Inf", "0.0", "-1.0", "-1e300"])
def test_sizes_must_be_finite_and_positive(api, tmp_path, name, value):
    group = case_variables()[name]
    status, message = check_bytes(api, tmp_path, f"&{group} {name} = {value} /".encode())
    assert status == 5, message
    assert f"&{group}: {name}" in message and "allowed" in message


@pytest.mark.parametrize("text,words", [
    ("&boundary plane_count = 1, plane_x(17) = 1.0 /", ["plane_x", "index 1 to 16"]),
    ("&boundary plane_x(0) = 1.0 /", ["plane_x", "index 1 to 16"]),
    ("&sph renormalise_every = 99999999999999 /", ["renormalise_every", "an integer"]),
    ("&scene column_centre = 0.2 /", ["column_centre", "inside"]),
    ("&scene column_centre = -5.0 /", ["column_centre", "inside"]),
    ("&scene plane_level = 2.0 /", ["plane_level", "tank_height"]),
    ("&scene water = 'static', particle_spacing = 1e-4 /", ["at most 5e7"]),
    ("&scene particle_spacing = 2.0 /", ["particle_spacing", "column_width"]),
    ("&time time_step = 1e-12 /", ["time_step", "1e9 steps"]),
    ("&checks min_neighbours = 10, max_neighbours = 5 /", ["max_neighbours"]),
    ("&output checkpoint_every = -3 /", ["checkpoint_every"]),
])
def test_named_bad_values(api, tmp_path, text, words):
    status, message = check_bytes(api, tmp_path, text.encode())
    assert status in (4, 5), message
    for word in words:
        assert word in message, message


def test_huge_file_is_refused_unread(api, tmp_path):
    data = b"! a comment\n" * 200_000 + b"&scene tank_length = 20.0 /\n"
    status, message = check_bytes(api, tmp_path, data)
    assert status == 4 and "at most 1048576" in message


def test_directory_as_case_file(api, tmp_path):
    status, message = api.check(str(tmp_path), "somewhere")
    assert int(status) == 3 and "cannot read the case file" in _text(message)


def test_executable_on_binary_file_prints_one_line(executable, tmp_path):
    case = tmp_path / "binary.nml"
    case.write_bytes(bytes(range(256)) * 4)
    completed = run_executable(executable, case, tmp_path)
    assert completed.returncode == 4
    assert completed.stdout == ""
    assert len(completed.stderr.strip().splitlines()) == 1
    assert "Fortran runtime error" not in completed.stderr
    assert not (tmp_path / "runs").exists()


RUN_ARGUMENTS = [
    (dict(cr="abc"), "restitution"),
    (dict(cr=None), "override cr=None"),
    (dict(cr={"a": 1}), "override cr="),
    (dict(cr=math.nan), "got NaN"),
    (dict(cr=math.inf), "got Inf"),
    (dict(cr=True), "a real number"),
    (dict(series_every=1.5), "an integer"),
    (dict(run_name="a/b"), "run_name"),
    (dict(end_time=-1.0), "end_time"),
    (dict(threads=0), "threads=0"),
    (dict(threads="2"), "threads='2'"),
    (dict(particle_spacing=0), "particle_spacing"),
    (dict(crr=0.5), "unknown case variable 'crr'"),
]


@pytest.mark.parametrize("arguments,words", RUN_ARGUMENTS,
                         ids=[str(a) for a, _ in RUN_ARGUMENTS])
def test_run_arguments(small_case, tmp_path, arguments, words):
    with pytest.raises(pyslick.CaseError, match=None) as caught:
        pyslick.run(small_case, quiet=True, output_root=str(tmp_path / "runs"), **arguments)
    assert words in str(caught.value)
    assert caught.value.status in (4, 5)
    assert not (tmp_path / "runs").exists()


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(value=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(),
                       st.text(max_size=10), st.booleans(), st.none()))
def test_run_restitution_of_any_type(small_case, tmp_path, value):
    assume(not (isinstance(value, float) and 0.0 <= value <= 1.0))
    assume(not (isinstance(value, int) and not isinstance(value, bool) and 0 <= value <= 1))
    with pytest.raises(pyslick.CaseError):
        pyslick.run(small_case, quiet=True, output_root=str(tmp_path / "runs"), cr=value)


def test_command_line_reports_bad_case_file_without_traceback(tmp_path):
    import sys
    case = write_case(tmp_path, "&scene tank_length = NaN /\n")
    completed = subprocess.run([sys.executable, "-m", "pyslick", "run", str(case)],
                               capture_output=True, text=True, cwd=tmp_path)
    assert completed.returncode == 5
    assert completed.stderr.strip().splitlines() == [
        f"pyslick: error: {case}: &scene: tank_length is out of range; "
        "allowed: a finite tank_length > 0, got NaN"]
