"""``episodic-air reproduce FIG... | all``: the paper's figures, measured here (PNG + JSON + REPORT.md)."""

from __future__ import annotations

import argparse

from episodic_air.commands.common import nonneg_int, positive_int

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``reproduce``."""
    p = sub.add_parser("reproduce", help="reproduce the paper's figures (2, 3, 7-10): PNG + JSON + REPORT.md",
                       description="'episodic-air reproduce FIG... | all [--quick] --out DIR': the paper's figures, "
                                   "measured here. Each figure asked for writes DIR/figN.png and DIR/figN.json (raw "
                                   "data, settings, seed, fitted numbers, claims); then DIR/REPORT.md sets each claim "
                                   "of the paper beside our measurement and says whether it holds.",
                       epilog="Exit status: 0 written, 1 an internal error (a bug: one line on stderr; --traceback "
                              "shows where), 2 refused (bad input: one line on stderr, nothing written).")
    p.add_argument("figures", nargs="+", metavar="FIG", help="fig2 fig3 fig7 fig8 fig9 fig10, or all")
    p.add_argument("--out", default="runs/reproduce", help="output folder (default runs/reproduce)")
    p.add_argument("--quick", action="store_true", help="fewer repeats and sizes, same shapes (minutes)")
    p.add_argument("--workers", type=positive_int, default=2, help="local worker processes (default 2; 1 = in-process)")
    p.add_argument("--ray-address", default=None,
                   help="run repetitions on Ray: auto, HOST:PORT, or local (a private instance; needs .[ray])")
    p.add_argument("--seed", type=nonneg_int, default=0, help="base seed; every repetition derives its own")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Check the figure names and the folder, then :func:`episodic_air.experiments.reproduce.reproduce`."""
    # Imported here, not at the top: --help and argument errors load no numpy.
    import importlib.util
    import json
    import sys

    from episodic_air.errors import OptionError, PathError, bad_input
    from episodic_air.experiments.registry import resolve_names
    from episodic_air.outputs import check_out_dir

    with bad_input(OptionError):
        resolve_names(args.figures)
    if args.ray_address is not None and importlib.util.find_spec("ray") is None:
        raise OptionError("--ray-address needs ray: pip install 'episodic-air[ray]'")
    with bad_input(PathError):
        check_out_dir(args.out)
    # Imported only now: a refusal above loads no figure (numba, MuJoCo, matplotlib).
    from episodic_air.experiments.reproduce import reproduce
    from episodic_air.experiments.runner import RayRunner, make_runner

    with bad_input(OptionError):
        runner = make_runner(args.workers, args.ray_address)
    try:
        summary = reproduce(args.figures, args.out, profile="quick" if args.quick else "full", seed=args.seed,
                            runner=runner, log=sys.stderr)
    finally:
        if isinstance(runner, RayRunner):
            runner.shutdown()
    print(json.dumps(summary, indent=2))
    return 0
