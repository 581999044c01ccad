"""The junction-box selection: hand-placed boxes on the office map, and the seeds it draws."""

import pytest

from episodic_air.evaluation.conditions import make_trial
from episodic_air.experiments.junction_box import box_near, in_side_mouth, junction_box_seeds, main
from episodic_air.world.maps import Obstacle, load_map


def _box(x: float, y: float) -> Obstacle:
    return Obstacle(center=(x, y), size=(0.4, 0.4), yaw=0.0)


def test_a_box_is_in_the_mouth_only_on_the_branch_side_within_its_span() -> None:
    office = load_map("office")  # the branch runs north from the main hallway's north wall, x 16-18
    assert in_side_mouth(office, _box(17.0, 0.6))
    assert in_side_mouth(office, _box(16.1, 0.6))
    assert not in_side_mouth(office, _box(17.0, -0.6))  # the south side: a wall faces it
    assert not in_side_mouth(office, _box(15.5, 0.6))  # beside the branch, under Room 4's wall
    assert not in_side_mouth(office, _box(10.0, 0.6))


def test_the_seeds_drawn_are_exactly_those_whose_box_is_in_the_mouth() -> None:
    office = load_map("office")
    seeds = junction_box_seeds(office, 8, 2, 100, 5)
    assert len(seeds) == 5 and seeds == sorted(seeds) and seeds[0] >= 100
    naive = [s for s in range(100, seeds[-1] + 1)
             if any(in_side_mouth(office, b) for b in make_trial(office, 8, 2, s, "perturbed").obstacles)]
    assert naive == seeds
    # another start gives other seeds
    assert junction_box_seeds(office, 8, 2, seeds[-1] + 1, 5)[0] > seeds[-1]


def test_boxes_near_a_point_are_drawn_by_distance() -> None:
    office = load_map("office")
    near = box_near(11.8, -0.6, 0.5)
    assert near(office, _box(11.8, -0.6)) and near(office, _box(12.2, -0.3))  # 0.5 m away: on the rim
    assert not near(office, _box(12.3, -0.6 + 0.1)) and not near(office, _box(11.8, 0.6))
    seeds = junction_box_seeds(office, 8, 2, 100, 4, keep=near)
    naive = [s for s in range(100, seeds[-1] + 1)
             if any(near(office, b) for b in make_trial(office, 8, 2, s, "perturbed").obstacles)]
    assert naive == seeds and len(seeds) == 4
    assert set(seeds).isdisjoint(junction_box_seeds(office, 8, 2, 100, 4))  # not the mouth's boxes


@pytest.mark.parametrize(("args", "needle"), [
    (["--near", "11.8"], "--near: expected X,Y or X,Y,R"),
    (["--near", "1,2,-1"], "--near: expected X,Y or X,Y,R"),
    (["--conditions", "perturbed,errands"], "--conditions: expected perturbed, nominal or kidnapped, got errands"),
    (["--workers", "0"], "--workers: expected an integer >= 1, got '0'"),
])
def test_bad_arguments_are_named(args: list[str], needle: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["--trials", "1", *args])
    assert exc.value.code == 2 and needle in capsys.readouterr().err
