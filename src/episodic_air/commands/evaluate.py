"""``episodic-air evaluate``: every controller on the same seeds, demonstrations and conditions."""

from __future__ import annotations

import argparse

from episodic_air.commands.common import PEER_NAMES, add_config, nonneg_int, positive_int, room

__all__ = ["CONDITION_NAMES", "CONTROLLER_NAMES", "ERRANDS", "FAULT_NAMES", "SPEED_NAMES", "add_parser", "run"]

# The names the help lists and the options are checked against, restated here so that neither --help nor a
# refused name loads a controller (numba, scikit-learn): a test holds each equal to its registry
# (evaluation.controllers.CONTROLLERS, evaluation.conditions).
CONTROLLER_NAMES = ("air", "air-paper", "air-full", "replay", "wander", "switching", *PEER_NAMES)
CONDITION_NAMES = ("nominal", "perturbed", "kidnapped")
FAULT_NAMES = ("fault-dead_sonar", "fault-dropout_bursts", "fault-stuck_bumper")
SPEED_NAMES = tuple(f"speed-{s:.1f}" for s in (0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3))
ERRANDS = "errands"
ERRANDS_PLAN = "8,2,9,5,8"


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``evaluate``."""
    p = sub.add_parser("evaluate", help="compare AIR with its peers on the same seeds, demonstrations and conditions",
                       description="Each trial (one seed) records its demonstrations once in the nominal world, then "
                                   "runs every controller under every condition; writes DIR/evaluation.json and "
                                   "DIR/evaluation.png. Progress (trials done, ETA, the success so far) goes to "
                                   "stderr.",
                       epilog="Exit status: 0 written, 2 refused (bad input: one line on stderr, nothing written).")
    p.add_argument("--trials", type=positive_int, default=20, metavar="N",
                   help="trials (seeds) per controller and condition (default 20)")
    p.add_argument("--out", default="runs/evaluate", metavar="DIR", help="output folder (default runs/evaluate)")
    add_config(p, "the configuration of the 'air' and 'air-full' controllers")
    p.add_argument("--first-seed", type=nonneg_int, default=0, metavar="S", help="the first trial seed (default 0)")
    p.add_argument("--demos", type=positive_int, default=5, metavar="K", help="demonstrations per trial (default 5)")
    p.add_argument("--controllers", default=",".join(CONTROLLER_NAMES), metavar="NAMES",
                   help=f"comma-separated subset of {', '.join(CONTROLLER_NAMES)} (default all; '' for none)")
    p.add_argument("--conditions", default=",".join(CONDITION_NAMES), metavar="NAMES",
                   help=f"comma-separated subset of {', '.join(CONDITION_NAMES)} (default all three), or any of "
                        "the conditions below")
    p.add_argument("--faults", action="store_true",
                   help=f"also run the nominal world under each sensor fault ({', '.join(FAULT_NAMES)})")
    p.add_argument("--speeds", action="store_true",
                   help=f"also run the nominal world at each fixed speed factor ({', '.join(SPEED_NAMES)})")
    p.add_argument("--errands", action="store_true",
                   help=f"also run the errands condition (plan {ERRANDS_PLAN}, success per leg)")
    p.add_argument("--errands-plan", default=ERRANDS_PLAN, metavar="A,B,...",
                   help=f"the errands condition's plan (default {ERRANDS_PLAN})")
    p.add_argument("--workers", type=positive_int, default=2, metavar="N",
                   help="worker processes (default 2; 1 = in-process)")
    p.add_argument("--ray-address", default=None, metavar="ADDR",
                   help="run the trials on Ray: auto, HOST:PORT or local")
    p.add_argument("--record", default=None, metavar="DIR", help="also write every leg as a ROS 2 bag under DIR")
    p.add_argument("--variant", action="append", default=[], metavar="NAME=CONFIG",
                   help="an extra AIR controller NAME with CONFIG (a preset or a TOML), on the same demonstrations; "
                        "repeatable")
    p.add_argument("--route", default=None, metavar="ROUTE",
                   help="a shipped route name or a route TOML (default room8_to_room2)")
    p.add_argument("--map", default=None, metavar="MAP",
                   help="with --from/--to: plan the main route on this map instead")
    p.add_argument("--from", dest="from_room", type=room, default=None, metavar="A",
                   help="the planned route's start room")
    p.add_argument("--to", dest="to_room", type=room, default=None, metavar="B", help="the planned route's goal room")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Check every option, then :func:`episodic_air.evaluation.evaluate.evaluate`; print the tables."""
    # Imported here, not at the top: --help and argument errors load no numpy.
    from pathlib import Path

    from episodic_air.config import load_air_config
    from episodic_air.errand_plan import check_plan, parse_plan
    from episodic_air.outputs import check_out_dir
    from episodic_air.planner import plan_route
    from episodic_air.routes import load_route
    from episodic_air.world.maps import load_map

    config = load_air_config(args.config) if args.config else None
    controllers = [c for c in args.controllers.split(",") if c]
    conditions = [c for c in args.conditions.split(",") if c] + (list(FAULT_NAMES) if args.faults else [])
    conditions += [c for c in SPEED_NAMES if args.speeds and c not in conditions]
    conditions += [ERRANDS] if args.errands and ERRANDS not in conditions else []
    for c in controllers:  # as evaluate() checks them, before it is loaded
        if c not in CONTROLLER_NAMES:
            raise ValueError(f"--controllers: unknown controller {c!r} (known: {', '.join(CONTROLLER_NAMES)})")
    known = (*CONDITION_NAMES, *FAULT_NAMES, *SPEED_NAMES, ERRANDS)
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
        office = load_map(planned[0])  # the main route, as a trial finds it (TrialSpec.main_route)
        plan_route(office, args.from_room, args.to_room)
    else:
        office = load_map(load_route(args.route or "room8_to_room2").map)
    errands_plan = parse_plan(args.errands_plan, "--errands-plan")
    if ERRANDS in conditions:
        check_plan(office, errands_plan, "--errands-plan")
    out = check_out_dir(args.out)
    if args.record is not None:
        check_out_dir(args.record, "--record")
    # Imported only now: a refusal above loads no simulator, numba, matplotlib or scikit-learn.
    from episodic_air.evaluation.evaluate import evaluate

    res = evaluate(args.trials, out, controllers=controllers, conditions=conditions, first_seed=args.first_seed,
                   demos=args.demos, route_name=args.route or "room8_to_room2", planned=planned, config=config,
                   workers=args.workers, ray_address=args.ray_address, errands_plan=errands_plan,
                   record=None if args.record is None else Path(args.record), variants=variants)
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
