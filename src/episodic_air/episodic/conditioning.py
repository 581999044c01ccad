"""A manoeuvre's end as an observation: the belief weighed toward where its runs end.

A manoeuvre (a behavior with its own perceptual trigger) that reports done says where the robot
is as surely as a reading does: its trigger fired, so the robot stands where one of that
manoeuvre's runs ended in the demonstrations. :func:`condition_on_end` multiplies the belief of
Eq 11 by that likelihood (a departure from the paper, ``matching.done_weight``): 1 at each run's
last event and its neighbours, ``weight`` everywhere else. It works on an
:class:`~episodic_air.episodic.matching.EventMatcher` through its public beliefs only.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from episodic_air.episodic.matching import EventMatcher, Match

__all__ = ["condition_on_end", "run_ends"]


def run_ends(behaviors: NDArray[np.integer], behavior: int) -> NDArray[np.bool_]:
    """At each event of an episode: is it the last event of a run of ``behavior``, or next to one (+-1)?"""
    b = np.asarray(behaviors)
    ends = (b == behavior) & np.append(b[1:] != behavior, True)
    out: NDArray[np.bool_] = ends | np.append(ends[1:], False) | np.insert(ends[:-1], 0, False)
    return out


def condition_on_end(matcher: EventMatcher, behavior: int, weight: float) -> list[Match]:
    """A manoeuvre ``behavior`` has just reported done: in every tracked episode, multiply the belief
    of each event that is not where one of its runs ends (:func:`run_ends`) by ``weight``, renormalise,
    and give Eq 15-17 on the result. An episode where ``behavior`` never ends keeps its belief; a
    belief with no mass left on the ends keeps it too (as if weighed by ``weight`` everywhere)."""
    if not 0.0 < weight <= 1.0:
        raise ValueError(f"condition_on_end: weight: expected a number in (0, 1], got {weight!r}")
    for i, c in enumerate(matcher.chains):
        near = run_ends(c.behaviors, behavior)
        if not near.any():
            continue
        weighed = matcher.belief(i)  # a copy
        weighed[1:] *= np.where(near, 1.0, weight)
        if weighed[1:].sum() > 0.0:
            matcher.set_belief(i, weighed)
    return matcher.matches()
