"""The replay score: every tick of a held-out log, its switch ticks, macro-F1, a bootstrap over segments.

A controller's choice at every tick t is compared with the log's label of t (what the robot ran
from reading t on). Beside the accuracy over all ticks (with its Wilson 95 % interval):

* **switch ticks** -- the ticks where the recorded behavior changes (label t differs from label
  t-1 of the same episode). Repeating the previous label is wrong at every one of them;
* **near a switch (+-k)** -- the ticks within k ticks of a switch tick (the switch tick included),
  where a choice a little early or late still counts where it agrees;
* **macro-F1** -- the mean over the recorded behaviors of each one's F1 (a rare behavior weighs as
  much as the common one; scikit-learn's ``f1_score(average="macro")`` over the recorded labels);
* **a bootstrap 95 % interval over segments** -- a segment is a run of ticks with one recorded
  label; ``B`` resamples of the segments with replacement (the same resamples for every
  controller), the accuracy of each (correct ticks over ticks), its 2.5 and 97.5 percentiles.
  Neighbouring ticks are not independent: the Wilson interval over ticks is too narrow, this one
  is the one to read.

The baselines come from the same inputs: ``persistence`` repeats the log's previous label (at an
episode's first tick: the log's initial label, or the majority), ``majority`` always says the most
frequent label of the training data.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, TypeAlias

import numpy as np
from numpy.typing import NDArray
from sklearn.metrics import f1_score

from episodic_air.evaluation.stats import wilson_ci95

__all__ = ["BOOTSTRAP", "SWITCH_K", "label_runs", "persistence", "score", "score_all", "switch_ticks"]

SWITCH_K = 3
"""+-k of "near a switch": 3 ticks, 0.3 s, about one event (DESIGN.md: an event is about 0.15 m)."""
BOOTSTRAP = 2000

IntArray = NDArray[np.int64]
Labels: TypeAlias = "Sequence[int] | NDArray[np.integer[Any]]"


def switch_ticks(target: Labels, starts: Sequence[int]) -> NDArray[np.bool_]:
    """``(T,)``: where the recorded label differs from the previous tick's, ``starts`` (an episode's
    first tick) excepted."""
    y = np.asarray(target)
    out = np.zeros(y.shape[0], dtype=bool)
    out[1:] = y[1:] != y[:-1]
    out[list(starts)] = False
    return out


def near(mask: NDArray[np.bool_], k: int) -> NDArray[np.bool_]:
    """``(T,)``: within ``k`` ticks of a True of ``mask``."""
    out = mask.copy()
    for d in range(1, k + 1):
        out[d:] |= mask[:-d]
        out[:-d] |= mask[d:]
    return out


def label_runs(target: Labels, starts: Sequence[int]) -> IntArray:
    """``(T,)``: the segment index of each tick (a new one at every change of label and every episode start)."""
    y = np.asarray(target)
    new = np.ones(y.shape[0], dtype=bool)
    new[1:] = y[1:] != y[:-1]
    new[list(starts)] = True
    out: IntArray = np.cumsum(new) - 1
    return out


def persistence(target: Labels, starts: Sequence[int], first: int) -> IntArray:
    """Repeat the previous tick's label; ``first`` at each episode's first tick."""
    y = np.asarray(target, dtype=np.int64)
    out = np.empty_like(y)
    out[1:] = y[:-1]
    out[list(starts)] = first
    return out


def _rate(correct: int, n: int) -> dict[str, Any]:
    return {"correct": correct, "n": n, "accuracy": correct / n if n else None,
            "ci95": list(wilson_ci95(correct, n)) if n else None}


def score(target: Labels, chosen: Labels, starts: Sequence[int], k: int = SWITCH_K,
          resamples: IntArray | None = None) -> dict[str, Any]:
    """One controller's score (see the module docstring); ``resamples``: ``(B, S)`` segment indices."""
    y, c = np.asarray(target, dtype=np.int64), np.asarray(chosen, dtype=np.int64)
    if y.shape != c.shape:
        raise ValueError(f"score: {c.shape[0]} choices for {y.shape[0]} ticks")
    ok = y == c
    sw = switch_ticks(y, starts)
    nr = near(sw, k)
    out: dict[str, Any] = {"all": _rate(int(ok.sum()), int(ok.size)), "switch": _rate(int(ok[sw].sum()), int(sw.sum())),
           f"near_switch_k{k}": _rate(int(ok[nr].sum()), int(nr.sum())),
           "macro_f1": float(f1_score(y, c, labels=np.unique(y), average="macro", zero_division=0))}
    if resamples is not None:
        runs = label_runs(y, starts)
        hits = np.bincount(runs, weights=ok.astype(np.float64))
        size = np.bincount(runs).astype(np.float64)
        acc = hits[resamples].sum(axis=1) / size[resamples].sum(axis=1)
        out["all"]["bootstrap_ci95"] = [float(np.percentile(acc, 2.5)), float(np.percentile(acc, 97.5))]
    return out


def score_all(target: Labels, chosen: Mapping[str, Labels], starts: Sequence[int],
              rng: np.random.Generator, k: int = SWITCH_K, b: int = BOOTSTRAP) -> dict[str, dict[str, Any]]:
    """Every controller's score, the bootstrap drawn once (paired: the same resampled segments for all)."""
    n_runs = int(label_runs(target, starts)[-1]) + 1 if len(target) else 0
    resamples = rng.integers(0, n_runs, (b, n_runs)) if n_runs else None
    return {name: score(target, c, starts, k, resamples) for name, c in chosen.items()}
