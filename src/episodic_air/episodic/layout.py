"""The flat layout of the recalled episodes: what the filter of Eq 11-17 reads and writes, by name.

All recalled episodes live in one flat array, each block being ``pads`` zeros, the episode's
virtual event 0 (the initial belief, before e_1) and its n events, so that one set of shifted adds
(the band of Eq 13) serves every episode at once and no shift crosses from one episode into the
next. :class:`FilterLayout` holds the blocks' positions, the belief over every flat position, the
behaviors stored at the events, and what the two backends need besides: the per-position masks of
the numpy reference, and the numba kernels' cached term of the sensor model (Eq 12) and the rows of
each episode in the buffer its readings are a slice of (no copy of a memory's readings is made).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from episodic_air.episodic.kernels import EpisodeArrays, sq_norms_into

if TYPE_CHECKING:
    from episodic_air.episodic.chain import Chain

__all__ = ["FilterLayout", "reading_groups"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@dataclass
class FilterLayout:
    """Every recalled episode in one flat array (module docstring); built by :meth:`build`."""

    ids: list[int]
    """The episode id of each block, in tracking order."""
    sizes: IntArray
    """n, the events of each episode."""
    starts: IntArray
    """The flat position of each block's first pad."""
    virtual: IntArray
    """The flat position of each episode's virtual event 0; its events follow it."""
    belief: FloatArray
    """The belief at every flat position (0 on the pads)."""
    behaviors: NDArray[np.int32]
    """The behavior stored in each event at its flat position (-1 on the pads and virtual events)."""
    is_event: NDArray[np.bool_]
    """The numpy reference's mask of the events (no transition ends on a pad or a virtual event)."""
    episode_of: IntArray
    """The numpy reference's block of each flat position."""
    groups: list[tuple[FloatArray, IntArray]]
    """(readings buffer, the episodes whose readings are rows of it)."""
    rows: IntArray
    """Each episode's first row in its readings buffer."""
    sq_norms: FloatArray
    """The kernels' cached term of the sensor model, sum_s w_s x_qs^2, at each event's flat position."""

    @classmethod
    def build(cls, chains: Sequence[Chain], pads: int, m: int, *, masks: bool = False,
              weights: FloatArray | None = None, carried: Mapping[int, FloatArray] | None = None) -> FilterLayout:
        """The layout of ``chains`` with ``pads`` zero pads before each virtual event.

        ``masks``: build the numpy reference's masks; ``weights`` (1 / sigma^2): compute the kernels'
        ``sq_norms``. ``carried`` maps an episode id to a belief over (virtual event 0, e_1..e_n) kept
        from before (used if its length fits); every other episode starts with all mass on its
        virtual event 0.
        """
        sizes = np.array([c.observations.shape[0] for c in chains], dtype=np.int64)
        block = sizes + 1 + pads  # pads, the virtual event 0, n events
        starts = np.concatenate(([0], np.cumsum(block)[:-1])).astype(np.int64)
        virtual = starts + pads
        total = int(block.sum())
        belief = np.zeros(total)
        behaviors = np.full(total, -1, dtype=np.int32)
        is_event = np.zeros(total if masks else 0, dtype=bool)
        episode_of = np.zeros(total if masks else 0, dtype=np.int64)
        for i, c in enumerate(chains):
            v, n = int(virtual[i]), int(sizes[i])
            behaviors[v + 1 : v + 1 + n] = c.behaviors
            if masks:
                is_event[v + 1 : v + 1 + n] = True
                episode_of[starts[i] : v + 1 + n] = i
            prior = None if carried is None else carried.get(c.episode_id)
            if prior is not None and prior.shape[0] == n + 1:
                belief[v : v + 1 + n] = prior
            else:
                belief[v] = 1.0
        groups, rows = reading_groups(chains, m)
        sq_norms = np.zeros(total if weights is not None else 0)
        if weights is not None:
            for obs, episodes in groups:
                for i in episodes.tolist():
                    v, n = int(virtual[i]), int(sizes[i])
                    sq_norms_into(obs, int(rows[i]), n, weights, sq_norms[v + 1 : v + 1 + n])
        return cls([c.episode_id for c in chains], sizes, starts, virtual, belief, behaviors, is_event, episode_of,
                   groups, rows, sq_norms)

    def span(self, i: int) -> slice:
        """The flat positions of episode i's virtual event 0 and its events."""
        v = int(self.virtual[i])
        return slice(v, v + 1 + int(self.sizes[i]))

    def events(self, i: int) -> slice:
        """The flat positions of episode i's events e_1..e_n."""
        v = int(self.virtual[i])
        return slice(v + 1, v + 1 + int(self.sizes[i]))

    def kernel_arrays(self) -> EpisodeArrays:
        """What the numba kernels read and write of it."""
        return EpisodeArrays(self.rows, self.sizes, self.virtual, self.belief, self.behaviors, self.sq_norms)


def _buffer_rows(a: FloatArray, m: int) -> tuple[FloatArray, int] | None:
    """(the C-contiguous (N, m) array ``a`` is a row slice of, first row) or None."""
    root = a
    while isinstance(root.base, np.ndarray):
        root = root.base
    if root.ndim != 2 or root.shape[1] != m or root.dtype != np.float64 or not root.flags.c_contiguous:
        return None
    if a.shape[0] and a.strides != root.strides:
        return None
    delta = a.__array_interface__["data"][0] - root.__array_interface__["data"][0]
    row, rest = divmod(delta, root.strides[0])
    if rest or row < 0 or row + a.shape[0] > root.shape[0]:
        return None
    return root, int(row)


def reading_groups(chains: Sequence[Chain], m: int) -> tuple[list[tuple[FloatArray, IntArray]], IntArray]:
    """Group the episodes by the buffer their readings are rows of: no copy of a memory's readings.

    The episodes of an :class:`~episodic_air.memory.EpisodicMemory` are row slices of one array, so
    they form one group and one kernel call serves them all; readings that are not such a slice
    (another layout, another dtype) are made C-contiguous on their own.
    """
    groups: dict[int, tuple[FloatArray, list[int]]] = {}
    rows = np.zeros(len(chains), dtype=np.int64)
    for i, c in enumerate(chains):
        found = _buffer_rows(c.observations, m)
        if found is None:
            own = np.ascontiguousarray(c.observations, dtype=np.float64).reshape(-1, m)
            found = (own, 0)
        root, rows[i] = found
        groups.setdefault(id(root), (root, []))[1].append(i)
    return [(root, np.asarray(ix, dtype=np.int64)) for root, ix in groups.values()], rows
