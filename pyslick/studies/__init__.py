"""``python -m pyslick validate``: the studies of docs/validation.md (pyslick.studies.study), each
run or reused and written as its own section of the document, the others kept."""

from __future__ import annotations

from pathlib import Path

from . import circular, floating, spills
from .study import Study

ROOT = Path(__file__).resolve().parent.parent.parent
#: The studies docs/validation.md has, each its own section, in the document's order.
STUDIES: dict[str, Study] = {study.name: study for study in (floating.STUDY, circular.STUDY,
                                                              spills.STUDY)}
#: name -> what it validates.
SECTIONS = {name: study.about for name, study in STUDIES.items()}
_MARK = "<!-- pyslick validate --study {} -->"


def write_section(study: str, lines: list[str], path: Path = ROOT / "docs" / "validation.md") -> Path:
    """Put `lines` in `path` as the section of `study` (SECTIONS), keeping the others: each
    study's runs are hours of their own, and a validation of one does not redo the other.
    A document written before sections existed is the floating slick's section."""
    if study not in SECTIONS:
        raise ValueError(f"validation: study must be one of {', '.join(SECTIONS)}, not {study!r}")
    sections = read_sections(path) if path.is_file() else {}
    sections[study] = "\n".join(lines).rstrip("\n") + "\n"
    text = "\n".join(_MARK.format(name) + "\n\n" + sections[name]
                     for name in SECTIONS if name in sections)
    path.write_text(text)
    return path


def read_sections(path: Path) -> dict[str, str]:
    """study -> its section's text, of a document write_section wrote."""
    text = path.read_text()
    marks = [(text.find(_MARK.format(name)), name) for name in SECTIONS]
    marks = sorted((at, name) for at, name in marks if at >= 0)
    if not marks:
        return {"floating": text}
    out = {}
    for k, (at, name) in enumerate(marks):
        end = marks[k + 1][0] if k + 1 < len(marks) else len(text)
        out[name] = text[at + len(_MARK.format(name)):end].strip("\n") + "\n"
    return out


def validate(output_root: Path = ROOT / "runs", workers: int = 2, long: bool = False,
             study: str = "all") -> Path:
    """Run (or reuse) the studies of `study` (a name of SECTIONS, or all; the runs of hours
    too if `long`) and write their sections of docs/validation.md; its path."""
    if study not in (*SECTIONS, "all"):
        raise ValueError(f"validation: study must be one of {', '.join(SECTIONS)} or all, not {study!r}")
    path = ROOT / "docs" / "validation.md"
    for name, chosen in STUDIES.items():
        if study in (name, "all"):
            write_section(name, chosen.document(chosen.run(output_root, workers, long),
                                                path.parent), path)
    return path
