"""pyslick's command line.

Commands: run (one case), plot (D(t) of stored runs), sweep (one case over several CR
values), paper (the paper's tables and figures, with the floating and circular slicks),
calibrate (the CR matching a target), handoff (Fay's later regimes after a run), validate
(the studies of docs/validation.md: the floating and circular slicks, the spills),
converge (a case at several spacings: each quantity's converged value and error bar),
oils (the oil presets), check (a case file without running it).
`python -m pyslick COMMAND --help` tells each one's arguments.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
import time
from pathlib import Path
from typing import Any, Sequence

from .errors import STATUS_USAGE, PyslickError


def _value(text: str) -> Any:
    """A --set value as the namelist would read it: integer, real, logical or string."""
    lowered = text.strip().lower()
    if lowered in (".true.", "true", "t"):
        return True
    if lowered in (".false.", "false", "f"):
        return False
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text.strip("'\"")


def _overrides(pairs: Sequence[str]) -> dict[str, Any]:
    overrides = {}
    for pair in pairs:
        name, equals, value = pair.partition("=")
        if not equals or not name.strip():
            raise PyslickError(f"--set {pair!r}: expected NAME=VALUE, for example --set cr=0.9",
                               STATUS_USAGE)
        overrides[name.strip()] = _value(value)
    return overrides


def _print_summary(result) -> None:
    """The lines slick_sph prints at the end of a run (fortran/api/slick_sph.f90), from the
    run's summary.json."""
    s = result.summary
    fay_ratio = s["diameter_m"] / s["fay_diameter_m"]
    print(f"pyslick: finished {s['case']}")
    print(f"  particles          {s['oil_particles']} oil, {s['water_particles']} water and "
          f"walls ({s['moving_particles']} moving)")
    print(f"  steps              {s['steps']} of {_fortran_es(s['time_step_s'])} s")
    print(f"  end time           {s['end_time_s']:10.4f} s")
    print(f"  diameter (SPH)     {s['diameter_m']:10.4f} m ({fay_ratio:.3f} x Fay)")
    print(f"  diameter (Fay)     {s['fay_diameter_m']:10.4f} m ({s.get('fay_law', 'axisymmetric')} law)")
    print(f"  extent             {s['extent_m']:10.4f} m")
    print(f"  wall time          {s['wall_time_s']:10.3f} s")
    print(f"  time loop          {s['loop_time_s']:10.3f} s")
    print(f"  particle-steps/s   {_fortran_es(s['particle_steps_per_second'])}")
    print(f"  results in         {Path(result.directory).resolve()}")
    if s.get("warning"):
        print(f"  warning            {s['warning']}")


def _fortran_es(value: float) -> str:
    """A number as Fortran's es10.3 writes it: ' 1.410E-04'."""
    mantissa, exponent = f"{value:.3E}".split("E")
    return f"{mantissa}E{int(exponent):+03d}".rjust(10)


def command_run(args: argparse.Namespace) -> int:
    from .runner import run

    result = run(args.case, quiet=args.quiet, resume=args.resume, overwrite=args.overwrite,
                 **_overrides(args.set))
    _print_summary(result)
    if args.plot:
        figure = result.directory / "diameter.png"
        result.plot(path=figure)
        print(f"  figure             {figure}")
    return 0


def command_plot(args: argparse.Namespace) -> int:
    from .plot import plot_diameter, plot_profile
    from .result import load_result

    results = [load_result(directory) for directory in args.runs]
    name = "profile.png" if args.profile else "diameter.png"
    output = Path(args.output) if args.output else results[0].directory / name
    (plot_profile if args.profile else plot_diameter)(results, path=output)
    print(f"pyslick: figure written to {output}")
    return 0


def command_check(args: argparse.Namespace) -> int:
    from .case import Case

    overrides = _overrides(args.set)
    case = Case.load(args.case)
    if overrides:
        case.replace(**overrides).check()
    settings = " with " + " ".join(f"--set {pair}" for pair in args.set) if args.set else ""
    print(f"pyslick: {args.case}{settings} is a valid case")
    return 0


def _restitutions(values: Sequence[float] | None) -> tuple[float, ...]:
    from .paper import RESTITUTIONS

    # Their range is the solver's to check (the sweep checks each run's case first).
    return tuple(values) if values else RESTITUTIONS


def command_sweep(args: argparse.Namespace) -> int:
    from .sweep import sweep

    outcome = sweep(args.case, _restitutions(args.cr), output_root=args.output_root,
                    name=args.name, workers=args.workers, scheduler=args.scheduler,
                    progress=not args.quiet, **_overrides(args.set))
    if outcome.reused:
        print(f"pyslick: reused finished runs for CR = {', '.join(map(str, outcome.reused))}")
    print((outcome.directory / "table2.md").read_text())
    print((outcome.directory / "table3.md").read_text())
    print("pyslick: wrote " + ", ".join(str(path) for path in outcome.files))
    return 0


#: s, how often a stage of a long command says it is still running.
STAGE_HEARTBEAT_S = 20.0


@contextlib.contextmanager
def _stage(what: str, every: float = STAGE_HEARTBEAT_S):
    """One line when a stage of a long command starts, one every `every` seconds while it
    runs and one when it ends, with its time: a quiet command still says what it is
    doing, and that it is alive."""
    from .batch import batch_progress
    from .runner import progress, step_words
    from .ticker import ticking

    start = time.monotonic()
    print(f"pyslick: {what}: started", flush=True)
    before = None

    def heartbeat() -> None:
        nonlocal before
        now = time.monotonic()
        line = f"pyslick: {what}: running, {now - start:.0f} s so far"
        reached, batch = progress(), batch_progress()
        if reached is None and batch is not None and batch[0] > 0:
            # Runs in worker processes (a sweep, a ladder, a study): how much of their
            # steps is done, and the time left at the stage's pace so far.
            done, runs_finished, runs = batch
            line += (f", {100 * done:.0f} % ({runs_finished} of {runs} runs finished), "
                     f"about {(now - start) * (1 - done) / done:.0f} s left")
        if reached is not None:
            # A run in this process (the slicks' stages): how far, its pace since the
            # line before, and the time left at that pace.
            step, total = reached
            pace = None
            if before is not None and before[1] == total and step > before[0]:
                pace = (step - before[0]) / (now - before[2])
            line += ", " + step_words(step, total, pace)
            before = (step, total, now)
        print(line, flush=True)

    with ticking(every, heartbeat):
        yield
    print(f"pyslick: {what}: done in {time.monotonic() - start:.0f} s", flush=True)


def command_paper(args: argparse.Namespace) -> int:
    """Both gravity models of the rigid plane over the paper's CR values, and the floating
    and circular slicks: every table and figure."""
    from .sweep import slick_run, sweep, write_model_comparison

    outcomes = {}
    for gravity in ("full", "reduced"):
        with _stage(f"the rigid plane under {gravity} gravity, CR = "
                    f"{', '.join(f'{cr:g}' for cr in _restitutions(None))}"):
            outcome = sweep(args.case, _restitutions(None), output_root=args.output_root,
                            name=f"paper-{gravity}-gravity", workers=args.workers,
                            scheduler=args.scheduler, progress=not args.quiet,
                            gravity_model=gravity)
        outcomes[gravity] = outcome
        print((outcome.directory / "table2.md").read_text())
        print((outcome.directory / "table3.md").read_text())
        print("pyslick: wrote " + ", ".join(str(path) for path in outcome.files) + "\n")
    with _stage("the floating slick (cases/floating.nml) to t_f"):
        floating = slick_run("floating", args.output_root)
    with _stage("the circular slick (cases/circular.nml) to t_f"):
        circular = slick_run("circular", args.output_root)
    files = write_model_comparison(outcomes["full"], outcomes["reduced"], floating, circular,
                                   Path(args.output_root) / "paper-models")
    print(files[1].read_text())
    print("pyslick: wrote " + ", ".join(str(path) for path in files))
    return 0


def command_validate(args: argparse.Namespace) -> int:
    """The floating and circular slicks' studies and docs/validation.md."""
    from .studies import validate

    with _stage(f"the validation studies ({args.study})"):
        path = validate(Path(args.output_root), workers=args.workers, long=args.long,
                        study=args.study)
    print(f"pyslick: wrote {path}")
    return 0


def command_calibrate(args: argparse.Namespace) -> int:
    from .calibrate import calibrate

    found = calibrate(args.case, target=args.target, tolerance=args.tolerance,
                      output_root=args.output_root, **_overrides(args.set))
    print(f"pyslick: CR = {found.restitution:.4f} gives D = {found.diameter:.4f} m "
          f"against the target {found.target:.4f} m ({found.relative_error:.2%}, "
          f"tolerance {found.tolerance:.2%}) after {len(found.runs)} runs")
    for cr, diameter in found.runs.items():
        print(f"  CR = {cr:.4f}  D = {diameter:.4f} m")
    return 0


def command_handoff(args: argparse.Namespace) -> int:
    from .handoff import continue_with_fay, plot_handoff
    from .result import load_result

    result = load_result(args.run)
    handoff = continue_with_fay(result, until=args.until * 3600.0,
                                spreading_coefficient=args.spreading_coefficient)
    figure = Path(args.output) if args.output else result.directory / "handoff.png"
    plot_handoff(result, handoff, path=figure)
    print(f"pyslick: D = {handoff.start_diameter:.4f} m at t_f = {handoff.start_time:.4f} s "
          f"starts Fay's gravity-viscous law at its time {handoff.virtual_start:.3f} s; "
          f"surface tension takes over at t = {handoff.tension_time:.0f} s; "
          f"D = {handoff.diameter[-1]:.2f} m at t = {handoff.time[-1]:.0f} s")
    print(f"pyslick: figure written to {figure}")
    return 0


def command_converge(args: argparse.Namespace) -> int:
    """The case at several spacings: each quantity's converged value and error bar."""
    from .ladder import converge, plan

    plan(args.case, args.spacings, args.end_time_in_t_f, args.quantities, args.target_error,
         **_overrides(args.set))
    with _stage(f"{args.case} at dx = {', '.join(f'{s:g}' for s in args.spacings)} m"):
        ladder = converge(args.case, args.spacings, output_root=args.output_root,
                          workers=args.workers, end_time_in_t_f=args.end_time_in_t_f,
                          quantities=args.quantities, target_error=args.target_error,
                          scheduler=args.scheduler, progress=not args.quiet,
                          **_overrides(args.set))
    print((ladder.directory / "convergence.md").read_text())
    print(f"pyslick: wrote {ladder.directory / 'convergence.json'}, convergence.md, "
          "convergence.png")
    return 0


def command_oils(args: argparse.Namespace) -> int:
    from .oils import presets

    print(f"{'oil':16} {'density kg/m3':>14} {'viscosity Pa s':>15} {'API':>6}  note")
    for oil in presets().values():
        print(f"{oil.name:16} {oil.density:14.1f} {oil.viscosity:15.4g} "
              f"{oil.api_gravity:6.1f}  {oil.note}")
    return 0


def add_case_file(command: argparse.ArgumentParser) -> None:
    command.add_argument("case", help="namelist case file, e.g. cases/cr092.nml (README.md "
                         "lists its variables)")


def add_overrides(command: argparse.ArgumentParser) -> None:
    command.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                         help="override a case variable (repeatable), e.g. --set cr=0.9 or "
                         "--set gravity_model=reduced")


def add_output_root(command: argparse.ArgumentParser) -> None:
    command.add_argument("--output-root", default="runs", help="directory of the run "
                         "directories (default: runs, in the working directory)")


def parser() -> argparse.ArgumentParser:
    top = argparse.ArgumentParser(prog="python -m pyslick", description=__doc__,
                                  formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = top.add_subparsers(dest="command", required=True)

    run = commands.add_parser("run", help="run a case file and write its run directory")
    add_case_file(run)
    add_overrides(run)
    run.add_argument("--quiet", action="store_true", help="no progress lines")
    run.add_argument("--resume", action="store_true",
                     help="go on from the checkpoint in the run directory")
    run.add_argument("--overwrite", action="store_true",
                     help="replace an unfinished run (interrupted, or stopped by a check) in "
                     "the run directory")
    run.add_argument("--plot", action="store_true",
                     help="also draw D(t) against Fay into RUN_DIR/diameter.png")
    run.set_defaults(handler=command_run)

    plot = commands.add_parser("plot", help="draw D(t) against Fay, or the oil's thickness "
                               "profile, from stored runs")
    plot.add_argument("runs", nargs="+", help="run directories, e.g. runs/cr092")
    plot.add_argument("--profile", action="store_true",
                      help="the thickness profile h(x) at each time profile.csv holds")
    plot.add_argument("-o", "--output", help="figure file (PNG, PDF, ...); default "
                      "FIRST_RUN/diameter.png (FIRST_RUN/profile.png with --profile)")
    plot.set_defaults(handler=command_plot)

    def parallel(command: argparse.ArgumentParser) -> None:
        add_output_root(command)
        command.add_argument("--workers", type=int, help="local processes (default: cores)")
        command.add_argument("--scheduler", metavar="ADDRESS",
                             help="run on an existing Dask cluster, e.g. tcp://127.0.0.1:8786")
        command.add_argument("--quiet", action="store_true", help="no progress bar")

    sweep = commands.add_parser("sweep", help="run a case over several CR values; write "
                                "Table 2, Table 3 and Figure 6")
    add_case_file(sweep)
    sweep.add_argument("--cr", type=float, nargs="+", help="default: 0.70 0.80 0.90 0.92")
    sweep.add_argument("--name", help="sweep directory name (default: sweep-CASE)")
    add_overrides(sweep)
    parallel(sweep)
    sweep.set_defaults(handler=command_sweep)

    paper = commands.add_parser("paper", help="the paper's results: the CR sweep on the "
                                "rigid plane under full and reduced gravity, the floating "
                                "and circular slicks beside them, every table and figure")
    paper.add_argument("case", nargs="?", default="cases/cr092.nml",
                       help="the rigid-plane case (default: cases/cr092.nml)")
    parallel(paper)
    paper.set_defaults(handler=command_paper)

    calibrate = commands.add_parser("calibrate", help="find the CR for which D_SPH(t_f) "
                                    "matches Fay (or --target)")
    add_case_file(calibrate)
    calibrate.add_argument("--target", type=float, metavar="METRES",
                           help="diameter to match instead of Fay's")
    calibrate.add_argument("--tolerance", type=float, default=0.005,
                           help="relative, default 0.005 (0.5 %%)")
    add_output_root(calibrate)
    add_overrides(calibrate)
    calibrate.set_defaults(handler=command_calibrate)

    handoff = commands.add_parser("handoff", help="continue a finished run with Fay's "
                                  "gravity-viscous and surface tension regimes")
    handoff.add_argument("run", help="run directory, e.g. runs/cr092")
    handoff.add_argument("--until", type=float, default=3.0, help="hours, default 3")
    handoff.add_argument("--spreading-coefficient", type=float, default=0.02,
                         help="N/m, default 0.02 (an assumed order of magnitude)")
    handoff.add_argument("-o", "--output", help="figure (default RUN/handoff.png)")
    handoff.set_defaults(handler=command_handoff)

    from .studies import SECTIONS

    validate = commands.add_parser("validate", help="the studies against physics ("
                                   + "; ".join(f"{name}: {about}" for name, about in
                                               SECTIONS.items())
                                   + "): runs them (hours; finished runs are reused) and "
                                   "writes docs/validation.md")
    validate.add_argument("--study", choices=(*SECTIONS, "all"), default="all",
                          help="which study's runs and section (default all; the others' "
                          "sections are kept)")
    add_output_root(validate)
    validate.add_argument("--workers", type=int, default=2,
                          help="runs at once, sharing the cores (default 2)")
    validate.add_argument("--long", action="store_true",
                          help="also the runs of hours (the dx = 0.01 m resolution runs); "
                          "without it the document uses them only once they have finished")
    validate.set_defaults(handler=command_validate)

    from .ladder import QUANTITY_FORMS

    converge = commands.add_parser("converge", help="run a case at several particle spacings "
                                   "and estimate each quantity's converged value and error "
                                   "(Celik et al. 2008's GCI); writes <case>-convergence/")
    add_case_file(converge)
    converge.add_argument("--spacings", type=float, nargs="+", default=[0.04, 0.02, 0.01],
                          metavar="DX", help="particle spacings in m, coarse to fine "
                          "(default 0.04 0.02 0.01)")
    converge.add_argument("--end-time-in-t-f", type=float, default=None, metavar="K",
                          help="run each to K t_f (default: the case's end)")
    converge.add_argument("--quantities", nargs="+", metavar="NAME",
                          help="the quantities to report, the first the one the runs' "
                          "errors and --target-error are of (default: all the runs have, "
                          f"of {', '.join(repr(q) for q in QUANTITY_FORMS)})")
    converge.add_argument("--target-error", type=float, metavar="FRACTION",
                          help="predict the spacing and time loop that give the first "
                          "quantity this relative error, e.g. 0.02")
    converge.add_argument("--scheduler", metavar="ADDRESS",
                          help="run on an existing Dask cluster, e.g. tcp://127.0.0.1:8786")
    converge.add_argument("--quiet", action="store_true", help="no progress lines")
    converge.add_argument("--workers", type=int, default=2,
                          help="runs at once, sharing the cores (default 2)")
    add_overrides(converge)
    add_output_root(converge)
    converge.set_defaults(handler=command_converge)

    oils = commands.add_parser("oils", help="list the oil presets (&fluid oil = 'NAME')")
    oils.set_defaults(handler=command_oils)

    check = commands.add_parser("check", help="read and check a case file without running")
    add_case_file(check)
    add_overrides(check)
    check.set_defaults(handler=command_check)
    # A subcommand's bad option is told with that subcommand's usage, not the top's.
    for command in commands.choices.values():
        command.set_defaults(command_parser=command)
    return top


def main(argv: Sequence[str] | None = None) -> int:
    args, unknown = parser().parse_known_args(argv)
    if unknown:
        args.command_parser.error(f"unrecognized arguments: {' '.join(unknown)}")
    try:
        return args.handler(args)
    except PyslickError as error:
        # RunInterrupted is a KeyboardInterrupt too: it must come first, with its status.
        print(f"pyslick: error: {error}", file=sys.stderr)
        return error.status
    except KeyboardInterrupt:
        print("pyslick: interrupted; finished runs and the checkpoints of interrupted ones "
              "are kept: the same command goes on from them", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
