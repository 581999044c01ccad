"""The whole cycle on a synthetic world: a corridor of places, each with its own reading."""

from __future__ import annotations

import numpy as np
import pytest

from episodic_air.config import AIRConfig, SamplingConfig
from episodic_air.episodic.goals import Goal, GoalRegistry
from episodic_air.episodic.sampling import EventSampler
from episodic_air.episodic.subsystem import EpisodicSubsystem, ObservationError
from episodic_air.memory import EpisodicMemory

M = 4
# A route of 12 places; the right behavior changes along it (0 = forward, 1 = turn, 2 = enter).
PLACES = np.array([[1, 1, 4, 1], [1, 3, 4, 1], [1, 1, 3, 1], [3, 1, 3, 3], [1, 1, 2, 1], [1, 3, 2, 1],
                   [3, 3, 2, 1], [1, 1, 1.5, 3], [1, 3, 1, 1], [3, 1, 1, 3], [1, 1, 0.5, 1], [3, 3, 0.5, 3]], float)
RIGHT = [0, 0, 0, 1, 1, 0, 0, 2, 2, 0, 0, 2]
TICKS_PER_PLACE = 6


def world_stream(rng: np.random.Generator) -> list[np.ndarray]:
    out = []
    for p in PLACES:
        for _ in range(TICKS_PER_PLACE):
            out.append(p + rng.normal(0, 0.02, M))
    return out


def make(memory: EpisodicMemory) -> EpisodicSubsystem:
    cfg = AIRConfig().with_(sampling=SamplingConfig(sensor_max=(5.0,)), likelihood__sigma=(0.3,),
                            recollection__theta_rho=0.9)
    goals = GoalRegistry(M, [Goal("end", PLACES[-1])])
    return EpisodicSubsystem(cfg, memory, goals, mu={"end": 1.0})


def demonstrate(sub: EpisodicSubsystem, rng: np.random.Generator) -> int:
    stream = world_stream(rng)
    for t, o in enumerate(stream):
        last = t == len(stream) - 1
        d = sub.step(o, RIGHT[t // TICKS_PER_PLACE], goal_reached=last, select=False)
    assert d.closed_episode is not None
    return d.closed_episode


def test_demonstrate_then_drive() -> None:
    rng = np.random.default_rng(5)
    mem = EpisodicMemory(M)
    sub = make(mem)
    eid = demonstrate(sub, rng)
    assert len(mem) == 1 and mem.reached[0]
    n = int(mem.offsets[1])
    assert 10 <= n <= 40  # about one event per place change
    assert mem.rewards[n - 1] == pytest.approx(1.0) and np.all(mem.rewards[: n - 1] == 0.0)

    # Drive: the world advances with the robot whatever it does; count how often AIR chose right.
    stream = world_stream(rng)
    chosen, executed, decisions = [], 0, 0
    for o in stream:
        d = sub.step(o, executed)
        executed = d.behavior
        if d.selection is not None:
            decisions += 1
            assert eid in d.recalled
        chosen.append(executed)
    assert decisions >= 8
    # After a decision AIR should run the behavior of the *next* stretch of the demonstration.
    agree = np.mean([c == RIGHT[t // TICKS_PER_PLACE] for t, c in enumerate(chosen)][TICKS_PER_PLACE:])
    assert agree >= 0.7


def test_goal_change_closes_episode_and_bad_input() -> None:
    mem = EpisodicMemory(M)
    sub = make(mem)
    sub.goals.register(Goal("other", np.zeros(M)))
    rng = np.random.default_rng(0)
    for o in world_stream(rng)[:30]:
        sub.step(o, 0, select=False)
    assert sub.open_events > 0
    sub.mu = {"other": 2.0}
    sub.step(PLACES[0], 0)  # the goal changes: the episode ends, not reached
    assert len(mem) == 1 and not mem.reached[0] and mem.goal_names == ["end"]
    before = (mem.n_events, len(mem))
    with pytest.raises(ObservationError, match="expected 4 readings"):
        sub.step(np.zeros(5), 0)
    with pytest.raises(ObservationError, match="reading 2 is nan"):
        sub.step(np.array([1.0, 1.0, np.nan, 1.0]), 0)
    with pytest.raises(ObservationError, match="behavior id"):
        sub.step(PLACES[0], -1)
    assert (mem.n_events, len(mem)) == before


def test_empty_memory_falls_back() -> None:
    sub = make(EpisodicMemory(M))
    fallbacks = [d.selection.fallback for o in world_stream(np.random.default_rng(1))
                 if (d := sub.step(o, 0)).selection is not None]
    assert fallbacks and all(fallbacks)


@pytest.mark.parametrize("reached", [True, False])
def test_record_equals_stepping_the_demonstration_live(reached: bool) -> None:
    """record() is step(select=False) tick by tick: switches force events, the last row is the arrival."""
    rng = np.random.default_rng(11)
    obs = np.array(world_stream(rng))
    beh = np.repeat(RIGHT, TICKS_PER_PLACE)
    switched = np.r_[False, beh[1:] != beh[:-1]]
    live_mem, rec_mem = EpisodicMemory(M), EpisodicMemory(M)
    live = make(live_mem)
    for t in range(len(obs)):
        live.step(obs[t], int(beh[t]), select=False, force_event=bool(switched[t]),
                  goal_reached=reached and t == len(obs) - 1)
    if not reached:
        live.close_episode(reached=False)
    seen = []
    eid = make(rec_mem).record(obs, beh, reached=reached, switched=switched, on_step=seen.append)
    assert len(rec_mem) == len(live_mem) == 1 and eid == int(rec_mem.episode_ids[0]) and len(seen) == len(obs)
    a, b = live_mem.episode(0), rec_mem.episode(0)
    np.testing.assert_array_equal(a.observations, b.observations)
    np.testing.assert_array_equal(a.behaviors, b.behaviors)
    np.testing.assert_array_equal(a.rewards, b.rewards)
    assert a.ticks is not None and b.ticks is not None
    np.testing.assert_array_equal(a.ticks, b.ticks)
    assert a.reached == b.reached == reached
    assert a == b
    # The forced events are there: every switch of behavior starts a run of its new behavior.
    assert sum(d.event is not None and d.event.reason == "forced" for d in seen) >= int(switched.sum()) - 1
    with pytest.raises(ObservationError, match="record: expected"):
        make(EpisodicMemory(M)).record(obs, beh[:-1], reached=True)


def _sampled_ticks(obs: np.ndarray, switched: np.ndarray) -> list[int]:
    """The reference: the ticks of the events EventSampler alone samples from the stream (Eq 6-8)."""
    sampler = EventSampler(make(EpisodicMemory(M)).config.sampling, M)
    return [s.tick for t in range(len(obs)) if (s := sampler.update(obs[t], force=bool(switched[t]))) is not None]


@pytest.mark.parametrize("reached", [True, False])
def test_stored_ticks_are_the_sampled_events_ticks_from_the_episode_start(reached: bool) -> None:
    obs = np.array(world_stream(np.random.default_rng(3)))
    beh = np.repeat(RIGHT, TICKS_PER_PLACE)
    switched = np.r_[False, beh[1:] != beh[:-1]]
    want = _sampled_ticks(obs, switched) + ([len(obs) - 1] if reached else [])  # the arrival: the last tick
    assert len(want) >= 10 and want != list(range(len(want)))  # events are ticks apart, not every tick
    mem = EpisodicMemory(M)
    sub = make(mem)
    sub.record(obs, beh, reached=reached, switched=switched)
    # A second demonstration in the same subsystem: its ticks count from its own start again.
    later = np.array(world_stream(np.random.default_rng(4)))[20:]
    sub.record(later, beh[20:], reached=True)
    want_later = [*_sampled_ticks(later, np.zeros(len(later), bool)), len(later) - 1]
    first, second = mem.episode(0), mem.episode(1)
    assert first.ticks is not None and first.ticks.tolist() == want
    assert second.ticks is not None and second.ticks.tolist() == want_later
    np.testing.assert_array_equal(mem.ticks, want + want_later)


def test_a_drive_stores_ticks_and_a_new_goal_restarts_them() -> None:
    rng = np.random.default_rng(5)
    mem = EpisodicMemory(M)
    sub = make(mem)
    demonstrate(sub, rng)
    stream = world_stream(rng)
    sub.goals.register(Goal("other", np.zeros(M)))
    executed = 0
    for o in stream[:40]:  # AIR drives (select=True) ...
        executed = sub.step(o, executed).behavior
    sub.mu = {"other": 2.0}
    sub.step(stream[40], executed)  # ... until the goal changes: the drive's episode closes at tick 39
    for o in stream[41:60]:
        sub.step(o, 0, select=False)
    sub.close_episode()
    drive, other = mem.episode(1), mem.episode(2)
    assert drive.ticks is not None and other.ticks is not None
    assert drive.ticks.tolist() == _sampled_ticks(np.array(stream[:40]), np.zeros(40, bool))
    assert other.ticks.tolist() == _sampled_ticks(np.array(stream[40:60]), np.zeros(20, bool))


def test_a_decision_says_when_its_beliefs_were_spread() -> None:
    rng = np.random.default_rng(7)
    mem = EpisodicMemory(M)
    cfg = AIRConfig().with_(sampling=SamplingConfig(sensor_max=(5.0,)), likelihood__sigma=(0.3,),
                            recollection__theta_rho=0.9, recovery__spread_unknown_start=True)
    sub = EpisodicSubsystem(cfg, mem, GoalRegistry(M, [Goal("end", PLACES[-1])]), mu={"end": 1.0})
    demonstrate(sub, rng)
    # Start mid-route (at place 7): the first matched cycle's reading misfits the episode's start.
    spreads = []
    for o in world_stream(rng)[7 * TICKS_PER_PLACE:]:
        d = sub.step(o, 0)
        if d.selection is not None:
            spreads.append(d.relocalised)
    assert spreads[0] and not any(spreads[1:])
    assert sub.recovery.spreads == 1
    # The same start from the route's beginning: nothing spread.
    sub.close_episode(store=False)
    sub.recovery.reset()
    flags = [d.relocalised for o in world_stream(rng) if (d := sub.step(o, 0)).selection is not None]
    assert flags and not any(flags)


def _drive_rewards(cfg_changes: dict[str, object], calls: list[int], computed: bool = False) -> np.ndarray:
    """Demonstrate then drive on a subsystem with ``cfg_changes``; the stored rewards. The reward
    function's calls are counted in ``calls``; ``computed`` makes the subsystem compute Eq 22-23 even
    when every weight is 0 (the reference of skipping them)."""
    mem = EpisodicMemory(M)
    sub = make(mem)
    sub = EpisodicSubsystem(sub.config.with_(**cfg_changes), mem, sub.goals, mu={"end": 1.0})
    inner = sub.reward_fn.__call__

    class Counting:
        def __call__(self, *args: object) -> float:
            calls.append(1)
            return inner(*args)  # type: ignore[arg-type]

    sub.reward_fn = Counting()  # type: ignore[assignment]
    if computed:
        sub._rewarded = sub._predicts = True
    rng = np.random.default_rng(5)
    demonstrate(sub, rng)
    executed = 0
    for t, o in enumerate(world_stream(rng)):
        executed = sub.step(o, executed, goal_reached=t == 12 * TICKS_PER_PLACE - 1).behavior
    assert len(mem) == 2
    return np.asarray(mem.rewards)


def test_rewards_with_every_weight_zero_are_not_computed_and_stored_the_same() -> None:
    calls: list[int] = []
    rewards = _drive_rewards({}, calls)
    assert calls == []  # the default's weights are all 0: Eq 22-23 never run
    reference: list[int] = []
    np.testing.assert_array_equal(rewards, _drive_rewards({}, reference, computed=True))
    assert len(reference) >= rewards.shape[0] and rewards.shape[0] > 20
    assert np.count_nonzero(rewards) == 2 and set(rewards[rewards != 0.0]) == {1.0}  # the two arrivals
    # With a weight, the reward is computed, and differs.
    weighted: list[int] = []
    got = _drive_rewards({"reward__kappa_g": 0.5, "reward__kappa_o": 0.25}, weighted)
    assert len(weighted) >= rewards.shape[0] and np.count_nonzero(got) > 2


def test_begin_leg_sets_the_drive_and_the_held_behavior() -> None:
    sub = make(EpisodicMemory(M))
    sub.goals.register(Goal("other", np.zeros(M)))
    sub.begin_leg("other", 2)
    assert sub.mu == {"other": 1.0} and sub.step(PLACES[0], 0).behavior == 2  # no event yet: held
    sub.begin_leg("end")
    assert sub.behavior == sub.config.selection.fallback
    with pytest.raises(ValueError, match="goal 'x'"):
        sub.begin_leg("x")
    with pytest.raises(ObservationError, match="behavior id"):
        sub.begin_leg("end", -3)
