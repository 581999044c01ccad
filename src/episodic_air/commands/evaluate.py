"""``episodic-air evaluate``: every controller on the same seeds, demonstrations and conditions."""

from __future__ import annotations

import argparse

from episodic_air.commands.common import PEER_NAMES, add_config, nonneg_int, positive_int, room
from episodic_air.evaluation.spec import (
    CONDITIONS,
    DEFAULT_ROUTE,
    ERRAND_CONDITIONS,
    ERRANDS,
    ERRANDS_PLAN,
    SPEED_CONDITIONS,
    EvaluationSpec,
)

__all__ = ["CONTROLLER_NAMES", "FAULT_NAMES", "add_parser", "run", "spec_from_args"]

# The names the help lists and the options are checked against, restated here so that neither --help nor a
# refused name loads a controller (numba, scikit-learn) or the sensor faults (numpy): a test holds each equal to
# its registry (evaluation.controllers.CONTROLLERS, evaluation.conditions.FAULT_CONDITIONS).
CONTROLLER_NAMES = ("air", "air-paper", "air-full", "replay", "wander", "switching", *PEER_NAMES)
FAULT_NAMES = ("fault-dead_sonar", "fault-dropout_bursts", "fault-stuck_bumper")
_DEFAULT = EvaluationSpec(CONTROLLER_NAMES)
"""The spec of ``episodic-air evaluate`` without options: the options' defaults."""
_PLAN = ",".join(str(r) for r in ERRANDS_PLAN)


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``evaluate``."""
    p = sub.add_parser("evaluate", help="compare AIR with its peers on the same seeds, demonstrations and conditions",
                       description="Each trial (one seed) records its demonstrations once in the nominal world, then "
                                   "runs every controller under every condition; writes DIR/evaluation.json and "
                                   "DIR/evaluation.png. Progress (trials done, ETA, the success so far) goes to "
                                   "stderr.",
                       epilog="Exit status: 0 written, 2 refused (bad input: one line on stderr, nothing written).")
    p.add_argument("--trials", type=positive_int, default=_DEFAULT.trials, metavar="N",
                   help=f"trials (seeds) per controller and condition (default {_DEFAULT.trials})")
    p.add_argument("--out", default="runs/evaluate", metavar="DIR", help="output folder (default runs/evaluate)")
    add_config(p, "the configuration of the 'air' and 'air-full' controllers")
    p.add_argument("--first-seed", type=nonneg_int, default=_DEFAULT.first_seed, metavar="S",
                   help=f"the first trial seed (default {_DEFAULT.first_seed})")
    p.add_argument("--demos", type=positive_int, default=_DEFAULT.demos, metavar="K",
                   help=f"demonstrations per trial (default {_DEFAULT.demos})")
    p.add_argument("--controllers", default=",".join(CONTROLLER_NAMES), metavar="NAMES",
                   help=f"comma-separated subset of {', '.join(CONTROLLER_NAMES)} (default all; '' for none)")
    p.add_argument("--conditions", default=",".join(_DEFAULT.conditions), metavar="NAMES",
                   help=f"comma-separated subset of {', '.join(CONDITIONS)} (default all three), or any of "
                        "the conditions below, or errands-speed (the errands plan at the speed factor perturbed "
                        "draws, no box)")
    p.add_argument("--faults", action="store_true",
                   help=f"also run the nominal world under each sensor fault ({', '.join(FAULT_NAMES)})")
    p.add_argument("--speeds", action="store_true",
                   help=f"also run the nominal world at each fixed speed factor ({', '.join(SPEED_CONDITIONS)})")
    p.add_argument("--errands", action="store_true",
                   help=f"also run the errands condition (plan {_PLAN}, success per leg)")
    p.add_argument("--errands-plan", default=_PLAN, metavar="A,B,...",
                   help=f"the errands condition's plan (default {_PLAN})")
    p.add_argument("--workers", type=positive_int, default=2, metavar="N",
                   help="worker processes (default 2; 1 = in-process)")
    p.add_argument("--ray-address", default=None, metavar="ADDR",
                   help="run the trials on Ray: auto, HOST:PORT or local")
    p.add_argument("--record", default=None, metavar="DIR", help="also write every leg as a ROS 2 bag under DIR")
    p.add_argument("--variant", action="append", default=[], metavar="NAME=CONFIG",
                   help="an extra AIR controller NAME with CONFIG (a preset or a TOML), on the same demonstrations; "
                        "repeatable")
    p.add_argument("--route", default=None, metavar="ROUTE",
                   help=f"a shipped route name or a route TOML (default {DEFAULT_ROUTE})")
    p.add_argument("--map", default=None, metavar="MAP",
                   help="with --from/--to: plan the main route on this map instead")
    p.add_argument("--from", dest="from_room", type=room, default=None, metavar="A",
                   help="the planned route's start room")
    p.add_argument("--to", dest="to_room", type=room, default=None, metavar="B", help="the planned route's goal room")
    p.set_defaults(run=run)


def spec_from_args(args: argparse.Namespace) -> EvaluationSpec:
    """The evaluation the options ask for, every option checked (a one-line ``ValueError`` or the loaders'
    errors otherwise), before a simulator, numba or scikit-learn is loaded."""
    # Imported here, not at the top: --help and argument errors load no numpy.
    from episodic_air.config import load_air_config
    from episodic_air.errand_plan import check_plan, parse_plan

    config = load_air_config(args.config) if args.config else None
    controllers = tuple(c for c in args.controllers.split(",") if c)
    conditions = [c for c in args.conditions.split(",") if c] + (list(FAULT_NAMES) if args.faults else [])
    conditions += [c for c in SPEED_CONDITIONS if args.speeds and c not in conditions]
    conditions += [ERRANDS] if args.errands and ERRANDS not in conditions else []
    for c in controllers:  # as evaluate() checks them, before it is loaded
        if c not in CONTROLLER_NAMES:
            raise ValueError(f"--controllers: unknown controller {c!r} (known: {', '.join(CONTROLLER_NAMES)})")
    known = (*CONDITIONS, *FAULT_NAMES, *SPEED_CONDITIONS, *ERRAND_CONDITIONS)
    for c in conditions:
        if c not in known:
            raise ValueError(f"--conditions: unknown condition {c!r} (known: {', '.join(known)})")
    variants = []
    for v in args.variant:
        name, sep, cfg = v.partition("=")
        if not sep or not name or not cfg:
            raise ValueError(f"--variant: expected NAME=CONFIG (a preset or a TOML), got {v!r}")
        if name in CONTROLLER_NAMES:
            raise ValueError(f"--variant: {name!r} is already a controller's name")
        variants.append((name, load_air_config(cfg)))
    planned = None
    if args.map is not None or args.from_room is not None or args.to_room is not None:
        if args.route is not None:
            raise ValueError("--route names its own map and rooms: give either --route or --map/--from/--to")
        if args.from_room is None or args.to_room is None:
            raise ValueError("--map/--from/--to: all three are needed to plan the main route")
        planned = (args.map or "office", args.from_room, args.to_room)
    spec = EvaluationSpec(controllers, tuple(conditions), trials=args.trials, first_seed=args.first_seed,
                          demos=args.demos, route=args.route or DEFAULT_ROUTE, planned=planned, config=config,
                          variants=tuple(variants), errands_plan=parse_plan(args.errands_plan, "--errands-plan"),
                          record=args.record)
    office, _ = spec.main_route()  # as a trial finds it
    if spec.drives_errands:
        check_plan(office, spec.errands_plan, "--errands-plan")
    return spec


def run(args: argparse.Namespace) -> int:
    """Check every option (:func:`spec_from_args`), then :func:`episodic_air.evaluation.evaluate.evaluate`;
    print the tables."""
    # Imported here, not at the top: --help and argument errors load no numpy.
    from episodic_air.outputs import check_out_dir

    spec = spec_from_args(args)
    out = check_out_dir(args.out)
    if args.record is not None:
        check_out_dir(args.record, "--record")
    # Imported only now: a refusal above loads no simulator, numba, matplotlib or scikit-learn.
    from episodic_air.evaluation.evaluate import evaluate

    res = evaluate(spec, out, workers=args.workers, ray_address=args.ray_address)
    for cond, block in res["conditions"].items():
        print(f"\n{cond}")
        print(f"  {'controller':11s} {'success':>8s} {'path ratio':>11s} {'time s':>8s} {'match us':>9s}")
        for name, r in block["controllers"].items():
            pr = "-" if r["path_ratio_mean"] is None else f"{r['path_ratio_mean']:.2f}"
            ts = "-" if r["time_s_mean"] is None else f"{r['time_s_mean']:.0f}"
            mu = "-" if r["matching_us_median"] is None else f"{r['matching_us_median']:.0f}"
            print(f"  {name:11s} {r['success_rate']:8.0%} {pr:>11s} {ts:>8s} {mu:>9s}")
    print(f"\nwrote {out / 'evaluation.json'}, {out / 'evaluation.png'}")
    return 0
