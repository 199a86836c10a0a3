"""The CR sweep: tables agree with the runs, interrupted sweeps resume, Dask gives the
same table as local processes."""

import csv
import json

import pytest
from conftest import HANG_GUARD

import pyslick
from pyslick import paper
from pyslick.sweep import run_name, sweep


def read_table(path):
    with path.open() as stream:
        return list(csv.DictReader(stream))


@pytest.fixture()
def swept(small_case, tmp_path):
    return sweep(small_case, [0.5, 0.9], output_root=tmp_path / "runs", progress=False)


@pytest.mark.slow
def test_tables_agree_with_the_runs(swept, small_case, tmp_path, monkeypatch):
    rows = read_table(swept.directory / "table2.csv")
    assert [float(r["CR"]) for r in rows] == [0.5, 0.9]
    for row in rows:
        cr = float(row["CR"])
        summary = json.loads((swept.directory / run_name(cr) / "summary.json").read_text())
        assert float(row["D_SPH_m"]) == summary["diameter_m"]
        assert float(row["D_Fay_m"]) == summary["fay_diameter_m"]
        assert float(row["difference_m"]) == pytest.approx(
            summary["fay_diameter_m"] - summary["diameter_m"], abs=1e-15)
    # The same run done on its own gives the same diameter.
    monkeypatch.chdir(tmp_path)
    alone = pyslick.run(small_case, cr=0.9, quiet=True)
    assert float(rows[1]["D_SPH_m"]) == alone.diameter_final
    # The paper's numbers stand beside ours as quoted data.
    assert float(rows[1]["paper_D_SPH_m"]) == paper.TABLE2[0.90][0]
    assert rows[0]["paper_D_SPH_m"] == ""
    times = read_table(swept.directory / "table3.csv")
    assert float(times[1]["paper_cpu_time_s"]) == 5 * 3600 + 44 * 60 + 4
    assert float(times[0]["wall_time_s"]) == swept.results[0.5].wall_time


@pytest.mark.slow
def test_markdown_tables_and_figures(swept):
    table2 = (swept.directory / "table2.md").read_text()
    assert "| 0.90 |" in table2 and "3.0971" in table2
    assert "does not follow from its stated inputs" in table2 and "2.1464 m" in table2
    assert "5 h 44 min 4 s" in (swept.directory / "table3.md").read_text()
    for name in ("figure6.png", "figure6.pdf"):
        assert (swept.directory / name).stat().st_size > 5000


@pytest.mark.slow
def test_interrupted_sweep_resumes(small_case, tmp_path):
    root = tmp_path / "runs"
    first = sweep(small_case, [0.5, 0.9], output_root=root, progress=False)
    assert first.reused == []
    # An interrupted run leaves no summary.json; a finished one is kept as it is.
    (first.directory / run_name(0.9) / "summary.json").unlink()
    kept = (first.directory / run_name(0.5) / "series.csv").stat().st_mtime_ns
    again = sweep(small_case, [0.5, 0.9, 0.7], output_root=root, progress=False)
    assert again.reused == [0.5]
    assert (first.directory / run_name(0.5) / "series.csv").stat().st_mtime_ns == kept
    assert sorted(again.results) == [0.5, 0.7, 0.9]


@pytest.mark.slow
def test_changed_case_is_run_again(small_case, tmp_path):
    root = tmp_path / "runs"
    sweep(small_case, [0.5], output_root=root, progress=False)
    small_case.write_text(small_case.read_text().replace("&boundary", "&sph\n  av_alpha = 0.2\n/\n&boundary"))
    again = sweep(small_case, [0.5], output_root=root, progress=False)
    assert again.reused == []
    assert again.results[0.5].summary["case_values"]["av_alpha"] == 0.2


@pytest.mark.slow
def test_a_run_from_before_a_variable_existed_is_reused_at_its_default(small_case, tmp_path):
    root = tmp_path / "runs"
    first = sweep(small_case, [0.5], output_root=root, progress=False)
    stored = first.directory / run_name(0.5) / "case.nml"
    # As an older build wrote it: without the later `geometry`.
    lines = stored.read_text().splitlines()
    assert any(line.strip().startswith("geometry") for line in lines)
    stored.write_text("\n".join(line for line in lines
                                if not line.strip().startswith("geometry")) + "\n")
    assert sweep(small_case, [0.5], output_root=root, progress=False).reused == [0.5]
    # Not when the case asks for another value than the one the older run had.
    from pyslick.batch import is_finished
    from pyslick.sweep import variant

    directory = first.directory / run_name(0.5)
    case = variant(pyslick.Case.load(small_case), 0.5, first.directory)
    stored.write_text("\n".join(line for line in stored.read_text().splitlines()
                                if not line.strip().startswith("av_epsilon")) + "\n")
    assert is_finished(case, directory)
    case.groups["sph"] = {**case.groups.get("sph", {}), "av_epsilon": 0.02}
    assert not is_finished(case, directory)


@pytest.mark.slow
def test_a_run_by_another_build_of_the_solver_is_not_reused(small_case, tmp_path):
    root = tmp_path / "runs"
    first = sweep(small_case, [0.5], output_root=root, progress=False)
    summary_path = first.directory / run_name(0.5) / "summary.json"
    summary = json.loads(summary_path.read_text())
    assert summary["solver_digest"] == pyslick.case.solver_digest()
    assert len(summary["solver_digest"]) == 16
    assert sweep(small_case, [0.5], output_root=root, progress=False).reused == [0.5]
    summary["solver_digest"] = "0" * 16
    summary_path.write_text(json.dumps(summary))
    assert sweep(small_case, [0.5], output_root=root, progress=False).reused == []


@pytest.mark.slow
def test_dask_cluster_gives_the_local_table(small_case, tmp_path):
    distributed = pytest.importorskip("distributed")
    local = sweep(small_case, [0.5, 0.9], output_root=tmp_path / "local", progress=False)
    import dask

    # The cluster's scratch space in the test's own folder, not left in the system's.
    with dask.config.set({"temporary-directory": str(tmp_path / "scratch")}), \
            distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                     host="127.0.0.1", dashboard_address=None) as cluster:
        remote = sweep(small_case, [0.5, 0.9], output_root=tmp_path / "dask", progress=False,
                       scheduler=cluster.scheduler_address)
    assert remote.reused == []
    a = read_table(local.directory / "table2.csv")
    b = read_table(remote.directory / "table2.csv")
    assert a == b


@pytest.mark.slow
def test_command_line_sweep(small_case, tmp_path):
    import subprocess
    import sys

    completed = subprocess.run(
        [sys.executable, "-m", "pyslick", "sweep", str(small_case), "--cr", "0.6", "0.8",
         "--output-root", str(tmp_path / "cli"), "--quiet"],
        capture_output=True, text=True)
    assert completed.returncode == 0, completed.stderr
    assert "| 0.60 |" in completed.stdout and "figure6.pdf" in completed.stdout
    bad = subprocess.run([sys.executable, "-m", "pyslick", "sweep", str(small_case), "--cr",
                          "1.5"], capture_output=True, text=True)
    # The solver's check, with the status of a value out of range, naming the override.
    assert bad.returncode == 5 and "override cr=1.5: &boundary: restitution is out of " \
        "range" in bad.stderr, bad.stderr


def test_a_missing_dask_scheduler_is_one_line(small_case, tmp_path):
    import subprocess
    import sys

    completed = subprocess.run([sys.executable, "-m", "pyslick", "sweep", str(small_case),
                                "--cr", "0.5", "--quiet", "--scheduler", "tcp://127.0.0.1:9"],
                               cwd=tmp_path, capture_output=True, text=True, timeout=HANG_GUARD)
    assert completed.returncode == 2
    assert "Traceback" not in completed.stderr
    lines = completed.stderr.strip().splitlines()
    assert len(lines) == 1 and "no Dask scheduler answers" in lines[0]
    # Nothing is left behind: no empty sweep directory.
    assert not (tmp_path / "runs" / "sweep-small").exists()
