"""Event (Eq 2-3) and Episode (Eq 1, 5): validation, read-only copies, per-event views."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from episodic_air.memory import Episode, Event, MemoryFormatError

OBS = np.array([[0.5, 1.0, 2.0], [0.25, 3.0, 4.0]])
GOOD: dict[str, Any] = {"observations": OBS, "behaviors": [0, 3], "rewards": [0.0, 1.0], "goal": [1.0, 2.0, 3.0]}


@pytest.mark.parametrize(
    ("kwargs", "needles"),
    [
        ({"observation": np.ones((2, 2))}, ["Event.observation", "1-D", "2-D"]),
        ({"observation": np.float64(1.0)}, ["Event.observation", "1-D", "0-D"]),
        ({"observation": [0.0, 1.0, 2.0, np.nan]}, ["Event.observation", "finite", "nan at index 3"]),
        ({"observation": [np.inf, 1.0]}, ["Event.observation", "finite", "inf at index 0"]),
        ({"observation": [1.0 + 2j]}, ["Event.observation", "complex"]),
        ({"observation": ["a", "b"]}, ["Event.observation", "dtype"]),
        ({"behavior": -1}, ["Event.behavior", "non-negative", "-1"]),
        ({"behavior": 1.5}, ["Event.behavior", "non-negative int", "1.5"]),
        ({"behavior": True}, ["Event.behavior", "bool"]),
        ({"behavior": 2**31}, ["Event.behavior", str(2**31)]),
        ({"reward": float("nan")}, ["Event.reward", "finite", "nan"]),
        ({"reward": -float("inf")}, ["Event.reward", "finite", "-inf"]),
        ({"reward": "1"}, ["Event.reward", "str"]),
    ],
)
def test_event_rejects(kwargs: dict[str, Any], needles: list[str]) -> None:
    fields: dict[str, Any] = {"observation": [1.0, 2.0], "behavior": 0, "reward": 0.0, **kwargs}
    with pytest.raises(MemoryFormatError) as info:
        Event(**fields)
    for needle in needles:
        assert needle in str(info.value)


def test_event_is_a_readonly_float64_copy() -> None:
    src = np.array([1, 2, 3], dtype=np.int16)
    e = Event(src, np.int64(4), np.float32(0.5))
    src[0] = 99
    assert e.observation.dtype == np.float64 and e.observation.flags.c_contiguous
    np.testing.assert_array_equal(e.observation, [1.0, 2.0, 3.0])
    assert not e.observation.flags.writeable
    with pytest.raises(ValueError):
        e.observation[0] = 5.0
    assert type(e.behavior) is int and e.behavior == 4
    assert type(e.reward) is float and e.reward == 0.5
    assert e.m == 3
    assert e == Event([1.0, 2.0, 3.0], 4, 0.5) and e != Event([1.0, 2.0, 3.0], 5, 0.5)
    assert e.replace(reward=2.0).reward == 2.0


@pytest.mark.parametrize(
    ("change", "needles"),
    [
        ({"observations": np.ones(3)}, ["Episode.observations", "2-D"]),
        ({"observations": np.ones((0, 3)), "behaviors": [], "rewards": []}, ["Episode.observations", "n >= 1"]),
        ({"observations": np.ones((2, 0)), "goal": []}, ["Episode.observations", "m >= 1"]),
        ({"observations": np.array([[1.0, 2.0, 3.0], [4.0, np.nan, 6.0]])}, ["Episode.observations", "(1, 1)"]),
        ({"observations": np.array([[1.0, 2.0, np.inf], [4.0, 5.0, 6.0]])}, ["Episode.observations", "inf"]),
        ({"behaviors": [0]}, ["Episode.behaviors", "length 2"]),
        ({"behaviors": [0, -2]}, ["Episode.behaviors", "-2 at index 1"]),
        ({"behaviors": [0.0, 1.0]}, ["Episode.behaviors", "integer"]),
        ({"behaviors": [0, 2**31]}, ["Episode.behaviors", str(2**31)]),
        ({"rewards": [0.0, np.nan]}, ["Episode.rewards", "finite", "nan at index 1"]),
        ({"rewards": [0.0, 1.0, 2.0]}, ["Episode.rewards", "length 2"]),
        ({"goal": [1.0, 2.0]}, ["Episode.goal", "m = 3", "(2,)"]),
        ({"goal": [[1.0, 2.0, 3.0]]}, ["Episode.goal", "m = 3", "(1, 3)"]),
        ({"goal": [1.0, np.inf, 3.0]}, ["Episode.goal", "finite", "inf at index 1"]),
        ({"goal_name": 3}, ["Episode.goal_name", "str"]),
        ({"reached": "yes"}, ["Episode.reached", "bool"]),
        ({"ticks": [0]}, ["Episode.ticks", "length 2", "got shape (1,)"]),
        ({"ticks": [[0, 1]]}, ["Episode.ticks", "1-D", "got shape (1, 2)"]),
        ({"ticks": 3}, ["Episode.ticks", "1-D", "got shape ()"]),
        ({"ticks": [0.0, 1.0]}, ["Episode.ticks", "integer ticks", "dtype float64"]),
        ({"ticks": [True, True]}, ["Episode.ticks", "integer ticks", "dtype bool"]),
        ({"ticks": ["0", "1"]}, ["Episode.ticks", "integer ticks", "dtype <U1"]),
        ({"ticks": [-1, 4]}, ["Episode.ticks", "ticks >= 0", "-1 at index 0"]),
        ({"ticks": [5, 4]}, ["Episode.ticks", "non-decreasing", "4 after 5 at index 1"]),
        ({"ticks": np.array([0, 2**63], np.uint64)}, ["Episode.ticks", f"<= {2**63 - 1}", f"{2**63} at index 1"]),
    ],
)
def test_episode_rejects(change: dict[str, Any], needles: list[str]) -> None:
    with pytest.raises(MemoryFormatError) as info:
        Episode(**{**GOOD, **change})
    for needle in needles:
        assert needle in str(info.value), str(info.value)


def test_episode_arrays_are_readonly_copies() -> None:
    obs = OBS.copy()
    ep = Episode(observations=obs, behaviors=np.array([0, 3]), rewards=[0.0, 1.0], goal=[1, 2, 3], goal_name="g")
    obs[0, 0] = -1.0
    assert ep.observations[0, 0] == 0.5
    assert (len(ep), ep.m) == (2, 3)
    assert ep.behaviors.dtype == np.int32 and ep.rewards.dtype == np.float64 and ep.goal.dtype == np.float64
    for arr in (ep.observations, ep.behaviors, ep.rewards, ep.goal):
        assert not arr.flags.writeable
        with pytest.raises(ValueError):
            arr.flags.writeable = True


def test_ticks_are_an_optional_readonly_int64_copy() -> None:
    assert Episode(**GOOD).ticks is None
    src = np.array([3, 3], dtype=np.uint8)  # equal ticks are allowed (two events of one tick)
    ep = Episode(**GOOD, ticks=src)
    src[0] = 0
    assert ep.ticks is not None and ep.ticks.dtype == np.int64 and ep.ticks.tolist() == [3, 3]
    assert not ep.ticks.flags.writeable
    with pytest.raises(ValueError):
        ep.ticks.flags.writeable = True
    big = Episode(**GOOD, ticks=np.array([0, 2**63 - 1], np.uint64))
    assert big.ticks is not None and big.ticks.tolist() == [0, 2**63 - 1]


def test_equality_and_repr_include_ticks() -> None:
    timed = Episode(**GOOD, ticks=[0, 7])
    assert timed == Episode(**GOOD, ticks=np.array([0, 7], np.int32))
    assert timed != Episode(**GOOD) and Episode(**GOOD) != timed  # known never equals unknown
    assert timed != Episode(**GOOD, ticks=[0, 8])
    assert repr(timed).endswith("ticks=0..7)") and repr(Episode(**GOOD)).endswith("ticks=None)")


def test_from_events_and_iteration_round_trip() -> None:
    events = [Event(OBS[0], 0, 0.0), Event(OBS[1], 3, 1.0)]
    ep = Episode.from_events(events, goal=[1.0, 2.0, 3.0], goal_name="room", reached=True)
    assert ep == Episode(**GOOD, goal_name="room", reached=True)
    assert list(ep) == events and ep.events == tuple(events)
    assert ep.event(-1) == events[1] and ep.total_reward == 1.0
    with pytest.raises(IndexError):
        ep.event(2)
    timed = Episode.from_events(events, goal=[1.0, 2.0, 3.0], ticks=[2, 9])
    assert timed == Episode(**GOOD, ticks=[2, 9]) and timed != Episode.from_events(events, goal=[1.0, 2.0, 3.0])
    with pytest.raises(MemoryFormatError, match="Episode.ticks: expected a 1-D array of length 2"):
        Episode.from_events(events, goal=[1.0, 2.0, 3.0], ticks=[2])


@pytest.mark.parametrize(
    ("events", "goal", "needle"),
    [
        ([], [0.0], "at least 1 event"),
        ([Event([1.0, 2.0], 0, 0.0), Event([1.0], 0, 0.0)], [0.0, 0.0], "Episode.events[1].observation"),
        ([Event([1.0, 2.0], 0, 0.0)], [0.0], "Episode.goal"),
        (["not an event"], [0.0], "Episode.events[0]"),
    ],
)
def test_from_events_rejects(events: list[Any], goal: list[float], needle: str) -> None:
    with pytest.raises(MemoryFormatError, match=None) as info:
        Episode.from_events(events, goal)
    assert needle in str(info.value)
