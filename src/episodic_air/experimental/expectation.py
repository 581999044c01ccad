"""Expected events: where the matched episodes had their next event, an event is due in this run too.

With events at places (an Eq 8 peak that stands out of the noise, and the operator's switches), a
demonstration's events include its switches, forced where the operator changed behavior; a run of AIR
has no operator, and where no reading changes at the demonstration's switch (a junction turn begun
before the branch opens), no event comes there and no behavior is chosen until the place is past.
The matched episodes say when their next event came: after a matching cycle at tick t whose matched
events are j_E (Eq 17), the run expects its next event at

    t + median_E (tau_E[j_E + 1] - tau_E[j_E])

tau_E the stored ticks of episode E's events (counted from its start), over the matched episodes
with a next event and stored ticks. The sampler samples an event there unless one came first
(:meth:`~episodic_air.episodic.sampling.EventSampler.expect`). Chosen by ``experimental.expect_events``
(with ``experimental.open_event``, so that a run is matched from its first reading); its measured
verdict is in ``docs/experimental.md``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from episodic_air.episodic.matching import Match

__all__ = ["expected_gap", "next_event_tick"]


def expected_gap(matches: Sequence[Match], ticks: Mapping[int, NDArray[np.int64] | None]) -> int | None:
    """The median over the matched episodes of the ticks from the matched event to the next (>= 1), or
    None where no matched episode has a next event with stored ticks. ``ticks`` maps an episode id to
    its events' ticks (None: not stored)."""
    gaps = []
    for m in matches:
        tau = ticks.get(m.episode_id)
        if not m.matched or tau is None or m.event + 1 >= len(tau):
            continue
        gaps.append(int(tau[m.event + 1]) - int(tau[m.event]))
    if not gaps:
        return None
    return max(1, int(round(float(np.median(gaps)))))


def next_event_tick(matches: Sequence[Match], ticks: Mapping[int, NDArray[np.int64] | None],
                    tick: int) -> int | None:
    """The tick the next event is due after a matching cycle at ``tick``: ``tick`` plus
    :func:`expected_gap`, or None where no gap is known."""
    gap = expected_gap(matches, ticks)
    return None if gap is None else tick + gap
