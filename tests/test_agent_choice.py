"""``choose_next``: when a running manoeuvre goes on and when the episodic layer's choice replaces it."""

from __future__ import annotations

from episodic_air.agent import choose_next
from episodic_air.behavior.status import Status
from episodic_air.episodic.selection import Selection

MANOEUVRE, OTHER = 3, 5
CHOICE = Selection(OTHER, scores={OTHER: 0.9, MANOEUVRE: 0.4}, support={OTHER: [1, 2], MANOEUVRE: [3]})


def test_a_running_manoeuvre_goes_on_at_an_ordinary_event() -> None:
    assert choose_next(CHOICE, MANOEUVRE, True, Status.RUNNING, False) == MANOEUVRE
    assert choose_next(CHOICE, MANOEUVRE, False, Status.RUNNING, False) == OTHER  # a plain behavior does not


def test_a_spread_belief_or_no_backing_cuts_a_running_manoeuvre_short() -> None:
    assert choose_next(CHOICE, MANOEUVRE, True, Status.RUNNING, False, surprised=True) == OTHER
    fallback = Selection(0, fallback=True)
    assert choose_next(fallback, MANOEUVRE, True, Status.RUNNING, False) == 0


def test_a_manoeuvre_just_done_gives_way_to_the_best_other() -> None:
    again = Selection(MANOEUVRE, scores={MANOEUVRE: 0.9, OTHER: 0.2, 7: 0.5}, support={MANOEUVRE: [1]})
    assert choose_next(again, MANOEUVRE, True, Status.DONE, True) == 7


def test_the_manoeuvre_done_at_the_last_cycle_gives_way_at_this_one_too() -> None:
    again = Selection(MANOEUVRE, scores={MANOEUVRE: 0.9, OTHER: 0.2, 7: 0.5}, support={MANOEUVRE: [1]})
    follow = 9  # the plain behavior chosen when the manoeuvre ended, running now
    assert choose_next(again, follow, False, Status.RUNNING, False, done_last=MANOEUVRE) == 7
    assert choose_next(again, follow, False, Status.RUNNING, False) == MANOEUVRE  # an earlier one: no bar
    only = Selection(MANOEUVRE, scores={MANOEUVRE: 0.9}, support={MANOEUVRE: [1]})
    assert choose_next(only, follow, False, Status.RUNNING, False, done_last=MANOEUVRE) == MANOEUVRE  # nothing else
