"""``episodic_air/Office-v0``: the Pioneer 2-DX in the MuJoCo office as a Gymnasium environment.

Observation: the 32 readings (16 sonar ranges in m, then 16 bumpers in {0, 1}), nothing else.
Action: ``(v, omega)`` in m/s and rad/s, within the Pioneer's limits. One step is one 10 Hz control
tick of the leg's world (:class:`~episodic_air.leg_world.LegWorld`), the world every controller of
the library is stepped in by :func:`~episodic_air.episodes.run_leg`. ``terminated`` when the
episode's :class:`~episodic_air.task.Task` says the robot has arrived (its centre at least
``arrival_margin`` m inside the goal room's walls, 1 m by default: the same rule as every controller
of ``evaluate``); ``truncated`` when the leg's ticks (``time_limit_s`` of simulated time) are spent.
Reward: the task's, 1 on arrival, 0 otherwise. ``info`` carries the ground truth
(:class:`~episodic_air.world.simulation.GroundTruth` fields plus ``start_room`` and ``goal_room``),
which a controller must not read.

``reset(seed=s, options={"start_room": 8, "goal_room": 2})`` starts run ``s`` as the library's
commands start it (:mod:`episodic_air.world.noisy`): the simulation's noise from the ``noise``
stream of ``Seeds(s)``, the start pose's jitter from its ``start`` stream; ``options["pose"] =
(x, y, yaw)`` overrides the start pose. The sonar has the noise of every run of the library by
default (:data:`~episodic_air.world.noisy.NOISE_SIGMA` m and a
:data:`~episodic_air.world.noisy.NOISE_DROPOUT` chance of a dropout per reading), so the readings
are those AIR gets in run ``s``; ``noise=False`` gives the noise-free ray casts, and
``sonar_noise_sigma`` / ``dropout_prob`` other amounts. A reset without a seed starts a run seed
drawn from the environment's generator. Sensor faults and sonar noise for any environment:
:mod:`episodic_air.envs.wrappers`; AIR's behaviors as the actions:
:mod:`episodic_air.envs.behavior_actions`.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import asdict
from pathlib import Path
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from episodic_air.leg_world import LegWorld
from episodic_air.seeding import Seeds
from episodic_air.task import DEFAULT_GOAL_DEPTH_M, Task
from episodic_air.world.maps import Obstacle, OfficeMap, load_map
from episodic_air.world.noisy import NOISE_DROPOUT, NOISE_SIGMA, noisy_simulation, seeded_start
from episodic_air.world.pioneer import MAX_OMEGA, MAX_V, N_BUMPERS, N_SONARS, SONAR_MAX_RANGE
from episodic_air.world.render import render_rgb
from episodic_air.world.simulation import GroundTruth

__all__ = ["OfficeEnv"]


class OfficeEnv(gym.Env[np.ndarray, np.ndarray]):
    """The office task: drive from ``start_room`` to ``goal_room`` on sonar and bumpers alone.

    ``noise`` (default True): the sonar noise of the library's runs, ``sonar_noise_sigma`` m (default
    :data:`~episodic_air.world.noisy.NOISE_SIGMA`) and a ``dropout_prob`` chance of a dropout (default
    :data:`~episodic_air.world.noisy.NOISE_DROPOUT`); False: none (giving an amount with it is an error).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        office_map: str | Path | OfficeMap = "office",
        *,
        start_room: int = 8,
        goal_room: int = 2,
        time_limit_s: float = 300.0,
        noise: bool = True,
        sonar_noise_sigma: float | None = None,
        dropout_prob: float | None = None,
        speed_scale: float = 1.0,
        extra_obstacles: Iterable[Obstacle] = (),
        jitter_xy: float = 0.3,
        jitter_yaw_deg: float = 15.0,
        arrival_margin: float = DEFAULT_GOAL_DEPTH_M,
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        self.office_map = office_map if isinstance(office_map, OfficeMap) else load_map(office_map)
        for key, room in (("start_room", start_room), ("goal_room", goal_room)):
            if room not in self.office_map.rooms:
                raise ValueError(f"{key}={room}: no such room in map '{self.office_map.name}'")
        self.start_room = start_room
        self.goal_room = goal_room
        self.time_limit_s = float(time_limit_s)
        self.jitter_xy = float(jitter_xy)
        self.jitter_yaw_deg = float(jitter_yaw_deg)
        self.arrival_margin = float(arrival_margin)
        self.render_mode = render_mode
        if not noise and (sonar_noise_sigma or dropout_prob):
            raise ValueError(f"noise=False: the readings have no noise, yet sonar_noise_sigma={sonar_noise_sigma} "
                             f"and dropout_prob={dropout_prob} were given")
        sigma = (NOISE_SIGMA if noise else 0.0) if sonar_noise_sigma is None else float(sonar_noise_sigma)
        dropout = (NOISE_DROPOUT if noise else 0.0) if dropout_prob is None else float(dropout_prob)
        if not (sigma >= 0.0 and 0.0 <= dropout <= 1.0):
            raise ValueError(f"need sonar_noise_sigma >= 0 and 0 <= dropout_prob <= 1, got {sigma} and {dropout}")
        self.noise = noise
        self._world_settings: dict[str, Any] = {
            "sonar_noise_sigma": sigma, "dropout_prob": dropout, "speed_scale": speed_scale,
            "extra_obstacles": tuple(extra_obstacles)}
        self.sim = noisy_simulation(self.office_map, Seeds(0), **self._world_settings)  # replaced at each reset
        self.action_space = spaces.Box(
            low=np.array([-MAX_V, -MAX_OMEGA], dtype=np.float32),
            high=np.array([MAX_V, MAX_OMEGA], dtype=np.float32),
            dtype=np.float32,
        )
        self.observation_space = spaces.Box(
            low=np.zeros(N_SONARS + N_BUMPERS),
            high=np.concatenate([np.full(N_SONARS, SONAR_MAX_RANGE), np.ones(N_BUMPERS)]),
            dtype=np.float64,
        )
        self._trail: list[tuple[float, float]] = []
        self._episode_goal = goal_room
        self._episode_start = start_room
        self._world = LegWorld(self.sim, Task(self.office_map, goal_room, None, start_room, self.time_limit_s,
                                              self.arrival_margin))

    def _info(self, truth: GroundTruth) -> dict[str, Any]:
        info = asdict(truth)
        info["start_room"] = self._episode_start
        info["goal_room"] = self._episode_goal
        return info

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode; ``options`` may set ``start_room``, ``goal_room`` and ``pose``."""
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"start_room", "goal_room", "pose"}
        if unknown:
            raise ValueError(f"unknown reset options {sorted(unknown)}")
        self._episode_start = int(options.get("start_room", self.start_room))
        self._episode_goal = int(options.get("goal_room", self.goal_room))
        for key, room in (("start_room", self._episode_start), ("goal_room", self._episode_goal)):
            if room not in self.office_map.rooms:
                raise ValueError(f"{key}={room}: no such room in map '{self.office_map.name}'")
        seeds = Seeds(seed if seed is not None else int(self.np_random.integers(2**31)))
        if "pose" in options:
            pose = tuple(float(v) for v in options["pose"])
            if len(pose) != 3:
                raise ValueError(f"options['pose'] must be (x, y, yaw), got {options['pose']!r}")
        else:
            pose = seeded_start(self.office_map, self._episode_start, seeds, jitter_xy=self.jitter_xy,
                                jitter_yaw_deg=self.jitter_yaw_deg)
        task = Task(self.office_map, self._episode_goal, pose, self._episode_start, self.time_limit_s,
                    self.arrival_margin)
        self.sim = noisy_simulation(self.office_map, seeds, **self._world_settings)
        self._world = LegWorld(self.sim, task)
        obs = self._world.start()
        truth = self._world.truth
        self._trail = [(truth.x, truth.y)]
        return obs, self._info(truth)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """One 10 Hz tick with ``action = (v, omega)``."""
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != (2,) or not np.all(np.isfinite(a)):
            raise ValueError(f"action must be two finite numbers (v, omega), got {action!r}")
        obs = self._world.step(a[0], a[1])
        truth = self._world.truth
        if self.render_mode is not None:
            self._trail.append((truth.x, truth.y))
        terminated = self._world.arrived
        truncated = (not terminated) and self._world.out_of_time
        return obs, self._world.task.reward(truth), terminated, truncated, self._info(truth)

    def render(self) -> np.ndarray | None:  # type: ignore[override]
        """The top-down picture (``render_mode="rgb_array"``): map, trail, robot and its sonar rays."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        return render_rgb(
            self.office_map,
            pose=self.sim.pose,
            sonar=self.sim.observation[:N_SONARS],
            paths=[np.asarray(self._trail)],
            extra_obstacles=self.sim.extra_obstacles,
        )

    def close(self) -> None:
        """Nothing to release (the renderer keeps no window)."""
