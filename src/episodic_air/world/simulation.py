"""The MuJoCo office with a Pioneer 2-DX: 10 ms physics, 10 Hz control, 16 sonars + 16 bumpers.

The controller sees :attr:`OfficeSimulation.observation` only (32 readings, no pose). The pose and
the bookkeeping of a run live apart in :attr:`OfficeSimulation.truth`, for evaluation, rendering
and the demonstrator.

Per control tick (:meth:`OfficeSimulation.step`): the command ``(v, omega)`` is clipped to the
Pioneer's limits, multiplied by ``speed_scale``, held for 10 physics steps (one ``mj_step`` call
with ``nstep=10``), then the sonars are read once: the model's rangefinder sensors (a cone of
:data:`~episodic_air.world.pioneer.SONAR_RAYS` rays per transducer, nearest hit) are disabled inside
the physics steps and evaluated by one ``mj_kinematics`` + ``mj_sensorPos`` at the end of the tick
(80 rays in C: about 4x cheaper than 16 ``mj_multiRay`` calls, which need one origin per call), and the bumpers
from the contacts of the hull at the end of the tick (contacts are reported within 1 cm of touching).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import mujoco
import numpy as np

from episodic_air.world.maps import Obstacle, OfficeMap
from episodic_air.world.mjcf import HULL_GEOM, ROBOT_BODY, build_mjcf
from episodic_air.world.pioneer import (
    MAX_OMEGA,
    MAX_V,
    N_BUMPERS,
    N_SONARS,
    OBS_DIM,
    PHYSICS_STEPS_PER_TICK,
    SONAR_MAX_RANGE,
    SONAR_RAYS,
)

__all__ = ["GroundTruth", "OfficeSimulation", "add_sonar_noise", "start_pose"]

Pose = tuple[float, float, float]


@dataclass(frozen=True)
class GroundTruth:
    """What really happened; never part of the observation.

    ``x, y`` in m, ``yaw`` in rad (wrapped to ``[-pi, pi)``); ``room`` the room the robot's centre is
    in (``None`` = hallway); ``distance`` travelled (m); ``time`` simulated (s); ``collisions`` the
    number of ticks on which the bumpers went from silent to pressed; ``bumped`` a bumper is pressed now.
    """

    x: float
    y: float
    yaw: float
    room: int | None
    distance: float
    time: float
    collisions: int
    bumped: bool

    @property
    def pose(self) -> Pose:
        """``(x, y, yaw)``."""
        return (self.x, self.y, self.yaw)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class OfficeSimulation:
    """A Pioneer 2-DX in the MuJoCo model of ``office_map``.

    ``seed`` seeds the only source of randomness (sonar noise and dropouts): same seed, same
    commands => bit-identical trajectory and readings. ``sonar_noise_sigma`` (m) is the standard
    deviation of Gaussian range noise; ``dropout_prob`` the per-reading probability of a missed echo
    (reads max range); ``speed_scale`` multiplies the clipped command (a perturbation of the drive);
    ``extra_obstacles`` are boxes added to the map's own.
    """

    def __init__(
        self,
        office_map: OfficeMap,
        *,
        seed: int | None,
        sonar_noise_sigma: float = 0.0,
        dropout_prob: float = 0.0,
        speed_scale: float = 1.0,
        extra_obstacles: Iterable[Obstacle] = (),
    ) -> None:
        if sonar_noise_sigma < 0 or not 0.0 <= dropout_prob <= 1.0 or speed_scale <= 0:
            raise ValueError(
                f"need sonar_noise_sigma >= 0, 0 <= dropout_prob <= 1, speed_scale > 0; got "
                f"{sonar_noise_sigma}, {dropout_prob}, {speed_scale}"
            )
        self.office_map = office_map
        self.extra_obstacles: tuple[Obstacle, ...] = tuple(extra_obstacles)
        self.sonar_noise_sigma = float(sonar_noise_sigma)
        self.dropout_prob = float(dropout_prob)
        self.speed_scale = float(speed_scale)
        self.rng = np.random.default_rng(seed)
        self.model = mujoco.MjModel.from_xml_string(build_mjcf(office_map, self.extra_obstacles))
        self.data = mujoco.MjData(self.model)
        self._body = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, ROBOT_BODY)
        self._hull = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, HULL_GEOM)
        self._flags_on = int(self.model.opt.disableflags) & ~int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
        self._flags_off = self._flags_on | int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
        self.model.opt.disableflags = self._flags_off  # no sensors inside the physics steps
        self._obs = np.zeros(OBS_DIM)
        self._sonar = self._obs[:N_SONARS]  # views into _obs
        self._bump = self._obs[N_SONARS:]
        self._distance = 0.0
        self._collisions = 0
        self._bumped = False
        self.reset()

    # ------------------------------------------------------------------ running

    def reset(self, pose: Pose | np.ndarray = (0.0, 0.0, 0.0), seed: int | None = None) -> np.ndarray:
        """Put the robot at rest at ``pose = (x, y, yaw)``; reseed when ``seed`` is given. Returns the observation."""
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:3] = (float(pose[0]), float(pose[1]), float(pose[2]))
        mujoco.mj_forward(self.model, self.data)
        self._distance = 0.0
        self._collisions = 0
        self._bumped = False
        self._sense()
        self._bumped = bool(self._bump.any())
        return self.observation

    def step(self, v: float, omega: float) -> np.ndarray:
        """One 10 Hz control tick with forward speed ``v`` (m/s) and turn rate ``omega`` (rad/s)."""
        v = min(max(float(v), -MAX_V), MAX_V) * self.speed_scale
        omega = min(max(float(omega), -MAX_OMEGA), MAX_OMEGA) * self.speed_scale
        d = self.data
        x0, y0 = d.qpos[0], d.qpos[1]
        d.ctrl[0] = v
        d.ctrl[1] = 0.0
        d.ctrl[2] = omega
        mujoco.mj_step(self.model, d, PHYSICS_STEPS_PER_TICK)
        self._distance += math.hypot(d.qpos[0] - x0, d.qpos[1] - y0)
        was = self._bumped
        self._sense()
        self._bumped = bool(self._bump.any())
        if self._bumped and not was:
            self._collisions += 1
        return self.observation

    # ------------------------------------------------------------------ sensing

    def _sense(self) -> None:
        m, d = self.model, self.data
        # the rangefinders run here only, once per tick, on the pose at the end of the tick
        m.opt.disableflags = self._flags_on
        mujoco.mj_kinematics(m, d)
        mujoco.mj_sensorPos(m, d)
        m.opt.disableflags = self._flags_off
        sonar, bump = self._sonar, self._bump
        rays = d.sensordata.reshape(N_SONARS, SONAR_RAYS)
        # -1 = no hit within the cutoff: max range
        np.min(np.where(rays < 0.0, SONAR_MAX_RANGE, rays), axis=1, out=sonar)
        add_sonar_noise(sonar, self.rng, self.sonar_noise_sigma, self.dropout_prob)
        bump.fill(0.0)
        if d.ncon:
            x, y, yaw = d.qpos[0], d.qpos[1], d.qpos[2]
            geom = d.contact.geom
            pos = d.contact.pos
            for k in range(d.ncon):
                if geom[k, 0] == self._hull or geom[k, 1] == self._hull:
                    bearing = math.atan2(pos[k, 1] - y, pos[k, 0] - x) - yaw
                    sector = int(math.floor((bearing + math.pi / N_BUMPERS) / (2 * math.pi / N_BUMPERS))) % N_BUMPERS
                    bump[sector] = 1.0

    # ------------------------------------------------------------------ reading

    @property
    def observation(self) -> np.ndarray:
        """A copy of the 32 readings: 16 sonar ranges (m, ARIA order) then 16 bumpers in {0, 1}."""
        return self._obs.copy()

    @property
    def pose(self) -> Pose:
        """Ground-truth ``(x, y, yaw)``, yaw wrapped to ``[-pi, pi)``."""
        q = self.data.qpos
        return (float(q[0]), float(q[1]), _wrap(float(q[2])))

    @property
    def velocity(self) -> tuple[float, float]:
        """Ground-truth ``(v, omega)`` in the robot frame."""
        q, dq = self.data.qpos, self.data.qvel
        return (float(math.cos(q[2]) * dq[0] + math.sin(q[2]) * dq[1]), float(dq[2]))

    @property
    def time(self) -> float:
        """Simulated seconds since reset."""
        return float(self.data.time)

    @property
    def truth(self) -> GroundTruth:
        """Ground truth of the run so far."""
        x, y, yaw = self.pose
        return GroundTruth(
            x, y, yaw, self.office_map.room_at(x, y), self._distance, self.time, self._collisions, self._bumped
        )

    def render_mujoco(self, width: int = 640, height: int = 640) -> np.ndarray:
        """An RGB image from MuJoCo's own top camera (needs OpenGL, e.g. ``MUJOCO_GL=egl``)."""
        with mujoco.Renderer(self.model, height, width) as renderer:
            renderer.update_scene(self.data, camera="top")
            return np.asarray(renderer.render()).copy()


def add_sonar_noise(sonar: np.ndarray, rng: np.random.Generator, sigma: float, dropout: float) -> None:
    """The sonar noise model, in place on the 16 ranges ``sonar``: Gaussian noise of ``sigma`` m (the
    result kept within 0..max range), then each reading a dropout (max range) with probability
    ``dropout``; nothing is drawn for a zero ``sigma`` or ``dropout``."""
    if sigma > 0.0:
        sonar += rng.normal(0.0, sigma, N_SONARS)
        np.maximum(sonar, 0.0, out=sonar)  # (np.clip is slower on 16 numbers)
        np.minimum(sonar, SONAR_MAX_RANGE, out=sonar)
    if dropout > 0.0:
        sonar[rng.random(N_SONARS) < dropout] = SONAR_MAX_RANGE


def start_pose(
    office_map: OfficeMap,
    room: int,
    rng: np.random.Generator,
    jitter_xy: float = 0.3,
    jitter_yaw_deg: float = 15.0,
    facing: tuple[float, float] | None = None,
) -> Pose:
    """A perturbed pose at the centre of ``room``: uniform ``+-jitter_xy`` m in x and y, facing
    ``facing`` (default: the room's door) ``+-jitter_yaw_deg``."""
    r = office_map.rooms[room]
    cx, cy = r.center
    x = cx + rng.uniform(-jitter_xy, jitter_xy)
    y = cy + rng.uniform(-jitter_xy, jitter_xy)
    fx, fy = facing if facing is not None else r.door.center
    yaw = math.atan2(fy - cy, fx - cx) + math.radians(rng.uniform(-jitter_yaw_deg, jitter_yaw_deg))
    return (float(x), float(y), _wrap(yaw))
