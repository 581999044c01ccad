"""The replay score against naive loops: accuracy, switch ticks, +-k, macro-F1 by hand, the paired bootstrap."""

from __future__ import annotations

import numpy as np

from episodic_air.logs.replay_score import label_runs, near, persistence, score, score_all, switch_ticks


def test_switch_ticks_runs_and_persistence_by_hand() -> None:
    y = [0, 0, 1, 1, 1, 2, 2, 0, 0]  # episode 1 starts at tick 5
    starts = [0, 5]
    np.testing.assert_array_equal(switch_ticks(y, starts), [0, 0, 1, 0, 0, 0, 0, 1, 0])  # tick 5 is a start
    np.testing.assert_array_equal(label_runs(y, starts), [0, 0, 1, 1, 1, 2, 2, 3, 3])
    np.testing.assert_array_equal(persistence(y, starts, 9), [9, 0, 0, 1, 1, 9, 2, 2, 0])
    np.testing.assert_array_equal(near(np.array([0, 0, 0, 1, 0, 0, 0, 0], bool), 2), [0, 1, 1, 1, 1, 1, 0, 0])


def _naive_f1(y: list[int], c: list[int]) -> float:
    out = []
    for k in sorted(set(y)):
        tp = sum(a == k and b == k for a, b in zip(y, c, strict=True))
        fp = sum(a != k and b == k for a, b in zip(y, c, strict=True))
        fn = sum(a == k and b != k for a, b in zip(y, c, strict=True))
        out.append(0.0 if tp == 0 else 2 * tp / (2 * tp + fp + fn))
    return sum(out) / len(out)


def test_score_against_naive_loops() -> None:
    rng = np.random.default_rng(0)
    y = np.repeat(rng.integers(0, 4, 40), rng.integers(1, 12, 40)).tolist()
    c = [v if rng.random() < 0.7 else int(rng.integers(0, 5)) for v in y]  # 4: a behavior never recorded
    starts = [0, 100]
    k = 2
    s = score(y, c, starts, k)
    t = len(y)
    sw = [i for i in range(1, t) if y[i] != y[i - 1] and i not in starts]
    nr = [i for i in range(t) if any(abs(i - j) <= k for j in sw)]
    assert s["all"]["correct"] == sum(a == b for a, b in zip(y, c, strict=True)) and s["all"]["n"] == t
    assert (s["switch"]["correct"], s["switch"]["n"]) == (sum(y[i] == c[i] for i in sw), len(sw))
    assert (s["near_switch_k2"]["correct"], s["near_switch_k2"]["n"]) == (sum(y[i] == c[i] for i in nr), len(nr))
    assert abs(s["macro_f1"] - _naive_f1(y, c)) < 1e-12
    lo, hi = s["all"]["ci95"]
    assert lo < s["all"]["accuracy"] < hi


def test_the_bootstrap_resamples_segments_and_pairs_the_controllers() -> None:
    rng = np.random.default_rng(1)
    y = np.repeat(rng.integers(0, 3, 30), rng.integers(2, 9, 30))
    y = y[np.concatenate([[True], y[1:] != y[:-1]]).cumsum() >= 0]
    c = np.where(rng.random(y.size) < 0.8, y, (y + 1) % 3)
    starts = [0]
    out = score_all(y, {"perfect": y, "noisy": c}, starts, np.random.default_rng(5), b=500)
    assert out["perfect"]["all"]["bootstrap_ci95"] == [1.0, 1.0]
    # a naive loop over the same resamples (drawn the same way from the same seed)
    runs = label_runs(y, starts)
    n_runs = runs[-1] + 1
    draws = np.random.default_rng(5).integers(0, n_runs, (500, n_runs))
    accs = []
    for row in draws:
        hit = tot = 0
        for r in row:
            idx = np.flatnonzero(runs == r)
            hit += int(np.sum(c[idx] == y[idx]))
            tot += idx.size
        accs.append(hit / tot)
    np.testing.assert_allclose(out["noisy"]["all"]["bootstrap_ci95"], np.percentile(accs, [2.5, 97.5]), rtol=1e-12)
    other = score_all(y, {"noisy": c}, starts, np.random.default_rng(6), b=500)
    assert other["noisy"]["all"]["bootstrap_ci95"] != out["noisy"]["all"]["bootstrap_ci95"]  # another seed
    lo, hi = out["noisy"]["all"]["bootstrap_ci95"]
    assert lo < out["noisy"]["all"]["accuracy"] < hi
