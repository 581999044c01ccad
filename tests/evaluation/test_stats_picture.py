"""The evaluation picture drawn from a summary, and a stored evaluation re-summarised from its rows."""

import itertools
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg

from episodic_air.evaluation import picture, resummarise
from episodic_air.evaluation.evaluate import INTERVALS_NOTE, summarise


def _rows(rng: np.random.Generator) -> list[dict[str, Any]]:
    """Trial rows of three controllers (one with long names) under three conditions, some cells under 5 wins."""
    rows = []
    for cond, (name, p) in itertools.product(["nominal", "perturbed", "fault-dropout_bursts"],
                                            [("air", 0.9), ("salient-timed-robust-gaussian", 0.2), ("wander", 0.0)]):
        for seed in range(12):
            ok = bool(rng.random() < p)
            ratio = 1.0 + rng.lognormal(-2.0, 1.0)
            rows.append({"condition": cond, "controller": name, "seed": seed, "success": ok,
                         "path_length_m": 5.0 * ratio, "shortest_path_m": 5.0, "time_s": 20.0 * ratio if ok else 90.0,
                         "matching_us_median": None})
    return rows


def test_figure_text_never_overlaps_and_stays_inside() -> None:
    rows = _rows(np.random.default_rng(0))
    fig = picture.evaluation_figure({"conditions": summarise(rows)})
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    box = fig.bbox
    texts = [fig.texts, *(s.texts for s in fig.subfigs)]
    labelled = [t for group in texts for t in group]
    for ax in fig.get_axes():
        labelled += [ax.title, ax.xaxis.label, *ax.get_yticklabels(), *ax.get_xticklabels()]
    extents = [t.get_window_extent(renderer) for t in labelled if t.get_visible() and t.get_text()]
    assert len(extents) > 20
    for e in extents:  # nothing cut off at the figure's edge
        assert box.x0 - 0.5 <= e.x0 and e.x1 <= box.x1 + 0.5 and box.y0 - 0.5 <= e.y0 and e.y1 <= box.y1 + 0.5
    for a, b in itertools.combinations(extents, 2):  # no label over another
        assert not a.overlaps(b) or a.width == 0 or b.width == 0


def test_intervals_drawn_only_where_the_summary_has_one() -> None:
    rows = _rows(np.random.default_rng(1))
    summary = summarise(rows)
    fig = picture.evaluation_figure({"conditions": summary})
    ratio_axes = [ax for ax in fig.get_axes() if ax.get_xscale() == "log" or "path" in ax.get_xlabel()]
    for ax, cond in zip(ratio_axes, summary, strict=True):
        ctl = summary[cond]["controllers"]
        with_ci = sum(r["path_ratio_ci95"] is not None for r in ctl.values())
        assert len(ax.containers) == with_ci  # one error bar per interval, none for the rest
        hollow = [ln for ln in ax.lines if ln.get_markerfacecolor() == "white"]
        assert len(hollow) == sum(r["path_ratio_mean"] is not None and r["path_ratio_ci95"] is None
                                  for r in ctl.values())


def test_picture_command_redraws_and_refuses_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "evaluation.json"
    f.write_text(json.dumps({"conditions": summarise(_rows(np.random.default_rng(2))), "trials": []}))
    assert picture.main([str(f)]) == 0
    assert f.with_suffix(".png").stat().st_size > 10_000
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"conditions": {"nominal": {"controllers": {"air": {"trials": 3}}}}}))
    assert picture.main([str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "conditions.nominal.controllers.air: missing success_rate" in err
    assert not bad.with_suffix(".png").exists()


def test_resummarise_rewrites_only_the_summary(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rows = _rows(np.random.default_rng(3))
    stale = {"settings": {"trials": 12}, "conditions": {"nominal": {"controllers": {}}}, "trials": rows}
    f = tmp_path / "evaluation.json"
    f.write_text(json.dumps(stale))
    assert resummarise.main([str(f)]) == 0
    data = json.loads(f.read_text())
    assert data["trials"] == rows and data["settings"] == {"trials": 12, "intervals": INTERVALS_NOTE}
    assert data["conditions"] == json.loads(json.dumps(summarise(rows)))
    assert f.with_suffix(".png").exists()
    g = tmp_path / "tuning_run.json"
    g.write_text(json.dumps(stale))
    assert resummarise.main(["--no-picture", str(g)]) == 0
    assert json.loads(g.read_text()) == data and not g.with_suffix(".png").exists()
    # A row without a field the summary reads: one line naming the row and field, no file touched.
    broken = tmp_path / "broken" / "evaluation.json"
    broken.parent.mkdir()
    broken.write_text(json.dumps({**stale, "trials": [*rows[:4], {"condition": "nominal"}]}))
    before = f.read_text()
    assert resummarise.main([str(f), str(broken)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "trials[4]: missing controller" in err
    assert f.read_text() == before and not broken.with_suffix(".png").exists()
