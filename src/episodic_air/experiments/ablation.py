"""What each departure from the paper buys: ``air`` under cumulative configurations.

``python -m episodic_air.experiments.ablation --trials 20 --first-seed 1000 --out docs/ablation`` runs
``evaluate`` once with one AIR controller per configuration file of ``configs/`` (each adds one
group of departures to the previous one, ending at the default), all taught the same
demonstrations on the same seeds, writes ``OUT/evaluation.json`` (and ``OUT/ablation.json``, the
per-step summary) and prints a Markdown table of success rates and path ratios per condition.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from episodic_air.arg_types import nonneg_int, positive_int
from episodic_air.config import load_config
from episodic_air.evaluation.evaluate import evaluate
from episodic_air.evaluation.spec import CONDITIONS, EvaluationSpec

__all__ = ["ablation"]

STEPS = {
    "1_paper": "the paper as written",
    "2_place_events": "+ events on the side sonars, median 3, gap 5, heartbeat 5 (Eq 8)",
    "3_no_teleport": "+ epsilon_m = 0 and a stay term (Eq 13)",
    "4_mean_likelihood": "+ mean log-likelihood at temperature 0.1 (Eq 12)",
    "5_stay_weight": "+ stay weight 2 (Eq 13)",
    "6_goal_names": "+ episodes recalled by their goal's name (Eq 10)",
    "7_belief_vote": "+ each behavior weighed by the belief behind it (Eq 20)",
    "8_recovery": "+ a spread belief where the start is unknown, every belief is at its end or the readings "
                  "fit elsewhere (Eq 11)",
    "9_done_weight": "+ a manoeuvre done weighs the belief toward its runs' ends (Eq 11)",
    "10_robust_sensors": "+ each sensor's term truncated, w = 0.18 (Eq 12)",
    "11_own_choice": "+ kappa_m = 1: the behavior AIR chose is not evidence of place (Eq 13) = default",
}
"""The cumulative configurations of ``configs/``, in order; the last is the default (tested)."""


def ablation(configs: Path, out: Path, trials: int, first_seed: int, workers: int) -> dict[str, dict[str, object]]:
    """Run ``evaluate`` for each step's config; returns {step: {condition: figures}}."""
    variants = [(step, load_config(configs / f"{step}.toml")) for step in STEPS]
    spec = EvaluationSpec((), CONDITIONS, trials=trials, first_seed=first_seed, variants=tuple(variants))
    res = evaluate(spec, out, workers=workers, progress=False)
    table = {step: {c: v["controllers"][step] for c, v in res["conditions"].items()} for step in STEPS}
    (out / "ablation.json").write_text(json.dumps(table, indent=2) + "\n")
    return table


def markdown(table: dict[str, dict[str, object]]) -> str:
    rows = ["| configuration | nominal success | nominal path ratio | perturbed success | perturbed path ratio |",
            "|---|---|---|---|---|"]
    for step, conds in table.items():
        cells = []
        for c in ("nominal", "perturbed"):
            r: dict[str, object] = conds[c]  # type: ignore[assignment]
            pr = r["path_ratio_mean"]
            cells += [f"{float(r['success_rate']):.0%}", "-" if pr is None else f"{float(pr):.2f}"]  # type: ignore[arg-type]
        rows.append(f"| {STEPS[step]} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--trials", type=positive_int, default=20)
    p.add_argument("--first-seed", type=nonneg_int, default=0)
    p.add_argument("--workers", type=positive_int, default=2)
    p.add_argument("--configs", default="configs")
    p.add_argument("--out", default="runs/ablation")
    a = p.parse_args(argv)
    table = ablation(Path(a.configs), Path(a.out), a.trials, a.first_seed, a.workers)
    print(markdown(table))


if __name__ == "__main__":
    main()
