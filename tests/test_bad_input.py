"""Bad input: one clear line naming file, group and variable; a documented exit status
from the executable, the same message as an exception from Python, no traceback."""

import re
import subprocess
import sys
import time

import numpy as np
import pytest

import pyslick
from conftest import CASES, ROOT, run_executable, write_case

BAD_CASES = [
    # (name, case text, exit status, words the message must contain)
    ("unknown_variable", "&scene particle_spacingg = 0.02 /", 4,
     ["&scene", 'unknown variable "particle_spacingg"', 'did you mean "particle_spacing"?']),
    ("unknown_variable_part", "&sph alpha = 0.1 /", 4, ['did you mean "av_alpha"?']),
    ("unknown_group", "&scenery tank_length = 20.0 /", 4,
     ["unknown group &scenery", 'did you mean "scene"?']),
    ("wrong_type_real", "&scene particle_spacing = abc /", 4,
     ["&scene", '"particle_spacing"', "abc", "a real number"]),
    ("wrong_type_integer", "&sph renormalise_every = 1.5 /", 4,
     ["&sph", '"renormalise_every"', "an integer"]),
    ("unquoted_string", "&scene water = static /", 4, ["&scene", '"water"', "quoted string"]),
    ("wrong_type_logical", "&sph laminar_viscosity = 3 /", 4,
     ["&sph", '"laminar_viscosity"', "logical"]),
    ("unclosed_group", "&time time_step = 1e-4", 4, ["&time", 'no closing "/"']),
    ("stray_text", "time_step = 1e-4", 4, ["outside any namelist group"]),
    ("unnamed_group", "&sph av_alpha = 0.1 / &: x = 1 /", 4,
     ["outside any namelist group", '"&:']),
    ("restitution_above_one", "&boundary restitution = 1.5 /", 5,
     ["&boundary", "restitution", "0 <= restitution <= 1", "1.5"]),
    ("negative_restitution", "&boundary restitution = -0.1 /", 5, ["restitution"]),
    ("interface_diffusion_above_one", "&sph interface_diffusion = 2.0 /", 5,
     ["&sph", "interface_diffusion", "0 <= interface_diffusion <= 1", "2.0"]),
    ("hydrostatic_split_without_water", "&sph hydrostatic_split = 0.3 /", 5,
     ["&sph", "hydrostatic_split", "water = 'moving' only", "no water to split"]),
    ("split_in_dx_without_water", "&sph hydrostatic_split_in_dx = 3.0 /", 5,
     ["&sph", "hydrostatic_split_in_dx", "water = 'moving' only"]),
    ("negative_hydrostatic_split",
     "&scene water = 'moving' / &sph hydrostatic_split = -0.3 /", 5,
     ["&sph", "hydrostatic_split", ">= 0", "-0.3"]),
    ("hydrostatic_split_below_the_water",
     "&scene water = 'moving', water_depth = 3.0 / &sph hydrostatic_split = 3.5 /", 5,
     ["&sph", "hydrostatic_split", "<= water_depth", "3.5"]),
    ("zero_spacing", "&scene particle_spacing = 0.0 /", 5,
     ["&scene", "particle_spacing", "> 0"]),
    ("too_coarse_for_sph", "&scene particle_spacing = 0.7 /", 5,
     ["&scene", "particle_spacing", "at least 2 particles across the column", "0.7"]),
    # 0.5 m: two particles across the paper's column each way, which passed and then
    # stopped for want of neighbours; 0.34 m (three) stopped at 0.66 s; 0.25 m (four) runs.
    ("too_few_along_the_column", "&scene particle_spacing = 0.5 /", 5,
     ["&scene", "particle_spacing", "at least 4 particles along the column's longer side",
      "0.5"]),
    ("column_outside_tank", "&scene column_centre = 19.8 /", 5,
     ["&scene", "column_centre", "inside 0 <= x <= tank_length"]),
    ("column_above_tank", "&scene column_height = 1.2 /", 5,
     ["&scene", "column_height", "tank_height"]),
    ("unknown_choice", "&fluid gravity_model = 'half' /", 5,
     ["&fluid", "gravity_model", "'full', 'reduced'"]),
    ("unknown_kernel", "&sph kernel = 'gaussian' /", 5, ["&sph", "kernel", "'wendland_c2'"]),
    ("unknown_negative_pressure", "&sph negative_pressure = 'clipped' /", 5,
     ["&sph", "negative_pressure", "'kept', 'zero'"]),
    ("negative_time_step", "&time time_step = -1e-4 /", 5, ["&time", "time_step"]),
    ("sinking_oil_reduced", "&fluid oil_density = 1100.0, gravity_model = 'reduced' /", 5,
     ["&fluid", "oil_density", "floating"]),
    ("no_end_time", "&fluid oil_density = 1100.0 /", 5, ["&time", "end_time", "Eq. 10"]),
    ("sinking_oil_on_moving_water", "&scene water = 'moving' /\n&fluid oil_density = 1000.0 /",
     5, ["&fluid", "oil_density", "oil_density < water_density", "floating"]),
    ("water_too_soft", "&scene water = 'moving' /\n&sph eos_b = 5000.0 /", 5,
     ["&sph", "eos_b", "compresses the water at rest", "water_depth", "max_compression",
      "mach_number"]),
    ("mach_number_above_one", "&scene water = 'moving' /\n&sph mach_number = 2.0 /", 5,
     ["&sph", "mach_number", "<= 1", "2.0"]),
    ("end_in_t_f_not_positive", "&time end_time_in_t_f = 0.0 /", 5,
     ["&time", "end_time_in_t_f", "> 0"]),
    ("too_many_particles", "&scene particle_spacing = 1e-5 /", 5,
     ["&scene", "particle_spacing", "at most 5e7"]),
    ("zero_normal", "&boundary plane_count = 1, plane_normal_x(1) = 0.0 /", 5,
     ["&boundary", "plane_normal_x(1)"]),
    ("water_under_the_draft", "&scene water = 'moving', water_depth = 0.8 /", 5,
     ["&scene", "water_depth", "draft", "bottom", "0.87"]),
    ("column_wider_than_tank", "&scene column_width = 25.0 /", 5,
     ["&scene", "column_width", "tank_length"]),
    ("water_above_the_tank", "&scene water = 'moving', water_depth = 3.0, tank_height = 2.5 /",
     5, ["&scene", "water_depth", "tank_height"]),
    ("oil_above_the_tank", "&scene water = 'moving', water_depth = 3.0, tank_height = 3.1 /",
     5, ["&scene", "tank_height", "top of the oil"]),
    ("symmetry_on_the_plane", "&scene symmetry = .true. /", 5,
     ["&scene", "symmetry", "water = 'moving'"]),
    ("axisymmetric_without_the_axis", "&scene water = 'moving', geometry = 'axisymmetric' /",
     5, ["&scene", "geometry", "symmetry = .true."]),
    ("unknown_geometry", "&scene geometry = 'spherical' /", 5,
     ["&scene", "geometry", "'planar'", "'axisymmetric'"]),
    ("reduced_gravity_on_water", "&scene water = 'moving' /\n&fluid gravity_model = 'reduced' /",
     5, ["&fluid", "gravity_model", "buoyancy"]),
]


@pytest.mark.parametrize("name,text,status,words", BAD_CASES, ids=[c[0] for c in BAD_CASES])
def test_executable_reports_bad_case(executable, tmp_path, name, text, status, words):
    case = write_case(tmp_path, text + "\n", f"{name}.nml")
    completed = run_executable(executable, case, tmp_path)
    assert completed.returncode == status
    lines = completed.stderr.strip().splitlines()
    assert len(lines) == 1, completed.stderr
    assert lines[0].startswith(f"slick_sph: error: {case}:")
    for word in words:
        assert word in lines[0]
    assert "Fortran runtime error" not in completed.stderr + completed.stdout
    assert not (tmp_path / "runs").exists()


@pytest.mark.parametrize("name,text,status,words", BAD_CASES, ids=[c[0] for c in BAD_CASES])
def test_python_raises_the_same_message(executable, tmp_path, name, text, status, words):
    case = write_case(tmp_path, text + "\n", f"{name}.nml")
    expected = run_executable(executable, case, tmp_path).stderr.strip()
    with pytest.raises(pyslick.CaseError) as caught:
        pyslick.run(case)
    assert caught.value.status == status
    assert f"slick_sph: error: {caught.value}" == expected


def test_missing_file(executable, tmp_path):
    missing = tmp_path / "nowhere.nml"
    completed = run_executable(executable, missing, tmp_path)
    assert completed.returncode == 3
    assert completed.stderr.strip() == f"slick_sph: error: {missing}: no such case file"
    with pytest.raises(pyslick.CaseError, match="no such case file"):
        pyslick.run(missing)


@pytest.mark.parametrize("arguments, what", [
    ([], "no case file given"), (["a.nml", "b.nml"], "one case file only"),
    (["--resum", "a.nml"], "unknown option --resum"), (["--version"], "unknown option --version"),
    (["--resume", "a.nml", "b.nml"], "one case file only"),
    (["--resume", "--overwrite", "a.nml"], "--resume goes on from a run, --overwrite replaces")])
def test_usage_without_argument(executable, arguments, what):
    completed = subprocess.run([str(executable), *arguments], capture_output=True, text=True)
    assert completed.returncode == 2
    assert completed.stderr.startswith(f"slick_sph: error: {what}")
    assert "usage: slick_sph [--resume | --overwrite] CASE.nml" in completed.stderr
    assert len(completed.stderr.strip().splitlines()) == 1


def test_unknown_override_names_the_variable(small_case):
    # An unknown name is a syntax error, as in a file (status 4), with a suggestion.
    with pytest.raises(pyslick.CaseError, match="unknown case variable 'crr'.*did you mean "
                       "'cr'") as raised:
        pyslick.run(small_case, crr=0.5)
    assert raised.value.status == 4
    completed = subprocess.run([sys.executable, "-m", "pyslick", "run", str(small_case),
                                "--set", "time_stepp=1e-4"], capture_output=True, text=True)
    assert completed.returncode == 4 and "did you mean 'time_step'" in completed.stderr


def test_help_of_the_executable(executable):
    completed = subprocess.run([str(executable), "--help"], capture_output=True, text=True)
    assert completed.returncode == 0
    assert completed.stdout.startswith("usage: slick_sph [--resume | --overwrite] CASE.nml")
    assert "README.md" in completed.stdout


def test_bad_override_value_is_checked_by_the_solver_and_named(small_case, tmp_path):
    # The file says nothing wrong: the error names the override that did, as given.
    with pytest.raises(pyslick.CaseError) as caught:
        pyslick.run(small_case, cr=2.0)
    assert str(caught.value) == (f"{small_case}, override cr=2.0: &boundary: restitution is "
                                 "out of range; allowed: 0 <= restitution <= 1, got 2.00000")
    assert caught.value.status == 5
    for arguments, status, words in (
            (["--set", "cr=abc"], 4, "override cr=abc: &boundary: bad value for "
             "\"restitution\": 'abc'"),
            (["--set", "restitution=-1"], 5, "override restitution=-1: &boundary: "
             "restitution is out of range")):
        completed = subprocess.run([sys.executable, "-m", "pyslick", "run", str(small_case),
                                    *arguments, "--quiet"], capture_output=True, text=True,
                                   cwd=tmp_path)
        assert completed.returncode == status, completed.stderr
        lines = completed.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith(f"pyslick: error: {small_case}, {words}"), lines
    # An override the error is not about is not blamed.
    with pytest.raises(pyslick.CaseError) as other:
        pyslick.run(write_case(tmp_path, "&boundary restitution = 1.5 /\n"), time_step=1e-4)
    assert ", override time_step" not in str(other.value) and "restitution" in str(other.value)


def test_command_line_prints_one_line_and_no_traceback(tmp_path):
    case = write_case(tmp_path, "&boundary restitution = 1.5 /\n")
    completed = subprocess.run([sys.executable, "-m", "pyslick", "run", str(case)],
                               capture_output=True, text=True, cwd=tmp_path)
    assert completed.returncode == 5
    assert "Traceback" not in completed.stderr
    assert completed.stderr.strip().splitlines() == [
        f"pyslick: error: {case}: &boundary: restitution is out of range; "
        "allowed: 0 <= restitution <= 1, got 1.50000"]


def test_unwritable_output_directory(executable, tmp_path):
    blocker = tmp_path / "blocked"
    blocker.write_text("a file where the output root should be")
    case = write_case(tmp_path, f"&output output_root = '{blocker}' /\n&time end_time = 0.01 /\n")
    completed = run_executable(executable, case, tmp_path)
    assert completed.returncode == 6
    assert "cannot create the run directory" in completed.stderr


def test_readme_status_table_is_the_solvers():
    # The README's table of exit statuses shows the solver's one table (slick_status):
    # every code with its meaning, and nothing else.
    from pyslick.errors import STATUSES

    readme = (ROOT / "README.md").read_text()
    rows = {}
    for line in readme.splitlines():
        # Markdown cells split at the pipes that are not escaped (\| is a pipe in a cell).
        cells = [cell.strip().replace("\\|", "|")
                 for cell in re.split(r"(?<!\\)\|", line.strip().strip("|"))]
        if len(cells) == 3 and cells[0].isdigit():
            rows[int(cells[0])] = cells[1].replace("`", "")
    assert rows == {code: meaning for code, meaning in STATUSES.values()}


def test_every_command_and_argument_has_help():
    import argparse

    from pyslick.__main__ import parser

    top = parser()
    assert "``" not in top.description
    commands = next(a for a in top._actions if isinstance(a, argparse._SubParsersAction))
    for name in commands.choices:
        assert name in top.description, name
    for name, command in commands.choices.items():
        for action in command._actions:
            if action.dest == "help":
                continue
            assert action.help, f"python -m pyslick {name}: {action.dest} has no help"


#: The shipped cases whose first steps take seconds (60,000 particles and more): slow.
HEAVY_CASES = ("floating.nml", "circular.nml")


@pytest.mark.parametrize("path", [pytest.param(path, marks=pytest.mark.slow)
                                  if path.name in HEAVY_CASES else path
                                  for path in sorted(CASES.glob("*.nml"))],
                         ids=lambda p: p.name)
def test_every_shipped_case_steps(path, tmp_path):
    """Each shipped case is accepted and takes its first 2 ms (15-20 steps) without a warning
    or a diagnosis, every value finite, every particle it set up still there."""
    from pyslick.case import Case

    case = Case.load(path).replace(end_time=2e-3, output_root=str(tmp_path), progress=False)
    result = pyslick.run(case, threads=1)
    summary = result.summary
    assert summary["status"] == "completed"
    assert summary["warning"] == "" and summary["diagnosis"] == ""
    assert summary["end_time_s"] >= 2e-3 and summary["steps"] >= 10
    particles = np.loadtxt(result.directory / "particles.csv", delimiter=",", skiprows=1)
    assert np.all(np.isfinite(particles))
    assert len(particles) == summary["oil_particles"] + summary["water_particles"]
    # The phases by name, the oil the one D is of: its particles are the oil's count.
    assert result.phases[result.spreading_phase - 1] == "oil"
    assert np.count_nonzero(result.particles["phase"] == result.spreading_phase) \
        == summary["oil_particles"]
    assert set(np.unique(result.particles["phase"])) <= set(range(1, len(result.phases) + 1))
    with pytest.raises(ValueError, match="no phase 'gas'; the run has oil"):
        result.phase_number("gas")
    # Fay's law of the scene, by hand: a floating slick's section spreads by the planar
    # law, D = 2 x 1.5 (g' A t^2)^(1/3); the circular slick and the paper's rigid plane
    # are compared with the axisymmetric Eq. 8, D = 2 x 1.14 (g' V t^2)^(1/4).
    values, t = result.summary["case_values"], summary["end_time_s"]
    reduced = values["gravity"] * (1 - values["oil_density"] / values["water_density"])
    area = values["column_width"] * values["column_height"]
    planar = 2 * 1.5 * (reduced * area * t**2) ** (1 / 3)
    axisymmetric = 2 * 1.14 * (reduced * np.pi / 4 * values["column_width"] * area * t**2) ** 0.25
    assert summary["fay_planar_diameter_m"] == pytest.approx(planar, rel=1e-12)
    assert summary["fay_axisymmetric_diameter_m"] == pytest.approx(axisymmetric, rel=1e-12)
    floating = values["water"] == "moving" and values["geometry"] == "planar"
    assert summary["fay_law"] == ("planar" if floating else "axisymmetric")
    assert summary["fay_diameter_m"] == pytest.approx(planar if floating else axisymmetric,
                                                      rel=1e-12)


def test_a_subcommands_bad_option_shows_its_own_usage(small_case):
    completed = subprocess.run([sys.executable, "-m", "pyslick", "run", str(small_case),
                                "--frobnicate"], capture_output=True, text=True)
    assert completed.returncode == 2
    assert completed.stderr.startswith("usage: python -m pyslick run ")
    assert completed.stderr.strip().endswith(
        "python -m pyslick run: error: unrecognized arguments: --frobnicate")


def test_check_takes_the_overrides_a_run_would(small_case):
    good = subprocess.run([sys.executable, "-m", "pyslick", "check", str(small_case), "--set",
                           "cr=0.5"], capture_output=True, text=True)
    assert good.returncode == 0 and "with --set cr=0.5 is a valid case" in good.stdout
    both = subprocess.run([sys.executable, "-m", "pyslick", "check", str(small_case), "--set",
                           "cr=0.5", "--set", "av_alpha=0.1"], capture_output=True, text=True)
    assert both.stdout.strip() == (f"pyslick: {small_case} with --set cr=0.5 --set "
                                   "av_alpha=0.1 is a valid case")
    bad = subprocess.run([sys.executable, "-m", "pyslick", "check", str(small_case), "--set",
                          "cr=1.5"], capture_output=True, text=True)
    assert bad.returncode == 5 and bad.stderr.strip().splitlines() == [
        f"pyslick: error: {small_case}, override cr=1.5: &boundary: restitution is out of "
        "range; allowed: 0 <= restitution <= 1, got 1.50000"]


def test_plot_of_a_folder_that_does_not_exist_says_so(tmp_path):
    completed = subprocess.run([sys.executable, "-m", "pyslick", "plot",
                                str(tmp_path / "nonexistent")], capture_output=True, text=True)
    assert completed.returncode == 6
    assert completed.stderr.strip().splitlines() == [
        f"pyslick: error: {tmp_path / 'nonexistent'}: no such directory (a run directory, "
        "e.g. runs/cr092)"]


#: Each fault of the README's status table (fortran/base/slick_status.f90) but "ok", provoked
#: by the test below at every entry point that can meet it.
FAULTS = ["usage", "missing_file", "bad_syntax", "bad_value", "output_failed", "unstable",
          "no_bracket", "interrupted", "unfinished_run"]
SHORT = "&time time_step = 5.0e-4, end_time = 0.002 /\n&output progress = .false. /\n"
#: Coarse, undamped and with a time step past the limit: a health check stops it.
DIVERGING = ("&scene particle_spacing = 0.1 /\n&sph av_alpha = 0.0, renormalise_every = 0 /\n"
             "&time time_step = 0.02, end_time = 2.0 /\n&output progress = .false. /\n")
#: A few seconds of the coarse paper scene: long enough to interrupt.
INTERRUPTIBLE = ("&scene particle_spacing = 0.05 /\n&time time_step = 2.5e-4, end_time = 2.0 /\n"
                 "&output progress = .true. /\n")
#: A drop too small to reach 2 m at any CR (tests/test_calibrate.py).
UNREACHABLE = ("&scene particle_spacing = 0.1 /\n&time time_step = 5.0e-4, end_time = 0.5 /\n"
               "&boundary plane_count = 3, plane_x = 0.0, 20.0, 0.0, plane_y = 0.0, 0.0, 0.2,\n"
               "  plane_normal_x = 1.0, -1.0, 0.0, plane_normal_y = 0.0, 0.0, 1.0 /\n"
               "&output progress = .false. /\n")


def test_the_faults_walked_are_the_readme_table():
    from pyslick.errors import STATUSES

    table = re.findall(r"^\| (\d+) \| ", (ROOT / "README.md").read_text(), flags=re.M)
    assert sorted(int(code) for code in table) == sorted(code for code, _ in STATUSES.values())
    assert sorted(FAULTS) == sorted(name for name in STATUSES if name != "ok")


def _interrupted(command: list[str], cwd) -> subprocess.CompletedProcess:
    """`command` stopped by SIGINT once its progress shows the time loop running."""
    import signal

    process = subprocess.Popen(command, cwd=cwd, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    while "%" not in process.stdout.readline():
        assert process.poll() is None, process.stderr.read()
    process.send_signal(signal.SIGINT)
    stdout, stderr = process.communicate(timeout=120)
    return subprocess.CompletedProcess(command, process.returncode, stdout, stderr)


def _interrupt_in_process(case, output_root) -> None:
    """pyslick.run(case), interrupted by a SIGINT to this process once its loop runs."""
    import os
    import signal
    import threading

    from pyslick.runner import progress

    def interrupt() -> None:
        while progress() is None or progress()[0] < 10:
            time.sleep(0.01)
        os.kill(os.getpid(), signal.SIGINT)

    threading.Thread(target=interrupt, daemon=True).start()
    pyslick.run(case, quiet=True, threads=1, output_root=str(output_root))


@pytest.mark.parametrize("fault", [pytest.param(fault, marks=pytest.mark.slow)
                                   if fault in ("no_bracket", "interrupted") else fault
                                   for fault in FAULTS])
def test_one_status_per_fault_at_every_entry_point(executable, tmp_path, fault):
    # The README's status table: each fault exits with its one status from the executable
    # and `python -m pyslick`, and raises in Python the exception the table names,
    # carrying the same status. (No checkpoint to resume from is the usage status's one
    # fault a case can provoke; calibrate is Python's only.)
    from pyslick.errors import STATUSES

    code = STATUSES[fault][0]
    solver, command = [str(executable)], [sys.executable, "-m", "pyslick", "run"]
    if fault == "missing_file":
        case, exception = tmp_path / "nowhere.nml", pyslick.CaseError
    elif fault == "usage":
        case, exception = write_case(tmp_path, SHORT), pyslick.NoCheckpointError
        solver, command = solver + ["--resume"], command + ["--resume"]
    elif fault == "bad_syntax":
        case = write_case(tmp_path, SHORT + "&boundary restitution = 'abc' /\n")
        exception = pyslick.CaseError
    elif fault == "bad_value":
        case = write_case(tmp_path, SHORT + "&boundary restitution = 1.5 /\n")
        exception = pyslick.CaseError
    elif fault == "output_failed":
        blocker = tmp_path / "blocked"
        blocker.write_text("a file where the output root should be")
        case = write_case(tmp_path, SHORT.replace("progress = .false.",
                                                  f"progress = .false., output_root = '{blocker}'"))
        exception = pyslick.OutputError
    elif fault == "unstable":
        case, exception = write_case(tmp_path, DIVERGING), pyslick.SimulationError
    elif fault == "no_bracket":
        from pyslick.calibrate import CalibrationError

        case, exception, solver = write_case(tmp_path, UNREACHABLE), CalibrationError, None
        command = [sys.executable, "-m", "pyslick", "calibrate", "--target", "2.0"]
    elif fault == "interrupted":
        case, exception = write_case(tmp_path, INTERRUPTIBLE), pyslick.RunInterrupted
    else:
        case = write_case(tmp_path, SHORT.replace("progress = .false.",
                                                  "progress = .false., output_root = 'runs'"))
        stopped = tmp_path / "runs" / "case"
        stopped.mkdir(parents=True)
        (stopped / "summary.json").write_text('{"status": "interrupted"}')
        exception = pyslick.UnfinishedRunError
    for k, entry in enumerate((solver, command)):
        if entry is None:
            continue
        # Each entry point its own runs/ (a run one left unfinished would be the next's
        # fault), but the unfinished run's, which is the fault.
        cwd = tmp_path if fault == "unfinished_run" else tmp_path / f"entry{k}"
        cwd.mkdir(exist_ok=True)
        if fault == "interrupted":
            completed = _interrupted(entry + [str(case)], cwd)
        else:
            quiet = ["--quiet"] if entry is command and fault != "no_bracket" else []
            completed = subprocess.run(entry + [str(case)] + quiet, cwd=cwd,
                                       capture_output=True, text=True)
        assert completed.returncode == code, completed.stderr
        errors = completed.stderr.strip().splitlines()
        assert "Traceback" not in completed.stderr and "Backtrace" not in completed.stderr
        assert errors[-1].startswith(("pyslick: error: ", "slick_sph: error: ")), errors
        if entry is command:
            assert len(errors) == 1, errors
    with pytest.raises(exception) as raised:
        if fault == "unfinished_run":
            pyslick.run(case, quiet=True, output_root=str(tmp_path / "runs"))
        elif fault == "usage":
            pyslick.run(case, quiet=True, resume=True, output_root=str(tmp_path / "py"))
        elif fault == "unstable":
            pyslick.run(case, quiet=True, output_root=str(tmp_path / "py"))
        elif fault == "no_bracket":
            from pyslick.calibrate import calibrate

            calibrate(case, target=2.0, output_root=tmp_path / "py")
        elif fault == "interrupted":
            _interrupt_in_process(case, tmp_path / "py")
        else:
            pyslick.run(case, quiet=True)
    assert raised.value.status == code
