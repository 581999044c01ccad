"""Anticipation on a replayed log: between AIR's events, follow the believed episode's own switch ticks.

Without it, AIR's choice on a replayed log is the behavior it selected at its last event, held until
the next one. With it (``replay --anticipate``), the choice made at an event also says *when* the
behaviors switch before the next event, read off the episode that backs it (Eq 19-20's look-ahead):

* the **believed episode** E is the matched episode of Gamma+(c) (Eq 19: its event after the matched
  one stores AIR's choice c) with the highest posterior peak; its believed event is j, the event
  ticks of E are tau (counted from E's start);
* the **plan** from AIR's event at tick t on: at tick t + d, E's behavior at tick tau_j + d, where
  E's behavior from tau_k on is b_k (the label its event k stores, the behavior run from it on) for
  the events k >= j + 1; before tau_{j+1} (d < tau_{j+1} - tau_j) the behavior AIR's scored choice ran up to t.
  So AIR switches to c at the tick E switched to it (not at once), and from c to E's next behavior
  at the tick E did, if that comes before AIR's next event;
* the plan holds until AIR's next event with a selection (which makes a new plan) or the episode's
  end; no plan (the held choice, as without the rule) where Eq 20 fell back, where AIR's choice is
  not Eq 20's argmax (a running manoeuvre goes on), or where E's events carry no ticks.

Ticks are counted as they are, scaled by nothing. The rule changes what is scored between events,
not what the episodic subsystem is told it ran (b_tau of Eq 13 stays its own choice at the event).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from episodic_air.episodic.matching import Match
from episodic_air.episodic.selection import Selection
from episodic_air.memory import Episode

__all__ = ["Plan", "believed_episode", "plan_at_event"]


@dataclass(frozen=True)
class Plan:
    """The behaviors of the ticks after an event: ``switches`` ``(offset, behavior)`` in increasing
    offset, ``held`` before the first one."""

    held: int
    switches: tuple[tuple[int, int], ...]

    def behavior(self, offset: int) -> int:
        """The planned behavior ``offset`` ticks after the event (0: the event's own tick)."""
        out = self.held
        for d, b in self.switches:
            if d > offset:
                break
            out = b
        return out


def believed_episode(matches: Sequence[Match], selection: Selection, chosen: int) -> Match | None:
    """The match of Gamma+(``chosen``) with the highest peak (ties: the smaller episode id), or None."""
    support = set(selection.support.get(chosen, ()))
    backing = [m for m in matches if m.matched and m.episode_id in support]
    if selection.fallback or not backing or chosen != selection.behavior:
        return None
    return max(backing, key=lambda m: (m.peak, -m.episode_id))


def plan_at_event(matches: Sequence[Match], selection: Selection | None, chosen: int, ran: int,
                  episodes: Mapping[int, Episode]) -> Plan | None:
    """The plan (module doc) of an event where Eq 20 chose ``chosen`` and ``ran`` ran up to it; None
    where the rule does not apply. ``episodes`` maps an episode id to the stored episode."""
    if selection is None:
        return None
    m = believed_episode(matches, selection, chosen)
    if m is None or m.episode_id not in episodes:
        return None
    e = episodes[m.episode_id]
    ticks = e.ticks
    j = m.event
    if ticks is None or j + 1 >= len(e):
        return None
    behaviors = np.asarray(e.behaviors)
    switches: list[tuple[int, int]] = []
    last = ran
    for k in range(j + 1, len(e)):
        b = int(behaviors[k])
        if b != last:
            switches.append((int(ticks[k] - ticks[j]), b))
            last = b
    return Plan(ran, tuple(switches))
