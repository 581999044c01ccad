"""A behavior b (Eq 4): a named set of instantiated motor schemata, and its canonical spec.

Two behaviors are equal when their sets are: :attr:`Behavior.spec` is a canonical JSON string of the
sorted schema list, which the episodic memory interns as a small integer id. Executing a behavior sums
the gained vectors of its schemata (Arkin's vector summation); :mod:`episodic_air.behavior.subsystem`
turns the sum into wheel commands.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from episodic_air.behavior.schemata import Schema, SchemaError, make_schema

__all__ = ["Behavior"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Behavior:
    """A named set of instantiated schemata (Eq 4).

    ``keeps_course``: the behavior never turns the robot round (see
    :class:`~episodic_air.behavior.subsystem.BehaviorSubsystem`); how it is driven, not what it is,
    so it is not part of the spec (the memory's identity of the behavior)."""

    name: str
    schemata: tuple[Schema, ...]
    keeps_course: bool = field(default=False, compare=False)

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
    def from_spec(name: str, spec: Sequence[Sequence[Any]], keeps_course: bool = False) -> Behavior:
        """Build from ``[[schema_name, {param: value}], ...]`` (the TOML / JSON form)."""
        schemata = []
        for i, item in enumerate(spec):
            if not (isinstance(item, list | tuple) and len(item) == 2 and isinstance(item[1], dict)):
                raise SchemaError(f"behavior '{name}': schema {i} expected [name, {{params}}], got {item!r}")
            schemata.append(make_schema(str(item[0]), **item[1]))
        if not schemata:
            raise SchemaError(f"behavior '{name}': expected at least one schema")
        return Behavior(name, tuple(schemata), keeps_course)
