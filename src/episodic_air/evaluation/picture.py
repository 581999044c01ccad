"""The picture of an evaluation (``evaluation.png``), drawn from its summary alone.

One row per condition, two panels a row: the success rate of each controller (bar, Wilson 95 %
interval, "successes/legs" beside it) and its path ratio over the successes (path / shortest path:
the mean, with its bootstrap 95 % interval where the summary has one; a hollow marker where it has
none, i.e. fewer than 5 successes; "no successes" where there is no mean). Every path-ratio panel
shares one x-axis (logarithmic unless a mean or bound is 0), so rows compare by eye. The figure's
height follows the number of conditions and controllers, and matplotlib's constrained layout keeps
the titles and labels apart.

``python -m episodic_air.evaluation.picture FILE [--out PNG]`` redraws a committed ``evaluation.json``'s
picture (by default beside it, ``FILE`` with ``.png``) without running a trial.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["check_summary", "evaluation_figure", "main", "plot"]

_ROW_FIELDS = ("trials", "success_rate", "success_ci95", "path_ratio_mean", "path_ratio_ci95")
_RATE_COLOUR, _RATIO_COLOUR = "#4a7ab5", "#b5524a"
_RATIO_TICKS = (0.25, 0.5, 0.75, 1.0, 1.1, 1.25, 1.5, 2.0, 3.0, 5.0, 10.0, 20.0, 50.0)


def check_summary(result: Any, where: str) -> None:
    """Raise ``ValueError`` (one line naming ``where`` and the field) unless ``result`` has a drawable summary."""
    if not isinstance(result, dict) or not isinstance(result.get("conditions"), dict) or not result["conditions"]:
        raise ValueError(f"{where}: expected an object with a non-empty 'conditions' object, got "
                         f"{type(result).__name__ if not isinstance(result, dict) else sorted(result)}")
    for cond, block in result["conditions"].items():
        ctl = block.get("controllers") if isinstance(block, dict) else None
        if not isinstance(ctl, dict) or not ctl:
            raise ValueError(f"{where}: conditions.{cond}.controllers: expected a non-empty object")
        for name, row in ctl.items():
            missing = [f for f in _ROW_FIELDS if not isinstance(row, dict) or f not in row]
            if missing:
                raise ValueError(f"{where}: conditions.{cond}.controllers.{name}: missing {', '.join(missing)}")


def plot(result: dict[str, Any], path: Path) -> None:
    """Draw :func:`evaluation_figure` of ``result`` to ``path`` (a PNG)."""
    evaluation_figure(result).savefig(path, dpi=110)


def evaluation_figure(result: dict[str, Any]) -> Figure:
    """The picture of ``result``'s summary (``result["conditions"]``, as
    :func:`~episodic_air.evaluation.evaluate.summarise` writes it): per condition, success rates and path
    ratios per controller."""
    from matplotlib.figure import Figure

    check_summary(result, "evaluation summary")
    conds = list(result["conditions"])
    blocks = [result["conditions"][c]["controllers"] for c in conds]
    heights = [0.9 + 0.28 * len(b) for b in blocks]
    fig = Figure(figsize=(11.0, 0.8 + sum(heights)), layout="constrained")
    subfigs = fig.subfigures(len(conds), 1, height_ratios=heights, squeeze=False)[:, 0]
    lo, hi = _ratio_span(blocks)
    for k, (cond, ctl, sub) in enumerate(zip(conds, blocks, subfigs, strict=True)):
        names = list(ctl)
        ys = list(range(len(names)))
        sub.suptitle(cond, x=0.01, ha="left", fontsize=11, fontweight="bold")
        ax, ax2 = sub.subplots(1, 2, sharey=True, width_ratios=[1.0, 1.2])
        _rates(ax, ctl, names, ys)
        _ratios(ax2, ctl, names, ys, lo, hi)
        ax.set_yticks(ys, names, fontsize=9)
        ax.set_ylim(len(names) - 0.5, -0.5)  # the first controller on top
        if k == 0:
            ax.set_title("success rate (95% Wilson CI)", fontsize=10)
            ax2.set_title("path / shortest path over the successes: mean, 95% bootstrap CI\n"
                          "(hollow: under 5 successes, no CI)", fontsize=10)
        if k == len(conds) - 1:
            ax.set_xlabel("success rate")
            ax2.set_xlabel("path / shortest path")
    return fig


def _rates(ax: Any, ctl: dict[str, Any], names: Sequence[str], ys: Sequence[int]) -> None:
    """Success-rate bars with their Wilson intervals and a "successes/legs" label."""
    rates = [float(ctl[n]["success_rate"]) for n in names]
    err = [[max(0.0, r - ctl[n]["success_ci95"][0]) for n, r in zip(names, rates, strict=True)],
           [max(0.0, ctl[n]["success_ci95"][1] - r) for n, r in zip(names, rates, strict=True)]]
    ax.barh(ys, rates, xerr=err, color=_RATE_COLOUR, height=0.6, capsize=2, error_kw={"linewidth": 0.9})
    for y, n in zip(ys, names, strict=True):
        r = ctl[n]
        won = r.get("successes", round(r["success_rate"] * r["trials"]))
        ax.text(1.02, y, f"{won}/{r['trials']}", va="center", ha="left", fontsize=8, transform=ax.get_yaxis_transform())
    ax.set_xlim(0.0, 1.0)
    ax.tick_params(axis="x", labelsize=8)
    ax.grid(axis="x", color="#dddddd", linewidth=0.6)
    ax.set_axisbelow(True)


def _ratios(ax: Any, ctl: dict[str, Any], names: Sequence[str], ys: Sequence[int], lo: float, hi: float) -> None:
    """Path-ratio means: filled with their interval where the summary has one, hollow where it has none."""
    for y, n in zip(ys, names, strict=True):
        m, ci = ctl[n]["path_ratio_mean"], ctl[n]["path_ratio_ci95"]
        if m is None:
            ax.text(lo, y, "  no successes", va="center", ha="left", fontsize=8, color="grey")
        elif ci is None:
            ax.plot([m], [y], "o", markerfacecolor="white", markeredgecolor=_RATIO_COLOUR, markersize=5)
        else:
            ax.errorbar([m], [y], xerr=[[max(0.0, m - ci[0])], [max(0.0, ci[1] - m)]], fmt="o", markersize=5,
                        color=_RATIO_COLOUR, capsize=2, linewidth=0.9)
    ax.axvline(1.0, color="grey", linewidth=0.8)
    if lo > 0:  # a log axis: 1.1 and 1.2 stay apart beside a ratio of 10
        ax.set_xscale("log")
        ticks = [t for t in _RATIO_TICKS if lo <= t <= hi]
        ax.set_xticks(ticks, [f"{t:g}" for t in ticks])
        ax.minorticks_off()
    ax.set_xlim(lo, hi)
    ax.tick_params(axis="x", labelsize=8)
    ax.grid(axis="x", color="#dddddd", linewidth=0.6)
    ax.set_axisbelow(True)


def _ratio_span(blocks: Sequence[dict[str, Any]]) -> tuple[float, float]:
    """One x-range for every path-ratio panel: 1 and every mean and interval end, with a margin."""
    vals = [1.0]
    for ctl in blocks:
        for r in ctl.values():
            if r["path_ratio_mean"] is not None:
                vals.append(float(r["path_ratio_mean"]))
            if r["path_ratio_ci95"] is not None:
                vals.extend(float(v) for v in r["path_ratio_ci95"])
    lo, hi = min(vals), max(vals)
    if lo > 0:  # a margin of 4 % of the log range on either side, at least 3 %
        factor = max(1.03, (hi / lo) ** 0.04)
        return lo / factor, hi * factor
    pad = 0.05 * max(hi - lo, 0.2)
    return lo - pad, hi + pad


def main(argv: Sequence[str] | None = None) -> int:
    """Redraw the picture of an ``evaluation.json``; a bad file is one line and exit status 2, nothing written."""
    ap = argparse.ArgumentParser(prog="python -m episodic_air.evaluation.picture", description=main.__doc__)
    ap.add_argument("file", type=Path, help="an evaluation.json")
    ap.add_argument("--out", type=Path, default=None, help="the PNG to write (default: FILE with .png)")
    args = ap.parse_args(argv)
    out = args.out if args.out is not None else args.file.with_suffix(".png")
    try:
        result = json.loads(args.file.read_text(encoding="utf-8"))
        check_summary(result, str(args.file))
    except (OSError, ValueError) as exc:  # json.JSONDecodeError is a ValueError
        msg = str(exc)
        print(f"picture: {msg if msg.startswith(str(args.file)) else f'{args.file}: {msg}'}", file=sys.stderr)
        return 2
    plot(result, out)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
