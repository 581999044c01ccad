"""``episodic-air evaluate``: every controller on the same seeds, demonstrations and conditions."""

from __future__ import annotations

import argparse

from episodic_air.commands.common import PEER_NAMES, add_config, nonneg_int, positive_int, room
from episodic_air.evaluation.spec import (
    CONDITIONS,
    DEFAULT_CONTROLLERS,
    DEFAULT_ROUTE,
    ERRAND_CONDITIONS,
    ERRANDS,
    ERRANDS_PLAN,
    REPORTED_FIRST_BUILDING,
    SPEED_CONDITIONS,
    EvaluationSpec,
    estimate_minutes,
)

__all__ = ["CONTROLLER_NAMES", "FAULT_NAMES", "add_parser", "estimate_line", "run", "spec_from_args"]

# The names the help lists and the options are checked against, restated here so that neither --help nor a
# refused name loads a controller (numba, scikit-learn) or the sensor faults (numpy): a test holds each equal to
# its registry (evaluation.controllers.CONTROLLERS, evaluation.conditions.FAULT_CONDITIONS).
CONTROLLER_NAMES = ("air", "air-paper", "air-full", "replay", "wander", "switching", *PEER_NAMES)
FAULT_NAMES = ("fault-dead_sonar", "fault-dropout_bursts", "fault-stuck_bumper")
_DEFAULT = EvaluationSpec(DEFAULT_CONTROLLERS)
"""The spec of ``episodic-air evaluate`` without options: the options' defaults."""
_PLAN = ",".join(str(r) for r in ERRANDS_PLAN)


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``evaluate``."""
    p = sub.add_parser("evaluate", help="compare AIR with its peers on the same seeds, demonstrations and conditions",
                       description="Each trial (one seed) records its demonstrations once in the nominal world, then "
                                   "runs every controller under every condition; writes DIR/evaluation.json and "
                                   "DIR/evaluation.png. Before it starts it prints an estimate of its time; "
                                   "progress (trials done, ETA, the success so far) goes to stderr. With "
                                   "--buildings N each trial drives its own generated building (seed B + i), room "
                                   "pair and errand plan, and the operator's demonstrations are a row of their own "
                                   f"(controller 'operator': the ceiling). Building seeds below "
                                   f"{REPORTED_FIRST_BUILDING} are for tuning; report on {REPORTED_FIRST_BUILDING} "
                                   "and up, never tuned on.",
                       epilog="Exit status: 0 written, 2 refused (bad input: one line on stderr, nothing written).")
    p.add_argument("--trials", type=positive_int, default=None, metavar="N",
                   help=f"trials (seeds) per controller and condition (default {_DEFAULT.trials})")
    p.add_argument("--buildings", type=positive_int, default=None, metavar="N",
                   help="N trials, each on its own generated building (seeds B .. B+N-1), its own room pair and "
                        "errand plan of 4-5 rooms drawn from the building's seed; instead of --trials and "
                        "--map/--from/--to/--route")
    p.add_argument("--first-building", type=nonneg_int, default=None, metavar="B",
                   help=f"the first building seed (default {REPORTED_FIRST_BUILDING}: seeds below "
                        f"{REPORTED_FIRST_BUILDING} are for tuning, reported figures start there; "
                        "'episodic-air map generate --seed S' redraws building S)")
    p.add_argument("--out", default="runs/evaluate", metavar="DIR", help="output folder (default runs/evaluate)")
    add_config(p, "the configuration of the 'air' and 'air-full' controllers")
    p.add_argument("--first-seed", type=nonneg_int, default=_DEFAULT.first_seed, metavar="S",
                   help=f"the first trial seed (default {_DEFAULT.first_seed})")
    p.add_argument("--demos", type=positive_int, default=_DEFAULT.demos, metavar="K",
                   help=f"demonstrations per trial (default {_DEFAULT.demos})")
    p.add_argument("--controllers", default=",".join(DEFAULT_CONTROLLERS), metavar="NAMES",
                   help=f"comma-separated subset of {', '.join(CONTROLLER_NAMES)} (default "
                        f"{','.join(DEFAULT_CONTROLLERS)}; '' for none)")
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
    p.add_argument("--errands-plan", default=None, metavar="A,B,...",
                   help=f"the errands condition's plan (default {_PLAN}; with --buildings each trial draws its own)")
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
    _check_buildings(args)
    first_building = None if args.buildings is None else (
        REPORTED_FIRST_BUILDING if args.first_building is None else args.first_building)
    trials = args.buildings or args.trials or _DEFAULT.trials
    spec = EvaluationSpec(controllers, tuple(conditions), trials=trials, first_seed=args.first_seed,
                          demos=args.demos, route=args.route or DEFAULT_ROUTE, planned=planned, config=config,
                          variants=tuple(variants),
                          errands_plan=parse_plan(args.errands_plan or _PLAN, "--errands-plan"),
                          record=args.record, first_building=first_building)
    if first_building is None:
        office, _ = spec.main_route()  # as a trial finds it
        if spec.drives_errands:
            check_plan(office, spec.errands_plan, "--errands-plan")
    return spec


def _check_buildings(args: argparse.Namespace) -> None:
    """``--buildings`` and ``--first-building`` against the options they replace (one-line ValueErrors)."""
    if args.buildings is None:
        if args.first_building is not None:
            raise ValueError("--first-building: only with --buildings N (the number of generated buildings)")
        return
    for given, option in ((args.route, "--route"), (args.map, "--map"), (args.from_room, "--from"),
                          (args.to_room, "--to")):
        if given is not None:
            raise ValueError(f"--buildings: each trial draws its own building and room pair: give either "
                             f"--buildings or {option}")
    if args.trials is not None:
        raise ValueError("--trials: with --buildings N each trial is one building: give --buildings N alone")
    if args.errands_plan is not None:
        raise ValueError("--errands-plan: with --buildings each trial draws its own errand plan from its building")


def estimate_line(spec: EvaluationSpec, workers: int) -> str:
    """``evaluate: N trials x M controllers x C conditions, about T min on W workers``
    (:func:`~episodic_air.evaluation.spec.estimate_minutes`)."""
    m = len(spec.controllers) + len(spec.variants)
    minutes = estimate_minutes(spec, workers)
    shown = f"{minutes:.0f}" if minutes >= 10 else f"{minutes:.1f}"
    return (f"evaluate: {spec.trials} trials x {m} controllers x {len(spec.conditions)} conditions, about {shown} min "
            f"on {workers} worker{'s' if workers != 1 else ''}")


def run(args: argparse.Namespace) -> int:
    """Check every option (:func:`spec_from_args`), then :func:`episodic_air.evaluation.evaluate.evaluate`;
    print the tables."""
    # Imported here, not at the top: --help and argument errors load no numpy.
    from episodic_air.outputs import check_out_dir

    spec = spec_from_args(args)
    out = check_out_dir(args.out)
    if args.record is not None:
        check_out_dir(args.record, "--record")
    print(estimate_line(spec, args.workers), flush=True)
    # Imported only now: a refusal above loads no simulator, numba, matplotlib or scikit-learn.
    from episodic_air.evaluation.evaluate import evaluate

    res = evaluate(spec, out, workers=args.workers, ray_address=args.ray_address)
    for cond, block in res["conditions"].items():
        print(f"\n{cond}")
        print(f"  {'controller':11s} {'success':>8s} {'of':>9s} {'95% CI':>10s} {'path ratio':>11s} {'time s':>8s} "
              f"{'match us':>9s}")
        for name, r in block["controllers"].items():
            pr = "-" if r["path_ratio_mean"] is None else f"{r['path_ratio_mean']:.2f}"
            ts = "-" if r["time_s_mean"] is None else f"{r['time_s_mean']:.0f}"
            mu = "-" if r["matching_us_median"] is None else f"{r['matching_us_median']:.0f}"
            lo, hi = r["success_ci95"]
            of = f"{r['successes']}/{r['trials']}"
            ci = f"[{lo:.0%},{hi:.0%}]"
            print(f"  {name:11s} {r['success_rate']:8.0%} {of:>9s} {ci:>10s} {pr:>11s} {ts:>8s} {mu:>9s}")
    print(f"\nwrote {out / 'evaluation.json'}, {out / 'evaluation.png'}")
    return 0
