"""Expected events (``experimental.expect_events``): the gap read off the matched episodes, the sampler's
event at the expected tick, and a run whose readings never change sampling where its episode did."""

from __future__ import annotations

import numpy as np

from episodic_air.config import AIRConfig, SamplingConfig
from episodic_air.episodic.goals import Goal, GoalRegistry
from episodic_air.episodic.matching import Match
from episodic_air.episodic.sampling import EventSampler
from episodic_air.episodic.subsystem import EpisodicSubsystem
from episodic_air.experimental.expectation import expected_gap
from episodic_air.memory import EpisodicMemory


def _match(eid: int, event: int) -> Match:
    return Match(eid, event, max(event, 0), 0.5, 0.9)


def test_the_expected_gap_is_the_median_over_the_matched_episodes_by_hand() -> None:
    ticks = {1: np.array([0, 4, 10, 30]), 2: np.array([0, 7, 9]), 3: np.array([0, 5]), 4: None}
    # gaps: episode 1 at event 1 -> 10 - 4 = 6; episode 2 at event 0 -> 7; episode 3 at its last event: none;
    # episode 4 has no ticks; episode 5 is not tracked; a novel match (-1) counts nothing
    matches = [_match(1, 1), _match(2, 0), _match(3, 1), _match(4, 0), _match(5, 0), _match(1, -1)]
    assert expected_gap(matches, ticks) == 6  # median of (6, 7) = 6.5, rounded to even
    assert expected_gap([_match(1, 2)], ticks) == 20
    assert expected_gap([_match(3, 1), _match(4, 0)], ticks) is None
    assert expected_gap([_match(2, 0)], {2: np.array([3, 3])}) == 1  # never less than a tick


def test_the_sampler_samples_at_the_expected_tick_unless_an_event_came_first() -> None:
    flat = np.ones(4)
    s = EventSampler(SamplingConfig(alpha=0.3, lam=0.5), 4)
    for _ in range(3):
        assert s.update(flat) is None
    s.expect(6)
    got = [(s.tick, ev) for _ in range(10) if (ev := s.update(flat)) is not None]
    assert [(t, ev.tick, ev.reason) for t, ev in got] == [(7, 6, "expected")]  # reported a tick later, once
    # an Eq 8 peak before the expected tick clears the expectation
    s.reset()
    stream = [flat] * 5 + [flat * 4.0] * 20
    s.expect(12)
    events = [ev for o in stream if (ev := s.update(o)) is not None]
    assert [(e.tick, e.reason) for e in events] == [(5, "peak")]


def test_a_run_with_no_change_in_its_readings_samples_where_its_episode_did() -> None:
    m = 2
    cfg = AIRConfig().with_(sampling=SamplingConfig(sensor_max=(5.0,)), experimental__open_event=True,
                            experimental__expect_events=True)
    goal = np.array([9.0, 9.0])
    sub = EpisodicSubsystem(cfg, EpisodicMemory(m), GoalRegistry(m, [Goal("end", goal)]), mu={"end": 1.0})
    stored_at = [0, 9, 21, 40]  # the demonstration's events: opening, two forced switches, the arrival
    flat = np.array([1.0, 2.0])
    for t in range(41):
        sub.step(flat if t < 40 else goal, 0 if t < 9 else 1 if t < 21 else 2, goal_reached=t == 40,
                 force_event=t in (10, 22), select=False)
    assert list(sub.memory.ticks) == stored_at
    events = []
    for _ in range(45):
        d = sub.step(flat, 0)
        if d.event is not None:
            events.append((d.event.tick, d.event.reason))
    # the open event, then the episode's own gaps from each matched event (the belief walks the events)
    ticks = [t for t, _ in events]
    assert ticks[0] == 0 and events[0][1] == "forced" and all(r == "expected" for _, r in events[1:])
    assert ticks[:3] == [0, 9, 21]  # the belief walks e_1, e_2, e_3 and expects each next one on time
    assert np.all(np.diff(ticks) > 0) and set(np.diff(ticks)) <= {9, 12, 19}
    # the same run without the rule: only the open event (no reading changes)
    off = EpisodicSubsystem(cfg.with_(experimental__expect_events=False), sub.memory,
                            GoalRegistry(m, [Goal("end", goal)]), mu={"end": 1.0})
    assert [d.event.tick for _ in range(45) if (d := off.step(flat, 0)).event is not None] == [0]
