"""The clock of the matching cycles: ticks since the last cycle, and when the next event is expected.

Two departures from the paper (issue 16) read it, both off in the ``paper`` configuration:

* the duration factor of the motion model (``matching.duration_sigma``,
  :mod:`episodic_air.episodic.motion`) needs Delta, the ticks between this cycle and the one before
  (for the first cycle of an episode, since the episode began: the virtual event 0 is at tick 0);
* anticipated events (``sampling.anticipate``). With events only at salient places (a door, the
  junction) a behavior chosen at one would run until the next, yet the demonstrations switch in
  between (an operator's switch is an event of the stored episode, not a salient place the live
  robot will sample). So after each cycle the clock takes, from every matched episode whose events
  carry ticks, the stored gap from the matched event to the next one, and expects the next event
  after their median; if no other test has sampled an event by then, the subsystem samples one
  ("anticipated"). The robot thus runs a cycle when its memory says the world should change -- the
  anticipation of the paper's title -- instead of by a fixed clock (the heartbeat). With no
  expectation (nothing matched, or episodes without ticks) the heartbeat, if configured, still keeps
  the clock.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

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

    def elapsed(self, tick: int) -> int:
        """Delta of the duration factor: ticks from the last cycle to a cycle at ``tick``; that cycle is now the last."""
        delta = max(int(tick) - self.last_tick, 0)
        self.last_tick = int(tick)
        return delta

    def expect(self, matches: Sequence[Match], ticks: Mapping[int, NDArray[np.int64] | None]) -> int | None:
        """Expect the next event the median stored gap after the matched events (None: no expectation).

        ``ticks`` maps an episode id to its events' ticks (-1 or None: unknown). Gaps shorter than
        ``min_gap_ticks`` count as that (two stored events at one tick do not make a cycle every tick).
        """
        gaps = []
        for m in matches:
            t = ticks.get(m.episode_id)
            if not m.matched or t is None or m.event + 1 >= t.shape[0]:
                continue
            a, b = int(t[m.event]), int(t[m.event + 1])
            if a >= 0 and b >= 0:
                gaps.append(max(b - a, self.min_gap_ticks))
        self.expected_tick = self.last_tick + int(np.median(gaps)) if gaps else None
        return self.expected_tick

    def due(self, tick: int) -> bool:
        """Is an event expected at ``tick`` (or before) and not yet come?"""
        return self.expected_tick is not None and tick >= self.expected_tick
