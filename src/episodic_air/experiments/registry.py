"""The registry of reproduced figures: ``episodic-air reproduce`` enumerates it.

Each figure module registers one :class:`Experiment` under its name (``fig2``, ``fig3``, ...)
when imported; :func:`load_all` imports the shipped modules. A second registration under the same
name raises :class:`DuplicateExperimentError` (dm_control's habit: a name means one thing).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from importlib import import_module
from typing import TYPE_CHECKING

from episodic_air.registry import Registry

if TYPE_CHECKING:  # pragma: no cover
    from episodic_air.experiments.common import Context, FigureResult

__all__ = ["DuplicateExperimentError", "Experiment", "ExperimentRegistry", "REGISTRY", "load_all", "register",
           "resolve_names"]

SHIPPED = ("fig2", "fig3", "fig7", "fig8", "fig9", "fig10")
"""The figure modules of :mod:`episodic_air.experiments`, in the order the report lists them."""


class DuplicateExperimentError(ValueError):
    """Two experiments were registered under one name."""


@dataclass(frozen=True)
class Experiment:
    """One reproduced figure: ``run(ctx)`` measures it and returns data, claims and a picture."""

    name: str
    title: str
    run: Callable[[Context], FigureResult]
    timing: bool = False
    """True when the figure measures wall-clock time (run in-process, one measurement at a time)."""


class ExperimentRegistry(Registry[Experiment]):
    """Experiments by name, in registration order; duplicates raise."""

    kind = "figure"
    duplicate_error = DuplicateExperimentError

    def add(self, experiment: Experiment) -> Experiment:
        """Register ``experiment``; raises :class:`DuplicateExperimentError` if its name is taken."""
        return self._add(experiment.name, experiment)


REGISTRY = ExperimentRegistry()


def register(
    name: str, title: str, *, timing: bool = False
) -> Callable[[Callable[[Context], FigureResult]], Callable[[Context], FigureResult]]:
    """Decorator: register ``run`` as experiment ``name`` in :data:`REGISTRY`."""

    def deco(run: Callable[[Context], FigureResult]) -> Callable[[Context], FigureResult]:
        REGISTRY.add(Experiment(name, title, run, timing))
        return run

    return deco


def load_all() -> ExperimentRegistry:
    """Import every shipped figure module (each registers itself once) and return the registry."""
    for name in SHIPPED:
        import_module(f"episodic_air.experiments.{name}")
    return REGISTRY


def resolve_names(names: Sequence[str]) -> list[str]:
    """Figure names in report order (the shipped ones, then any other registered); ``all`` means every one.
    Unknown names raise a one-line ValueError. No figure module is imported: the names are checked first."""
    known = [*SHIPPED, *(n for n in REGISTRY.names() if n not in SHIPPED)]
    if "all" in names:
        return known
    bad = [n for n in names if n not in known]
    if bad:
        raise ValueError(f"unknown figure '{bad[0]}' (known: {', '.join(known)}, all)")
    return [n for n in known if n in names]
