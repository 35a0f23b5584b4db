"""``evolve resume RUN.h5``: continue a run file (bit-identical to an uninterrupted run)."""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from .common import add_set_argument
from .run import add_run_options, check_passes, drive

HELP = "continue an evolution run file (N more passages, or up to its target)"


def add_arguments(parser) -> None:
    parser.add_argument("runfile", metavar="RUN.h5", help="run file written by evolve run")
    add_run_options(parser)
    parser.add_argument("--case", default=None, metavar="CASE",
                        help="refuse unless the run is of this case (with its --set overrides)")
    add_set_argument(parser)


def run(args) -> int:
    from ..evolution.runfile import run_lock
    from ..io.atomic import check_replaceable, resolved

    n = check_passes(args.passes)
    if args.overrides and not args.case:
        raise InputError("--set: only with --case (the run file records its own case)")
    if not Path(args.runfile).is_file():
        raise InputError(f"{args.runfile}: file not found")
    check_replaceable(resolved(args.runfile))   # before a passage is computed
    with run_lock(args.runfile):
        return _resume(args, n)


def _resume(args, n) -> int:
    from ..case import load_case
    from ..evolution.engine import build_engine
    from ..evolution.runfile import open_run

    state = open_run(args.runfile)
    if args.case:
        other = load_case(args.case, overrides=args.overrides)
        if other.fingerprint() != state.case.fingerprint():
            raise InputError(f"{state.path}: the run is of case {state.case.name!r} "
                             f"(fingerprint {state.case.fingerprint()[:12]}...), not of "
                             f"{args.case} ({other.fingerprint()[:12]}...)")
    check_passes(n, state.passages_done)
    target = state.passages_done + n if n else state.target_passes
    if target <= state.passages_done:
        if not args.quiet:
            print(f"evolve: {state.path}: run complete ({state.passages_done} passages); "
                  "use --passes N for more")
        return 0
    from ..evolution.runfile import check_run_size

    check_run_size(state.case, state.grid.n_cells, target)
    engine = build_engine(state.case, state.grid)
    return drive(state.path, engine, state.profile, passages_done=state.passages_done,
                 target=target, run_time=state.run_time, quiet=args.quiet)
