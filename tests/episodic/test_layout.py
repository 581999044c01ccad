"""The flat layout of the recalled episodes: positions, masks, carried beliefs and cached norms by hand."""

import numpy as np

from episodic_air.episodic.layout import FilterLayout
from episodic_air.episodic.matching import Chain
from episodic_air.memory import Episode, EpisodicMemory


def test_blocks_masks_and_carried_beliefs(rng: np.random.Generator) -> None:
    sizes = (4, 1, 6)
    chains = [Chain(10 + i, rng.uniform(0, 5, (n, 3)), rng.integers(0, 3, n).astype(np.int32))
              for i, n in enumerate(sizes)]
    carried = {10: np.full(5, 0.2), 12: np.ones(3)}  # 12's length does not fit: it starts afresh
    weights = np.array([1.0, 4.0, 0.25])
    lay = FilterLayout.build(chains, 8, 3, masks=True, weights=weights, carried=carried)
    assert lay.ids == [10, 11, 12]
    np.testing.assert_array_equal(lay.starts, [0, 13, 23])  # each block: 8 pads, the virtual event, n events
    np.testing.assert_array_equal(lay.virtual, lay.starts + 8)
    assert lay.belief.shape == (8 * 3 + 3 + sum(sizes),)
    for i, c in enumerate(chains):
        ev = lay.events(i)
        np.testing.assert_array_equal(lay.behaviors[ev], c.behaviors)
        np.testing.assert_allclose(lay.sq_norms[ev], (c.observations**2) @ weights, rtol=1e-14)
        assert lay.span(i) == slice(int(lay.virtual[i]), ev.stop)
        np.testing.assert_array_equal(lay.episode_of[lay.starts[i] : ev.stop], i)
    np.testing.assert_allclose(lay.belief[lay.span(0)], 0.2)
    for i in (1, 2):  # all mass on the virtual event 0
        assert lay.belief[lay.virtual[i]] == 1.0 and lay.belief[lay.events(i)].sum() == 0.0
    want_events = np.zeros(lay.belief.shape[0], bool)
    for i in range(3):
        want_events[lay.events(i)] = True
    np.testing.assert_array_equal(lay.is_event, want_events)
    assert np.all(lay.behaviors[~want_events] == -1)  # pads and virtual events store no behavior
    pads = ~want_events
    pads[lay.virtual] = False
    np.testing.assert_array_equal(lay.belief[pads], 0.0)


def test_episodes_of_one_memory_are_one_group_without_a_copy(rng: np.random.Generator) -> None:
    mem = EpisodicMemory(3)
    for n in (5, 7):
        obs = rng.uniform(0, 5, (n, 3))
        mem.append_episode(Episode(observations=obs, behaviors=np.zeros(n, np.int32), rewards=np.zeros(n),
                                   goal=obs[-1]))
    chains = []
    for p in (1, 0):
        sl = mem.episode_slice(p)
        chains.append(Chain(int(mem.episode_ids[p]), mem.observations[sl], mem.behaviors[sl]))
    own = Chain(9, rng.uniform(0, 5, (4, 3)).T.copy().T, np.zeros(4, np.int32))  # not C-contiguous: its own group
    lay = FilterLayout.build([*chains, own], 5, 3)
    assert len(lay.groups) == 2 and np.shares_memory(lay.groups[0][0], mem.observations)
    np.testing.assert_array_equal(lay.groups[0][1], [0, 1])
    np.testing.assert_array_equal(lay.rows[:2], [5, 0])  # the second episode's rows come after the first's
    np.testing.assert_array_equal(lay.groups[1][0], own.observations)
    assert lay.sq_norms.shape == (0,) and lay.is_event.shape == (0,)  # neither asked for
