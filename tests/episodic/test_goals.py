import math

import numpy as np
import pytest

from episodic_air.config import RewardConfig
from episodic_air.episodic.goals import Goal, GoalRegistry, RewardFunction, choose_goal


def test_registry_rejects_duplicates_and_wrong_length() -> None:
    reg = GoalRegistry(3, [Goal("a", np.zeros(3))])
    with pytest.raises(ValueError, match="already registered"):
        reg.register(Goal("a", np.ones(3)))
    with pytest.raises(ValueError, match="length m=3"):
        reg.register(Goal("b", np.ones(4)))
    with pytest.raises(KeyError, match="unknown goal 'zz'"):
        reg["zz"]


def test_motivation_argmax() -> None:
    reg = GoalRegistry(2, [Goal("room2", np.zeros(2)), Goal("charge", np.ones(2))])
    assert choose_goal(reg, np.zeros(2), {"room2": 0.2, "charge": 0.7}).name == "charge"
    assert choose_goal(reg, np.zeros(2), {}).name == "room2"  # ties: the first registered
    custom = choose_goal(reg, np.ones(2), {}, lambda g, o, mu: -float(np.sum((g.vector - o) ** 2)))
    assert custom.name == "charge"


def test_reward_eq22_by_hand() -> None:
    sigma = np.ones(2)
    omega = [np.array([0.0, 0.0]), np.array([2.0, 2.0])]
    fn = RewardFunction(RewardConfig(kappa_g=2.0, kappa_o=0.5, kappa_omega=(1.0, -3.0)), sigma, omega)
    goal = Goal("g", np.array([1.0, 1.0]))
    o = np.array([1.0, 0.0])
    predicted = [np.array([1.0, 0.0]), np.array([3.0, 0.0])]
    # f_L similarities: exp(mean(-0.5 d^2)).
    expect = (
        2.0 * math.exp(-0.25)  # goal: d = (0, 1)
        + 0.5 * 1.0  # the best prediction is exact
        + 1.0 * math.exp(-0.25)  # omega_1: d = (1, 0)
        - 3.0 * math.exp(-0.5 * (1 + 4) / 2)  # omega_2: d = (1, 2)
    )
    assert fn(goal, o, predicted) == pytest.approx(expect)
    assert fn(goal, o, ()) == pytest.approx(expect - 0.5)  # no Gamma+(b'): no prediction term


def test_reward_weights_must_match_states() -> None:
    with pytest.raises(ValueError, match="kappa_omega"):
        RewardFunction(RewardConfig(kappa_omega=(1.0,)), np.ones(2), [])
