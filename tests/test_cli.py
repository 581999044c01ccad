import argparse
import hashlib
import json
import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from episodic_air.cli import build_parser, main
from episodic_air.commands.common import PEER_NAMES, PRESET_NAMES, SHIPPED_MAPS
from episodic_air.commands.evaluate import CONTROLLER_NAMES, FAULT_NAMES
from episodic_air.commands.replay import SWITCH_K
from episodic_air.commands.run import REMEMBER_CHOICES
from episodic_air.config import PRESETS
from episodic_air.drives import REMEMBER, keeps
from episodic_air.evaluation.conditions import FAULT_CONDITIONS
from episodic_air.evaluation.controllers import CONTROLLERS
from episodic_air.logs import replay_score
from episodic_air.logs.fixtures import fixture_path
from episodic_air.memory import EpisodicMemory, inspect_memory
from episodic_air.peers import PEERS
from episodic_air.world.maps import MAPS, load_map

TINY = ["--route", "tiny_room1_to_room2"]


def sha(p: Path) -> str:
    return hashlib.sha256(p.read_bytes()).hexdigest()


def test_demo_office_writes_summary_and_grows_memory(tmp_path: Path) -> None:
    main(["demo", "--out", str(tmp_path), "--demos", "2", "--seed", "3", "--no-gif"])
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in ("success", "path_length_m", "shortest_path_m", "time_s", "events_per_demonstration",
                "episodes_in_memory"):
        assert key in summary
    assert summary["episodes_in_memory"] == 3  # two demonstrations + AIR's own run
    info = inspect_memory(tmp_path / "memory.sqlite")
    assert [e["events"] for e in info["episodes"][:2]] == summary["events_per_demonstration"]
    assert all(e["reached"] for e in info["episodes"][:2])  # the demonstrator reaches Room 2
    assert all(20 <= n <= 200 for n in summary["events_per_demonstration"])  # the paper's episode sizes
    assert summary["shortest_path_m"] > 20.0  # the route is at least 20 m through the hallway
    assert (tmp_path / "trajectory.png").stat().st_size > 1000


def test_air_reaches_goal_on_short_route_after_one_demonstration(tmp_path: Path) -> None:
    code = main(["demo", "--out", str(tmp_path), "--demos", "1", "--seed", "3", "--gif", *TINY])
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert code == 0 and summary["success"]
    assert summary["path_ratio"] < 1.5
    assert (tmp_path / "run.gif").stat().st_size > 1000  # --gif asks for it (the default writes none)
    # each episode names the command that records it again, and its place among the episodes of its kind
    origins = [(e["kind"], e["seed"], e["origin"]) for e in inspect_memory(tmp_path / "memory.sqlite")["episodes"]]
    line = "demo --seed 3 --demos 1 --route tiny_room1_to_room2"
    assert origins == [("demonstration", 3, f"{line}, demonstration 1"), ("own-run", 3, f"{line}, own-run 1")]


def test_train_inspect_run_grow_memory(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mem = tmp_path / "m.sqlite"
    assert main(["train", "--memory", str(mem), "--seed", "1", *TINY]) == 0
    assert main(["train", "--memory", str(mem), "--seed", "2", *TINY]) == 0
    capsys.readouterr()
    assert main(["inspect", str(mem), "--json"]) == 0
    listed = json.loads(capsys.readouterr().out)
    assert len(listed["episodes"]) == 2
    for e in listed["episodes"]:
        assert {"id", "goal", "events"} <= set(e) and e["events"] > 0 and e["goal_name"] == "room2"
        assert len(e["goal"]) == 32
        assert e["last_tick"] >= e["events"] - 1  # one event per tick at most, the first at tick >= 0
    main(["run", "--memory", str(mem), "--out", str(tmp_path / "r"), "--seed", "5", "--remember", "all", *TINY])
    episodes = inspect_memory(mem)["episodes"]
    assert len(episodes) == 3  # the run became an episode
    # each episode says where it came from and the seed that reproduces it
    assert [(e["kind"], e["seed"]) for e in episodes] == [("demonstration", 1), ("demonstration", 2), ("own-run", 5)]
    assert [e["origin"] for e in episodes] == ["train --seed 1 --route tiny_room1_to_room2",
                                               "train --seed 2 --route tiny_room1_to_room2",
                                               "run --seed 5 --route tiny_room1_to_room2"]
    capsys.readouterr()
    assert main(["inspect", str(mem)]) == 0
    lines = capsys.readouterr().out.splitlines()
    rows = [line.split() for line in lines[2:]]
    assert [(r[0], r[1], r[4], r[5]) for r in rows] == [("1", "demonstration", "yes", "1"),
                                                        ("2", "demonstration", "yes", "2"),
                                                        ("3", "own-run", "yes" if episodes[2]["reached"] else "no",
                                                         "5")]
    assert lines[1].split() == ["id", "kind", "goal", "events", "reached", "seed", "reward", "last", "tick",
                                "reproduced", "by"]
    assert [line.split("  ")[-1] for line in lines[2:]] == [e["origin"] for e in episodes]


RANDOM = bytes(np.random.default_rng(0).integers(0, 256, 4096, dtype=np.uint8))


@pytest.mark.parametrize("content", [b"", b"not a database at all" * 50, RANDOM])
def test_run_with_corrupt_memory_fails_cleanly(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], content: bytes
) -> None:
    mem = tmp_path / "bad.sqlite"
    mem.write_bytes(content)
    before = sha(mem)
    assert main(["run", "--memory", str(mem), "--out", str(tmp_path / "o"), *TINY]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("episodic-air: error:") and "bad.sqlite" in err and len(err.splitlines()) == 1
    assert sha(mem) == before


def test_user_errors_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "--memory", str(tmp_path / "missing.sqlite")]) == 2
    assert "no such memory file" in capsys.readouterr().err
    route = tmp_path / "r.toml"
    route.write_text('name = "x"\nstart_room = 1\ngoal_room = 2\nlegs = []\n')
    assert main(["train", "--memory", str(tmp_path / "m.sqlite"), "--route", str(route)]) == 2
    err = capsys.readouterr().err
    assert "r.toml" in err and "legs" in err and len(err.strip().splitlines()) == 1
    cfg = tmp_path / "c.toml"
    cfg.write_text("[matching]\nkappa_m = 7\n")
    assert main(["train", "--memory", str(tmp_path / "m.sqlite"), "--config", str(cfg), *TINY]) == 2
    assert "matching.kappa_m" in capsys.readouterr().err


def test_no_command_prints_help() -> None:
    assert main([]) == 0


def test_train_and_run_between_any_two_rooms_of_a_map(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mem = tmp_path / "m.sqlite"
    assert main(["train", "--memory", str(mem), "--map", "tiny", "--from", "2", "--to", "1", "--seed", "1"]) == 0
    info = inspect_memory(mem)
    assert [e["goal_name"] for e in info["episodes"]] == ["room1"] and info["episodes"][0]["reached"]
    # a map given as a TOML path works the same
    path = Path(__file__).parents[1] / "src" / "episodic_air" / "data" / "maps" / "tiny.toml"
    assert main(["train", "--memory", str(mem), "--map", str(path), "--from", "2", "--to", "1", "--seed", "2"]) == 0
    out = tmp_path / "r"
    main(["run", "--memory", str(mem), "--out", str(out), "--map", "tiny", "--to", "1", "--start", "7,0,180",
          "--remember", "all"])
    summary = json.loads((out / "summary.json").read_text())
    # the floor from (7, 0) to Room 1's centre (2, 3): at least the straight line, at most via the door (2, 1)
    assert np.hypot(5.0, 3.0) <= summary["shortest_path_m"] <= np.hypot(5.0, 1.0) + 2.0 + 1e-9
    assert len(inspect_memory(mem)["episodes"]) == 3


BAD_PLANS = [
    (["--map", "office", "--from", "11", "--to", "2"], "room 11 is not on map 'office' (rooms: 1, 2, 3"),
    (["--map", "office", "--from", "2", "--to", "2"], "same room (2)"),
    (["--map", "nosuch", "--from", "1", "--to", "2"], "'nosuch' is neither a shipped map (office, tiny, two_halls"),
    (["--route", "room8_to_room2", "--from", "8", "--to", "2"], "give either --route or --map/--from/--to"),
    (["--map", "office", "--from", "8"], "--to"),
    (["--map", "tiny", "--to", "2"], "--from"),
]


@pytest.mark.parametrize(("args", "message"), BAD_PLANS)
def test_bad_plans_fail_before_the_memory_file_is_created(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], message: str
) -> None:
    mem = tmp_path / "m.sqlite"
    assert main(["train", "--memory", str(mem), *args]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("episodic-air: error:") and message in err and len(err.splitlines()) == 1
    assert list(tmp_path.iterdir()) == []  # no memory file, no journal


def test_map_without_hallway_route_and_bad_map_file_create_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    split = tmp_path / "split.toml"
    split.write_text('name = "split"\n'
                     '[[hallways]]\nname = "a"\nx = [0.0, 10.0]\ny = [-1.0, 1.0]\n'
                     '[[hallways]]\nname = "b"\nx = [12.0, 22.0]\ny = [-1.0, 1.0]\n'
                     '[[rooms]]\nnumber = 1\nx = [0.0, 4.0]\ny = [1.0, 5.0]\n'
                     'door = { center = [2.0, 1.0], width = 1.0 }\n'
                     '[[rooms]]\nnumber = 2\nx = [14.0, 18.0]\ny = [1.0, 5.0]\n'
                     'door = { center = [16.0, 1.0], width = 1.0 }\n')
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "bad"\n[[hallways]]\nname = "a"\nx = [0.0]\ny = [-1.0, 1.0]\n')
    mem = tmp_path / "m.sqlite"
    for path, message in ((split, "no hallway route from room 1 to room 2"), (bad, "bad.toml")):
        assert main(["train", "--memory", str(mem), "--map", str(path), "--from", "1", "--to", "2"]) == 2
        err = capsys.readouterr().err.strip()
        assert message in err and len(err.splitlines()) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml", "split.toml"]


@pytest.mark.parametrize(("start", "message"), [
    ("1,2", "expected X,Y,YAW_DEG"), ("a,0,0", "expected X,Y,YAW_DEG"), ("nan,0,0", "expected X,Y,YAW_DEG"),
    ("30,0,0", "(30, 0) is not on the floor of map 'tiny'"), ("5,-5,0", "is not on the floor"),
    ("5,0.9,0", "of a wall"), ("8,3,0", "already in the goal room 2"),
])
def test_bad_start_pose_leaves_memory_and_out_untouched(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], start: str, message: str
) -> None:
    mem = tmp_path / "m.sqlite"
    assert main(["train", "--memory", str(mem), "--seed", "1", *TINY]) == 0  # a seed the demonstrator reaches
    before = sha(mem)
    out = tmp_path / "out"
    capsys.readouterr()
    assert main(["run", "--memory", str(mem), "--out", str(out), "--map", "tiny", "--from", "1", "--to", "2",
                 "--start", start]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("episodic-air: error: --start") and message in err and len(err.splitlines()) == 1
    assert sha(mem) == before and not out.exists()


# ---------------------------------------------------------------- issue 25: seeds, remember, help, map

SEED_LINE = re.compile(r"^seed (\d+) \(give --seed \1 ", re.M)


def test_train_draws_a_fresh_seed_prints_it_and_the_seed_reproduces_the_episode(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    mem = tmp_path / "m.sqlite"
    seeds = []
    codes = []
    for _ in range(2):
        # a fresh seed is any seed: the demonstrator misses the goal on a few in a thousand (exit 1, the
        # episode still recorded); what is checked here is the seed, not the drive
        codes.append(main(["train", "--memory", str(mem), *TINY]))
        match = SEED_LINE.search(capsys.readouterr().out)
        assert match is not None
        seeds.append(int(match.group(1)))
    assert set(codes) <= {0, 1}
    assert seeds[0] != seeds[1]  # two draws of 10^6 seeds: equal once in a million
    assert [e["seed"] for e in inspect_memory(mem)["episodes"]] == seeds
    assert main(["train", "--memory", str(mem), "--seed", str(seeds[0]), *TINY]) == codes[0]
    with EpisodicMemory.open(mem, readonly=True, snapshot=True) as memory:
        first, again, other = memory.episode(0), memory.episode(2), memory.episode(1)
    np.testing.assert_array_equal(again.observations, first.observations)  # --seed reproduces exactly
    assert again.observations.shape != other.observations.shape or not np.array_equal(again.observations,
                                                                                       other.observations)


@pytest.mark.parametrize(("remember", "success", "kept"), [
    ("all", True, True), ("all", False, True), ("reached", True, True), ("reached", False, False),
    ("none", True, False), ("none", False, False),
])
def test_what_run_remembers(remember: str, success: bool, kept: bool) -> None:
    assert keeps(remember, success) is kept  # type: ignore[arg-type]


def test_run_remember_none_leaves_the_memory_file_and_folder_as_they_were(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    mem = tmp_path / "m.sqlite"
    assert main(["train", "--memory", str(mem), "--seed", "1", *TINY]) == 0
    before = {p.name: sha(p) for p in tmp_path.iterdir()}
    code = main(["run", "--memory", str(mem), "--out", str(tmp_path / "o"), "--seed", "5", "--remember", "none",
                 *TINY])
    assert code in (0, 1)
    assert {p.name: sha(p) for p in tmp_path.iterdir() if p.name != "o"} == before  # no -wal, no -shm either
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["episode_id"] is None and summary["episodes_in_memory"] == 1 and summary["seed"] == 5
    assert summary["goal_demonstrations_in_memory"] == 1 and summary["goal_own_runs_in_memory"] == 0
    assert "events_per_demonstration" not in summary  # run records no demonstrations


SRC = str(Path(__file__).resolve().parents[1] / "src")
HEAVY = ("numba", "mujoco", "matplotlib", "sklearn", "ray")
"""What neither ``--help`` nor a refusal may load: each takes a second or more to import."""
PROBE = textwrap.dedent("""
    import contextlib, io, json, sys
    from episodic_air.cli import main
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(sys.argv[1:])
    print(json.dumps({"code": code, "err": err.getvalue(), "modules": sorted({m.split(".")[0] for m in sys.modules})}))
""")
COMMANDS = [name for action in build_parser()._actions if isinstance(action, argparse._SubParsersAction)
            for name in action.choices]


def _probe(argv: list[str], cwd: Path) -> dict[str, Any]:
    """``episodic-air ARGV`` in a fresh interpreter (in ``cwd``): its exit status, stderr and the top-level
    modules it loaded."""
    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    done = subprocess.run([sys.executable, "-c", PROBE, *argv], capture_output=True, text=True, env=env, cwd=cwd,
                          timeout=300, check=True)
    return dict(json.loads(done.stdout.splitlines()[-1]))


def test_every_command_is_probed() -> None:
    assert COMMANDS == ["demo", "train", "run", "errands", "inspect", "map", "evaluate", "reproduce", "import",
                        "replay"]


@pytest.mark.parametrize("command", ["", *COMMANDS])
def test_help_loads_no_heavy_library(tmp_path: Path, command: str) -> None:
    got = _probe([command, "--help"] if command else ["--help"], tmp_path)
    assert got["code"] == 0, got["err"]
    assert [m for m in got["modules"] if m in (*HEAVY, "numpy", "scipy")] == []  # argparse, not the library


@pytest.mark.parametrize("argv", [["train", "--memory", "m", "--from", "eight"], ["demo", "--demos", "0"],
                                  ["reproduce", "fig2", "--workers", "0"], ["import", "--memory", "m"],
                                  ["replay", "--memory", "m", "--csv", "x", "--switch-k", "two"]])
def test_argument_errors_load_no_heavy_library(tmp_path: Path, argv: list[str]) -> None:
    got = _probe(argv, tmp_path)
    assert got["code"] == 2 and len(got["err"].strip().splitlines()) == 1, got["err"]
    assert [m for m in got["modules"] if m in (*HEAVY, "numpy", "scipy")] == []


LOG, SPEC = str(fixture_path("tiny_demo_seed1.csv")), str(fixture_path("tiny.toml"))
LIGHT_REFUSALS: list[tuple[list[str], str]] = [  # (argv, what the one line says); each after parsing
    (["train", "--memory", "m.sqlite", "--map", "office", "--from", "99", "--to", "2"],
     "room 99 is not on map 'office'"),
    (["train", "--memory", "m.sqlite", "--map", "nosuch", "--from", "1", "--to", "2"], "'nosuch' is neither"),
    (["train", "--memory", "m.sqlite", "--route", "nowhere"], "route file not found"),
    (["train", "--memory", "m.sqlite", "--config", "fb99.toml", *TINY], "selection.fallback_behavior"),
    (["train", "--memory", "m.sqlite", "--config", "nan.toml", *TINY], "sampling.alpha"),
    (["demo", "--out", "o", "--map", "tiny", "--from", "1", "--to", "99"], "room 99 is not on map 'tiny'"),
    (["run", "--memory", "none.sqlite", "--out", "o", *TINY], "no such memory file"),
    (["run", "--memory", "bad.sqlite", "--out", "o", *TINY], "bad.sqlite"),
    (["errands", "--memory", "m.sqlite", "--map", "tiny", "--plan", "1,99", "--out", "o"], "leg 1 -> 99"),
    (["evaluate", "--controllers", "hal", "--out", "o"], "unknown controller 'hal'"),
    (["evaluate", "--conditions", "moon", "--out", "o"], "unknown condition 'moon'"),
    (["evaluate", "--map", "office", "--from", "1", "--to", "99", "--out", "o"], "room 99 is not on map 'office'"),
    (["import", "--memory", "m.sqlite", "--csv", "none.csv", "--topics", SPEC], "no such CSV log"),
    (["import", "--memory", "bad.sqlite", "--csv", LOG, "--topics", SPEC], "bad.sqlite"),
    (["replay", "--memory", "none.sqlite", "--csv", LOG, "--topics", SPEC, "--out", "o"], "no such memory file"),
    (["reproduce", "fig99", "--out", "o"], "unknown figure 'fig99'"),
    (["map", "nowhere"], "'nowhere' is neither a shipped map"),
    (["inspect", "none.sqlite"], "no such memory file"),
]


@pytest.mark.parametrize(("argv", "needle"), LIGHT_REFUSALS, ids=[" ".join(a[:1] + [n]) for a, n in LIGHT_REFUSALS])
def test_refusals_load_no_heavy_library(tmp_path: Path, argv: list[str], needle: str) -> None:
    """A refusal found after parsing (an unknown room, map, route, file, figure; a bad config value) is checked
    with the light modules, before the simulator, the episodic subsystem or the pictures are imported."""
    (tmp_path / "fb99.toml").write_text("[selection]\nfallback_behavior = 99\n")
    (tmp_path / "nan.toml").write_text("[sampling]\nalpha = nan\n")
    (tmp_path / "bad.sqlite").write_bytes(b"not a database at all" * 50)
    before = sorted(p.name for p in tmp_path.iterdir())
    got = _probe(argv, tmp_path)
    lines = got["err"].strip().splitlines()
    assert got["code"] == 2 and len(lines) == 1 and needle in lines[0], got["err"]
    assert [m for m in got["modules"] if m in HEAVY] == []
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing created


def test_argparse_errors_are_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    for argv, needle in ((["train", "--memory", "m", "--from", "eight"], "--from: expected a room number"),
                         (["demo", "--demos", "0"], "--demos: expected an integer >= 1, got '0'"),
                         (["evaluate", "--trials", "-3"], "--trials: expected an integer >= 1"),
                         (["bogus"], "invalid choice: 'bogus'"), (["train"], "--memory")):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and needle in err, err


def test_help_names_what_the_registries_hold() -> None:
    assert set(PRESET_NAMES) == set(PRESETS)
    assert set(SHIPPED_MAPS) == set(MAPS.names())
    assert REMEMBER == REMEMBER_CHOICES
    assert CONTROLLER_NAMES == tuple(CONTROLLERS.names())  # the default --controllers: all, in order
    assert FAULT_NAMES == FAULT_CONDITIONS and PEER_NAMES == tuple(PEERS.names()) and SWITCH_K == replay_score.SWITCH_K
    text = build_parser().format_help()
    for name in ("demo", "train", "run", "errands", "inspect", "map", "evaluate", "reproduce", "import", "replay"):
        assert name in text
    assert "x to the east" in text and "Exit status: 0" in text


def test_map_prints_rooms_doors_and_hallways_and_draws_the_frame(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    office = load_map("office")
    assert main(["map", "office", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert sorted(int(n) for n in info["rooms"]) == sorted(office.rooms)
    for n, room in office.rooms.items():
        got = info["rooms"][str(n)]
        assert got["x"] == [room.xmin, room.xmax] and got["y"] == [room.ymin, room.ymax]
        assert got["door"]["centre"] == pytest.approx(list(room.door.center))
    assert [h.name for h in office.hallways] == list(info["hallways"])
    png = tmp_path / "office.png"
    assert main(["map", "office", "--out", str(png)]) == 0
    text = capsys.readouterr().out
    assert "room   8:" in text and "x east" in text and png.stat().st_size > 10_000
    assert main(["map", "nowhere"]) == 2
    assert main(["map", "office", "--out", str(tmp_path / "no" / "m.png")]) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["office.png"]


def test_imported_episodes_say_so_and_replay_leaves_the_memory_folder_as_it_was(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    mem, spec = tmp_path / "m.sqlite", str(fixture_path("tiny.toml"))
    assert main(["import", "--memory", str(mem), "--csv", str(fixture_path("tiny_demo_seed1.csv")), "--topics",
                 spec]) == 0
    assert [e["kind"] for e in inspect_memory(mem)["episodes"]] == ["imported"]
    before = {p.name: sha(p) for p in tmp_path.iterdir()}
    assert main(["replay", "--memory", str(mem), "--csv", str(fixture_path("tiny_demo_seed3.csv")), "--topics", spec,
                 "--out", str(tmp_path / "o")]) == 0
    assert main(["inspect", str(mem)]) == 0
    assert {p.name: sha(p) for p in tmp_path.iterdir() if p.name != "o"} == before  # no -wal, no -shm


def test_a_gif_only_with_gif_in_demo_and_run() -> None:
    parser = build_parser()
    for command in (["demo"], ["run", "--memory", "m.sqlite"]):
        assert parser.parse_args(command).gif is False
        assert parser.parse_args([*command, "--gif"]).gif is True
        assert parser.parse_args([*command, "--no-gif"]).gif is False


def test_inspect_help_explains_every_column(capsys: pytest.CaptureFixture[str]) -> None:
    from episodic_air.commands.inspect import COLUMNS

    assert main(["inspect", "--help"]) == 0
    text = capsys.readouterr().out
    assert [name for name, _ in COLUMNS] == ["id", "kind", "goal", "events", "reached", "seed", "reward", "last tick",
                                             "reproduced by"]
    for name, explanation in COLUMNS:
        assert f"  {name} " in text and explanation.split()[0] in text
    assert "Seeds(0).demonstration(3)" in text.replace("\n", " ").replace(" " * 17, "")
