"""The tables of the README and of the site's pages, written from the committed JSONs under ``docs/``.

A table sits between ``<!-- table: NAME -->`` and ``<!-- /table -->``; :data:`TABLES` maps each NAME
to the function that renders it from its JSON. ``python -m episodic_air.readme_tables [--readme PAGE]``
rewrites every marked block of README.md (or of PAGE, e.g. ``docs/results.md``) in place (``--check``
only compares, exit status 1 on a difference); ``tests/test_readme.py`` fails when a page and the JSONs
disagree. ``docs/index.md`` names the command that regenerates each JSON.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

__all__ = ["TABLES", "render", "rewrite"]

ROOT = Path(__file__).resolve().parents[2]


def _load(rel: str) -> Any:
    return json.loads((ROOT / rel).read_text(encoding="utf-8"))


def _pct(x: float | None) -> str:
    return "-" if x is None else f"{100 * x:.0f}%"


def _num(x: float | None, fmt: str = ".2f") -> str:
    return "-" if x is None else format(x, fmt)


def _ci(ci: list[float] | None, fmt: str = ".2f") -> str:
    return "" if not ci else f" [{format(ci[0], fmt)}, {format(ci[1], fmt)}]"


def _success(r: dict[str, Any]) -> str:
    """A summary row's success: rate [Wilson 95 % CI, %] (trials)."""
    lo, hi = r["success_ci95"]
    return f"{_pct(r['success_rate'])} [{100 * lo:.0f}, {100 * hi:.0f}] ({r['trials']})"


def evaluation_table(rel: str = "docs/evaluation.json") -> str:
    """Success, path ratio (95 % CI), time and matching cost per condition and controller."""
    data = _load(rel)
    lines = ["| condition | controller | success [95% CI] (legs) | path / shortest [95% CI] | time to goal s | "
             "act µs/tick | matching µs/event |", "|---|---|---|---|---|---|---|"]
    for cond, block in data["conditions"].items():
        for name, r in block["controllers"].items():
            lines.append(f"| {cond} | {name} | {_success(r)} | "
                         f"{_num(r['path_ratio_mean'])}{_ci(r['path_ratio_ci95'])} | "
                         f"{_num(r['time_s_mean'], '.0f')} | {_num(r.get('act_us_median'), '.0f')} | "
                         f"{_num(r['matching_us_median'], '.0f')} |")
    return "\n".join(lines)


def errand_legs_table(rel: str = "docs/evaluation.json", condition: str = "errands") -> str:
    """Under an errand condition (``errands``, ``errands-speed``): success of each leg of the plan, per controller."""
    data = _load(rel)
    rows = [t for t in data["trials"] if t["condition"] == condition]
    if not rows:
        return f"(no {condition} condition in {rel})"
    legs = sorted({(t["leg"], t["start_room"], t["goal_room"]) for t in rows})
    head = "| controller | " + " | ".join(f"leg {i + 1}: {a} -> {b}" for i, a, b in legs) + " | all legs |"
    lines = [head, "|---" * (len(legs) + 2) + "|"]
    for name in dict.fromkeys(t["controller"] for t in rows):
        cells = []
        for i, _a, _b in legs:
            mine = [t for t in rows if t["controller"] == name and t["leg"] == i]
            cells.append(f"{sum(t['success'] for t in mine)}/{len(mine)}")
        mine = [t for t in rows if t["controller"] == name]
        cells.append(f"{_pct(sum(t['success'] for t in mine) / len(mine))}")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def headline_table(rel: str = "docs/evaluation.json") -> str:
    """One run's success [Wilson 95 % CI] (trials) and path ratio per condition, AIR beside its reference."""
    data = _load(rel)
    names = list(dict.fromkeys(n for b in data["conditions"].values() for n in b["controllers"]))
    lines = ["| condition | " + " | ".join(f"{n}: success [95% CI] (trials) | {n}: path / shortest" for n in names)
             + " |", "|---" * (1 + 2 * len(names)) + "|"]
    for cond, block in data["conditions"].items():
        cells = []
        for n in names:
            r = block["controllers"].get(n)
            cells += ["-", "-"] if r is None else [_success(r), _num(r["path_ratio_mean"])]
        lines.append(f"| {cond} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def baselines_table(rel: str = "docs/peers/cloning/evaluation.json", names: tuple[str, ...] = ("wander",)) -> str:
    """The trivial baselines' success [Wilson 95 % CI] (trials) per condition of their run."""
    data = _load(rel)
    lines = ["| condition | " + " | ".join(f"{n}: success [95% CI] (trials)" for n in names) + " |",
             "|---" * (1 + len(names)) + "|"]
    for cond, block in data["conditions"].items():
        cells = ["-" if (r := block["controllers"].get(n)) is None else _success(r) for n in names]
        lines.append(f"| {cond} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def speeds_table(rel: str = "docs/speeds/evaluation.json") -> str:
    """Success [Wilson 95 % CI] (trials) per fixed speed factor and controller."""
    data = _load(rel)
    conds = [c for c in data["conditions"] if c.startswith("speed-")]
    names = list(dict.fromkeys(n for c in conds for n in data["conditions"][c]["controllers"]))
    lines = ["| speed factor | " + " | ".join(c.removeprefix("speed-") for c in conds) + " |",
             "|---" * (len(conds) + 1) + "|"]
    for n in names:
        rows = [data["conditions"][c]["controllers"].get(n) for c in conds]
        cells = ["-" if r is None else _success(r) for r in rows]
        lines.append(f"| {n} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def reproduce_table(rel: str = "docs/results") -> str:
    """Each claim of the paper beside our measurement (``reproduce all``: ``docs/results/figN.json``)."""
    lines = ["| figure | the paper's claim | measured here | verdict |", "|---|---|---|---|"]
    for n in (2, 3, 7, 8, 9, 10):
        data = _load(f"{rel}/fig{n}.json")
        for c in data["claims"]:
            lines.append(f"| {n} | {c['paper']} | {c['measured']} | {c['verdict']} |")
    return "\n".join(lines)


def ablation_table(rel: str = "docs/ablation/ablation.json") -> str:
    """What each departure bought: success and path ratio per cumulative configuration."""
    from episodic_air.experiments.ablation import STEPS

    data = _load(rel)
    conds = list(next(iter(data.values())))
    lines = ["| configuration | " + " | ".join(f"{c} success [95% CI] (trials) | {c} path ratio" for c in conds)
             + " |", "|---" * (1 + 2 * len(conds)) + "|"]
    for step, block in data.items():
        cells = []
        for c in conds:
            cells += [_success(block[c]), _num(block[c]["path_ratio_mean"])]
        lines.append(f"| {STEPS.get(step, step)} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def goal_identity_table(rel: str = "docs/goal_identity.json") -> str:
    """One memory for Rooms 2 and 5: success per recall key and goal."""
    data = _load(rel)
    what = {"name": "by name (default)", "similarity": "by similarity (the paper's Eq 10)",
            "paper": "the paper's configuration", "alone": "by name, only the goal's own demonstrations"}
    goals = data["goal_rooms"]
    lines = ["| recollection | " + " | ".join(f"to Room {g} (95% CI)" for g in goals) + " |",
             "|---" * (1 + len(goals)) + "|"]
    for key, block in data["summary"].items():
        cells = []
        for g in goals:
            r = block[f"room{g}"]
            cells.append(f"{r['successes']}/{r['trials']} [{100 * r['ci95'][0]:.0f}, {100 * r['ci95'][1]:.0f}]")
        lines.append(f"| {what.get(key, key)} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def relocalisation_table(rel: str = "docs/relocalisation.json") -> str:
    """Re-localisation alternatives: success per condition, and kidnapped split at the junction."""
    data = _load(rel)
    conds = data["settings"]["conditions"]
    extra = ["kidnapped_junction_ahead", "kidnapped_past_junction"]
    head = [*conds, "kidnapped, junction ahead", "kidnapped, past the junction", "resets per run (kidnapped)"]
    lines = ["| `matching.relocalise` | " + " | ".join(head) + " |", "|---" * (1 + len(head)) + "|"]
    for alt, block in data["alternatives"].items():
        cells = [f"{block[c]['successes']}/{block[c]['trials']}" for c in conds + extra]
        cells.append(_num(block["kidnapped"]["relocalisations_mean"], ".1f") if "kidnapped" in block else "-")
        lines.append(f"| `{alt}` | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def growing_memory_table(rel: str = "docs/events/growing_memory.json") -> str:
    """AIR's own runs filling a capped memory: success from the demonstrations, from own runs, cascades."""
    data = _load(rel)
    lines = ["| configuration | all drives [95% CI] | first drive (demonstrations only) | drives from own runs "
             "(10+ episodes) | longest run of failures |", "|---|---|---|---|---|"]
    for name, v in data["variants"].items():
        a, d, o = v["all"], v["from_demonstrations"], v["from_own_runs"]
        lo, hi = a["success_ci95"]
        lines.append(f"| `{name}` | {_pct(a['success_rate'])} [{100 * lo:.0f}, {100 * hi:.0f}] ({a['drives']}) | "
                     f"{d['successes']}/{d['drives']} | {_pct(o['success_rate'])} ({o['drives']}) | "
                     f"{v['longest_failure_run']} |")
    return "\n".join(lines)


def localisation_table(rel: str = "docs/events/localisation.json") -> str:
    """Where the belief says the robot is: the localisation error of each configuration, per condition."""
    data = _load(rel)
    lines = ["| configuration | condition | success | error median m | error p90 m | "
             "slips ahead / behind (along the hallway) | failed runs: where first lost |",
             "|---|---|---|---|---|---|---|"]
    for name, block in data["variants"].items():
        for cond, r in block.items():
            a = r["all"]
            lost = ", ".join(f"{k}: {v}" for k, v in r["failed_lost_in"].items()) or "-"
            lines.append(f"| `{name}` | {cond} | {_pct(r['success_rate'])} | {_num(a.get('error_median_m'))} | "
                         f"{_num(a.get('error_p90_m'), '.1f')} | "
                         f"{_pct(a.get('slips_ahead'))} / {_pct(a.get('slips_behind'))} | {lost} |")
    return "\n".join(lines)


def planner_table(rel: str = "docs/planner.json") -> str:
    """Every ordered pair of rooms of each shipped map, demonstrated from the planned legs."""
    data = _load(rel)
    lines = ["| map | pairs reached | runs reached | mean path ratio | worst pair's path ratio |",
             "|---|---|---|---|---|"]
    for m in data["maps"]:
        lines.append(f"| {m['map']} | {m['reached']}/{m['pairs']} | {m['runs_reached']}/{m['runs']} | "
                     f"{m['path_ratio_mean']:.3f} | {m['path_ratio_max']:.3f} |")
    return "\n".join(lines)


def replay_table(rel: str = "docs/replay/replay.json") -> str:
    """Offline replay of a held-out log, every tick scored: accuracy (bootstrap 95 % over segments), switch
    ticks, within +-k, macro-F1, per controller and baseline; the tuned setting; where one beats AIR."""
    data = _load(rel)
    k = data["k"]
    near = f"near_switch_k{k}"

    def rate(r: dict[str, Any], ci: str) -> str:
        if r["accuracy"] is None:
            return "-"
        lo, hi = r[ci]
        return f"{_pct(r['accuracy'])} [{lo:.0%}, {hi:.0%}] ({r['n']})"

    def value(r: dict[str, Any], key: str) -> float:
        v = r[key] if key == "macro_f1" else r[key]["accuracy"]
        return -1.0 if v is None else float(v)

    ctl = data["controllers"]
    air = ctl["air"]
    shown = {"all": "every tick", "switch": "switch ticks", near: f"±{k}", "macro_f1": "macro-F1"}
    lines = [f"| controller | kind | every tick [bootstrap 95 %] (ticks) | switch ticks [Wilson 95 %] (n) | "
             f"within ±{k} of a switch (n) | macro-F1 | tuned on the training logs | beats AIR on |",
             "|---|---|---|---|---|---|---|---|"]
    for name, r in ctl.items():
        tuned = data.get("tuning", {}).get(name, {}).get("winner")
        setting = ", ".join(f"{a} {b}" for a, b in tuned.items()) if tuned else "-"
        wins = [label for key, label in shown.items() if name != "air" and value(r, key) > value(air, key)]
        lines.append(f"| {name} | {r['kind']} | {rate(r['all'], 'bootstrap_ci95')} | {rate(r['switch'], 'ci95')} | "
                     f"{rate(r[near], 'ci95')} | {r['macro_f1']:.3f} | {setting} | "
                     f"{'**' + ', '.join(wins) + '**' if wins else '-'} |")
    return "\n".join(lines)


def performance_table(rel: str = "benchmarks/results.json") -> str:
    """``make bench``'s targets: each a ratio measured in one run, the absolute figure beside it."""
    data = _load(rel)
    lines = ["| target (a ratio, both terms from the same run) | ratio | target | | absolute, beside it |",
             "|---|---|---|---|---|"]
    for name, t in data["targets"].items():
        (abs_name, abs_value), = t["absolute"].items()
        verdict = "met" if t["met"] else "**not met**"
        bound = t["target"].replace("<=", "≤").replace(">=", "≥")
        lines.append(f"| `{name}`: {t['what']} | {t['ratio']:.3g} | {bound} | {verdict} "
                     f"| `{abs_name}` = {abs_value:.3g} |")
    return "\n".join(lines)


def peers_benchmark_table(rel: str = "benchmarks/results.json") -> str:
    """One update of one n-event episode, m = 32, µs: hmmlearn, numpy full, banded numpy, banded numba."""
    f = _load(rel)["figures"]
    rows = [("hmmlearn `_hmmc.forward_scaling` (dense, C++; emissions given for free)", "peer_hmmlearn"),
            ("numpy, transition matrix rebuilt each update (our full mode)", "peer_numpy_full"),
            ("banded, numpy (our reference backend)", "peer_numpy_banded"),
            ("banded, numba (ours)", "peer_numba_banded")]
    lines = ["| method | n = 200 | n = 1,000 | n = 10,000 |", "|---|---|---|---|"]
    for label, key in rows:
        cells = [f"{f[k]:,.1f}" if (k := f"{key}_n{n}_us") in f else "-" for n in (200, 1000, 10000)]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def errands_table(rel: str = "docs/errands/summary.json") -> str:
    """The legs of an ``errands`` run (its ``summary.json``)."""
    data = _load(rel)
    lines = ["| leg | from | to | reached | path m | shortest m | path ratio | time s | events |",
             "|---|---|---|---|---|---|---|---|---|"]
    for i, leg in enumerate(data["legs"]):
        lines.append(f"| {i + 1} | {leg['from']} | {leg['to']} | {'yes' if leg['success'] else 'no'} | "
                     f"{leg['path_length_m']:.1f} | {leg['shortest_path_m']:.1f} | "
                     f"{leg['path_length_m'] / leg['shortest_path_m']:.2f} | {leg['time_s']:.0f} | {leg['events']} |")
    lines.append(f"| all | | | {_pct(data['success_rate'])} | | | | | "
                 f"{data['episodes_in_memory']} episodes in memory |")
    return "\n".join(lines)


def _caption(d: dict[str, Any], rel: str) -> list[str]:
    """The lines above an experiment's table: the command that wrote its JSON, and the JSON."""
    return [f"`{d['command']}` (`{rel}`)", ""]


def manoeuvres_table(rel: str = "docs/manoeuvres.json") -> str:
    d = _load(rel)
    out = [*_caption(d, rel), "| map | scenario | success [95% CI] (starts) | heading error median / max deg |",
           "|---|---|---|---|"]
    for r in d["rows"]:
        lo, hi = r["ci95"]
        out.append(f"| {r['map']} | {r['scenario']} | {_pct(r['rate'])} [{100 * lo:.0f}, {100 * hi:.0f}] "
                   f"({r['trials']}) | {_num(r['heading_error_deg_median'], '.1f')} / "
                   f"{_num(r['heading_error_deg_max'], '.1f')} |")
    return "\n".join(out)


def operator_table(rel: str = "docs/buildings/operator.json") -> str:
    """The operator's planned demonstrations on generated buildings: reached and within 1.5x the shortest
    path, each with its Wilson 95 % interval and run count, overall, by topology and by start."""
    d = _load(rel)
    s = d["summary"]
    out = [*_caption(d, rel), "| buildings | runs | reached [95% CI] | within 1.5x shortest [95% CI] | median ratio |",
           "|---|---|---|---|---|"]
    starts = [(f"{k} starts", v) for k, v in sorted(s["by_start_kind"].items())]
    groups = [("all", s["overall"]), *sorted(s["by_topology"].items()), *starts]
    for name, g in groups:
        reach = [100 * v for v in g["reach_ci95"]]
        within = [100 * v for v in g["within_1p5_ci95"]]
        out.append(f"| {name} | {g['runs']} | {g['reached']} ({_pct(g['reach_rate'])}){_ci(reach, '.0f')} | "
                   f"{g['within_1p5']} ({_pct(g['within_1p5_rate'])}){_ci(within, '.0f')} | "
                   f"{_num(g['ratio_median'])} |")
    return "\n".join(out)


def outlier_grid_table(rel: str = "docs/tuning/outlier.json") -> str:
    d = _load(rel)
    out = [*_caption(d, rel), "| likelihood.outlier | condition | success [95% CI] (trials) | failed seeds |",
           "|---|---|---|---|"]
    for r in d["results"]:
        lo, hi = r["ci95"]
        failed = ", ".join(str(s) for s in r["failed_seeds"]) or "-"
        out.append(f"| {r['outlier']:g} | {r['condition']} | {_pct(r['success'] / r['trials'])} [{lo}, {hi}] "
                   f"({r['trials']}) | {failed} |")
    return "\n".join(out)


def json_block(rel: str) -> Callable[[], str]:
    """A JSON file shown as it is (e.g. ``make demo``'s summary), in a fenced block."""
    def render() -> str:
        data = _load(rel)
        return "```json\n" + json.dumps(data, indent=None, separators=(", ", ": ")) + "\n```"

    return render


TABLES: dict[str, Callable[[], str]] = {
    "evaluation": evaluation_table,
    "headline": headline_table,
    "baselines": baselines_table,
    "baselines-buildings": lambda: baselines_table("docs/buildings/wander/evaluation.json"),
    "errand-legs": errand_legs_table,
    "two-halls": lambda: evaluation_table("docs/two_halls/evaluation.json"),
    "two-halls-peers": lambda: evaluation_table("docs/two_halls/peers/evaluation.json"),
    "peers-pfoe-1pct": lambda: evaluation_table("docs/peers/pfoe_1pct/evaluation.json"),
    "two-halls-peers-legs": lambda: errand_legs_table("docs/two_halls/peers/evaluation.json"),
    "peers-closed-loop": lambda: evaluation_table("docs/peers/closed_loop/evaluation.json"),
    "peers-closed-loop-errand-legs": lambda: errand_legs_table("docs/peers/closed_loop/evaluation.json"),
    "peers-cloning": lambda: evaluation_table("docs/peers/cloning/evaluation.json"),
    "peers-cloning-errand-legs": lambda: errand_legs_table("docs/peers/cloning/evaluation.json"),
    "peers-faults": lambda: evaluation_table("docs/peers/faults/evaluation.json"),
    "peers-pfoe-variants": lambda: evaluation_table("docs/peers/pfoe_variants/evaluation.json"),
    "peers-pfoe-variants-errand-legs": lambda: errand_legs_table("docs/peers/pfoe_variants/evaluation.json"),
    "salient": lambda: evaluation_table("docs/salient/evaluation.json"),
    "selection": lambda: evaluation_table("docs/selection/evaluation.json"),
    "two-halls-errand-legs": lambda: errand_legs_table("docs/two_halls/evaluation.json"),
    "errands-speed": lambda: evaluation_table("docs/errands_speed/evaluation.json"),
    "errands-speed-legs": lambda: errand_legs_table("docs/errands_speed/evaluation.json", "errands-speed"),
    "errands-summary": errands_table,
    "speeds": speeds_table,
    "events": lambda: evaluation_table("docs/events/evaluation.json"),
    "events-timed": lambda: evaluation_table("docs/events/timed/evaluation.json"),
    "events-seeds4000": lambda: evaluation_table("docs/events/seeds4000/evaluation.json"),
    "localisation": localisation_table,
    "growing-memory": growing_memory_table,
    "growing-memory-seed1": lambda: growing_memory_table("docs/events/growing_memory_seed1.json"),
    "demo-summary": json_block("docs/demo_summary.json"),
    "reproduce": reproduce_table,
    "ablation": ablation_table,
    "goal-identity": goal_identity_table,
    "relocalisation": relocalisation_table,
    "planner": planner_table,
    "manoeuvres": manoeuvres_table,
    "operator-buildings": operator_table,
    "manoeuvres-buildings": lambda: manoeuvres_table("docs/buildings/manoeuvres.json"),
    "evaluation-buildings": lambda: evaluation_table("docs/buildings/evaluation.json"),
    "evaluation-buildings-today": lambda: evaluation_table("docs/buildings/beside_path/evaluation.json"),
    "outlier-grid": outlier_grid_table,
    "box-opposite-doors": lambda: outlier_grid_table("docs/tuning/box_opposite_doors.json"),
    "tuning-perturbed-outlier": lambda: evaluation_table("docs/tuning/perturbed_seeds100-139_outlier.json"),
    "tuning-perturbed-turn-before": lambda: evaluation_table(
        "docs/tuning/perturbed_seeds100-399_parallel_before/evaluation.json"),
    "tuning-perturbed-turn": lambda: evaluation_table("docs/tuning/perturbed_seeds100-399_parallel/evaluation.json"),
    "tuning-window-errands-before": lambda: evaluation_table(
        "docs/tuning/errands_seeds100-139_window_before/evaluation.json"),
    "tuning-window-errands": lambda: evaluation_table("docs/tuning/errands_seeds100-139_window/evaluation.json"),
    "tuning-window-kidnapped-before": lambda: evaluation_table(
        "docs/tuning/kidnapped_seeds100-299_window_before/evaluation.json"),
    "tuning-window-kidnapped": lambda: evaluation_table("docs/tuning/kidnapped_seeds100-299_window/evaluation.json"),
    "tuning-window-perturbed": lambda: evaluation_table("docs/tuning/perturbed_seeds100-399_window/evaluation.json"),
    "replay": replay_table,
    "replay-wall-following": lambda: replay_table("docs/replay/wall_following/replay.json"),
    "replay-wall-following-gaussian": lambda: replay_table("docs/replay/wall_following_gaussian/replay.json"),
    "performance": performance_table,
    "bench-peers": peers_benchmark_table,
}
"""README table name -> its renderer (each reads one JSON under ``docs/``)."""


# The body of a block never reaches into another block (an empty block is its two markers).
_BLOCK = re.compile(r"(<!-- table: ([\w-]+) -->\n)((?:(?!<!-- table: ).)*?)(<!-- /table -->)", re.S)


def render(text: str) -> str:
    """``text`` with every marked table block re-rendered from its JSON."""
    def sub(m: re.Match[str]) -> str:
        name = m.group(2)
        if name not in TABLES:
            raise KeyError(f"unknown table '{name}' (known: {', '.join(TABLES)})")
        return m.group(1) + TABLES[name]() + "\n" + m.group(4)

    return _BLOCK.sub(sub, text)


def rewrite(path: Path, check: bool = False) -> bool:
    """Re-render ``path``'s tables; returns whether it was already up to date (``check``: write nothing)."""
    text = path.read_text(encoding="utf-8")
    new = render(text)
    if not check and new != text:
        path.write_text(new, encoding="utf-8")
    return new == text


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0] if __doc__ else None)
    p.add_argument("--readme", default=str(ROOT / "README.md"))
    p.add_argument("--check", action="store_true", help="compare only; exit 1 if a table is stale")
    a = p.parse_args(argv)
    same = rewrite(Path(a.readme), a.check)
    print(("up to date: " if same else ("stale: " if a.check else "rewrote: ")) + a.readme)
    return 0 if same or not a.check else 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
