"""One loop: the Gymnasium environment steps the world a leg steps, so a Gymnasium user sees what AIR sees.

A leg is driven by the library (the demonstrator through :func:`run_leg`); the environment is then
reset with the same run seed and given the same commands: every reading, pose and the arrival must
come out the same. The same for a sensor fault (the wrapper against the evaluation's faulty
simulation) and for the sonar noise (the wrapper against the simulator's own noise).
"""

from __future__ import annotations

import numpy as np
import pytest

from episodic_air.agent_config import behavior_table
from episodic_air.behavior.subsystem import default_library
from episodic_air.demonstration import demonstrate_leg
from episodic_air.envs.office_env import OfficeEnv
from episodic_air.envs.wrappers import SensorFaults, SonarNoise
from episodic_air.episodes import RunRecord
from episodic_air.evaluation.conditions import make_trial
from episodic_air.memory import EpisodicMemory
from episodic_air.routes import load_route
from episodic_air.seeding import Seeds
from episodic_air.world.faults import FAULTS, make_fault
from episodic_air.world.maps import load_map
from episodic_air.world.noisy import NOISE_DROPOUT, NOISE_SIGMA, noisy_simulation, seeded_start
from episodic_air.world.pioneer import OBS_DIM
from episodic_air.world.simulation import OfficeSimulation

ROUTE = load_route("tiny_room1_to_room2")
TINY = load_map(ROUTE.map)
LIMIT_S = 60.0


def _demonstrate(sim: object, pose: tuple[float, float, float]) -> RunRecord:
    ids, by_id = behavior_table(EpisodicMemory(OBS_DIM), default_library())
    return demonstrate_leg(sim, ROUTE, TINY, pose, ids, by_id, LIMIT_S)  # type: ignore[arg-type]


def _env(**kwargs: object) -> OfficeEnv:
    return OfficeEnv(TINY, start_room=ROUTE.start_room, goal_room=ROUTE.goal_room, time_limit_s=LIMIT_S,
                     arrival_margin=ROUTE.goal_depth, **kwargs)  # type: ignore[arg-type]


def _replay(env: object, rec: RunRecord, seed: int, options: dict[str, object] | None = None) -> None:
    """Reset ``env`` with run ``seed`` and send it ``rec``'s commands: it must give ``rec``'s readings and poses."""
    obs, info = env.reset(seed=seed, options=options)  # type: ignore[attr-defined]
    np.testing.assert_array_equal(obs, rec.readings[0])
    assert (info["x"], info["y"], info["yaw"]) == rec.start_pose
    for i, (v, w) in enumerate(rec.commands):
        obs, reward, terminated, truncated, info = env.step(np.array([v, w]))  # type: ignore[attr-defined]
        np.testing.assert_array_equal(obs, rec.observations[i])
        if i + 1 < len(rec.readings):
            np.testing.assert_array_equal(obs, rec.readings[i + 1])
        assert (info["x"], info["y"], info["yaw"]) == rec.poses[i]
        last = i == len(rec.commands) - 1
        assert terminated == (last and rec.success) and reward == float(terminated)
        assert truncated == (last and not rec.success and rec.time_s >= LIMIT_S - 1e-9)


@pytest.mark.parametrize("seed", [3, 11])
def test_the_env_of_a_run_seed_gives_the_readings_of_that_run(seed: int) -> None:
    seeds = Seeds(seed)
    rec = _demonstrate(noisy_simulation(TINY, seeds), seeded_start(TINY, ROUTE.start_room, seeds))
    assert rec.success and len(rec.commands) > 50
    _replay(_env(), rec, seed)  # the env's default noise is the library's


def test_another_run_seed_gives_other_readings() -> None:
    rec = _demonstrate(noisy_simulation(TINY, 3), seeded_start(TINY, ROUTE.start_room, 3))
    with pytest.raises(AssertionError):
        _replay(_env(sonar_noise_sigma=NOISE_SIGMA, dropout_prob=NOISE_DROPOUT), rec, 4)


@pytest.mark.parametrize("fault", sorted(FAULTS))
def test_the_fault_wrapper_is_the_evaluations_faulty_world(fault: str) -> None:
    """A trial's ``fault-<name>`` world (:meth:`Trial.simulation`) against the wrapper on the env of the same run."""
    seed = 5
    trial = make_trial(TINY, ROUTE.start_room, ROUTE.goal_room, seed, f"fault-{fault}")
    rec = _demonstrate(trial.simulation(TINY), trial.pose)
    clean = _demonstrate(noisy_simulation(TINY, seed), trial.pose)
    assert any(not np.array_equal(a, b) for a, b in zip(rec.readings, clean.readings, strict=False))  # it bites
    env = SensorFaults(_env(sonar_noise_sigma=NOISE_SIGMA, dropout_prob=NOISE_DROPOUT), [make_fault(fault)],
                       Seeds(seed).rng("fault"))
    _replay(env, rec, seed, {"pose": trial.pose})


def test_the_noise_wrapper_is_the_simulators_noise() -> None:
    pose = seeded_start(TINY, ROUTE.start_room, 2)
    sim = OfficeSimulation(TINY, seed=None, sonar_noise_sigma=NOISE_SIGMA, dropout_prob=NOISE_DROPOUT)
    env = SonarNoise(_env(noise=False), rng=np.random.default_rng(9))  # a noise-free env under the wrapper
    got, _ = env.reset(seed=0, options={"pose": pose})
    want = sim.reset(pose, seed=9)
    np.testing.assert_array_equal(got, want)
    assert not np.array_equal(got, _env(noise=False).reset(seed=0, options={"pose": pose})[0])  # there is noise
    for v, w in np.random.default_rng(1).uniform((0.0, -1.0), (0.5, 1.0), size=(40, 2)):
        np.testing.assert_array_equal(env.step(np.array([v, w]))[0], sim.step(v, w))
