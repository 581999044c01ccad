"""Anticipation on a replayed log: between AIR's events, follow the believed episode's own switch ticks.

Without it, AIR's choice on a replayed log is the behavior it selected at its last event, held until
the next one. With it (``replay --anticipate``), the choice made at an event also says *when* the
behaviors switch before the next event, read off the episode that backs it (Eq 19-20's look-ahead):

* the **believed episode** E is the matched episode of Gamma+(c) (Eq 19: its event after the matched
  one stores AIR's choice c) with the highest posterior peak; its believed event is j, the event
  ticks of E are tau (counted from E's start);
* an event k stores b_k, the behavior that ran *up to* it (b_tau of Eq 13), sampled at the reading
  of tick tau_k just before the next behavior starts (an operator's switch forces an event on the
  reading before it); so from tau_j on E ran b_{j+1} (Eq 19: AIR's choice c), and from tau_k on
  (k > j) it ran b_{k+1};
* the **plan** from AIR's event at tick t on: c at once, then at tick t + (tau_k - tau_j) E's
  behavior from tau_k on, b_{k+1}, for every k > j where it changes: AIR switches at the tick E
  switched, counted from the believed event, when that comes before AIR's next event. (AIR's event
  at tick t matches the reading of tick t - 1, as E's event k is the reading before E's switch.)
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


def plan_at_event(matches: Sequence[Match], selection: Selection | None, chosen: int,
                  episodes: Mapping[int, Episode]) -> Plan | None:
    """The plan (module doc) of an event where AIR chose ``chosen``; None where the rule does not
    apply. ``episodes`` maps an episode id to the stored episode."""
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
    last = chosen
    for k in range(j + 1, len(e) - 1):
        b = int(behaviors[k + 1])
        if b != last:
            switches.append((int(ticks[k] - ticks[j]), b))
            last = b
    return Plan(chosen, tuple(switches))
