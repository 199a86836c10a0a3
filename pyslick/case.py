"""Case files: Fortran namelists read and written with f90nml, checked by the solver.

The solver (fortran/scene/slick_case.fypp) is the one authority on which variables exist, their
defaults and their allowed ranges; this module asks it rather than keeping a second list.
"""

from __future__ import annotations

import copy
import functools
import os
import re
import tempfile
import threading
from pathlib import Path
from typing import Any, Mapping

import f90nml

from .errors import CaseError

#: Short names accepted as overrides, for the variables users change most.
ALIASES = {"cr": "restitution"}


#: The solver keeps state in its modules (the namelist being read, the threads asked
#: for, the signal handlers): one call that reads a case at a time in a process. A run
#: from another Python thread waits for the one in progress, so concurrent runs give
#: what sequential ones give.
solver_lock = threading.Lock()


def _api():
    from . import _slick

    return _slick.slick_api


def solver_digest() -> str:
    """This build's identity: a digest of the solver's sources and of the build options
    that change its numbers (summary.json's solver_digest of the runs it makes)."""
    return _text(_api().build_info()[2])


def _text(raw: bytes | str) -> str:
    return raw.decode(errors="replace").strip() if isinstance(raw, bytes) else raw.strip()


def _c_text(text: str | os.PathLike[str]) -> bytes:
    """A path or label as the solver's character arguments take it: f2py refuses a str
    with characters outside ASCII (a folder named "données"), bytes pass as they are."""
    return os.fsencode(text)


def check_file(path: str | os.PathLike[str], label: str | None = None) -> None:
    """Let the solver read and check a case file; raise CaseError with its message."""
    from .errors import error_for_status

    with solver_lock:
        status, message = _api().check(_c_text(path), _c_text(label or str(path)))
    if status != 0:
        raise error_for_status(int(status), _text(message))


def effective_case(path: str | os.PathLike[str], label: str | None = None) -> f90nml.Namelist:
    """Every variable of a case file with the solver's defaults filled in."""
    from .errors import error_for_status

    with tempfile.TemporaryDirectory(prefix="pyslick-") as scratch:
        destination = Path(scratch) / "effective.nml"
        with solver_lock:
            status, message = _api().write_effective(_c_text(path),
                                                     _c_text(label or str(path)),
                                                     _c_text(destination))
        if status != 0:
            raise error_for_status(int(status), _text(message))
        return f90nml.read(destination)


@functools.lru_cache(maxsize=1)
def _variable_table() -> tuple[tuple[str, str, str, bool], ...]:
    """(group, name, kind, changes no result) of every case variable, from the solver's
    one table of them (fortran/scene/slick_case.fypp)."""
    api = _api()
    rows = []
    for k in range(1, int(api.variable_table_size()) + 1):
        group, name, kind, free = api.variable_entry(k)
        rows.append((_text(group), _text(name), _text(kind), bool(free)))
    return tuple(rows)


def case_variables() -> dict[str, str]:
    """Map of every case variable to its namelist group, as the solver knows them."""
    return {name: group for group, name, _, _ in _variable_table()}


def result_free_variables() -> frozenset[str]:
    """The variables that change no result (run_name, progress, ...): they do not rename
    a run directory, and a resumed or reused run may differ in them."""
    return frozenset(name for _, name, _, free in _variable_table() if free)


def _plain_value(value: Any) -> bool:
    """True for what a namelist variable can hold: a scalar, or a list of numbers."""
    if isinstance(value, (list, tuple)):
        return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
    return isinstance(value, (int, float, str, bool))


class Case:
    """A case: namelist groups as the solver reads them, plus where it came from.

    Only the variables the file states are kept; the solver fills in the rest.
    """

    def __init__(self, groups: Mapping[str, Mapping[str, Any]], name: str,
                 source: Path | None = None, overridden: Mapping[str, str] | None = None) -> None:
        self.groups = f90nml.Namelist({g.lower(): dict(v) for g, v in groups.items()})
        self.name = name
        self.source = source
        #: variable -> the override that set it, as given ("cr=1.5"): what an error names.
        self.overridden = dict(overridden or {})

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> "Case":
        """Read a case file. Raises CaseError, naming the file and the variable, when the
        solver would refuse it."""
        path = Path(path)
        check_file(path)
        return cls(f90nml.read(path), name=path.stem, source=path)

    def get(self, name: str, default: Any = None) -> Any:
        """The value the file gives `name`, or `default` when it leaves it to the solver."""
        name = ALIASES.get(name, name)
        group = case_variables().get(name)
        return self.groups.get(group, {}).get(name, default) if group else default

    def replace(self, **overrides: Any) -> "Case":
        """A copy with some variables set, by name (`restitution=0.9`, or the alias `cr`).
        The run name gains a suffix per override, so each variant has its own directory."""
        known = case_variables()
        groups = copy.deepcopy(self.groups)
        overridden = dict(self.overridden)
        suffix = []
        for key, value in overrides.items():
            name = ALIASES.get(key, key)
            if name not in known:
                import difflib

                from .errors import STATUS_BAD_SYNTAX

                near = difflib.get_close_matches(name, [*known, *ALIASES], n=1)
                hint = f", did you mean {near[0]!r}?" if near else ""
                raise CaseError(
                    f"{self.label}: unknown case variable {key!r} in the overrides{hint} "
                    f"(known: {', '.join(sorted(known))}, and the alias 'cr')",
                    STATUS_BAD_SYNTAX)
            if not _plain_value(value):
                # f90nml would drop None silently and write the others as something else.
                raise CaseError(f"{self.label}: override {key}={value!r}: give a number, "
                                "a string, a bool, or a list of numbers (plane_x, ...)")
            # f90nml's Namelist copies a dict given to setdefault: assign, then look up.
            if known[name] not in groups:
                groups[known[name]] = {}
            groups[known[name]][name] = value
            overridden[name] = f"{key}={value}"
            if name not in result_free_variables():
                # A directory name from any value: no separators, blanks or control bytes.
                suffix.append(re.sub(r"[^A-Za-z0-9._+-]", "_", f"{key}{value}"))
        base = str(self.groups.get("output", {}).get("run_name", "") or self.name)
        name = str(overrides.get("run_name") or "-".join([base, *suffix]))
        if "output" not in groups:
            groups["output"] = {}
        groups["output"]["run_name"] = name
        return Case(groups, name=name, source=self.source, overridden=overridden)

    def without(self, name: str) -> "Case":
        """A copy that leaves `name` to the solver's default (the file's value dropped)."""
        groups = copy.deepcopy(self.groups)
        group = case_variables().get(ALIASES.get(name, name))
        if group in groups:
            groups[group] = {k: v for k, v in groups[group].items() if k != name}
        return Case(groups, name=self.name, source=self.source, overridden=self.overridden)

    def blame(self, error: CaseError) -> CaseError:
        """`error` (the solver's message about this case) naming the override that set the
        variable it is about, when an override did: ``FILE, override cr=1.5: &boundary:
        restitution is out of range ...``, not the file, which says otherwise."""
        message = str(error)
        prefix = f"{self.label}: "
        for name, given in self.overridden.items():
            if message.startswith(prefix) and re.search(rf"\b{re.escape(name)}\b", message):
                blamed = type(error)(f"{self.label}, override {given}: {message[len(prefix):]}",
                                     error.status)
                return blamed
        return error

    def check(self) -> None:
        """Let the solver check the case as it would run it; raise CaseError (naming the
        override where one set the variable at fault)."""
        self._through_solver(check_file)

    def effective(self) -> f90nml.Namelist:
        """Every variable as the solver would run the case, defaults filled in; raises
        CaseError as check does."""
        return self._through_solver(effective_case)

    def _through_solver(self, reader):
        with tempfile.TemporaryDirectory(prefix="pyslick-") as scratch:
            try:
                return reader(self.write(Path(scratch) / "case.nml"), self.label)
            except CaseError as error:
                raise self.blame(error) from None

    @property
    def label(self) -> str:
        """How messages name this case: its file, or its name when it has none."""
        return str(self.source) if self.source else self.name

    def write(self, path: str | os.PathLike[str]) -> Path:
        """Write the case as a namelist file the executable reads."""
        path = Path(path)
        groups = copy.deepcopy(self.groups)
        if "output" not in groups:
            groups["output"] = {}
        if "run_name" not in groups["output"]:
            groups["output"]["run_name"] = self.name
        groups.write(path, force=True)
        return path

    def __repr__(self) -> str:
        return f"Case(name={self.name!r}, source={str(self.source)!r}, groups={dict(self.groups)!r})"
