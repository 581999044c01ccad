"""The junction-box selection: hand-placed boxes on the office map, and the seeds it draws."""

from episodic_air.evaluation.conditions import make_trial
from episodic_air.experiments.junction_box import in_side_mouth, junction_box_seeds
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
