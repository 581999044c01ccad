"""The shipped example logs: demonstrations on the tiny map, made by our own simulator, as CSV.

``python -m episodic_air.logs.fixtures [OUT]`` (default ``src/episodic_air/data/logs``) regenerates
``tiny_demo_seed{1,2,3}.csv`` (route ``tiny_room1_to_room2``, the demonstrator, sonar noise
0.05 m and 2 % dropouts, seeds 1-3) and ``tiny.toml``, the spec that says what the columns are
(the Pioneer's full scales, the default config's sampling sensors, the goal's name). Readings keep
3 decimals (1 mm), which keeps each file under 60 KB. They are the example and test fixture of
``episodic-air import --csv`` and ``episodic-air replay``.
"""

from __future__ import annotations

import sys
from importlib import resources
from pathlib import Path

import numpy as np

from episodic_air.world.pioneer import N_BUMPERS, N_SONARS

__all__ = ["SEEDS", "SPEC", "fixture_path", "write_fixtures"]

SEEDS = (1, 2, 3)
ROUTE = "tiny_room1_to_room2"
SPEC = "tiny.toml"
COLUMNS = [f"sonar{i:02d}" for i in range(N_SONARS)] + [f"bumper{i:02d}" for i in range(N_BUMPERS)]


def fixture_path(name: str) -> Path:
    """The path of a shipped log (e.g. ``tiny_demo_seed1.csv``) or of ``tiny.toml``."""
    return Path(str(resources.files("episodic_air").joinpath(f"data/logs/{name}")))


def write_fixtures(out: Path) -> list[Path]:
    """Record the demonstrations and write them with their spec into ``out``."""
    from episodic_air.agent import AIRAgent
    from episodic_air.config import default_config
    from episodic_air.logs.csv_log import write_csv
    from episodic_air.memory import EpisodicMemory
    from episodic_air.routes import load_route
    from episodic_air.world.maps import load_map
    from episodic_air.world.noisy import noisy_simulation, seeded_start

    route = load_route(ROUTE)
    office = load_map(route.map)
    cfg = default_config()
    agent = AIRAgent(EpisodicMemory(32), office, route.goal_room, cfg)
    names = {i: b.name for i, b in agent.by_id.items()}
    out.mkdir(parents=True, exist_ok=True)
    files = []
    for seed in SEEDS:
        rec = agent.demonstrate(noisy_simulation(office, seed), route, seeded_start(office, route.start_room, seed))
        end = len(rec.readings) - 1 if rec.success else None
        files.append(write_csv(out / f"tiny_demo_seed{seed}.csv", np.array(rec.readings),
                               [names[b] for b in rec.log.executed], reached_at=end, columns=COLUMNS, digits=3))
    sensors = ", ".join(str(i) for i in cfg.sampling.sensors)
    spec = out / SPEC
    spec.write_text(
        "# What the columns of tiny_demo_seed*.csv are (python -m episodic_air.logs.fixtures regenerates both).\n"
        f"sensor_max = [{', '.join(['5.0'] * N_SONARS + ['1.0'] * N_BUMPERS)}]\n"
        f"sampling_sensors = [{sensors}]   # the default config's side sonars\n"
        f"bumper_readings = [{', '.join(str(N_SONARS + i) for i in range(N_BUMPERS))}]   # 0/1, not ranges\n"
        f'goal = "{agent.goal.name}"\n'
        'convention = "demonstration"\n')
    return [*files, spec]


if __name__ == "__main__":  # pragma: no cover
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("src/episodic_air/data/logs")
    print("wrote " + ", ".join(str(p) for p in write_fixtures(target)))
