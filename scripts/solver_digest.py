"""Write slick_build.f90: the build's identity, a digest of the solver's sources and of
the options that change its numbers, so that a stored run or checkpoint is reused only by
the solver that made it (pyslick.sweep.is_run_of, slick_checkpoint).

Called by meson: solver_digest.py OUTPUT PRECISION NATIVE SOURCE...
"""
import hashlib
import sys
from pathlib import Path


def main(output: str, precision: str, native: str, *sources: str) -> None:
    digest = hashlib.sha256(f"precision={precision} native={native}\n".encode())
    for source in sorted(sources, key=lambda path: Path(path).name):
        digest.update(Path(source).name.encode() + b"\n" + Path(source).read_bytes())
    Path(output).write_text(
        "!> Written by scripts/solver_digest.py at build time: which solver this build is.\n"
        "module slick_build\n"
        "  implicit none\n"
        "  private\n"
        "  public :: solver_digest\n"
        "  !> The first 16 hex digits of the SHA-256 of the solver's sources and options.\n"
        f"  character(len=*), parameter :: solver_digest = '{digest.hexdigest()[:16]}'\n"
        "end module slick_build\n")


if __name__ == "__main__":
    main(*sys.argv[1:])
