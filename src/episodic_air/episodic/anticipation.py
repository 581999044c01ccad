"""The clock of the matching cycles: ticks since the last cycle, and when the next event is expected.

Two departures from the paper (issue 16) read it, both off in the ``paper`` configuration:

* the duration factor of the motion model (``matching.duration_sigma``,
  :mod:`episodic_air.episodic.motion`) needs Delta, the ticks between this cycle and the one before
  (for the first cycle of an episode, since the episode began: the virtual event 0 is at tick 0);
* anticipated cycles (``sampling.anticipate``). With events only at salient places (a door, the
  junction) a behavior chosen at one runs until the next, yet the demonstrations switch behavior in
  between: an operator's switch is an event of the stored episode, not a salient place the live
  robot will sample. After each cycle the clock looks, in every matched episode whose events carry
  ticks, at the next stored event: if the behavior selected there (Eq 19: the one stored after it)
  differs from the one selected now, the episode foresees a switch after the stored gap. The clock
  expects a cycle after the median of those gaps; if no event has come by then the subsystem runs
  a cycle with no reading -- a time update of the beliefs (Eq 11 with p(o | e) = 1, the motion model
  and its duration factor) and a selection -- and stores nothing (no event: memory keeps the
  salient places only). The robot thus decides when its memory says the behavior should change --
  the anticipation of the paper's title -- instead of by a fixed clock (the heartbeat).

Predictive cycles (``sampling.predict_ticks``, :meth:`CycleClock.since`) read the clock without
moving it: their Delta is counted from the last event, and their prediction is not committed.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from episodic_air.episodic.matching import Match

__all__ = ["CycleClock"]


class CycleClock:
    """Ticks of the matching cycles of one episode; :meth:`expect` after each, :meth:`due` every tick."""

    def __init__(self, min_gap_ticks: int = 1) -> None:
        self.min_gap_ticks = max(int(min_gap_ticks), 1)
        self.reset()

    def reset(self) -> None:
        """A new episode: the virtual event 0 is the last cycle, at tick 0; nothing expected."""
        self.last_tick = 0
        self.expected_tick: int | None = None

    def since(self, tick: int) -> int:
        """The ticks from the last cycle to ``tick``, without making ``tick`` the last (a predictive cycle)."""
        return max(int(tick) - self.last_tick, 0)

    def elapsed(self, tick: int) -> int:
        """Delta of the duration factor: the ticks from the last cycle to one at ``tick`` (now the last)."""
        delta = max(int(tick) - self.last_tick, 0)
        self.last_tick = int(tick)
        return delta

    def expect(self, matches: Sequence[Match], ticks: Mapping[int, NDArray[np.int64] | None],
               views: Mapping[int, Sequence[NDArray[Any]]]) -> int | None:
        """Expect a cycle the median stored gap to a foreseen switch (None: no expectation).

        Episode E foresees a switch when, with e_j its matched event, b_{j+2} != b_{j+1} (Eq 19 would
        select b_{j+2} once the robot is at e_{j+1}); its gap is t_{j+1} - t_j. ``ticks`` maps an
        episode id to its events' ticks (-1 or None: unknown), ``views`` to the subsystem's
        (observations, rewards, behaviors) of it.
        Gaps shorter than ``min_gap_ticks`` count as that (no cycle every tick).
        """
        gaps = []
        for m in matches:
            t = ticks.get(m.episode_id)
            j = m.event
            if not m.matched or t is None or j + 2 >= t.shape[0]:
                continue
            b = views[m.episode_id][2]
            a, c = int(t[j]), int(t[j + 1])
            if a >= 0 and c >= 0 and b[j + 2] != b[j + 1]:
                gaps.append(max(c - a, self.min_gap_ticks))
        self.expected_tick = self.last_tick + int(np.median(gaps)) if gaps else None
        return self.expected_tick

    def due(self, tick: int) -> bool:
        """Is an event expected at ``tick`` (or before) and not yet come?"""
        return self.expected_tick is not None and tick >= self.expected_tick
