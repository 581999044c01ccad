"""A fitted ``HistGradientBoostingClassifier`` as flat arrays, for one reading at a time.

scikit-learn's ``predict`` on a single row walks its hundreds of trees one by one in Python and
costs tens of milliseconds here (about 34 ms a tick for 200 iterations x 4 behaviors): too slow to
drive at 10 Hz. :class:`CompiledTrees` stacks every tree's nodes into flat arrays and walks all
trees at once, level by level, with numpy; the leaves' values summed per class plus the baseline
are scikit-learn's raw predictions, and the class is theirs (the argmax; with two classes, the
second when the raw value is > 0). ``tests/peers`` hold it to ``model.predict`` row by row.
Numerical splits only (``x <= threshold`` goes left, NaN where ``missing_go_to_left`` says).

:func:`fit_trees` fits and compiles one classifier (:func:`gbt`'s settings). The fit is
deterministic (no early stopping, no subsampling), so a peer rebuilt on the same demonstrations --
``evaluate`` builds it afresh for every condition of a trial -- reuses the fit already made in
this process instead of repeating a minutes-long fit.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from sklearn.ensemble import HistGradientBoostingClassifier

__all__ = ["MAX_ITER", "CompiledTrees", "fit_trees", "gbt"]

MAX_ITER = 200
"""Boosting iterations of every tree peer."""
FITS_KEPT = 16
"""How many fits :func:`fit_trees` keeps for reuse (the oldest goes first)."""


@dataclass(frozen=True)
class CompiledTrees:
    """Every tree's nodes, flat (global node indices), and each tree's class column."""

    feature: NDArray[np.int64]
    threshold: NDArray[np.float64]
    missing_left: NDArray[np.bool_]
    left: NDArray[np.int64]
    right: NDArray[np.int64]
    leaf: NDArray[np.bool_]
    value: NDArray[np.float64]
    roots: NDArray[np.int64]
    column: NDArray[np.int64]
    baseline: NDArray[np.float64]
    classes: NDArray[np.int64]
    depth: int

    @staticmethod
    def of(model: HistGradientBoostingClassifier) -> CompiledTrees:
        """The fitted ``model``'s trees (raises ``ValueError`` on a categorical split)."""
        parts, roots, column = [], [], []
        start = 0
        for iteration in model._predictors:
            for k, tree in enumerate(iteration):
                nodes = tree.nodes
                if np.any(nodes["is_categorical"]):
                    raise ValueError("compiled trees: categorical splits are not supported")
                parts.append((nodes, start))
                roots.append(start)
                column.append(k)
                start += nodes.shape[0]
        cat = np.concatenate
        return CompiledTrees(
            feature=cat([n["feature_idx"].astype(np.int64) for n, _ in parts]),
            threshold=cat([n["num_threshold"].astype(np.float64) for n, _ in parts]),
            missing_left=cat([n["missing_go_to_left"].astype(bool) for n, _ in parts]),
            left=cat([n["left"].astype(np.int64) + s for n, s in parts]),
            right=cat([n["right"].astype(np.int64) + s for n, s in parts]),
            leaf=cat([n["is_leaf"].astype(bool) for n, _ in parts]),
            value=cat([n["value"].astype(np.float64) for n, _ in parts]),
            roots=np.array(roots, dtype=np.int64),
            column=np.array(column, dtype=np.int64),
            baseline=np.asarray(model._baseline_prediction, dtype=np.float64).reshape(-1),
            classes=np.asarray(model.classes_).astype(np.int64),
            depth=int(max(int(n["depth"].max()) for n, _ in parts)) if parts else 0,
        )

    def raw(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """The raw prediction (one value per class column) of one row ``x``."""
        node = self.roots.copy()
        for _ in range(self.depth):
            inner = ~self.leaf[node]
            if not inner.any():
                break
            v = x[self.feature[node]]
            go_left = np.where(np.isnan(v), self.missing_left[node], v <= self.threshold[node])
            node = np.where(inner, np.where(go_left, self.left[node], self.right[node]), node)
        out: NDArray[np.float64] = self.baseline + np.bincount(self.column, weights=self.value[node],
                                                               minlength=self.baseline.shape[0])
        return out

    def predict(self, x: NDArray[np.float64]) -> int:
        """The class of one row ``x``, as ``model.predict`` gives it."""
        r = self.raw(np.asarray(x, dtype=np.float64))
        if r.shape[0] == 1:
            return int(self.classes[int(r[0] > 0)])
        return int(self.classes[int(np.argmax(r))])


def gbt(learning_rate: float, max_leaf_nodes: int, seed: int) -> HistGradientBoostingClassifier:
    """The classifier every tree peer fits: :data:`MAX_ITER` iterations, no early stopping."""
    return HistGradientBoostingClassifier(learning_rate=learning_rate, max_leaf_nodes=max_leaf_nodes,
                                          max_iter=MAX_ITER, early_stopping=False, random_state=seed)


_FITS: dict[str, CompiledTrees] = {}  # by the digest of the data and settings they were fitted on


def fit_trees(x: NDArray[np.float64], y: NDArray[np.integer], learning_rate: float, max_leaf_nodes: int,
              seed: int) -> CompiledTrees:
    """:func:`gbt` fitted on ``(x, y)`` and compiled; the same data and settings again return the
    fit already made in this process."""
    x, y = np.ascontiguousarray(x, dtype=np.float64), np.ascontiguousarray(y)
    digest = hashlib.sha256()
    for part in (repr((x.shape, y.shape, str(y.dtype), learning_rate, max_leaf_nodes, seed, MAX_ITER)).encode(),
                 x.tobytes(), y.tobytes()):
        digest.update(part)
    key = digest.hexdigest()
    if key not in _FITS:
        if len(_FITS) >= FITS_KEPT:
            del _FITS[next(iter(_FITS))]
        _FITS[key] = CompiledTrees.of(gbt(learning_rate, max_leaf_nodes, seed).fit(x, y))
    return _FITS[key]
