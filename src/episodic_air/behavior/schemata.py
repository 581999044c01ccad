"""Motor schemata (Arkin's schema-based control): readings in, a motion vector out.

Each schema maps the 16 sonar ranges and 16 bumper bits of the Pioneer 2-DX to a vector in the
robot frame (x forward, y left), scaled by its gain. A *behavior* (Eq 4 of the paper) is a set of
instantiated schemata; :mod:`episodic_air.behavior.subsystem` sums their vectors into (v, omega).
The schemata see only the readings -- never the pose.

Registered schemata: AvoidObstacle, MoveForward, SwirlObstacle, EnterOpening, TurnLeft, TurnRight.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from episodic_air.errors import EpisodicAirError
from episodic_air.registry import Registry
from episodic_air.robot import BUMPER_ANGLES, N_SONARS, ROBOT_RADIUS, SONAR_ANGLES, SONAR_BEAM_WIDTH, SONAR_POSES

__all__ = [
    "SCHEMATA",
    "Schema",
    "SchemaError",
    "SchemaRegistry",
    "make_schema",
    "register_schema",
]

FloatArray = NDArray[np.float64]

# SONAR_ANGLES (sonar headings) and BUMPER_ANGLES (sector centres) come from the robot description.
_UNIT = np.stack([np.cos(SONAR_ANGLES), np.sin(SONAR_ANGLES)], axis=1)
_BUMP_UNIT = np.stack([np.cos(BUMPER_ANGLES), np.sin(BUMPER_ANGLES)], axis=1)

BESIDE_MARGIN_M = 0.1
"""An echo whose lateral offset from the robot's axis exceeds the robot's radius by this (or more) is
beside its straight path (AvoidObstacle ``beside = "lateral"``)."""

# The echo's point nearest the robot's axis within each cone: the cone's ray nearest straight ahead
# (behind the robot, nearest straight back), from the sonar's mount.
_INNER_ANGLE = np.where(np.abs(SONAR_ANGLES) <= math.pi / 2,
                        np.sign(SONAR_ANGLES) * np.maximum(np.abs(SONAR_ANGLES) - SONAR_BEAM_WIDTH / 2, 0.0),
                        SONAR_ANGLES)
_AHEAD = np.cos(SONAR_ANGLES) > 1e-9  # the sonars whose echoes lie ahead of the mount


def beside_path(sonar: FloatArray) -> FloatArray:
    """Per sonar, how far its echo lies beside the robot's straight path ahead: 0 for an echo the robot
    would hit driving straight on (lateral offset under the robot's radius), rising to 1 at
    :data:`BESIDE_MARGIN_M` more; 0 for the sonars that look back."""
    lateral = np.abs(SONAR_POSES[:, 1] + sonar * np.sin(_INNER_ANGLE))
    out: FloatArray = np.clip((lateral - ROBOT_RADIUS) / BESIDE_MARGIN_M, 0.0, 1.0) * _AHEAD
    return out


SIDES: dict[str, tuple[int, ...]] = {
    "front": (2, 3, 4, 5),
    "left": (0, 1),
    "right": (6, 7),
}


class SchemaError(EpisodicAirError):
    """An unknown schema or a bad schema parameter; the message names it."""


@dataclass(frozen=True)
class Schema:
    """An instantiated motor schema: a name, its parameters, and the function it runs."""

    name: str
    params: tuple[tuple[str, float | str], ...]
    fn: Callable[[FloatArray, FloatArray], FloatArray] = field(compare=False, repr=False)

    def __call__(self, sonar: FloatArray, bumpers: FloatArray) -> FloatArray:
        return self.fn(sonar, bumpers)

    @property
    def spec(self) -> list[Any]:
        """A JSON-able canonical description: ``[name, {param: value}]``."""
        return [self.name, dict(self.params)]


SchemaFactory = Callable[..., Callable[[FloatArray, FloatArray], FloatArray]]


class SchemaRegistry(Registry[SchemaFactory]):
    """Schema factories by name; registering a name twice, or asking for an unknown one, is a SchemaError."""

    kind = "schema"
    duplicate_error = SchemaError
    unknown_error = SchemaError


SCHEMATA = SchemaRegistry()


def register_schema(name: str) -> Callable[[SchemaFactory], Any]:
    """Register a schema factory under ``name``; a second registration of a name raises."""

    def deco(factory: SchemaFactory) -> Any:
        return SCHEMATA._add(name, factory)

    return deco


def make_schema(name: str, **params: float | str) -> Schema:
    """Instantiate a registered schema with its parameters (defaults fill the rest)."""
    factory = SCHEMATA[name]  # an unknown name: SchemaError naming the known ones
    try:
        fn = factory(**params)
    except TypeError as exc:
        raise SchemaError(f"schema '{name}': {exc}") from None
    return Schema(name, tuple(sorted(params.items())), fn)


def _positive(name: str, key: str, v: float) -> float:
    if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
        raise SchemaError(f"schema '{name}': parameter '{key}' expected a positive number, got {v!r}")
    return float(v)


@register_schema("MoveForward")
def move_forward(gain: float = 1.0) -> Callable[[FloatArray, FloatArray], FloatArray]:
    """A constant pull straight ahead."""
    g = _positive("MoveForward", "gain", gain)
    vec = np.array([g, 0.0])
    return lambda sonar, bumpers: vec.copy()


@register_schema("TurnLeft")
def turn_left(gain: float = 1.0) -> Callable[[FloatArray, FloatArray], FloatArray]:
    """A constant pull to the left (+y): blended with MoveForward it turns the robot."""
    g = _positive("TurnLeft", "gain", gain)
    vec = np.array([0.0, g])
    return lambda sonar, bumpers: vec.copy()


@register_schema("TurnRight")
def turn_right(gain: float = 1.0) -> Callable[[FloatArray, FloatArray], FloatArray]:
    """A constant pull to the right (-y)."""
    g = _positive("TurnRight", "gain", gain)
    vec = np.array([0.0, -g])
    return lambda sonar, bumpers: vec.copy()


@register_schema("AvoidObstacle")
def avoid_obstacle(
    gain: float = 1.0, safety: float = 0.3, influence: float = 0.9, sector: str = "all", beside: str = "push"
) -> Callable[[FloatArray, FloatArray], FloatArray]:
    """Repulsion from every echo closer than ``influence`` (m), growing linearly to 1 at ``safety``
    and beyond 1 inside it; a fired bumper pushes straight away from its sector with magnitude 2.

    ``beside = "lateral"``: an echo beside the robot's straight path (:func:`beside_path`) pushes it
    sideways only, not back; an echo on the path, radially. A box and the hallway's wall at either side
    of a gap the robot fits through then centre it in the gap instead of summing into a push back that
    holds it before the gap (the narrow-passage trap of potential fields; Arkin's radial repulsion
    everywhere is ``"push"``).

    ``sector = "diagonal"`` listens only to the four front diagonal sonars (+-30, +-50 deg): between
    two walls their imbalance grows with the heading error as much as with the offset, so a wide
    ``influence`` on them centres the robot in a hallway without the weave of a pure side push."""
    g = _positive("AvoidObstacle", "gain", gain)
    s = _positive("AvoidObstacle", "safety", safety)
    inf = _positive("AvoidObstacle", "influence", influence)
    if inf <= s:
        raise SchemaError("schema 'AvoidObstacle': parameter 'influence' must exceed 'safety'")
    if sector not in ("all", "diagonal"):
        raise SchemaError(f"schema 'AvoidObstacle': parameter 'sector' expected 'all' or 'diagonal', got {sector!r}")
    if beside not in ("push", "lateral"):
        raise SchemaError(f"schema 'AvoidObstacle': parameter 'beside' expected 'push' or 'lateral', got {beside!r}")
    mask = np.ones(N_SONARS) if sector == "all" else np.isin(np.arange(N_SONARS), (1, 2, 5, 6)).astype(float)
    lateral = beside == "lateral"

    def fn(sonar: FloatArray, bumpers: FloatArray) -> FloatArray:
        mag = np.clip((inf - sonar) / (inf - s), 0.0, None) * mask
        if lateral and np.any(mag > 0):
            units = _UNIT.copy()
            units[:, 0] *= 1.0 - beside_path(sonar)
            vec = -(mag @ units)
        else:
            vec = -(mag @ _UNIT)
        if np.any(bumpers > 0.5):
            vec -= 2.0 * ((bumpers > 0.5).astype(np.float64) @ _BUMP_UNIT)
        out: FloatArray = g * vec
        return out

    return fn


@register_schema("SwirlObstacle")
def swirl_obstacle(gain: float = 1.0, influence: float = 1.2) -> Callable[[FloatArray, FloatArray], FloatArray]:
    """A tangential push around the nearest obstacle in front, toward the more open side, so that
    the robot slides along an obstacle instead of stopping against it."""
    g = _positive("SwirlObstacle", "gain", gain)
    inf = _positive("SwirlObstacle", "influence", influence)
    front = np.array(SIDES["front"])

    def fn(sonar: FloatArray, bumpers: FloatArray) -> FloatArray:
        r = sonar[front]
        k = int(np.argmin(r))
        if r[k] >= inf:
            return np.zeros(2)
        left_open = sonar[0] + sonar[1] >= sonar[6] + sonar[7]
        a = SONAR_ANGLES[front[k]] + (np.pi / 2 if left_open else -np.pi / 2)
        mag = g * (inf - r[k]) / inf
        return np.array([mag * math.cos(a), mag * math.sin(a)])

    return fn


@register_schema("EnterOpening")
def enter_opening(
    gain: float = 1.0, side: str = "front", depth: float = 1.0
) -> Callable[[FloatArray, FloatArray], FloatArray]:
    """Attraction toward an opening on one ``side`` (front, left or right): the sonars of that side
    that read at least ``depth`` (m) farther than the nearest of them are "open", and the pull
    points along their range-weighted mean heading. Only the side's own sonars are looked at, so
    the view down a hallway is never taken for a door."""
    g = _positive("EnterOpening", "gain", gain)
    dep = _positive("EnterOpening", "depth", depth)
    if side not in SIDES:
        raise SchemaError(f"schema 'EnterOpening': parameter 'side' expected one of {sorted(SIDES)}, got {side!r}")
    idx = np.array(SIDES[side])
    # The nearest reference for a side opening is the wall ahead on that side of the robot.
    ref_idx = np.array(SIDES[side]) if side == "front" else np.array((1, 2) if side == "left" else (5, 6))

    def fn(sonar: FloatArray, bumpers: FloatArray) -> FloatArray:
        r = sonar[idx]
        ref = float(min(sonar[ref_idx].min(), r.min()))
        w = np.clip(r - ref - dep, 0.0, None)
        if not np.any(w > 0):
            return np.zeros(2)
        direction = w @ _UNIT[idx]
        norm = float(np.hypot(direction[0], direction[1]))
        out: FloatArray = g * direction / norm
        return out

    return fn
