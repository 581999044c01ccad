"""``episodic-air replay``: a held-out robot log fed through AIR (and the peers), every tick scored against it.

``--folds LOG [LOG ...]`` instead of ``--memory`` and one log: every episode of the logs held out in
turn, AIR (a memory in RAM) and the peers taught the others (:mod:`episodic_air.logs.replay_folds`).
"""

from __future__ import annotations

import argparse
from typing import Any

from episodic_air.commands.common import PEER_NAMES, nonneg_int

__all__ = ["SWITCH_K", "add_parser", "run"]

SWITCH_K = 3
"""The default +-k of "near a switch": :data:`episodic_air.logs.replay_score.SWITCH_K` (a test holds the two equal)."""


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``replay``."""
    p = sub.add_parser("replay", help="feed a held-out robot log through AIR and score every tick against the log")
    p.add_argument("--memory", default=None, help="the SQLite memory file (read only; not with --folds)")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--bag", help="a rosbag2 folder (MCAP or sqlite3)")
    src.add_argument("--csv", help="a CSV log: a header, one row per tick")
    src.add_argument("--folds", nargs="+", default=None, metavar="LOG",
                     help="CSV logs or bag folders: each episode held out in turn, AIR and the peers taught the "
                          "others (no --memory, no --train); writes replay_folds.json and replay_folds.png")
    p.add_argument("--topics", default=None, help="TOML naming the log's topics, sensor ranges, labels")
    p.add_argument("--behavior-column", default="behavior", help="the CSV column of behavior labels")
    p.add_argument("--out", default="runs/replay", help="output folder (default runs/replay)")
    p.add_argument("--config", default=None, help="'paper', 'default' (the default) or an AIR config TOML")
    p.add_argument("--peers", default=None, help="also score these peers (e.g. pfoe,bc-gbt,bc-history)")
    p.add_argument("--train", nargs="+", default=None,
                   help="the logs (CSV files or bag folders) the peers learn and are tuned on, and the majority counts")
    p.add_argument("--no-tune", dest="tune", action="store_false",
                   help="the peers' default settings, no tuning grid on the training logs")
    p.add_argument("--switch-k", type=int, default=SWITCH_K, help=f"+-k ticks of 'near a switch' (default {SWITCH_K})")
    p.add_argument("--seed", type=nonneg_int, default=0, help="the peers' seed (particles) and the bootstrap's")
    p.add_argument("--anticipate", action="store_true",
                   help="between its events AIR follows the believed episode's switch ticks instead of holding "
                        "its choice (default: held)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Read the logs, the memory and the config and check the peers (every check first), then train and tune the
    peers and :func:`episodic_air.logs.replay.replay_log`; write replay.json and replay.png."""
    # Imported here, not at the top: --help and argument errors load no numpy.
    import json
    from pathlib import Path

    from episodic_air.config import load_air_config
    from episodic_air.errors import OptionError, PathError, bad_input
    from episodic_air.logs.importer import memory_in_ram, read_log
    from episodic_air.logs.topics import LogError, load_spec
    from episodic_air.outputs import check_out_dir

    if args.folds is not None:
        return _run_folds(args)
    if args.memory is None:
        raise OptionError("--memory: required with --bag or --csv (a memory to replay over)")
    with bad_input():
        log = read_log(args.bag, args.csv, args.topics, args.behavior_column)
        memory = memory_in_ram(args.memory)
    if memory.m != log.m:
        raise LogError(f"{log.source}: the log has {log.m} readings, the memory stores m = {memory.m}")
    config = load_air_config(args.config)
    with bad_input():
        labels = load_spec(args.topics).labels
    names = [n for n in (args.peers or "").split(",") if n]
    if names and not args.train:
        raise OptionError("--peers: the peers learn from tick-by-tick logs: give them with --train LOG [LOG ...]")
    for n in names:  # an unknown name fails before any training (as PEERS[n] would)
        if n not in PEER_NAMES:
            raise OptionError(f"--peers: unknown peer '{n}' (known: {', '.join(PEER_NAMES)})")
    with bad_input():
        train = [read_log(t if Path(t).is_dir() else None, None if Path(t).is_dir() else t, args.topics,
                          args.behavior_column) for t in args.train or []]
    with bad_input(PathError):
        check_out_dir(args.out)
    # Imported only now: a refusal above loads no episodic subsystem (numba), peer (scikit-learn) or picture.
    from episodic_air.controller import Controller, Demonstration
    from episodic_air.logs.replay import log_demonstrations, replay_log, replay_png, sensors_for
    from episodic_air.outputs import out_dir

    peers: dict[str, Controller] = {}
    tuning: dict[str, Any] = {}
    demos: list[Demonstration] | None = None
    if train:  # the peers (scikit-learn) are loaded only when they are trained
        from episodic_air.peers import make_peer
        from episodic_air.peers.tuning import tune

        demos = log_demonstrations(train, memory, labels=labels)
        sensors = sensors_for(log, config)
        for n in names:
            tuning[n] = tune(n, demos, args.seed, sensors) if args.tune else {"grid": [], "winner": {}}
            peers[n] = make_peer(n, demos, args.seed, sensors, tuning[n]["winner"])
    report = replay_log(log, memory, config, labels=labels, peers=peers, train=demos, k=args.switch_k,
                        seed=args.seed, anticipate=args.anticipate)
    report["memory"] = str(args.memory)
    report["train"] = list(args.train or [])
    report["tuning"] = tuning
    report["peers"] = {n: p.config() for n, p in peers.items() if hasattr(p, "config")}
    out = out_dir(args.out)
    (out / "replay.json").write_text(json.dumps(report, indent=1) + "\n")
    png = replay_png(out / "replay.png", report, log)
    print(f"replayed {log.source} ({len(log)} ticks, {report['switch_ticks']} switch ticks) over {args.memory}: "
          f"{report['events']} AIR events; accuracy all / switch / +-{args.switch_k} / macro-F1:")
    for name, r in report["controllers"].items():
        def pct(x: dict[str, Any]) -> str:
            return "-" if x["accuracy"] is None else f"{x['accuracy']:.3f}"
        print(f"  {name} ({r['kind']}): {pct(r['all'])} / {pct(r['switch'])} / "
              f"{pct(r[f'near_switch_k{args.switch_k}'])} / {r['macro_f1']:.3f}")
    print(f"wrote {out / 'replay.json'}, {png}")
    return 0


def _read(path: str, topics: str | None, behavior_column: str) -> Any:
    """The log at ``path``: a bag folder or a CSV file."""
    from pathlib import Path

    from episodic_air.logs.importer import read_log

    return read_log(path if Path(path).is_dir() else None, None if Path(path).is_dir() else path, topics,
                    behavior_column)


def _run_folds(args: argparse.Namespace) -> int:
    """``--folds``: read every log and check the options (every check first), then
    :func:`episodic_air.logs.replay_folds.replay_folds`; write replay_folds.json and replay_folds.png."""
    import json
    import shlex

    from episodic_air.config import load_air_config
    from episodic_air.errors import OptionError, PathError, bad_input
    from episodic_air.logs.topics import load_spec
    from episodic_air.outputs import check_out_dir

    for flag, value in (("--memory", args.memory), ("--train", args.train)):
        if value is not None:
            raise OptionError(f"{flag}: not taken with --folds (each fold teaches AIR and the peers the other logs)")
    names = [n for n in (args.peers or "").split(",") if n]
    for n in names:
        if n not in PEER_NAMES:
            raise OptionError(f"--peers: unknown peer '{n}' (known: {', '.join(PEER_NAMES)})")
    config = load_air_config(args.config)
    with bad_input():
        logs = [_read(f, args.topics, args.behavior_column) for f in args.folds]
        labels = load_spec(args.topics).labels
        from episodic_air.logs.replay_folds import fold_units

        units = fold_units(logs)
        from episodic_air.logs.importer import require_a_change

        for u in units:
            require_a_change(u)
    with bad_input(PathError):
        check_out_dir(args.out)
    from episodic_air.logs.replay import sensors_for
    from episodic_air.logs.replay_folds import folds_png, replay_folds
    from episodic_air.outputs import out_dir

    def make_peers(demos: Any, held: Any, memory: Any) -> tuple[dict[str, Any], dict[str, Any]]:
        if not names:
            return {}, {}
        from episodic_air.peers import make_peer
        from episodic_air.peers.tuning import tune

        sensors = sensors_for(held, config)
        peers, tuning = {}, {}
        for n in names:
            winner = tune(n, demos, args.seed, sensors)["winner"] if args.tune else {}
            tuning[n] = winner
            peers[n] = make_peer(n, demos, args.seed, sensors, winner)
        return peers, tuning

    report = replay_folds(logs, config, labels=labels, peers=make_peers, seed=args.seed, k=args.switch_k,
                          anticipate=args.anticipate)
    given = [("--topics", args.topics), ("--peers", args.peers), ("--config", args.config),
             ("--switch-k", args.switch_k if args.switch_k != SWITCH_K else None),
             ("--seed", args.seed or None), ("--out", args.out)]
    line = ["episodic-air", "replay", "--folds", *args.folds,
            *(f"{flag} {v}" for flag, v in given if v is not None),
            *(["--no-tune"] if not args.tune else []), *(["--anticipate"] if args.anticipate else [])]
    report = {"command": " ".join(shlex.quote(w) if " " not in w else w for w in line), **report}
    out = out_dir(args.out)
    (out / "replay_folds.json").write_text(json.dumps(report, indent=1) + "\n")
    png = folds_png(out / "replay_folds.png", report)
    print(f"{len(report['folds'])} folds of {len(units)} episodes; {report['rule']}; mean over folds "
          "(bootstrap 95 % over folds), every tick / switch ticks:")
    for name, r in report["across"].items():
        def show(x: dict[str, Any]) -> str:
            if x["mean"] is None:
                return "-"
            lo, hi = x["bootstrap_ci95"]
            return f"{x['mean']:.3f} [{lo:.3f}, {hi:.3f}]"
        print(f"  {name} ({r['kind']}): {show(r['all'])} / {show(r['switch'])}")
    print(f"wrote {out / 'replay_folds.json'}, {png}")
    return 0
