"""The library imports without the simulator; the Gymnasium id is one import (or one id prefix) away.

Each check runs in a fresh interpreter, so that what this test session imported does not count.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

PROBE = "print(sorted(k for k in ('gymnasium', 'mujoco') if k in sys.modules))"
SRC = str(Path(__file__).resolve().parents[1] / "src")


def _run(code: str) -> str:
    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()


@pytest.mark.parametrize(
    "module", ["episodic_air", "episodic_air.config", "episodic_air.memory", "episodic_air.episodic.subsystem"]
)
def test_library_imports_without_gymnasium_or_mujoco(module: str) -> None:
    out = _run(f"import sys, {module}; {PROBE}")
    assert out == "[]"


def test_the_simulator_does_load_them() -> None:
    # The same probe sees them when they are imported: the check above can fail.
    out = _run(f"import sys, episodic_air.world.simulation; {PROBE}")
    assert "mujoco" in out


def test_registration_on_importing_envs() -> None:
    code = (
        "import gymnasium as gym, episodic_air\n"
        "before = 'episodic_air/Office-v0' in gym.registry\n"
        "import episodic_air.envs\n"
        "env = gym.make('episodic_air/Office-v0', office_map='tiny', start_room=1, goal_room=2)\n"
        "print(before, env.reset(seed=0)[0].shape)"
    )
    assert _run(code) == "False (32,)"


def test_make_with_the_module_in_the_id() -> None:
    code = (
        "import gymnasium as gym\n"
        "env = gym.make('episodic_air.envs:episodic_air/Office-v0', office_map='tiny', start_room=1, goal_room=2)\n"
        "print(env.reset(seed=0)[0].shape)"
    )
    assert _run(code) == "(32,)"


def test_naming_the_peers_loads_no_scikit_learn() -> None:
    """The controllers' registry lists every peer; scikit-learn loads only when a behaviour cloner is built."""
    probe = "print('sklearn' in sys.modules)"
    names = "from episodic_air.evaluation.controllers import CONTROLLERS; print(CONTROLLERS.names()[-1])"
    assert _run(f"import sys; {names}; {probe}") == "bc-mlp-1s\nFalse"
    build = ("from episodic_air.peers import make_peer; from tests.peers.conftest import ramp_demonstration; "
             "make_peer('bc-knn-memoryless', [ramp_demonstration()], 0)")
    assert _run(f"import sys; {build}; {probe}") == "True"


def test_the_core_loads_the_experimental_plugins_only_when_a_config_asks() -> None:
    probe = "print('episodic_air.experimental' in sys.modules)"
    build = ("from episodic_air.config import {cfg}; from episodic_air.episodic.goals import Goal, GoalRegistry; "
             "from episodic_air.episodic.subsystem import EpisodicSubsystem; from episodic_air.memory import "
             "EpisodicMemory; import numpy as np; "
             "s = EpisodicSubsystem({cfg}().with_(sampling__sensor_max=(5.0,)), EpisodicMemory(32), "
             "GoalRegistry(32, [Goal('g', np.zeros(32))])); print(type(s.sampler.test).__name__)")
    assert _run(f"import sys, episodic_air.agent, episodic_air.logs.replay; {probe}") == "False"
    assert _run(f"import sys; {build.format(cfg='default_config')}; {probe}") == "NoneType\nFalse"
    assert _run(f"import sys; {build.format(cfg='salient_events_config')}; {probe}") == "RobustPeak\nTrue"
