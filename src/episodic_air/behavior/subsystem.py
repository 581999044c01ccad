"""The behavior subsystem (the reactive layer of Figure 4): behaviors and their blending.

A behavior b is a set of instantiated motor schemata (Eq 4). Two behaviors are equal when their
sets are: :attr:`Behavior.spec` is a canonical JSON string of the sorted schema list, which the
episodic memory interns as a small integer id. Executing a behavior sums the gained vectors of
its schemata (Arkin's vector summation) and turns the sum into wheel commands:

    theta = atan2(V_y, V_x),  omega = k_omega * theta,  v = v_max * min(|V|, 1) * max(cos theta, 0)

so a vector to the side turns the robot in place and a vector ahead drives it straight.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from episodic_air.behavior.schemata import Schema, SchemaError, make_schema
from episodic_air.behavior.sensor_check import SensorCheck
from episodic_air.behavior.status import Status
from episodic_air.registry import Registry
from episodic_air.robot import MAX_OMEGA, MAX_V, N_SONARS

__all__ = ["Behavior", "BehaviorLibrary", "BehaviorSubsystem", "default_library"]

FloatArray = NDArray[np.float64]

@dataclass(frozen=True)
class Behavior:
    """A named set of instantiated schemata (Eq 4)."""

    name: str
    schemata: tuple[Schema, ...]

    @property
    def spec(self) -> str:
        """Canonical JSON of the schema set: equal sets give equal strings whatever the order."""
        items = sorted(json.dumps(s.spec, sort_keys=True) for s in self.schemata)
        return "[" + ",".join(items) + "]"

    def vector(self, sonar: FloatArray, bumpers: FloatArray) -> FloatArray:
        """The summed motion vector of the active schemata (robot frame)."""
        total = np.zeros(2)
        for s in self.schemata:
            total += s(sonar, bumpers)
        return total

    @staticmethod
    def from_spec(name: str, spec: Sequence[Sequence[Any]]) -> Behavior:
        """Build from ``[[schema_name, {param: value}], ...]`` (the TOML / JSON form)."""
        schemata = []
        for i, item in enumerate(spec):
            if not (isinstance(item, list | tuple) and len(item) == 2 and isinstance(item[1], dict)):
                raise SchemaError(f"behavior '{name}': schema {i} expected [name, {{params}}], got {item!r}")
            schemata.append(make_schema(str(item[0]), **item[1]))
        if not schemata:
            raise SchemaError(f"behavior '{name}': expected at least one schema")
        return Behavior(name, tuple(schemata))


class BehaviorLibrary(Registry[Behavior]):
    """The behaviors a demonstrator or AIR can instantiate, by name; duplicates raise."""

    kind = "behavior"
    duplicate_error = SchemaError
    unknown_error = SchemaError

    def __init__(self, behaviors: Iterable[Behavior] = ()) -> None:
        super().__init__()
        for b in behaviors:
            self.register(b)

    def register(self, behavior: Behavior) -> Behavior:
        return self._add(behavior.name, behavior)


def default_library() -> BehaviorLibrary:
    """The behaviors of the Room 8 -> Room 2 route (Section IV.C's schemata)."""
    avoid = ["AvoidObstacle", {"gain": 1.0, "influence": 0.6, "safety": 0.3}]
    center = ["AvoidObstacle", {"gain": 0.3, "influence": 2.0, "safety": 0.3, "sector": "diagonal"}]
    swirl = ["SwirlObstacle", {"gain": 0.6}]
    fwd = ["MoveForward", {"gain": 1.0}]
    spec: dict[str, list[list[Any]]] = {
        "wander": [fwd, avoid, swirl],
        "exit_room": [fwd, avoid, ["EnterOpening", {"gain": 1.2, "side": "front", "depth": 1.0}]],
        "turn_right": [["TurnRight", {"gain": 1.0}], ["MoveForward", {"gain": 0.25}], avoid],
        "turn_left": [["TurnLeft", {"gain": 1.0}], ["MoveForward", {"gain": 0.25}], avoid],
        "follow_hallway": [fwd, avoid, center],
        "enter_right": [
            ["EnterOpening", {"gain": 1.5, "side": "right", "depth": 1.0}],
            ["MoveForward", {"gain": 0.4}],
            avoid,
        ],
        "enter_room": [fwd, avoid, ["EnterOpening", {"gain": 1.2, "side": "front", "depth": 1.0}]],
    }
    return BehaviorLibrary(Behavior.from_spec(name, s) for name, s in spec.items())


class BehaviorSubsystem:
    """Executes one behavior: readings in, (v, omega) out.

    Its one piece of state is a :class:`~episodic_air.behavior.sensor_check.SensorCheck` (stuck
    bumpers, dead sonars); call :meth:`reset` at the start of each run. :meth:`command` checks the
    readings and drives; the agent calls :meth:`sense` once per tick instead, so that the episodic
    layer sees the same cleaned readings, and then :meth:`drive`.
    """

    def __init__(
        self, k_omega: float = 0.8, max_v: float = MAX_V, max_omega: float = MAX_OMEGA,
        check: SensorCheck | None = None,
    ) -> None:
        self.k_omega = k_omega
        self.max_v = max_v
        self.max_omega = max_omega
        self.check = check or SensorCheck()
        self.status = Status.RUNNING
        """The report on the behavior driven last (:meth:`drive`), for the controller's next choice."""

    def reset(self) -> None:
        """A new run: forget the sensor history."""
        self.check.reset()
        self.status = Status.RUNNING

    def sense(self, observation: FloatArray) -> FloatArray:
        """The readings with implausible ones masked (advances the check by one tick)."""
        return self.check(observation)

    def drive(self, behavior: Behavior, observation: FloatArray) -> tuple[float, float]:
        """(v, omega) for ``behavior`` on already-checked readings."""
        return self.blend(behavior.vector(observation[:N_SONARS], observation[N_SONARS : 2 * N_SONARS]))

    def command(self, behavior: Behavior, observation: FloatArray) -> tuple[float, float]:
        """(v, omega) for ``behavior`` on the 32 raw readings (16 sonar, 16 bumpers): sense + drive."""
        return self.drive(behavior, self.sense(observation))

    def blend(self, vec: FloatArray) -> tuple[float, float]:
        """The vector-to-wheels rule of the module docstring."""
        mag = float(np.hypot(vec[0], vec[1]))
        if mag < 1e-9:
            return 0.0, 0.0
        theta = math.atan2(vec[1], vec[0])
        omega = max(-self.max_omega, min(self.max_omega, self.k_omega * theta))
        v = self.max_v * min(mag, 1.0) * max(math.cos(theta), 0.0)
        return v, omega
