"""episodic_air/Office-v0 keeps the Gymnasium contract."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from episodic_air.envs import ENV_ID, register_envs  # importing it registers the id
from episodic_air.envs.office_env import OfficeEnv
from episodic_air.seeding import Seeds
from episodic_air.world.maps import load_map
from episodic_air.world.noisy import NOISE_DROPOUT, NOISE_SIGMA, noisy_simulation
from episodic_air.world.simulation import OfficeSimulation


def test_registered_once() -> None:
    spec = gym.registry[ENV_ID]
    assert spec.entry_point == "episodic_air.envs.office_env:OfficeEnv"
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # Gymnasium warns when an id is overridden: a second call must not
        register_envs()
    assert gym.registry[ENV_ID] is spec
    assert [k for k in gym.registry if k.startswith("episodic_air/")] == [ENV_ID]


def test_check_env_unwrapped_and_wrapped() -> None:
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*symmetric and normalized.*")
        warnings.filterwarnings("ignore", message=".*different from the unwrapped.*")
        check_env(gym.make(ENV_ID, render_mode="rgb_array").unwrapped)
        check_env(gym.make(ENV_ID))


def test_reset_options_step_and_info() -> None:
    env = gym.make(ENV_ID, office_map="office")
    obs, info = env.reset(seed=3, options={"start_room": 8, "goal_room": 2})
    assert obs.shape == (32,) and env.observation_space.contains(obs)
    assert info["room"] == 8 and info["goal_room"] == 2 and {"x", "y", "yaw", "distance", "time"} <= set(info)
    obs, reward, terminated, truncated, info = env.step(np.array([0.3, 0.0], dtype=np.float32))
    assert env.observation_space.contains(obs) and not terminated and not truncated and reward == 0.0
    assert info["time"] == pytest.approx(0.1)
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"start": 1})
    with pytest.raises(ValueError, match="no such room"):
        env.reset(options={"goal_room": 99})


def test_same_seed_same_episode_another_seed_another() -> None:
    def run(seed: int) -> np.ndarray:
        env = OfficeEnv(sonar_noise_sigma=0.05, dropout_prob=0.02)
        out = [env.reset(seed=seed)[0]]
        rng = np.random.default_rng(0)
        for _ in range(30):
            out.append(env.step(rng.uniform(env.action_space.low, env.action_space.high))[0])
        return np.array(out)

    first = run(11)
    assert np.array_equal(first, run(11))
    other = run(12)
    assert other.shape == first.shape and not np.array_equal(first, other)


def test_terminated_in_goal_and_truncated_at_time_limit() -> None:
    env = OfficeEnv("tiny", start_room=1, goal_room=2, time_limit_s=1.0)
    env.reset(seed=0, options={"pose": (8.0, 3.0, 0.0)})
    _, reward, terminated, truncated, _ = env.step(np.zeros(2, dtype=np.float32))
    assert terminated and not truncated and reward == 1.0
    env.reset(seed=0)
    flags = [env.step(np.zeros(2, dtype=np.float32))[2:4] for _ in range(10)]
    assert flags[-1] == (False, True) and all(f == (False, False) for f in flags[:-1])


def test_render_rgb_array() -> None:
    env = OfficeEnv("tiny", start_room=1, goal_room=2, render_mode="rgb_array")
    env.reset(seed=0)
    env.step(np.array([0.5, 0.0], dtype=np.float32))
    frame = env.render()
    assert frame is not None and frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8
    with pytest.raises(ValueError, match="render_mode"):
        OfficeEnv(render_mode="human")


def test_the_default_noise_is_the_librarys_and_noise_false_turns_it_off() -> None:
    """Reset with a pose: the default env reads the library's noisy simulation of the run seed; ``noise=False``
    reads the noise-free ray casts, the same for every seed."""
    office = load_map("tiny")
    pose = (2.0, 2.0, 0.3)
    for seed in (1, 2):
        noisy = OfficeEnv("tiny", start_room=1, goal_room=2).reset(seed=seed, options={"pose": pose})[0]
        np.testing.assert_array_equal(noisy, noisy_simulation(office, Seeds(seed)).reset(pose))
        clean = OfficeEnv("tiny", start_room=1, goal_room=2, noise=False).reset(seed=seed, options={"pose": pose})[0]
        exact = OfficeSimulation(office, seed=None, sonar_noise_sigma=0.0, dropout_prob=0.0).reset(pose)
        np.testing.assert_array_equal(clean, exact)
        assert not np.array_equal(noisy, clean)
    first, second = (OfficeEnv("tiny", start_room=1, goal_room=2).reset(seed=s, options={"pose": pose})[0]
                     for s in (1, 2))
    assert not np.array_equal(first, second)  # another seed, other noise
    env = OfficeEnv("tiny", start_room=1, goal_room=2)
    assert env._world_settings["sonar_noise_sigma"] == NOISE_SIGMA
    assert env._world_settings["dropout_prob"] == NOISE_DROPOUT
    with pytest.raises(ValueError, match="noise=False"):
        OfficeEnv("tiny", start_room=1, goal_room=2, noise=False, sonar_noise_sigma=0.05)
    with pytest.raises(ValueError, match="dropout_prob"):
        OfficeEnv("tiny", start_room=1, goal_room=2, dropout_prob=1.5)
