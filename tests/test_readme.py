"""Every example of the README runs as written and exits as the README says.

Each fenced block after the two set-up commands runs in a fresh directory holding a copy
of cases/ and the build: a shell block line by line (a line's comment says "(exit N)"
when it exits with N; "(long)" marks the validation, which takes hours, and `paper`, the
main job of minutes, whose workflow tests/test_validation.py runs on small cases: they run
only with PYSLICK_README_LONG=1), a Python block as one script.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import HANG_GUARD, ROOT

README = ROOT / "README.md"
FENCE = re.compile(r"^```(\w+)\n(.*?)^```", re.M | re.S)


def blocks() -> list[tuple[int, str, str]]:
    """(line of the block, language, text) of every example block but the set-up two."""
    text = README.read_text()
    found = []
    for match in FENCE.finditer(text):
        line = text.count("\n", 0, match.start()) + 1
        found.append((line, match.group(1), match.group(2)))
    setup = {"bash scripts/main.sh", "bash scripts/test.sh"}
    return [b for b in found if b[2].strip() not in setup]


def commands(block: str) -> list[tuple[str, int, bool]]:
    """(command, expected exit status, long) of each line of a shell block; a line whose
    comment continues the one above adds nothing."""
    out = []
    for line in block.splitlines():
        command, _, comment = line.partition("#")
        if not command.strip():
            continue
        status = re.search(r"\(exit (\d+)\)", comment)
        out.append((command.strip(), int(status.group(1)) if status else 0, "(long)" in comment))
    return out


def fresh_directory(tmp_path: Path) -> Path:
    work = tmp_path / "readme"
    work.mkdir()
    shutil.copytree(ROOT / "cases", work / "cases")
    (work / "build").symlink_to(ROOT / "build", target_is_directory=True)
    return work


def environment() -> dict[str, str]:
    # `python` is the environment's interpreter, as after `source .../bin/activate`. The
    # thread count is the runs' own choice (the processors idle at their start) unless
    # the caller set OMP_NUM_THREADS: two threads forced on a busy machine spin for cores
    # they do not get.
    return {**os.environ, "PATH": f"{Path(sys.executable).parent}:{os.environ['PATH']}"}


def test_the_readme_has_its_examples():
    languages = [language for _, language, _ in blocks()]
    assert languages.count("python") == 1 and languages.count("sh") >= 3


@pytest.mark.readme
@pytest.mark.parametrize("line,language,text", blocks(), ids=[f"line{b[0]}" for b in blocks()])
def test_readme_block_runs_as_written(tmp_path, line, language, text):
    work = fresh_directory(tmp_path)
    if language == "python":
        script = work / "example.py"
        script.write_text(text)
        completed = subprocess.run([sys.executable, str(script)], cwd=work, env=environment(),
                                   capture_output=True, text=True, timeout=HANG_GUARD)
        assert completed.returncode == 0, completed.stderr[-2000:]
        return
    for command, status, long in commands(text):
        if long and not os.environ.get("PYSLICK_README_LONG"):
            continue
        completed = subprocess.run(command, shell=True, cwd=work, env=environment(),
                                   capture_output=True, text=True, timeout=HANG_GUARD)
        assert completed.returncode == status, (
            f"README line {line}: `{command}` exited {completed.returncode}, not {status}:\n"
            + completed.stderr[-2000:])
        if status:
            # A failure is one line naming what went wrong, never a traceback.
            assert "Traceback" not in completed.stderr
            assert completed.stderr.strip().startswith("pyslick: error: ")


def test_the_readme_case_table_lists_every_variable_of_its_group():
    # The README's table is written by hand; the solver's table (slick_case.fypp) is the
    # source. Each group's row names exactly that group's variables.
    from pyslick.case import case_variables

    rows = re.findall(r"^\| `&(\w+)` \| (.*) \|$", README.read_text(), re.M)
    listed = {group: set(re.findall(r"(?:^|, )`(\w+)`", text)) for group, text in rows}
    solver: dict[str, set[str]] = {}
    for name, group in case_variables().items():
        solver.setdefault(group, set()).add(name)
    assert listed == solver



def test_the_readme_answers_are_the_stored_ladders():
    # The README's first table is benchmarks/ladders.py's, from the ladders it stored in
    # benchmarks/ladders/ (pyslick.converge's convergence.json): as that script writes it.
    sys.path.insert(0, str(ROOT / "benchmarks"))
    import ladders

    text = README.read_text()
    start, end = "<!-- benchmarks/ladders.py -->\n", "<!-- end of benchmarks/ladders.py -->"
    written = text[text.index(start) + len(start):text.index(end)].strip()
    assert written == "\n".join(ladders.table())
    assert len(ladders.table()) == 2 + len(list(ladders.STORED.glob("*.json"))) >= 5
