import numpy as np
import pytest

from episodic_air.config import SamplingConfig
from episodic_air.episodic.sampling import EventSampler


def stream_with_steps(length: int, steps: list[int], m: int = 4) -> np.ndarray:
    z = np.full((length, m), 1.0)
    level = 1.0
    for t in range(length):
        if t in steps:
            level = 4.0 if level == 1.0 else 1.0
        z[t] = level
    return z


def run(sampler: EventSampler, stream: np.ndarray) -> list[int]:
    return [ev.tick for o in stream if (ev := sampler.update(o)) is not None]


def test_events_at_steps_none_on_flat() -> None:
    steps = [20, 45, 80]
    ticks = run(EventSampler(SamplingConfig(alpha=0.3, lam=0.5), 4), stream_with_steps(120, steps))
    assert ticks == steps  # the RMS error peaks exactly where the reading jumps


def test_td_lambda_update_by_hand() -> None:
    cfg = SamplingConfig(alpha=0.5, lam=0.5, sensor_max=(1.0,))
    s = EventSampler(cfg, 1)
    s.update(np.array([0.5]))  # t=0: nothing to predict from
    assert s.w[0] == 1.0
    s.update(np.array([0.25]))  # z'=1*0.5, delta=-0.25, trace=0.5, w=1+0.5*-0.25*0.5
    np.testing.assert_allclose(s.w, [0.9375])
    np.testing.assert_allclose(s.trace, [0.5])
    s.update(np.array([0.25]))  # z'=0.9375*0.25, delta=0.015625, trace=0.25+0.25
    np.testing.assert_allclose(s.trace, [0.5])
    np.testing.assert_allclose(s.w, [0.9375 + 0.5 * (0.25 - 0.234375) * 0.5])
    np.testing.assert_allclose(s.last_rms, 0.015625)


def test_peak_rule_matches_eq8_on_the_error_series(rng: np.random.Generator) -> None:
    s = EventSampler(SamplingConfig(), 6)
    stream = rng.uniform(0, 5, (300, 6))
    stream[::3] = stream[::3].round(0)  # plateaus and ties in the error series
    ticks, errors = [], []
    for o in stream:
        ev = s.update(o)
        errors.append(s.last_rms)
        if ev is not None:
            ticks.append(ev.tick)
    f = errors
    ref = [t for t in range(1, len(f) - 1) if f[t] >= f[t - 1] and f[t] > f[t + 1]]
    assert ticks == ref


def test_sensor_subset_ignores_other_sensors() -> None:
    stream = stream_with_steps(60, [30], m=2)
    stream[:, 1] = 1.0
    stream[10, 1] = 5.0  # a spike on sensor 1 only
    cfg = SamplingConfig(sensors=(0,), sensor_max=(5.0,))
    assert run(EventSampler(cfg, 2), stream) == [30]


def test_heartbeat_on_a_flat_stream() -> None:
    flat = np.full((50, 3), 2.0)
    cfg = SamplingConfig(heartbeat_ticks=10)
    ticks = run(EventSampler(cfg, 3), flat)
    assert ticks == [9, 19, 29, 39]
    assert np.all(np.diff(ticks) == 10)


def test_forced_event_returns_previous_observation() -> None:
    s = EventSampler(SamplingConfig(), 2)
    s.update(np.array([1.0, 2.0]))
    ev = s.update(np.array([1.0, 2.0]), force=True)
    assert ev is not None and ev.tick == 0 and ev.reason == "forced"
    np.testing.assert_array_equal(ev.observation, [1.0, 2.0])


def test_min_gap_drops_close_peaks() -> None:
    steps = [20, 22, 45]
    ticks = run(EventSampler(SamplingConfig(min_gap_ticks=5), 4), stream_with_steps(80, steps))
    assert ticks == [20, 45]  # the step at 22 falls in the refractory gap after 20


def test_running_median_equals_numpy_median() -> None:
    """The window-3 fast path (min/max) and the general path both equal np.median over the last ticks."""
    rng = np.random.default_rng(4)
    stream = rng.uniform(0.0, 5.0, (60, 6))
    stream[::7, 2] = 5.0  # dropouts: single-tick spikes
    for window in (3, 5):
        s = EventSampler(SamplingConfig(median_window=window), 6)
        for t, o in enumerate(stream):
            got = s._filtered(o * s._inv_scale)
            lo = max(0, t - window + 1)
            want = np.median(stream[lo : t + 1] * s._inv_scale, axis=0)
            np.testing.assert_array_equal(got, want)


def test_the_event_clock_by_hand() -> None:
    from episodic_air.episodic.sampling import EventClock

    clock = EventClock(min_gap_ticks=3, heartbeat_ticks=5)
    assert not clock.is_clock and EventClock(5, 5).is_clock and not EventClock(0, 0).is_clock
    assert clock.gate(0, True) == (True, "peak")  # no event yet: no gap
    clock.last_event_tick = 10
    assert clock.gate(12, True) == (False, "peak")  # 2 ticks after an event: inside the gap
    assert clock.gate(13, True) == (True, "peak")
    assert clock.gate(14, False) == (False, "peak")
    assert clock.gate(15, False) == (True, "heartbeat")  # 5 ticks without an event
    clock.reset()
    assert clock.gate(3, False) == (False, "peak") and clock.gate(4, False) == (True, "heartbeat")


def test_with_gap_equal_to_heartbeat_the_events_are_a_clock() -> None:
    rng = np.random.default_rng(2)
    stream = np.clip(rng.normal(1.0, 0.3, (200, 4)), 0.0, 5.0)
    s = EventSampler(SamplingConfig(sensor_max=(5.0,), min_gap_ticks=5, heartbeat_ticks=5), 4)
    ticks = [ev.tick for o in stream if (ev := s.update(o)) is not None]
    # the first event (a peak, or the heartbeat at tick 4) sets the phase; then one every 5 ticks
    assert s.clock.is_clock and ticks[0] <= 4 and np.all(np.diff(ticks) == 5) and len(ticks) >= 39
    free = EventSampler(SamplingConfig(sensor_max=(5.0,)), 4)
    assert [ev.tick for o in stream if (ev := free.update(o)) is not None] != ticks  # Eq 8 alone: no clock


def test_the_open_event_samples_a_runs_first_reading_once_per_run() -> None:
    steps = [20, 45, 80]
    stream = stream_with_steps(120, steps)
    stream[0] = 2.5  # the run's first reading, which Eq 8 cannot sample (nothing before it)
    off = EventSampler(SamplingConfig(alpha=0.3, lam=0.5), 4)
    on = EventSampler(SamplingConfig(alpha=0.3, lam=0.5), 4, open_event=True)
    events = [ev for o in stream if (ev := on.update(o)) is not None]
    assert [e.tick for e in events] == [0, *run(off, stream)]  # the first reading, then Eq 8's own
    assert events[0].reason == "forced" and np.all(events[0].observation == 2.5)
    on.reset()  # a new run opens with an event again
    assert on.update(stream[5]) is None and on.update(stream[6]).tick == 0


def test_twin_sensors_read_the_nearer_of_each_pair() -> None:
    """Two sensors that look the same way (0 and 1; 2 and 3 alone): a dropout burst on one (full range
    while its twin still reads the wall) is no event with the pair, an event without it; an opening
    passed (both go far, the second 4 ticks after the first) is one event either way, with the pair at
    the tick the second sees it."""
    cfg = SamplingConfig(alpha=0.3, lam=0.5, sensor_max=(5.0,), sensors=(0, 1))
    wall = np.full((120, 4), 1.0)
    burst = wall.copy()
    burst[30:36, 0] = 5.0  # sensor 0 hears no echo for 6 ticks
    opening = wall.copy()
    opening[60:, 0], opening[64:, 1] = 4.5, 4.0  # the twin behind sees the opening 4 ticks later
    alone, paired = EventSampler(cfg, 4), EventSampler(cfg, 4, twins=(0, 1))
    assert 30 in run(alone, burst) and run(paired, burst) == []
    alone.reset()
    paired.reset()
    assert run(alone, opening) == [60, 64]
    events = [ev for o in opening if (ev := paired.update(o)) is not None]
    assert [ev.tick for ev in events] == [64]
    np.testing.assert_array_equal(events[0].observation, [4.5, 4.0, 1.0, 1.0])  # stored as read, not paired
    with pytest.raises(ValueError, match="twin_sensors"):
        EventSampler(cfg, 4, twins=(0, 4))
    with pytest.raises(ValueError, match="twin_sensors"):
        EventSampler(cfg, 4, twins=(0,))
