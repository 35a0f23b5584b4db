"""``evolve run CASE -o RUN.h5``: multi-pass corrugation evolution into a run file."""

from __future__ import annotations

import sys

from ..errors import InputError
from .common import add_case_arguments, case_from_args, check_output_path

HELP = "run the multi-pass evolution of a case into an HDF5 run file"


def add_arguments(parser) -> None:
    add_case_arguments(parser)
    parser.add_argument("-o", "--output", required=True, metavar="RUN.h5", help="run file to write")
    add_run_options(parser)
    parser.add_argument("--force", action="store_true", help="overwrite an existing run file")


def add_run_options(parser) -> None:
    parser.add_argument("--passes", type=int, default=None, metavar="N",
                        help="simulated passages (run: default evolution.passes; resume: "
                             "this many more, default: up to the run's target)")
    parser.add_argument("--quiet", action="store_true", help="no progress output")


def check_passes(n, done: int = 0) -> int | None:
    """*n* passages (``--passes``) checked against the range of ``evolution.passes``, with
    *done* passages already in the run file."""
    from ..case import MAX_PASSES

    if n is not None and n < 1:
        raise InputError(f"--passes: must be >= 1 (got {n})")
    if n is not None and n + done > MAX_PASSES:
        raise InputError(f"--passes: at most {MAX_PASSES - done} more passages (got {n}; "
                         f"a run holds at most {MAX_PASSES})")
    return n


def drive(path, engine, profile, *, passages_done: int, target: int, run_time: float,
          quiet: bool) -> int:
    """Run the loop with signal handling and progress; the command's exit status."""
    from ..evolution.loop import run_passages
    from ..evolution.progress import Progress
    from ..evolution.signals import StopOnSignal

    progress = Progress(passages_done, target, quiet=quiet)
    progress.message(f"{engine.case.name}: {engine.name} engine, passages "
                     f"{passages_done + 1}..{target} into {path}")
    with StopOnSignal() as stop:
        try:
            result = run_passages(path, engine, profile, passages_done=passages_done,
                                  target=target, run_time=run_time, progress=progress,
                                  stop=stop)
        finally:
            progress.close()
    if result.exit_status:
        name = {130: "SIGINT", 143: "SIGTERM"}.get(result.exit_status, "a signal")
        # reported even with --quiet: the run did not reach its target
        print(f"evolve: stopped by {name} after passage {result.passages_done}; "
              f"checkpoint written to {path}", file=sys.stderr)
    else:
        progress.message(f"{result.passages_done} passages in {path} "
                         f"({result.run_time:.1f} s computing)")
    return result.exit_status


def run(args) -> int:
    from ..evolution.api import start_run
    from ..evolution.runfile import run_lock
    from ..io.atomic import check_replaceable, resolved

    case = case_from_args(args)
    out = check_output_path(args.output, "-o")
    if out.exists() and not args.force:
        raise InputError(f"-o {out}: file exists (use --force to overwrite)")
    check_replaceable(resolved(out), "-o")   # before the (long) model build
    n = check_passes(args.passes) or case.evolution.passes
    with run_lock(out):
        engine, profile, n = start_run(case, out, passes=n, force=args.force)
        return drive(out, engine, profile, passages_done=0, target=n, run_time=0.0,
                     quiet=args.quiet)
