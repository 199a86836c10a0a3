"""The house's declarations that live in two places agree: docs/architecture.md's module
table with the code's `use` lines, and the interactions of slick_phases with the rows of
slick_pair_loops.fypp's INTERACTIONS; and no procedure is over its size."""

from __future__ import annotations

import re

from conftest import ROOT

FORTRAN = ROOT / "fortran"


def _path(module: str):
    """The source of `module`, in whichever part's folder it is."""
    found = [path for suffix in (".f90", ".fypp") for path in FORTRAN.glob(f"*/{module}{suffix}")]
    if len(found) != 1:
        raise FileNotFoundError(module)
    return found[0]


def _source(module: str) -> str:
    return _path(module).read_text()


def _uses(text: str) -> set[str]:
    """The slick_ modules a source uses, without the slick_ prefix and without kinds."""
    names = set(re.findall(r"^\s*use\s+slick_(\w+)", text, re.M | re.I))
    return {name.lower() for name in names} - {"kinds"}


def test_the_architecture_table_is_the_code():
    table = (ROOT / "docs" / "architecture.md").read_text()
    rows = re.findall(r"^\| `(slick_\w+)`(?:, `(slick_\w+)`)?(?: \(program\))? \| .* \| ?([\w, ]*?) ?\|$",
                      table, re.M)
    assert len(rows) >= 30
    wrong = {}
    for first, second, listed in rows:
        for module in filter(None, (first, second)):
            if module == "slick_build":
                continue   # generated at build time: it uses nothing
            documented = {name.strip() for name in listed.split(",") if name.strip()}
            if second:
                # A row of two modules lists what either uses.
                actual = _uses(_source(first)) | _uses(_source(second))
                actual -= {first[len("slick_"):], second[len("slick_"):]}
            else:
                actual = _uses(_source(module))
            if documented != actual:
                wrong[module] = (sorted(documented - actual), sorted(actual - documented))
    assert not wrong, f"(listed but not used, used but not listed): {wrong}"
    # "Each module uses only modules above it in this list".
    above: set[str] = {"build"}
    for first, second, listed in rows:
        for name in (n.strip() for n in listed.split(",") if n.strip()):
            assert name in above, f"{first} uses {name}, which the table lists below it"
        above |= {m[len("slick_"):] for m in (first, second) if m}


def test_each_part_builds_on_the_parts_before_it():
    # docs/architecture.md's tables, one per folder in the parts' order: each module is in
    # the folder its table names, and uses only its own part's modules and earlier parts'.
    text = (ROOT / "docs" / "architecture.md").read_text()
    parts = re.findall(r"^### `fortran/(\w+)/`$", text, re.M)
    assert parts == ["base", "core", "scene", "run", "api"]
    part_of = {}
    for k, part in enumerate(parts):
        section = text.split(f"### `fortran/{part}/`")[1].split("\n### ")[0].split("\n## ")[0]
        for module in re.findall(r"^\| `(slick_\w+)`", section, re.M):
            part_of[module[len("slick_"):]] = k
    folders = {path.stem[len("slick_"):]: path.parent.name for path in FORTRAN.glob("*/slick_*.*")}
    assert set(folders) == set(part_of) - {"build"}, set(folders) ^ set(part_of)
    assert all(parts[part_of[module]] == folder for module, folder in folders.items())
    later = {module: sorted(used for used in _uses(_source(f"slick_{module}")) - {"build"}
                            if part_of[used] > part_of[module])
             for module in folders}
    assert not any(later.values()), {m: u for m, u in later.items() if u}


def test_the_interactions_are_declared_alike():
    phases = _source("slick_phases")
    constants = {int(k): name for name, k in
                 re.findall(r"integer, parameter :: interaction_(\w+) = (\d+)", phases)
                 if name not in ("none", "count")}
    count = int(re.search(r"interaction_count = (\d+)", phases).group(1))
    named = [constants[k] for k in range(1, count + 1)]
    receives = re.search(r"partner_receives\(interaction_count\) = \[(.*?)\]", phases,
                         re.S).group(1)
    receives = [flag == ".true." for flag in re.findall(r"\.(?:true|false)\.", receives)]
    loops = _source("slick_pair_loops")
    block = loops[loops.index("#:set INTERACTIONS = ["):]
    rows = re.findall(r"^  \('(\w+)', '(?:[^']|'')*',\s*&?\s*(True|False),", block, re.M)
    assert [name for name, _ in rows] == named
    assert [scatter == "True" for _, scatter in rows] == receives


#: The most lines a procedure may have, counting the procedures it contains, and the most
#: arguments (docs/architecture.md, "Where to add": a procedure).
LONGEST_PROCEDURE, MOST_ARGUMENTS = 150, 12
_START = re.compile(r"^\s*(?:(?:pure|elemental|recursive|impure|module)\s+)*"
                    r"(?:(?:real|integer|logical|character|type)\s*(?:\([^)]*\))?\s+)?"
                    r"(subroutine|function)\s+(\w+)\s*\(([^)]*)\)?", re.I)
_END = re.compile(r"^\s*end\s+(subroutine|function)\b", re.I)


def _procedures(path) -> list[tuple[str, int, int]]:
    """(name, lines with what it contains, arguments) of each outermost procedure."""
    found, depth, name, first, arguments = [], 0, "", 0, 0
    lines = path.read_text().splitlines()
    for number, line in enumerate(lines):
        code = line.split("!")[0]
        if _END.match(code):
            depth -= 1
            if depth == 0:
                found.append((name, number - first + 1, arguments))
        elif (start := _START.match(code)) and not re.match(r"^\s*end", code, re.I):
            if depth == 0:
                name, first = start.group(2), number
                # The argument list may go on over continuation lines.
                text, k = code, number
                while text.rstrip().endswith("&"):
                    k += 1
                    text = text.rstrip()[:-1] + lines[k].split("!")[0]
                inside = re.search(r"\(([^)]*)\)", text[start.start(2):])
                arguments = len([a for a in inside.group(1).split(",") if a.strip()]) \
                    if inside else 0
            depth += 1
    return found


def test_no_procedure_is_long_or_takes_many_arguments():
    sources = sorted(FORTRAN.glob("*/*.f90")) + sorted(FORTRAN.glob("*/*.fypp"))
    procedures = {(path.name, name): (length, arguments)
                  for path in sources for name, length, arguments in _procedures(path)}
    assert len(procedures) > 300 and procedures[("slick_case.fypp", "check_case")][1] == 3
    long = {key: length for key, (length, _) in procedures.items() if length > LONGEST_PROCEDURE}
    many = {key: count for key, (_, count) in procedures.items() if count > MOST_ARGUMENTS}
    assert not long, long
    assert not many, many


def test_meson_installs_every_module_of_the_package():
    # An editable install finds a module only if meson lists it.
    listed = set(re.findall(r"'(pyslick/[\w/]+\.py)'", (ROOT / "meson.build").read_text()))
    present = {str(path.relative_to(ROOT)) for path in (ROOT / "pyslick").rglob("*.py")}
    assert listed == present, (sorted(listed - present), sorted(present - listed))


def test_the_reference_cites_no_dated_note():
    # The reference docs and the code say what holds now; the dated notes are history.
    reference = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    code = [path for part in ("fortran", "pyslick", "tests", "benchmarks", "scripts")
            for path in sorted((ROOT / part).rglob("*")) if path.suffix in
            (".f90", ".fypp", ".c", ".py", ".sh", ".build")]
    assert len(reference) > 8 and len(code) > 80
    citing = [str(path.relative_to(ROOT)) for path in reference + code
              if path.name != "test_house.py" and "docs/notes/" in path.read_text()]
    assert not citing, citing


def test_only_the_geometry_and_the_case_checks_ask_which_geometry_it_is():
    # Elsewhere a geometry is what its traits (slick_geometry's geometries) and its pair
    # weights (GEOMETRIES) say, so a new one is a row, not a search for the tests.
    asked = re.compile(r"(==|/=)\s*geometry_\w+|geometry_(planar|axisymmetric)\s*(==|/=)", re.I)
    sources = sorted(FORTRAN.glob("*/*.f90")) + sorted(FORTRAN.glob("*/*.fypp"))
    asking = {path.name for path in sources if asked.search(path.read_text())}
    assert asking == {"slick_case.fypp"}, asking
