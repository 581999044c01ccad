"""Gymnasium registration: ``episodic_air/Office-v0`` (see :mod:`episodic_air.envs.office_env`).

Importing this module registers the id (importing :mod:`episodic_air` alone does not, so the library
runs without Gymnasium); registering twice is a no-op. ``gym.make("episodic_air.envs:episodic_air/Office-v0")``
imports it for you. One concern per wrapper: :mod:`episodic_air.envs.wrappers` (sensor faults, sonar
noise on any environment) and :mod:`episodic_air.envs.behavior_actions` (AIR's behaviors as a
``Discrete`` action).
"""

from __future__ import annotations

import gymnasium as gym

__all__ = ["ENV_ID", "register_envs"]

ENV_ID = "episodic_air/Office-v0"


def register_envs() -> None:
    """Register ``episodic_air/Office-v0`` with Gymnasium unless it is registered already."""
    if ENV_ID not in gym.registry:
        gym.register(id=ENV_ID, entry_point="episodic_air.envs.office_env:OfficeEnv")


register_envs()
