"""Plug-ins that were measured and not adopted: off in the ``paper`` and ``default`` configurations.

Each is chosen by a field of the config's ``experimental`` section
(:class:`~episodic_air.config.ExperimentalConfig`) and enters the core through one extension point,
never through a branch in the per-cycle path. Their measured verdicts are in ``docs/experimental.md``.

* ``robust_peak`` (:class:`RobustPeak`): the event test of Eq 8 against the error's own noise
  (the ``salient`` preset, :func:`~episodic_air.config.salient_events_config`);
* ``expect_events`` (:func:`~episodic_air.experimental.expectation.next_event_tick`): an event due
  where the matched episodes had their next one, for events at places (``open_event``: a run's first
  reading is an event).
"""

from __future__ import annotations

from episodic_air.config import ExperimentalConfig, salient_events_config
from episodic_air.episodic.sampling import EventTest
from episodic_air.episodic.subsystem import Expectation
from episodic_air.experimental.expectation import next_event_tick
from episodic_air.experimental.robust_peak import RobustPeak, RobustScore

__all__ = ["RobustPeak", "RobustScore", "event_test", "expectation", "salient_events_config"]


def event_test(config: ExperimentalConfig) -> EventTest | None:
    """The event test ``config.event_test`` names; None for ``eq8`` (the sampler's own Eq 8 test)."""
    if config.event_test == "robust_peak":
        return RobustPeak(config)
    return None


def expectation(config: ExperimentalConfig) -> Expectation | None:
    """The expected-event rule if ``config.expect_events``, else None."""
    return next_event_tick if config.expect_events else None
