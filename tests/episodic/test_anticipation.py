"""The cycle clock: Delta between cycles, and the expected next event from the matched episodes' gaps."""

import numpy as np

from episodic_air.config import AIRConfig
from episodic_air.episodic.anticipation import CycleClock
from episodic_air.episodic.goals import Goal, GoalRegistry
from episodic_air.episodic.matching import Match
from episodic_air.episodic.subsystem import EpisodicSubsystem
from episodic_air.memory import EpisodicMemory


def match(eid: int, event: int) -> Match:
    return Match(eid, event, max(event, 0), 0.1, 0.9)


def test_elapsed_counts_from_the_virtual_event_and_from_each_cycle() -> None:
    clock = CycleClock()
    assert clock.elapsed(7) == 7  # the virtual event 0 is at tick 0
    assert clock.elapsed(19) == 12
    clock.reset()
    assert clock.elapsed(3) == 3


def test_expectation_is_the_median_gap_to_a_foreseen_switch() -> None:
    clock = CycleClock(min_gap_ticks=5)
    ticks = {1: np.array([0, 10, 40, 50]), 2: np.array([5, 25, 26, 30]), 3: np.array([0, 30, 60]), 4: None,
             5: np.array([-1, -1, -1]), 7: np.array([0, 12, 30, 31])}
    stored = {1: np.array([0, 0, 0, 1]), 2: np.array([0, 0, 0, 1]), 3: np.array([0, 1, 0]),
              4: np.array([0, 0, 1]), 5: np.array([0, 0, 1]), 7: np.array([0, 0, 0, 0])}
    views = {k: (None, None, b) for k, b in stored.items()}  # the subsystem's (observations, rewards, behaviors)
    clock.elapsed(100)
    # Each matched at event 1: episode 1 foresees 0 -> 1 after 30 ticks; 2 after 1 tick, floored to 5;
    # 3 has no e_{j+2}; 4 has no ticks, 5 unknown ticks; 6 is novel; 7 foresees no switch.
    got = clock.expect([match(1, 1), match(2, 1), match(3, 1), match(4, 1), match(5, 1), match(6, -1),
                        match(7, 1)], ticks, views)
    assert got == 100 + int(np.median([30, 5]))
    assert not clock.due(got - 1) and clock.due(got) and clock.due(got + 1)
    # episode 3 matched at event 0: b_2 = 0 differs from b_1 = 1, after 30 ticks
    assert clock.expect([match(3, 0)], ticks, views) == 130
    assert clock.expect([match(7, 0), match(6, -1)], ticks, views) is None  # nothing to expect
    assert not clock.due(10_000)


def subsystem(anticipate: bool, memory: EpisodicMemory, goal_vector: np.ndarray) -> EpisodicSubsystem:
    cfg = AIRConfig().with_(sampling__detector="robust_peak", sampling__anticipate=anticipate,
                            sampling__min_gap_ticks=2, matching__epsilon_m=0.0, matching__stay_weight=2.0,
                            matching__duration_sigma=0.3, recollection__key="name")
    return EpisodicSubsystem(cfg, memory, GoalRegistry(goal_vector.shape[0], [Goal("g", goal_vector)]),
                             mu={"g": 1.0})


def test_an_anticipated_cycle_switches_behavior_at_the_stored_time_and_stores_no_event() -> None:
    """A taught episode: a salient jump at tick 10, a switch 0 -> 1 stored 20 ticks later, nothing
    salient in between. Live, the same jump; with anticipation the robot switches 20 ticks after it."""
    m = 4
    stream = np.full((80, m), 2.0)
    stream[10:] = 3.0  # the one salient place
    mem = EpisodicMemory(m)
    sub = subsystem(False, mem, stream[-1])
    behaviors = np.where(np.arange(80) < 30, 0, 1)
    sub.record(stream, behaviors, reached=True, switched=np.diff(behaviors, prepend=0) != 0)
    ep = mem.episode(0)
    assert ep.ticks is not None and list(ep.behaviors) == [0, 0, 1]  # the jump, the switch, the arrival
    switch = int(ep.ticks[1])  # the operator's switch: an event 19 ticks after the jump
    live = {}
    for anticipate in (False, True):
        sub = subsystem(anticipate, mem, stream[-1])
        chosen = []
        stored_before = mem.n_events
        for o in stream[:60]:
            d = sub.step(o, chosen[-1] if chosen else 0)
            chosen.append(d.behavior)
        sub.close_episode(reached=False)
        live[anticipate] = (chosen, mem.n_events - stored_before)
    without, with_ = live[False][0], live[True][0]
    assert 1 not in without[:59]  # no event after the jump: the behavior chosen there runs on
    first = with_.index(1)
    assert first == switch + 1, (first, switch, ep.ticks)  # the cycle at tick 29 is decided on tick 30
    # the anticipated cycle stores no event; the switch it decided is, at the next step, as an
    # operator's switch is: the reading the deciding step saw (tick ``first``), with the behavior run then
    assert live[True][1] == live[False][1] + 1
    own = mem.episode(len(mem) - 1)
    assert own.ticks is not None and list(own.ticks) == [int(ep.ticks[0]), first]
    assert list(own.behaviors) == [0, 0]


def test_predictive_cycles_switch_behavior_near_the_stored_time_and_store_no_event() -> None:
    """The same taught episode; live, with a predictive cycle every 5 ticks (no anticipation), the
    robot switches at the first predictive cycle at which the duration factor puts it past the
    stored switch, stores no event for those cycles, and another period gives another switch tick."""
    m = 4
    stream = np.full((80, m), 2.0)
    stream[10:] = 3.0
    mem = EpisodicMemory(m)
    behaviors = np.where(np.arange(80) < 30, 0, 1)
    subsystem(False, mem, stream[-1]).record(stream, behaviors, reached=True,
                                            switched=np.diff(behaviors, prepend=0) != 0)
    ep = mem.episode(0)
    assert ep.ticks is not None
    jump, switch = int(ep.ticks[0]), int(ep.ticks[1])
    first = {}
    for every in (0, 5, 7):
        cfg = subsystem(False, mem, stream[-1]).config.with_(sampling__predict_ticks=every)
        sub = EpisodicSubsystem(cfg, mem, GoalRegistry(m, [Goal("g", stream[-1])]), mu={"g": 1.0})
        chosen, stored_before = [], mem.n_events
        for o in stream[:60]:
            chosen.append(sub.step(o, chosen[-1] if chosen else 0).behavior)
        sub.close_episode(reached=False)
        first[every] = chosen.index(1) if 1 in chosen else None
        # the jump, then each switch a predictive cycle decided, at the reading of the deciding step
        # (past the taught episode's end the prediction runs on and the choice may flip back)
        own = mem.episode(len(mem) - 1)
        switches = [t for t in range(1, 59) if chosen[t] != chosen[t - 1]]
        want = [jump, *switches]
        assert own.ticks is not None and list(own.ticks) == want, (own.ticks, switches)
        assert mem.n_events - stored_before == len(want)  # the predictive cycles themselves store nothing
    assert first[0] is None  # no event after the jump: the behavior chosen there runs on
    for every in (5, 7):
        got = first[every]
        assert got is not None and (got - 1 - jump) % every == 0, (got, jump, every)  # on a predictive cycle
        # the first cycle whose Delta from the jump reaches the stored gap: there, with stay_weight 2,
        # staying (2 f_p(0) x survival 1/2) and advancing (f_p(1) x 1) tie; past it the advance wins
        assert switch - jump <= got - 1 - jump < switch - jump + every, (got, jump, switch, every)
    assert first[5] != first[7]
