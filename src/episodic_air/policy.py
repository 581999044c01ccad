"""AIR's decision, tick by tick: the one home of "what runs next", for the live agent, the replay of a
robot log and a Gymnasium wrapper alike.

:class:`AIRPolicy` wraps an :class:`~episodic_air.episodic.subsystem.EpisodicSubsystem`. Its input is
one tick's cleaned observation (the robot's readings) and the reactive layer's report
(:class:`~episodic_air.behavior.status.Status`) on the behavior that ran up to it; its output the
behavior to run until the next tick. One tick (:meth:`AIRPolicy.step`):

1. **a manoeuvre's end** (:class:`~episodic_air.behavior.status.EndWatch`): the first done or failed
   report of a manoeuvre forces an event at this reading, as the operator's switch at the same
   trigger forced one in the demonstrations;
2. **the done weighting**: a manoeuvre that reports done is evidence of where the robot is; it is
   handed to the cycle, which weighs the belief toward the ends of its runs (``matching.done_weight``,
   :func:`~episodic_air.episodic.conditioning.condition_on_end`);
3. **the episodic subsystem's cycle** (Figure 1, Eq 6-23), told the behavior that ran (b_tau of Eq 13);
4. **the choice of the next behavior** after a matching cycle (:func:`choose_next`): Eq 20's argmax,
   except that a running manoeuvre goes on and one just done gives way.

The subsystem's state changes only through its own methods (:meth:`~EpisodicSubsystem.begin_leg`,
:meth:`~EpisodicSubsystem.step`, :meth:`~EpisodicSubsystem.arrive`, :meth:`~EpisodicSubsystem.give_up`).
"""

from __future__ import annotations

from collections.abc import Mapping

from numpy.typing import ArrayLike

from episodic_air.behavior.manoeuvres import Manoeuvre
from episodic_air.behavior.status import EndWatch, Status
from episodic_air.behavior.subsystem import Behavior
from episodic_air.episodic.selection import Selection
from episodic_air.episodic.subsystem import Decision, EpisodicSubsystem

__all__ = ["AIRPolicy", "NextChoice", "choose_next"]


def choose_next(selection: Selection, current: int, is_manoeuvre: bool, status: Status, ended: bool,
                surprised: bool = False, done_last: int | None = None) -> int:
    """The behavior to run after a matching cycle: Eq 19-20's choice (``selection``), but a running
    manoeuvre goes on (unless the cycle found no backing at all, or ``surprised``: the beliefs were
    spread this cycle, so the manoeuvre was chosen where the robot is not), and one that has just
    ended gives way to the best-scored other behavior (if any is backed). ``current`` ran up to this
    reading. ``done_last``, the manoeuvre that reported done at the last matching cycle, gives way
    the same way at this one (a departure: a belief left on its run's last-but-one event still sees
    that manoeuvre ahead, and would run it twice)."""
    if is_manoeuvre and status is Status.RUNNING and not selection.fallback and not surprised:
        return current  # the manoeuvre ends on its own trigger, not at an ordinary event
    again = selection.behavior == current if ended else selection.behavior == done_last
    if again:
        others = {b: v for b, v in selection.scores.items() if b != selection.behavior}
        if others:
            return max(others, key=lambda b: (others[b], len(selection.support.get(b, ())), -b))
    return selection.behavior


class NextChoice:
    """:func:`choose_next` with what it remembers between matching cycles (the manoeuvre that reported
    done at the last one): one object per leg."""

    def __init__(self) -> None:
        self.done_last: int | None = None

    def __call__(self, selection: Selection, current: int, is_manoeuvre: bool, status: Status, ended: bool,
                 surprised: bool) -> int:
        chosen = choose_next(selection, current, is_manoeuvre, status, ended, surprised, self.done_last)
        self.done_last = current if ended and status is Status.DONE else None
        return chosen


class AIRPolicy:
    """AIR's decision over one episodic subsystem (see the module doc).

    ``behaviors`` maps a behavior id to the behavior that runs it (which of them are manoeuvres);
    ``fallback`` is the behavior a leg starts with, before its first choice.
    """

    def __init__(self, episodic: EpisodicSubsystem, behaviors: Mapping[int, Behavior], fallback: int) -> None:
        self.episodic = episodic
        self.behaviors = behaviors
        self.fallback = fallback
        self._ends = EndWatch()
        self._next = NextChoice()

    @property
    def behavior(self) -> int:
        """The behavior chosen at the last tick: the one that runs until the next."""
        return self.episodic.behavior

    def begin(self, goal: str) -> None:
        """A leg toward ``goal`` (Eq 21): the fallback runs until the first choice, and nothing of the
        last leg's reports or choices carries over."""
        self.episodic.begin_leg(goal, self.fallback)
        self._ends = EndWatch()
        self._next = NextChoice()

    def step(self, observation: ArrayLike, status: Status = Status.RUNNING) -> Decision:
        """One tick: ``status`` is the reactive layer's report on the behavior that ran up to
        ``observation``; the decision's ``behavior`` runs from here (steps 1-4 of the module doc)."""
        current = self.episodic.behavior
        ended = self._ends.ended(status)
        done = ended and status is Status.DONE  # only a manoeuvre reports an end
        is_manoeuvre = isinstance(self.behaviors.get(current), Manoeuvre)

        def choose(selection: Selection, surprised: bool) -> int:
            return self._next(selection, current, is_manoeuvre, status, ended, surprised)

        d = self.episodic.step(observation, current, force_event=ended, done_behavior=current if done else None,
                               choose=choose)
        if d.behavior != current:
            self._ends.switched()  # a new behavior: its report starts afresh
        return d

    def arrive(self, observation: ArrayLike) -> Decision:
        """The goal is reached at ``observation``: the leg's episode closes on it, its last, rewarded event."""
        return self.episodic.arrive(observation, self.episodic.behavior)

    def give_up(self) -> int | None:
        """The leg ends short of its goal: its episode closes unreached; the id of the stored episode."""
        return self.episodic.give_up()
