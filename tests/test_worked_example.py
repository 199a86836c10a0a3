"""The worked example of docs/architecture.md applies as written: its diff, applied to a
copy of the tree and built, gives a term that conserves momentum in both geometries
(tests/worked_example_check.py says what is checked)."""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT


def _example_diff() -> str:
    text = (ROOT / "docs" / "architecture.md").read_text()
    section = text.split("## Worked example", 1)[1]
    return re.search(r"```diff\n(.*?)```", section, re.S).group(1)


def _copy_of_the_tree(to: Path) -> None:
    """The files git tracks, as they are in the working tree (uncommitted edits too)."""
    listed = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True,
                            check=True).stdout.decode().split("\0")
    for name in filter(None, listed):
        source = ROOT / name
        if source.is_file():
            (to / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, to / name)


@pytest.mark.slow
def test_the_worked_example_applies_builds_and_conserves(tmp_path):
    tree = tmp_path / "tree"
    _copy_of_the_tree(tree)
    (tmp_path / "example.diff").write_text(_example_diff())
    applied = subprocess.run(["git", "apply", "--verbose", str(tmp_path / "example.diff")],
                             cwd=tree, capture_output=True, text=True)
    assert applied.returncode == 0, applied.stderr
    # The build tools are the environment's (meson, ninja, fypp beside this Python).
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
    for command in (["meson", "setup", "build"], ["ninja", "-C", "build"]):
        built = subprocess.run(command, cwd=tree, capture_output=True, text=True, env=env)
        assert built.returncode == 0, built.stdout[-3000:] + built.stderr[-3000:]
    work = tmp_path / "work"
    work.mkdir()
    checked = subprocess.run([sys.executable, str(ROOT / "tests" / "worked_example_check.py"),
                              str(tree / "build"), str(work)], capture_output=True, text=True)
    assert checked.returncode == 0, checked.stdout + checked.stderr
    assert "ring signal_velocity" in checked.stdout
