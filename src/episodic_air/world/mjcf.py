"""Generate the MuJoCo model (MJCF XML) of an office map with a Pioneer 2-DX in it.

Walls and obstacles are static box geoms of the world body (group 0, which the sonar rays see); the
floor is a visual plane (group 1). The robot is a planar body with ``slide-x, slide-y, hinge-z``
joints at the drive axle, so that ``qpos = (x, y, yaw)``; the body itself is never rotated in the
model. Its collision hull is a sphere of :data:`~episodic_air.world.pioneer.ROBOT_RADIUS` centred at
wall mid-height, which in the plane is the same disc as a cylinder and collides analytically with
boxes. Each sonar is a cone of ``SONAR_RAYS`` rangefinder sensors on sites at the transducer. Three
velocity actuators on a site at the axle take the forward speed, the sideways speed (always
commanded 0: the wheels do not slip sideways) and the turn rate, all in the robot frame.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from episodic_air.world.maps import Obstacle, OfficeMap
from episodic_air.world.pioneer import (
    BODY_LENGTH,
    BODY_WIDTH,
    MASS,
    PHYSICS_DT,
    ROBOT_RADIUS,
    SONAR_BEAM_WIDTH,
    SONAR_HEIGHT,
    SONAR_MAX_RANGE,
    SONAR_POSES,
    SONAR_RAYS,
)

__all__ = ["HULL_GEOM", "KV_ROTATION", "KV_TRANSLATION", "ROBOT_BODY", "build_mjcf"]

ROBOT_BODY = "pioneer"
HULL_GEOM = "hull"
KV_TRANSLATION = 400.0
"""Velocity-actuator gain, N per (m/s): time constant ``MASS / KV`` ~ 22 ms."""
KV_ROTATION = 10.0
"""N m per (rad/s): time constant ~ 22 ms for the hull's 0.225 kg m^2."""
_FORCE_LIMIT = 100.0  # N: ~11 m/s^2 of thrust, and a shallow push into a wall
_TORQUE_LIMIT = 10.0  # N m


def _f(v: float) -> str:
    return repr(float(v))  # full precision: the numpy ray caster must agree to ~1e-9


def _box(name: str, cx: float, cy: float, hx: float, hy: float, hz: float, yaw: float, rgba: str) -> str:
    quat = f"{_f(math.cos(yaw / 2))} 0 0 {_f(math.sin(yaw / 2))}"
    return (
        f'    <geom name="{name}" type="box" pos="{_f(cx)} {_f(cy)} {_f(hz)}" size="{_f(hx)} {_f(hy)} {_f(hz)}" '
        f'quat="{quat}" group="0" rgba="{rgba}"/>'
    )


def build_mjcf(office_map: OfficeMap, extra_obstacles: Iterable[Obstacle] = ()) -> str:
    """The MJCF XML of ``office_map`` (plus ``extra_obstacles``) with the robot at the origin."""
    h = office_map.wall_height / 2.0
    x0, y0, x1, y1 = office_map.bounds
    lines = [
        f'<mujoco model="{office_map.name}">',
        '  <compiler angle="radian"/>',
        f'  <option timestep="{_f(PHYSICS_DT)}" integrator="implicitfast" gravity="0 0 -9.81"/>',
        '  <visual><global offwidth="1280" offheight="1280"/></visual>',
        "  <worldbody>",
        f'    <light pos="{_f((x0 + x1) / 2)} {_f((y0 + y1) / 2)} 30" dir="0 0 -1" directional="true"/>',
        f'    <geom name="floor" type="plane" pos="{_f((x0 + x1) / 2)} {_f((y0 + y1) / 2)} 0" '
        f'size="{_f((x1 - x0) / 2 + 1)} {_f((y1 - y0) / 2 + 1)} 0.1" contype="0" conaffinity="0" group="1" '
        'rgba="0.92 0.92 0.9 1"/>',
        f'    <camera name="top" pos="{_f((x0 + x1) / 2)} {_f((y0 + y1) / 2)} {_f(max(x1 - x0, y1 - y0) * 0.9)}" '
        'quat="1 0 0 0" fovy="60"/>',
    ]
    for i, (cx, cy, hx, hy) in enumerate(
        ((b[0] + b[2]) / 2, (b[1] + b[3]) / 2, (b[2] - b[0]) / 2, (b[3] - b[1]) / 2) for b in office_map.wall_boxes()
    ):
        lines.append(_box(f"wall{i}", cx, cy, hx, hy, h, 0.0, "0.35 0.35 0.4 1"))
    for i, ob in enumerate(list(office_map.obstacles) + list(extra_obstacles)):
        lines.append(
            _box(f"obstacle{i}", ob.center[0], ob.center[1], ob.size[0] / 2, ob.size[1] / 2, h, ob.yaw, "0.6 0.4 0.2 1")
        )
    r = ROBOT_RADIUS
    lines += [
        f'    <body name="{ROBOT_BODY}" pos="0 0 0">',
        '      <joint name="x" type="slide" axis="1 0 0"/>',
        '      <joint name="y" type="slide" axis="0 1 0"/>',
        '      <joint name="yaw" type="hinge" axis="0 0 1"/>',
        # margin/gap: contacts are reported from 1 cm away (the bumpers see them) but push only on touch;
        # condim 1: frictionless, so that a robot pressed on a wall can still turn and slide along it
        f'      <geom name="{HULL_GEOM}" type="sphere" size="{_f(r)}" pos="0 0 {_f(h)}" mass="{_f(MASS)}" '
        'margin="0.01" gap="0.01" condim="1" priority="1" group="2" rgba="0.8 0.1 0.1 0.3"/>',
        f'      <geom name="shell" type="box" size="{_f(BODY_LENGTH / 2)} {_f(BODY_WIDTH / 2)} 0.1" '
        f'pos="-0.045 0 0.2" contype="0" conaffinity="0" mass="0" group="2" rgba="0.8 0.1 0.1 1"/>',
        '      <site name="axle" pos="0 0 0.25"/>',
    ]
    # one rangefinder per ray of each sonar cone, sonar i ray k is sensor SONAR_RAYS * i + k
    offsets = np.linspace(-SONAR_BEAM_WIDTH / 2, SONAR_BEAM_WIDTH / 2, SONAR_RAYS)
    sensors = []
    for i, (sx, sy, heading) in enumerate(SONAR_POSES):
        for k, off in enumerate(offsets):
            a = heading + off
            lines.append(
                f'      <site name="sonar{i}_{k}" pos="{_f(sx)} {_f(sy)} {_f(SONAR_HEIGHT)}" '
                f'zaxis="{_f(math.cos(a))} {_f(math.sin(a))} 0" size="0.005" group="3"/>'
            )
            sensors.append(f'    <rangefinder name="sonar{i}_{k}" site="sonar{i}_{k}" cutoff="{_f(SONAR_MAX_RANGE)}"/>')
    lines += [
        "    </body>",
        "  </worldbody>",
        "  <actuator>",
        f'    <velocity name="v" site="axle" gear="1 0 0 0 0 0" kv="{_f(KV_TRANSLATION)}" '
        f'forcelimited="true" forcerange="-{_f(_FORCE_LIMIT)} {_f(_FORCE_LIMIT)}"/>',
        f'    <velocity name="side" site="axle" gear="0 1 0 0 0 0" kv="{_f(KV_TRANSLATION)}" '
        f'forcelimited="true" forcerange="-{_f(_FORCE_LIMIT)} {_f(_FORCE_LIMIT)}"/>',
        f'    <velocity name="omega" site="axle" gear="0 0 0 0 0 1" kv="{_f(KV_ROTATION)}" '
        f'forcelimited="true" forcerange="-{_f(_TORQUE_LIMIT)} {_f(_TORQUE_LIMIT)}"/>',
        "  </actuator>",
        "  <sensor>",
        *sensors,
        "  </sensor>",
        "</mujoco>",
    ]
    return "\n".join(lines) + "\n"
