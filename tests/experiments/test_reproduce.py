"""reproduce: the registry, the CLI on Fig 3, a tiny version of every other figure, runner equality."""

from __future__ import annotations

import json
import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from episodic_air.cli import main
from episodic_air.experiments.common import Context, FigureResult, derive_seed, loglog_slope, t_interval
from episodic_air.experiments.fig2 import PassTask, corridor_pass
from episodic_air.experiments.registry import (
    SHIPPED,
    DuplicateExperimentError,
    Experiment,
    ExperimentRegistry,
    load_all,
    resolve_names,
)
from episodic_air.experiments.reproduce import reproduce
from episodic_air.experiments.runner import THREAD_VARIABLES, InProcessRunner, PoolRunner, make_runner


def _dummy(ctx: Context) -> FigureResult:  # pragma: no cover - never run
    raise AssertionError


def _verdict(holds: bool) -> str:
    return "holds" if holds else "does not hold"


def test_registry_raises_on_a_duplicate_name() -> None:
    reg = ExperimentRegistry()
    reg.add(Experiment("figX", "x", _dummy))
    with pytest.raises(DuplicateExperimentError, match="figX"):
        reg.add(Experiment("figX", "again", _dummy))
    with pytest.raises(KeyError, match="unknown figure 'figY'"):
        reg["figY"]


def test_every_shipped_figure_is_registered_once() -> None:
    reg = load_all()
    assert reg.names() == list(SHIPPED)
    load_all()  # importing again registers nothing twice
    assert len(reg) == len(SHIPPED)
    assert resolve_names(["all"]) == list(SHIPPED)
    assert resolve_names(["fig9", "fig3"]) == ["fig3", "fig9"]
    with pytest.raises(ValueError, match="unknown figure 'fig4'"):
        resolve_names(["fig4"])


def test_cli_reproduce_fig3(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["reproduce", "fig3", "--out", str(tmp_path), "--workers", "1"]) == 0
    doc = json.loads((tmp_path / "fig3.json").read_text())
    assert doc["package_version"] and doc["seed"] == 0 and doc["profile"] == "full"
    np.testing.assert_allclose(doc["data"]["pmf"], doc["data"]["scipy_pmf"], rtol=1e-12)
    assert doc["pmf_6"] < 1e-3 and doc["claims"][0]["verdict"] == "holds"
    assert (tmp_path / "fig3.png").stat().st_size > 1000
    report = (tmp_path / "REPORT.md").read_text()
    assert "| [fig3](#fig3) |" in report and "![fig3](fig3.png)" in report


def test_cli_reproduce_rejects_unknown_figures_and_bad_workers(tmp_path: Path) -> None:
    assert main(["reproduce", "fig4", "--out", str(tmp_path)]) == 2
    assert main(["reproduce", "fig3", "--workers", "0", "--out", str(tmp_path)]) == 2  # argparse's one line


def test_tiny_versions_of_the_other_figures(tmp_path: Path) -> None:
    summary = reproduce(["fig2", "fig7", "fig8", "fig9", "fig10"], tmp_path, profile="tiny", runner=InProcessRunner())
    assert summary["figures"] == ["fig2", "fig7", "fig8", "fig9", "fig10"]
    for name in summary["figures"]:
        doc = json.loads((tmp_path / f"{name}.json").read_text())
        assert doc["figure"] == name and doc["profile"] == "tiny" and doc["claims"]
        assert (tmp_path / f"{name}.png").exists()
    # Each verdict follows from the measurement stored beside it (the figures' thresholds, restated).
    fig7 = json.loads((tmp_path / "fig7.json").read_text())
    sl = fig7["slopes"]
    assert set(sl) == {"limited_total", "limited_sensor", "limited_motion", "full_total", "full_sensor", "full_motion"}
    assert sl["full_motion"] > sl["limited_motion"]
    want7 = [sl["full_total"] >= 1.8, sl["full_motion"] >= 1.8, sl["full_sensor"] <= 1.2, sl["limited_total"] <= 1.2,
             sl["limited_sensor"] <= 1.2 and sl["limited_motion"] <= 1.2]
    assert [c["verdict"] for c in fig7["claims"]] == [_verdict(w) for w in want7]
    fig8 = json.loads((tmp_path / "fig8.json").read_text())
    s8 = fig8["slopes"]
    assert set(s8) == {"limited_total", "full_total"}
    want8 = [_verdict(abs(s8["limited_total"]) <= 0.2), _verdict(0.7 <= s8["full_total"] <= 1.3), "not applicable"]
    assert [c["verdict"] for c in fig8["claims"]] == want8
    fig10 = json.loads((tmp_path / "fig10.json").read_text())
    assert "p_welch" in fig10 and fig10["capped"]["runs"] == fig10["full"]["runs"]
    report = (tmp_path / "REPORT.md").read_text()
    for name in summary["figures"]:
        assert f"## {name}" in report


def test_pool_and_in_process_give_identical_results() -> None:
    tasks = [PassTask("paper", True, derive_seed(3, k), time_limit_s=8.0) for k in range(2)]
    a = InProcessRunner().map(corridor_pass, tasks)
    b = PoolRunner(2).map(corridor_pass, tasks)
    assert a == b
    assert a[0]["rms"] != a[1]["rms"]  # different seeds, different passes


def native_threads(_: int) -> dict[str, int]:
    """In a worker: the thread count of each native pool its numpy (BLAS) and scikit-learn (OpenMP) load."""
    import sklearn.ensemble  # noqa: F401 -- loads scikit-learn's OpenMP runtime
    from threadpoolctl import threadpool_info

    return {info["user_api"]: int(info["num_threads"]) for info in threadpool_info()}


def test_pool_workers_run_native_pools_on_one_thread(monkeypatch: pytest.MonkeyPatch) -> None:
    # N workers on N cores: OpenMP trees with a thread per core in each worker spin (runner's docstring)
    for name in THREAD_VARIABLES:
        monkeypatch.delenv(name, raising=False)
    pools = PoolRunner(2).map(native_threads, [0, 1])
    assert {"blas", "openmp"} <= set(pools[0])
    assert all(n == 1 for p in pools for n in p.values())
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(1, mp_context=ctx) as bare:  # without the initializer: a pool per core
        assert bare.submit(native_threads, 0).result()["openmp"] == os.cpu_count()
    monkeypatch.setenv("OMP_NUM_THREADS", "2")  # a size the user set is kept too
    assert PoolRunner(2).map(native_threads, [0, 1])[0]["openmp"] == 2


def test_make_runner() -> None:
    assert isinstance(make_runner(1), InProcessRunner)
    assert isinstance(make_runner(3), PoolRunner)
    with pytest.raises(ValueError):
        PoolRunner(0)


def test_statistics_helpers() -> None:
    x = np.array([10.0, 100.0, 1000.0])
    assert loglog_slope(x, 3 * x**2) == pytest.approx(2.0)
    mean, lo, hi = t_interval([1.0, 2.0, 3.0, 4.0])
    assert mean == 2.5 and lo < 2.5 < hi
    # t(0.975, 3) * sd / sqrt(4)
    assert hi - mean == pytest.approx(3.182446 * np.std([1, 2, 3, 4], ddof=1) / 2, rel=1e-5)
    assert derive_seed(0, 1, 2) == derive_seed(0, 1, 2) != derive_seed(0, 2, 1)


@pytest.mark.slow
def test_quick_run_of_every_figure(tmp_path: Path) -> None:
    assert main(["reproduce", "all", "--quick", "--out", str(tmp_path)]) == 0
    for name in SHIPPED:
        assert (tmp_path / f"{name}.json").exists() and (tmp_path / f"{name}.png").exists()
