"""AIR's behaviors as a Gymnasium action: the wrapper drives what the library's leg loop drives.

A demonstration is driven by the library (the operator choosing a behavior each tick, the behavior
subsystem driving it); the wrapped environment is then reset with the same run seed and given the
operator's choices as actions: every reading, pose and the arrival must come out the same.
"""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from episodic_air.agent_config import behavior_table
from episodic_air.behavior.subsystem import BehaviorLibrary, default_library
from episodic_air.demonstration import demonstrate_leg
from episodic_air.envs import ENV_ID
from episodic_air.envs.behavior_actions import BehaviorActions
from episodic_air.envs.office_env import OfficeEnv
from episodic_air.episodes import RunRecord
from episodic_air.memory import EpisodicMemory
from episodic_air.routes import load_route
from episodic_air.seeding import Seeds
from episodic_air.world.maps import load_map
from episodic_air.world.noisy import noisy_simulation, seeded_start
from episodic_air.world.pioneer import OBS_DIM

ROUTE = load_route("tiny_room1_to_room2")
TINY = load_map(ROUTE.map)
LIMIT_S = 60.0


def _env(**kwargs: object) -> BehaviorActions:
    return BehaviorActions(OfficeEnv(TINY, start_room=ROUTE.start_room, goal_room=ROUTE.goal_room,
                                     time_limit_s=LIMIT_S, arrival_margin=ROUTE.goal_depth, **kwargs))  # type: ignore[arg-type]


def _demonstration(seed: int) -> tuple[RunRecord, list[str]]:
    """The library's demonstration of run ``seed`` and the name of the behavior it drove at each tick."""
    ids, by_id = behavior_table(EpisodicMemory(OBS_DIM), default_library())
    seeds = Seeds(seed)
    rec = demonstrate_leg(noisy_simulation(TINY, seeds), ROUTE, TINY, seeded_start(TINY, ROUTE.start_room, seeds),
                          ids, by_id, LIMIT_S)
    return rec, [by_id[b].name for b in rec.behaviors]


def test_the_actions_are_the_librarys_behaviors_in_order() -> None:
    env = _env()
    names = [b.name for b in default_library()]
    assert env.behavior_names == tuple(names) and env.action_space == gym.spaces.Discrete(len(names))
    assert {"wander", "follow_hallway", "exit_room", "enter_room", "turn_left", "take_hallway_right"} <= set(names)
    only = BehaviorActions(OfficeEnv(TINY, start_room=1, goal_room=2), BehaviorLibrary([default_library()["wander"]]))
    assert only.behavior_names == ("wander",) and only.action_space.n == 1


@pytest.mark.parametrize("seed", [3, 11])
def test_choosing_the_operators_behaviors_drives_the_operators_run(seed: int) -> None:
    rec, chosen = _demonstration(seed)
    assert rec.success and len(set(chosen)) >= 2  # a manoeuvre and a plain behavior at least
    env = _env()
    obs, info = env.reset(seed=seed)
    np.testing.assert_array_equal(obs, rec.readings[0])
    statuses = []
    for i, name in enumerate(chosen):
        obs, reward, terminated, truncated, info = env.step(env.behavior_names.index(name))
        np.testing.assert_array_equal(obs, rec.observations[i])
        assert (info["x"], info["y"], info["yaw"]) == rec.poses[i] and info["behavior"] == name
        statuses.append(info["behavior_status"])
        assert terminated == (i == len(chosen) - 1) and reward == float(terminated) and not truncated
    assert set(statuses) <= {"running", "done", "failed"} and "done" in statuses  # a manoeuvre ended on its trigger


def test_another_seed_drives_another_run() -> None:
    rec, chosen = _demonstration(3)
    env = _env()
    obs, _ = env.reset(seed=4)
    seen = [obs] + [env.step(env.behavior_names.index(name))[0] for name in chosen[:30]]
    assert not all(np.array_equal(a, b) for a, b in zip(seen, [rec.readings[0], *rec.observations[:30]], strict=True))


def test_check_env_passes_and_bad_actions_are_refused() -> None:
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*different from the unwrapped.*")
        check_env(_env())
        check_env(BehaviorActions(gym.make(ENV_ID, office_map="tiny", start_room=1, goal_room=2)))
    env = _env()
    with pytest.raises(gym.error.ResetNeeded):
        env.step(0)
    env.reset(seed=0)
    for bad in (-1, len(env.behavior_names), 1.5):
        with pytest.raises(ValueError, match="behavior index"):
            env.step(bad)
