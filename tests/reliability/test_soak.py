"""Long runs (slow): the capped history keeps the cycle time flat as the memory grows; RSS follows the data."""

from __future__ import annotations

import pytest
from benchmarks.soak import report, soak


@pytest.mark.slow
def test_capped_history_cycle_time_stays_flat_and_rss_is_bounded() -> None:
    r = soak(cycles=30_000, ticks_per_episode=60, history="capped")
    print("\n" + report(r, "capped"))
    assert r.episodes >= 500
    assert r.drift < 2.0 and r.event_drift < 2.0  # (full history: x10, below)
    # growth while recording: the arrays (capacity doubles: <= 2x) plus SQLite's page cache
    assert r.rss_end_mb - r.rss_warm_mb < 3 * r.array_mb + 16


@pytest.mark.slow
def test_full_history_cycle_time_grows_so_the_measurement_can_tell() -> None:
    r = soak(cycles=15_000, ticks_per_episode=60, history="full")
    print("\n" + report(r, "full"))
    assert r.event_drift > 3.0  # matching every episode: cost grows with the memory
