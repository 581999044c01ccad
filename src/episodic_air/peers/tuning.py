"""Each peer's small tuning grid, and choosing its point on tuning data only.

``tune(name, demonstrations, ...)`` scores every point of ``GRIDS[name]`` by leave-one-out over
the demonstrations of each goal: the peer is trained on all but one and replayed, tick by tick
(``begin``, ``act`` on every reading, no behavior label given), on the one left out; the score is
the share of its ticks where the choice is the demonstrated behavior, over every fold. The point
with the best score wins (ties: the earlier point of the grid, the grid's first point being the
peer's published or default setting). A goal with a single demonstration (or whose other
demonstrations show a single behavior) gives no fold; with no fold at all the first point wins
and the record says so.

Callers pass tuning data only: ``replay`` its training logs (never the held-out log), the
simulator's tuning seeds (never evaluate's seeds). The record (``grid``, each point's score and
tick count, ``winner``) goes into the JSON of the comparison it served.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from episodic_air.controller import Demonstration
from episodic_air.peers.common import Sensors

__all__ = ["GRIDS", "TUNED", "leave_one_out_score", "tune", "tune_on_seeds"]

_PFOE_GRID = [{"particles": p, "sonar_floor_m": f} for p in (1000, 2000) for f in (0.05, 0.2)]

GRIDS: dict[str, list[dict[str, Any]]] = {
    "pfoe": _PFOE_GRID,
    "pfoe-1pct": _PFOE_GRID,
    "pfoe-advance": _PFOE_GRID,
    "pfoe-mode": _PFOE_GRID,
    "pfoe-replay": _PFOE_GRID,
    "bc-gbt": [{"learning_rate": lr, "max_leaf_nodes": n} for n in (31, 15) for lr in (0.1, 0.05, 0.2)],
    "bc-history": [{"window": w, "hold": h, "previous": p} for p in (True, False) for h in (3, 1) for w in (30, 50)],
    "bc-knn-memoryless": [{"k": k} for k in (5, 1, 15)],
    "bc-mlp-1s": [{"alpha": a} for a in (1e-3, 1e-4, 1e-2)],
}
"""Peer name -> the points tried (first: the default). PFoE: particles 1000 (published) or 2000, the
log floor 5 or 20 cm; trees: learning rate and leaves; bc-history: window 3 or 5 s,
hold 3 or 1 tick, with or without the previous choice; kNN: k; MLP: L2 alpha."""


def _folds(demonstrations: Sequence[Demonstration]) -> list[tuple[list[Demonstration], Demonstration]]:
    out = []
    for i, held in enumerate(demonstrations):
        rest = [d for j, d in enumerate(demonstrations) if j != i and d.goal == held.goal]
        others = [d for j, d in enumerate(demonstrations) if j != i and d.goal != held.goal]
        if rest and np.unique(np.concatenate([d.behaviors for d in rest])).size >= 2:
            out.append(([*rest, *others], held))
    return out


def leave_one_out_score(name: str, demonstrations: Sequence[Demonstration], params: Mapping[str, Any],
                        seed: int = 0, sensors: Sensors | None = None) -> tuple[int, int]:
    """(correct ticks, ticks) of peer ``name`` with ``params`` over the leave-one-out folds."""
    from episodic_air.peers import make_peer

    correct = total = 0
    for train, held in _folds(demonstrations):
        peer = make_peer(name, train, seed, sensors, params)
        peer.begin(held.goal)
        chosen = np.array([peer.act(o) for o in held.observations])
        peer.end(held.reached, held.observations[-1])
        correct += int(np.sum(chosen == held.behaviors))
        total += int(held.behaviors.shape[0])
    return correct, total


def tune(name: str, demonstrations: Sequence[Demonstration], seed: int = 0,
         sensors: Sensors | None = None) -> dict[str, Any]:
    """Every grid point's leave-one-out score and the winner: ``{"grid", "winner", "folds", "data"}``."""
    if name not in GRIDS:
        raise ValueError(f"tune: no grid for peer '{name}' (grids: {', '.join(GRIDS)})")
    rows: list[dict[str, Any]] = []
    for params in GRIDS[name]:
        c, n = leave_one_out_score(name, demonstrations, params, seed, sensors)
        rows.append({"params": dict(params), "correct": c, "ticks": n, "accuracy": c / n if n else None})
    scored = [r for r in rows if r["accuracy"] is not None]
    best = max(scored, key=lambda r: r["accuracy"]) if scored else rows[0]  # max keeps the first of equals
    return {"grid": rows, "winner": dict(best["params"]), "folds": len(_folds(demonstrations)),
            "rule": "leave one demonstration out, tick accuracy, no label given; ties: the earlier point"}


TUNED: dict[str, dict[str, Any]] = {
    "pfoe": {"particles": 2000, "sonar_floor_m": 0.2},
    "pfoe-1pct": {"particles": 2000, "sonar_floor_m": 0.2},
    "pfoe-advance": {"particles": 2000, "sonar_floor_m": 0.05},
    "pfoe-mode": {"particles": 1000, "sonar_floor_m": 0.2},
    "pfoe-replay": {"particles": 1000, "sonar_floor_m": 0.05},
    "bc-gbt": {"learning_rate": 0.1, "max_leaf_nodes": 15},
    "bc-history": {"window": 50, "hold": 1, "previous": False},
    "bc-knn-memoryless": {"k": 5},
    "bc-mlp-1s": {"alpha": 0.01},
}
"""The settings ``evaluate`` drives each peer with: the winner of its grid on the simulator's tuning
seeds (``docs/peers/tuning.json``, written by ``python -m episodic_air.peers.tuning``; a test holds the
two equal). A peer missing here runs its default (the grid's first point)."""


def tune_on_seeds(first_seed: int, trials: int, demos: int = 5, route_name: str = "room8_to_room2",
                  names: Sequence[str] | None = None) -> dict[str, Any]:
    """Every peer's grid on the demonstrations of the tuning seeds ``first_seed ..`` (``trials`` of them,
    ``demos`` each, as ``evaluate`` records them), leave one demonstration out within each seed."""
    from episodic_air.peers import PEERS
    from episodic_air.routes import load_route
    from episodic_air.seeding import Seeds
    from episodic_air.teaching import record_demonstrations
    from episodic_air.world.maps import load_map

    route = load_route(route_name)
    office = load_map(route.map)
    recorded = [record_demonstrations(office, route, Seeds(first_seed + k), demos) for k in range(trials)]
    out: dict[str, Any] = {}
    for name in names or PEERS.names():
        rows: list[dict[str, Any]] = []
        for params in GRIDS[name]:
            c = n = 0
            for k, ds in enumerate(recorded):
                ck, nk = leave_one_out_score(name, ds, params, first_seed + k, Sensors.pioneer())
                c, n = c + ck, n + nk
            rows.append({"params": dict(params), "correct": c, "ticks": n, "accuracy": c / n if n else None})
        best = max(rows, key=lambda r: -1.0 if r["accuracy"] is None else r["accuracy"])
        out[name] = {"grid": rows, "winner": dict(best["params"])}
        print(f"{name}: winner {best['params']} ({best['accuracy']:.4f})", flush=True)
    return {"route": route_name, "tuning_seeds": list(range(first_seed, first_seed + trials)), "demos": demos,
            "rule": "leave one demonstration out within each seed, tick accuracy, no label given; "
                    "ties: the earlier point", "peers": out}


def _main(argv: Sequence[str] | None = None) -> int:
    import argparse
    import json
    from pathlib import Path

    p = argparse.ArgumentParser(prog="python -m episodic_air.peers.tuning",
                                description="each peer's tuning grid on the simulator's tuning seeds")
    p.add_argument("--first-seed", type=int, default=9000,
                   help="the first tuning seed (not one of evaluate's reported seeds, 12000 and up)")
    p.add_argument("--trials", type=int, default=2)
    p.add_argument("--peers", default=None, help="comma-separated (default: every peer)")
    p.add_argument("--out", default="docs/peers/tuning.json")
    args = p.parse_args(argv)
    result = tune_on_seeds(args.first_seed, args.trials, names=args.peers.split(",") if args.peers else None)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(_main())
