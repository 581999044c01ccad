"""Sensor faults (world/faults.py): what each does to the stream, and AIR keeps driving under each."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from episodic_air.agent import AIRAgent
from episodic_air.config import default_config
from episodic_air.memory import EpisodicMemory
from episodic_air.routes import load_route
from episodic_air.world.faults import (
    FAULTS,
    DeadSonar,
    DropoutBursts,
    FaultySimulation,
    SensorFault,
    StuckBumper,
    make_fault,
)
from episodic_air.world.maps import load_map
from episodic_air.world.simulation import GroundTruth, OfficeSimulation, start_pose


class _Stub:
    """A stand-in simulation: sonar i reads 1 + i/100 m (never max range), bumpers 0, so every fault shows."""

    def __init__(self) -> None:
        self.ticks = 0
        self.office_map = "stub"

    def _obs(self) -> np.ndarray:
        return np.concatenate([1.0 + np.arange(16) / 100.0, np.zeros(16)])

    def reset(self, pose: object = (0.0, 0.0, 0.0), seed: int | None = None) -> np.ndarray:
        self.ticks = 0
        return self._obs()

    def step(self, v: float, omega: float) -> np.ndarray:
        self.ticks += 1
        return self._obs()

    @property
    def observation(self) -> np.ndarray:
        return self._obs()

    @property
    def truth(self) -> GroundTruth:
        return GroundTruth(0.0, 0.0, 0.0, None, 0.0, self.ticks / 10.0, 0, False)


def _stream(faults: list[SensorFault], seed: int, ticks: int = 400) -> np.ndarray:
    sim = FaultySimulation(_Stub(), faults, np.random.default_rng(seed))  # type: ignore[arg-type]
    rows = [sim.reset()]
    rows += [sim.step(0.1, 0.0) for _ in range(ticks)]
    return np.array(rows)


CLEAN = _Stub()._obs()


def test_dead_sonar_reads_max_range_forever_and_nothing_else_changes() -> None:
    s = _stream([DeadSonar(sonar=7)], seed=0)
    assert (s[:, 7] == 5.0).all()
    np.testing.assert_array_equal(np.delete(s, 7, axis=1), np.delete(np.tile(CLEAN, (len(s), 1)), 7, axis=1))


def test_random_dead_sonar_is_one_sonar_per_run_and_seeded() -> None:
    s = _stream([DeadSonar()], seed=3)
    changed = np.flatnonzero((s != CLEAN).any(axis=0))
    assert len(changed) == 1 and changed[0] < 16 and (s[:, changed[0]] == 5.0).all()
    np.testing.assert_array_equal(s, _stream([DeadSonar()], seed=3))
    dead = {int(np.flatnonzero((_stream([DeadSonar()], seed=k, ticks=1) != CLEAN).any(axis=0))[0]) for k in range(30)}
    assert len(dead) > 5  # the seed picks the sonar


def test_stuck_bumper_reads_pressed_forever() -> None:
    s = _stream([StuckBumper(bumper=0)], seed=0)
    assert (s[:, 16] == 1.0).all()
    changed = np.flatnonzero((s != CLEAN).any(axis=0))
    assert list(changed) == [16]


def test_dropout_bursts_are_bursts_of_several_sonars() -> None:
    fault = DropoutBursts(rate=0.05, min_ticks=3, max_ticks=6, n_sonars=4)
    s = _stream([fault], seed=11, ticks=3000)
    hit = s != CLEAN
    assert not hit[:, 16:].any()  # bumpers untouched
    assert (s[hit] == 5.0).all()  # a dropout reads max range
    counts = hit[:, :16].sum(axis=1)
    assert set(np.unique(counts)) == {0, 4}  # a tick is clean or has exactly n_sonars dropped
    # run lengths of consecutive faulty ticks with the same sonars (an independent recount)
    runs, length, prev = [], 0, None
    for row in hit[:, :16]:
        key = tuple(np.flatnonzero(row))
        if key and key == prev:
            length += 1
        else:
            if length:
                runs.append(length)
            length = 1 if key else 0
        prev = key if key else None
    if length:
        runs.append(length)
    assert len(runs) > 50
    # each burst is 3..6 ticks (two back-to-back bursts on the same 4 of 16 sonars would merge: rare)
    assert min(runs) >= 3 and np.mean([3 <= r <= 6 for r in runs]) > 0.98
    frac = hit[:, :16].any(axis=1).mean()
    expected = 4.5 / (4.5 + 1 / 0.05)  # mean burst 4.5 ticks, mean gap 1/rate ticks
    assert abs(frac - expected) < 0.05, frac


def test_faults_compose_and_the_stream_is_reproducible() -> None:
    def faults() -> list[SensorFault]:
        return [DeadSonar(), DropoutBursts(rate=0.1), StuckBumper()]

    a, b, c = _stream(faults(), 5), _stream(faults(), 5), _stream(faults(), 6)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


@pytest.mark.parametrize("bad", [lambda: DeadSonar(sonar=16), lambda: StuckBumper(bumper=-1),
                                 lambda: DropoutBursts(rate=1.5), lambda: DropoutBursts(min_ticks=5, max_ticks=2),
                                 lambda: DropoutBursts(n_sonars=0), lambda: make_fault("melted")])
def test_bad_fault_parameters_raise(bad: object) -> None:
    with pytest.raises(ValueError):
        bad()  # type: ignore[operator]


def test_faulty_simulation_keeps_the_truth_and_the_clean_readings() -> None:
    office = load_map("tiny")
    sim = OfficeSimulation(office, seed=0)
    faulty = FaultySimulation(sim, [DeadSonar(sonar=0), StuckBumper(bumper=3)], np.random.default_rng(0))
    pose = start_pose(office, 1, np.random.default_rng(0))
    seen = faulty.reset(pose)
    for _ in range(20):
        seen = faulty.step(0.3, 0.1)
    assert faulty.truth == sim.truth and faulty.office_map is office
    clean = faulty.true_observation
    np.testing.assert_array_equal(clean, sim.observation)
    np.testing.assert_array_equal(faulty.observation, seen)
    assert seen[0] == 5.0 and seen[19] == 1.0
    np.testing.assert_array_equal(np.delete(seen, [0, 19]), np.delete(clean, [0, 19]))


# ---------------------------------------------------------------- AIR under each fault, short route


@pytest.fixture(scope="module")
def tiny_memory(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("faults") / "memory.sqlite"
    route = load_route("tiny_room1_to_room2")
    office = load_map(route.map)
    with EpisodicMemory.open(path, 32) as mem:
        agent = AIRAgent(mem, office, route.goal_room, default_config())
        sim = OfficeSimulation(office, seed=1, sonar_noise_sigma=0.05, dropout_prob=0.02)
        assert agent.demonstrate(sim, route, start_pose(office, route.start_room, np.random.default_rng(1))).success
    return path


@pytest.mark.parametrize("name", sorted(FAULTS))
def test_air_keeps_driving_under_each_fault(tiny_memory: Path, tmp_path: Path, name: str) -> None:
    path = tmp_path / "m.sqlite"
    shutil.copy(tiny_memory, path)
    route = load_route("tiny_room1_to_room2")
    office = load_map(route.map)
    limit = 60.0
    with EpisodicMemory.open(path) as mem:
        agent = AIRAgent(mem, office, route.goal_room, default_config())
        sim = OfficeSimulation(office, seed=7, sonar_noise_sigma=0.05, dropout_prob=0.02)
        faulty = FaultySimulation(sim, [make_fault(name)], np.random.default_rng(7))
        run = agent.drive(faulty, start_pose(office, route.start_room, np.random.default_rng(7)),  # type: ignore[arg-type]
                          time_limit_s=limit)
        assert len(mem) == 2  # the faulty run is remembered like any other
    # it finished: either it reached the goal or it used up the time limit
    assert run.success or run.time_s == pytest.approx(limit, abs=0.11)
    if run.success:
        assert office.rooms[route.goal_room].contains(sim.truth.x, sim.truth.y)
    assert run.observations and all(np.isfinite(o).all() for o in run.observations)
