"""The experimental plug-ins: the ``robust_peak`` event test against naive references."""

import numpy as np
import pytest

from episodic_air.config import ConfigError, ExperimentalConfig, SamplingConfig
from episodic_air.episodic.sampling import EventSampler
from episodic_air.experimental import RobustPeak, event_test
from episodic_air.experimental.robust_peak import MAD_TO_SIGMA, MIN_HISTORY, RobustScore


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(1234)


def naive_scores(f: np.ndarray, window: int, floor: float) -> list[float]:
    """The robust score of each value against the ``window`` values before it, recomputed from scratch."""
    out = []
    for t in range(len(f)):
        h = f[max(0, t - window) : t]
        if len(h) < MIN_HISTORY:
            out.append(0.0)
            continue
        med = np.median(h)
        mad = np.median(np.abs(h - med))
        out.append((f[t] - med) / max(MAD_TO_SIGMA * mad, floor))
    return out


def test_robust_score_matches_naive_loop(rng: np.random.Generator) -> None:
    f = np.abs(rng.normal(0.03, 0.01, 300))
    f[::37] += 0.5  # spikes inside the windows
    r = RobustScore(window=50, floor=0.002)
    got = [r.score(float(v)) for v in f]
    np.testing.assert_allclose(got, naive_scores(f, 50, 0.002), rtol=1e-12, atol=1e-12)


def test_robust_score_by_hand() -> None:
    r = RobustScore(window=10, floor=1e-9)
    for v in [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0]:
        assert r.score(v) == 0.0  # fewer than MIN_HISTORY values before it
    # median 5.5, |x - 5.5| = 4.5, 3.5, ..., 0.5 (twice each) -> MAD 2.5
    assert r.score(20.0) == pytest.approx((20.0 - 5.5) / (MAD_TO_SIGMA * 2.5))


def noisy_stream(rng: np.random.Generator, length: int, steps: list[int], sigma: float) -> np.ndarray:
    """Four sensors at 1 m with Gaussian noise; at each step sensor 0 jumps by 2 m (a door opening)."""
    z = rng.normal(1.0, sigma, (length, 4))
    level = 0.0
    for t in range(length):
        if t in steps:
            level = 2.0 - level
        z[t, 0] += level
    return np.clip(z, 0.0, 5.0)


def events(cfg: SamplingConfig, stream: np.ndarray, plugin: ExperimentalConfig | None = None) -> list[int]:
    s = EventSampler(cfg, stream.shape[1], None if plugin is None else event_test(plugin))
    return [ev.tick for o in stream if (ev := s.update(o)) is not None]


def robust(**kw: float) -> ExperimentalConfig:
    return ExperimentalConfig(event_test="robust_peak", **kw)  # type: ignore[arg-type]


def test_steps_in_noise_found_where_eq8_fires_everywhere() -> None:
    steps = [100, 220, 350]
    stream = noisy_stream(np.random.default_rng(7), 450, steps, sigma=0.05)
    got = events(SamplingConfig(min_gap_ticks=5), stream, robust(threshold=8.0))
    # Each step is found within two ticks (a step makes one or two error ticks).
    for s in steps:
        assert any(s <= t <= s + 2 for t in got), (s, got)
    assert len(got) <= 2 * len(steps)  # and hardly anything else
    eq8 = events(SamplingConfig(), stream)
    assert len(eq8) > 100  # the paper's rule fires on every local maximum of the noise


def test_pure_noise_fires_rarely_and_the_noise_level_does_not_matter() -> None:
    """On noise alone the false-alarm rate is small, whatever sigma (the test adapts to the spread)."""
    n = 2000
    for sigma in (0.01, 0.05, 0.2):
        got = events(SamplingConfig(), noisy_stream(np.random.default_rng(11), n, [], sigma), robust(threshold=8.0))
        assert len(got) / n < 0.005, (sigma, len(got))


def test_a_lower_threshold_fires_more_on_noise_and_another_seed_differs() -> None:
    """The false-alarm count falls with the threshold (an invariant), and depends on the noise's seed."""
    a = noisy_stream(np.random.default_rng(1), 3000, [], 0.05)
    b = noisy_stream(np.random.default_rng(2), 3000, [], 0.05)
    counts = [len(events(SamplingConfig(), a, robust(threshold=k))) for k in (1.0, 2.0, 4.0)]
    assert counts[0] > counts[1] > counts[2]
    low = robust(threshold=1.0)
    assert events(SamplingConfig(), a, low) != events(SamplingConfig(), b, low)


def test_robust_peak_is_eq8_peaks_filtered_by_the_score(rng: np.random.Generator) -> None:
    """robust_peak samples exactly the Eq 8 peaks whose naive robust score exceeds the threshold."""
    stream = rng.uniform(0, 5, (400, 3))
    cfg = robust(threshold=0.5, spread_window=20)
    test = RobustPeak(cfg)
    s = EventSampler(SamplingConfig(), 3, test)
    ticks, f = [], []
    for o in stream:
        ev = s.update(o)
        f.append(s.last_rms)
        if ev is not None:
            ticks.append(ev.tick)
    score = naive_scores(np.asarray(f), 20, cfg.spread_floor)
    ref = [t for t in range(1, len(f) - 1) if f[t] >= f[t - 1] and f[t] > f[t + 1] and score[t] > 0.5]
    assert ticks == ref and ticks


def test_bad_plugin_settings_name_the_field() -> None:
    with pytest.raises(ConfigError, match="experimental.event_test"):
        ExperimentalConfig(event_test="bocpd").validate()  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="experimental.spread_window"):
        ExperimentalConfig(spread_window=3).validate()


def test_presets_default_and_paper_keep_eq8_and_salient_uses_the_robust_test() -> None:
    from episodic_air.config import PRESETS, default_config, paper_config, salient_events_config

    assert paper_config().experimental == ExperimentalConfig() == default_config().experimental
    assert event_test(default_config().experimental) is None  # the sampler's own Eq 8 test
    s = salient_events_config()
    assert PRESETS["salient"] is salient_events_config
    assert (s.experimental.event_test, s.experimental.threshold, s.sampling.heartbeat_ticks) == ("robust_peak", 3.0, 0)
    assert s.experimental.open_event and s.experimental.expect_events
    assert s.matching == default_config().matching and s.likelihood == default_config().likelihood
    assert isinstance(event_test(s.experimental), RobustPeak)


def test_the_verdicts_page_agrees_with_its_jsons() -> None:
    """docs/experimental.md's tables are what the committed JSONs render to, and every JSON it cites exists."""
    import re
    from pathlib import Path

    from episodic_air.readme_tables import render

    root = Path(__file__).resolve().parents[1]
    text = (root / "docs" / "experimental.md").read_text(encoding="utf-8")
    assert len(re.findall(r"<!-- table: ([\w-]+) -->", text)) >= 5
    assert render(text) == text, "stale: run python -m episodic_air.readme_tables --readme docs/experimental.md"
    cited = set(re.findall(r"`(docs/[\w/*.-]+\.json)`", text))
    assert cited and all(list(root.glob(c)) for c in cited), cited
