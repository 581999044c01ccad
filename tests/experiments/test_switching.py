from episodic_air.experiments.switching import switching_trials


def test_schemata_alone_reach_room2_from_perturbed_starts() -> None:
    res = switching_trials(seeds=range(500, 505))
    assert res["successes"] == 5
    assert res["path_ratio_mean"] is not None and res["path_ratio_mean"] < 1.2
    assert all(r["collisions"] <= 1 for r in res["runs"])  # type: ignore[union-attr]
