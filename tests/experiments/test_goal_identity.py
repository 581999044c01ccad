"""experiments.goal_identity: its rows, its summary, and the two recollection keys on a mixed memory."""

from __future__ import annotations

import numpy as np
import pytest

from episodic_air.experiments.goal_identity import (
    ALONE,
    config_named,
    interleaved,
    main,
    recalled_goals,
    run_trial,
    summarise,
    taught_agent,
)
from episodic_air.planner import plan_route
from episodic_air.seeding import Seeds
from episodic_air.teaching import record_demonstrations
from episodic_air.world.maps import load_map

SHORT_S = 5.0  # simulated seconds: far too short to reach a room 30 m away, enough to record episodes


@pytest.fixture(scope="module")
def office():
    return load_map("office")


@pytest.fixture(scope="module")
def mixed(office):
    """Three short demonstrations toward Room 2 and three toward Room 5, interleaved 2, 5, 2, 5, 2, 5."""
    seeds = Seeds(7)
    groups = [record_demonstrations(office, plan_route(office, 8, g), seeds, 3, route_key=i + 1, time_limit_s=SHORT_S)
              for i, g in enumerate((2, 5))]
    return interleaved(groups)


def test_interleaved_takes_one_of_each_in_turn():
    assert interleaved([["a0", "a1", "a2"], ["b0", "b1"]]) == ["a0", "b0", "a1", "b1", "a2"]
    assert interleaved([]) == []


def test_the_two_keys_recall_different_episodes_from_one_mixed_memory(office, mixed):
    """Rooms 2 and 5 look alike: by similarity Eq 10 recalls the K latest of either; by name only its own."""
    assert [d.goal for d in mixed] == ["room2", "room5"] * 3
    recalled = {}
    for key in ("name", "similarity"):
        agent = taught_agent(office, mixed, config_named(key))
        mem = agent.episodic.memory
        assert len(mem) == 6 and mem.goal_names == ["room2", "room5"] * 3
        np.testing.assert_allclose(mem.goals[0], mem.goals[1], atol=1e-12)  # the premise: identical goal states
        k = agent.episodic.config.recollection.k
        for goal in ("room2", "room5"):
            positions = agent.episodic.recollector(agent.goals[goal].vector, mem.goals, goal, mem.goal_names_since)
            # Naive references, newest first: every stored goal is within theta_rho (identical vectors).
            if key == "name":
                expected = [p for p in range(len(mem) - 1, -1, -1) if mem.goal_names[p] == goal][:k]
            else:
                expected = list(range(len(mem) - 1, -1, -1))[:k]
            assert positions.tolist() == expected
            recalled[key, goal] = set(positions.tolist())
            assert recalled_goals(agent, goal) == [mem.goal_names[p] for p in expected]
    assert recalled["name", "room2"] != recalled["similarity", "room2"]
    assert recalled["name", "room2"].isdisjoint(recalled["name", "room5"])
    assert recalled["similarity", "room2"] == recalled["similarity", "room5"]


def test_run_trial_rows(office):
    rows = run_trial(11, office, 8, (2, 5), ("name", "similarity"), demos=1, time_limit_s=SHORT_S)
    assert [(r["config"], r["goal_room"]) for r in rows] == [("name", 2), ("name", 5), ("similarity", 2),
                                                              ("similarity", 5)]
    for r in rows:
        assert r["seed"] == 11 and r["success"] is False  # 5 s cannot cover 30 m
        assert r["time_s"] == pytest.approx(SHORT_S, abs=0.11)
        assert r["rooms_entered"][:1] == [8]
        assert r["path_ratio"] == pytest.approx(r["path_length_m"] / r["shortest_path_m"], abs=2e-3)
        assert r["demonstrations_reached"] == {"room2": 0, "room5": 0}
    by = {(r["config"], r["goal_room"]): r["recalled_goals"] for r in rows}
    assert by["name", 2] == ["room2"] and by["name", 5] == ["room5"]
    assert by["similarity", 2] == by["similarity", 5] == ["room5", "room2"]
    # The control remembers the goal's own demonstrations only. Keyed by name, the other room's episodes
    # are never recalled, so the same seed drives exactly as the control; another seed drives otherwise.
    alone = run_trial(11, office, 8, (2, 5), (ALONE,), demos=1, time_limit_s=SHORT_S)
    assert [r["recalled_goals"] for r in alone] == [["room2"], ["room5"]]
    assert alone[0]["end_pose"] == rows[0]["end_pose"] and alone[0]["events"] == rows[0]["events"]
    other = run_trial(12, office, 8, (2,), ("name",), demos=1, time_limit_s=SHORT_S)
    assert other[0]["end_pose"] != rows[0]["end_pose"]


def test_summarise_counts_rates_and_path_ratios():
    def row(cfg, goal, ok, ratio, seed):
        return {"config": cfg, "goal_room": goal, "success": ok, "path_ratio": ratio, "seed": seed}

    rows = [row("name", 2, True, 1.2, 1), row("name", 2, False, 0.4, 2), row("name", 2, True, 1.4, 3),
            row("similarity", 2, False, 0.9, 1)]
    s = summarise(rows)
    assert s["name"]["room2"]["successes"] == 2 and s["name"]["room2"]["trials"] == 3
    assert s["name"]["room2"]["path_ratio_mean"] == pytest.approx(1.3)  # successes only
    assert s["name"]["room2"]["failed_seeds"] == [2]
    lo, hi = s["name"]["room2"]["ci95"]
    assert lo < 2 / 3 < hi
    assert s["similarity"]["room2"]["path_ratio_mean"] is None
    assert s["similarity"]["room2"]["ci95"][0] == 0.0


def test_bad_arguments_exit_2(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--trials", "0", "--out", str(tmp_path / "x.json")])
    assert exc.value.code == 2
    assert "--trials" in capsys.readouterr().err
    assert not (tmp_path / "x.json").exists()
    with pytest.raises(ValueError, match="config"):
        config_named("nonsense")
