"""Shared runs for the robot-log tests: one demonstration and one AIR drive on the tiny map."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from episodic_air.agent import AIRAgent, RunRecord
from episodic_air.config import default_config
from episodic_air.logs.bag_writer import write_agent_bag
from episodic_air.memory import EpisodicMemory
from episodic_air.routes import load_route
from episodic_air.world.maps import load_map
from episodic_air.world.noisy import noisy_simulation as _sim
from episodic_air.world.noisy import seeded_start as _pose


@dataclass
class Runs:
    memory: EpisodicMemory
    agent: AIRAgent
    office: Any
    demo: RunRecord
    drive: RunRecord
    demo_bag: Path
    drive_bag: Path


@pytest.fixture(scope="session")
def runs(tmp_path_factory: pytest.TempPathFactory) -> Runs:
    route = load_route("tiny_room1_to_room2")
    office = load_map(route.map)
    memory = EpisodicMemory(32)
    agent = AIRAgent(memory, office, route.goal_room, default_config())
    demo = agent.demonstrate(_sim(office, 1), route, _pose(office, route.start_room, 1))
    drive = agent.drive(_sim(office, 0), _pose(office, route.start_room, 0))
    assert demo.success and drive.success
    d = tmp_path_factory.mktemp("bags")
    return Runs(memory, agent, office, demo, drive, write_agent_bag(d / "demo", agent, demo, "demonstration"),
                write_agent_bag(d / "drive", agent, drive))


def episode_of(runs: Runs, record: RunRecord) -> Any:
    ids = [int(i) for i in runs.memory.episode_ids]
    return runs.memory.episode(ids.index(int(record.log.episode_id)))
