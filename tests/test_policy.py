"""``AIRPolicy``: AIR's decision tick by tick, against the same rules written out by hand on a synthetic world."""

from __future__ import annotations

import numpy as np
import pytest

from episodic_air.behavior.manoeuvres import Manoeuvre
from episodic_air.behavior.status import Status
from episodic_air.behavior.subsystem import Behavior, default_library
from episodic_air.episodic.conditioning import condition_on_end
from episodic_air.episodic.subsystem import EpisodicSubsystem
from episodic_air.memory import EpisodicMemory
from episodic_air.policy import AIRPolicy, choose_next
from tests.episodic.test_subsystem import M, demonstrate, make, world_stream

FALLBACK = 0
TURN = 1  # a manoeuvre in this world: it reports done or failed now and then


def behaviors() -> dict[int, Behavior]:
    lib = default_library()
    return {0: lib["follow_hallway"], 1: lib["turn_left"], 2: lib["wander"]}


def statuses(rng: np.random.Generator, n: int) -> list[Status]:
    return [Status.DONE if u < 0.15 else Status.FAILED if u < 0.2 else Status.RUNNING for u in rng.uniform(size=n)]


def subsystem(done_weight: float) -> tuple[EpisodicSubsystem, EpisodicMemory]:
    mem = EpisodicMemory(M)
    sub = make(mem)
    sub.config = sub.config.with_(matching__done_weight=done_weight)
    demonstrate(sub, np.random.default_rng(5))
    return sub, mem


def by_hand(sub: EpisodicSubsystem, stream: list[np.ndarray], reports: list[Status]) -> list[int]:
    """The rules of the policy written out: the end watch, the forced event, the done weighting and
    choose_next, over the subsystem's own step (select and override, as a caller without a policy would)."""
    by_id = behaviors()
    sub.mu = {"end": 1.0}
    sub.behavior = FALLBACK
    last, done_last, out = Status.RUNNING, None, []
    for o, status in zip(stream, reports, strict=True):
        current = sub.behavior
        reported = status if current == TURN else Status.RUNNING  # only a manoeuvre reports an end
        ended = reported is not Status.RUNNING and last is Status.RUNNING
        last = reported
        done = ended and reported is Status.DONE
        d = sub.step(o, current, force_event=ended)
        if d.selection is not None:
            selection = d.selection
            if done and sub.config.matching.done_weight < 1.0:  # re-select on the weighed beliefs
                matches = condition_on_end(sub.matcher, current, sub.config.matching.done_weight)
                selection = sub._select(matches)
            sub.behavior = choose_next(selection, current, isinstance(by_id.get(current), Manoeuvre), reported,
                                       ended, d.relocalised, done_last)
            done_last = current if done else None
        if sub.behavior != current:
            last = Status.RUNNING
        out.append(sub.behavior)
    return out


def by_policy(sub: EpisodicSubsystem, stream: list[np.ndarray], reports: list[Status]) -> list[int]:
    policy = AIRPolicy(sub, behaviors(), FALLBACK)
    policy.begin("end")
    out = []
    for o, status in zip(stream, reports, strict=True):
        reported = status if policy.behavior == TURN else Status.RUNNING
        out.append(policy.step(o, reported).behavior)
    return out


@pytest.mark.parametrize("done_weight", [1.0, 0.3])
def test_the_policy_is_the_rules_written_out(done_weight: float) -> None:
    stream = world_stream(np.random.default_rng(8))
    reports = statuses(np.random.default_rng(9), len(stream))
    want_sub, want_mem = subsystem(done_weight)
    got_sub, got_mem = subsystem(done_weight)
    want = by_hand(want_sub, stream, reports)
    got = by_policy(got_sub, stream, reports)
    assert got == want
    assert len(set(got)) >= 2 and TURN in got  # the manoeuvre ran, and not alone
    # the drive's episode: the same events stored either way
    want_sub.close_episode(reached=False)
    assert got_sub.give_up() is not None
    assert want_mem.episode(1) == got_mem.episode(1)


def test_other_reports_give_other_choices() -> None:
    stream = world_stream(np.random.default_rng(8))
    runs = [by_policy(subsystem(0.3)[0], stream, statuses(np.random.default_rng(seed), len(stream)))
            for seed in (9, 9, 10)]
    assert runs[0] == runs[1]  # one seed reproduces
    assert runs[0] != runs[2]


def test_begin_arrive_and_give_up_go_through_the_subsystem() -> None:
    sub, mem = subsystem(1.0)
    sub.goals.register(type(sub.goals["end"])("other", np.zeros(M)))
    policy = AIRPolicy(sub, behaviors(), 2)
    policy.begin("other")
    assert sub.mu == {"other": 1.0} and policy.behavior == 2
    stream = world_stream(np.random.default_rng(1))
    for o in stream[:20]:
        policy.step(o)
    d = policy.arrive(stream[20])
    assert d.closed_episode is not None and mem.reached[-1] and mem.goal_names[-1] == "other"
    assert mem.rewards[-1] == pytest.approx(sub.config.goals.goal_reward)  # the arrival is the rewarded event
    policy.begin("end")
    for o in stream[:20]:
        policy.step(o)
    n = len(mem)
    assert policy.give_up() is not None and len(mem) == n + 1 and not mem.reached[-1]
    with pytest.raises(ValueError, match="goal 'nowhere'"):
        policy.begin("nowhere")
