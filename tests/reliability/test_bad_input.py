"""Bad input wherever a user can reach: config, map, route and memory files, and CLI arguments.

Each mistake must end in a documented error type (a ValueError subclass) whose message names the
file or key, and, through the CLI, exit status 2 with one line ``episodic-air: error: ...``. The fuzz
tests feed random bytes, random TOML and mutated valid files to every loader: nothing but the
documented errors may come out (no KeyError, TypeError, AttributeError, IndexError, ...).
"""

from __future__ import annotations

import copy
import json
import sqlite3
import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from episodic_air.behavior.subsystem import default_library
from episodic_air.cli import main
from episodic_air.config import ConfigError, config_to_dict, default_config, load_config
from episodic_air.demonstration import Demonstrator
from episodic_air.memory import Episode, EpisodicMemory, MemoryFileError, MemoryFormatError
from episodic_air.routes import RouteError, load_route
from episodic_air.world.maps import MapError, load_map
from tests.reliability.recorder import expected_episode

TINY = ["--route", "tiny_room1_to_room2"]
DOCUMENTED = (ConfigError, MapError, RouteError, MemoryFileError, MemoryFormatError)
FUZZ = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


def _shipped(kind: str, name: str) -> dict[str, Any]:
    text = resources.files("episodic_air").joinpath(f"data/{kind}/{name}.toml").read_text("utf-8")
    return tomllib.loads(text)


VALID = {
    "config": config_to_dict(default_config()),
    "map": _shipped("maps", "tiny"),
    "route": _shipped("routes", "tiny_room1_to_room2"),
}
TINY_MAP = load_map("tiny")


def _load(kind: str, path: Path) -> None:
    """Call the loader of ``kind``; a loader's error must name the file and be one line."""
    try:
        if kind == "config":
            load_config(path)
        elif kind == "map":
            load_map(path)
        else:
            route = load_route(path, default_library())
    except DOCUMENTED as exc:
        msg = str(exc)
        assert "\n" not in msg and path.name in msg, msg
        raise
    if kind == "route":  # then checked against its map, as the CLI does: the error names the route
        try:
            Demonstrator(route, TINY_MAP)
        except RouteError as exc:
            assert "\n" not in str(exc) and f"route '{route.name}'" in str(exc), str(exc)
            raise


def _only_documented(kind: str, path: Path) -> None:
    """Nothing but the documented error types comes out of the loader (checked inside :func:`_load`)."""
    try:
        _load(kind, path)
    except DOCUMENTED:
        pass


# ---------------------------------------------------------------- hand-made bad files


BAD_FILES: list[tuple[str, bytes, str]] = [
    ("config", b"", ""),  # an empty config is the default: no error
    ("config", b"\xff\xfe\x00 garbage", "not valid TOML"),
    ("config", b"[sampling\nalpha = 1\n", "not valid TOML"),
    ("config", b"sampling = 3\n", "'sampling': expected a table"),
    ("config", b"[sampling]\nalpha = 'fast'\n", "'sampling.alpha': expected a number"),
    ("config", b"[sampling]\nalpha = nan\n", "sampling.alpha"),
    ("config", b"[sampling]\nsensors = [0, 'x']\n", "sampling.sensors[1]"),
    ("config", b"[sampling]\nsensors = [-1]\n", "sampling.sensors"),
    ("config", b"[matching]\ntransitions = 'some'\n", "matching.transitions"),
    ("config", b"[matching.extra]\nx = 1\n", "'matching.extra': unknown key"),
    ("config", b"[nosuch]\n", "'nosuch': unknown key"),
    ("map", b"", "'hallways': missing"),
    ("map", b"\x00\x01\x02", "not valid TOML"),
    ("map", b"\xff\xfe garbage", "not valid TOML"),
    ("map", b"hallways = 1\nrooms = 2\n", "'hallways'"),
    ("map", b"[[hallways]]\nx = [0, 10]\ny = [-1, 1]\n[[rooms]]\nnumber = 1\nx = [0, 4]\ny = [1, 5]\n", "no door"),
    ("map", b"[[hallways]]\nx = [0, 'a']\ny = [-1, 1]\n[[rooms]]\nnumber = 1\n", "hallways[0].x[1]"),
    ("map", b"[[hallways]]\nx = [0, inf]\ny = [-1, 1]\n[[rooms]]\nnumber = 1\n", "hallways[0].x[1]"),
    ("route", b"", "'name': missing"),
    ("route", b"\xff\xfe garbage", "not valid TOML"),
    ("route", b"name = 'r'\nstart_room = 1\ngoal_room = 2\nlegs = []\n", "legs"),
    ("route", b"name = 'r'\nstart_room = 1\ngoal_room = 2\nlegs = [1]\n", "legs[0]"),
    ("route", b"name = 'r'\nstart_room = 1\ngoal_room = 2\n[[legs]]\nbehavior = 'fly'\nuntil = {in_room = 2}\n",
     "unknown behavior 'fly'"),
    ("route", b"name = 'r'\nstart_room = 1\ngoal_room = 9\n[[legs]]\nbehavior = 'wander'\nuntil = {in_room = 2}\n",
     "room 9 is not on map"),
    ("route", b"name = 'r'\nstart_room = 1\ngoal_room = 2\n[[legs]]\nbehavior = 'wander'\nuntil = {x_below = 'a'}\n",
     "until.x_below"),
    ("route", b"name = 'r'\nstart_room = 1\ngoal_room = 2\ngoal_depth = -1\n[[legs]]\nbehavior = 'wander'\n"
              b"until = {in_room = 2}\n", "goal_depth"),
]


@pytest.mark.parametrize(("kind", "content", "needle"), BAD_FILES, ids=[f"{k}:{n or 'ok'}" for k, _, n in BAD_FILES])
def test_bad_file_gets_its_documented_error(tmp_path: Path, kind: str, content: bytes, needle: str) -> None:
    path = tmp_path / f"bad_{kind}.toml"
    path.write_bytes(content)
    if not needle:
        _load(kind, path)
        return
    with pytest.raises(DOCUMENTED) as info:
        _load(kind, path)
    assert needle in str(info.value), str(info.value)


@pytest.mark.parametrize("kind", ["config", "map", "route"])
@pytest.mark.parametrize("what", ["missing", "directory", "no permission"])
def test_unreadable_file_gets_its_documented_error(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, kind: str, what: str
) -> None:
    path = tmp_path / "f.toml"
    if what == "directory":
        path.mkdir()
    elif what == "no permission":  # root ignores mode bits: make the read itself fail
        path.write_text("")

        def denied(self: Path, *args: Any, **kwargs: Any) -> str:
            raise PermissionError(13, "Permission denied", str(self))

        monkeypatch.setattr(Path, "read_text", denied)
    with pytest.raises(DOCUMENTED) as info:
        _load(kind, path)
    msg = str(info.value)
    assert "f.toml" in msg and "\n" not in msg, msg
    if what == "no permission":
        assert "Permission denied" in msg, msg


# ---------------------------------------------------------------- fuzz: random bytes, random TOML, mutations

_scalars = st.one_of(
    st.integers(-(2**63), 2**63 - 1),
    st.floats(allow_nan=True, allow_infinity=True),
    st.booleans(),
    st.text(max_size=12),
    st.dates(),
)
_keys = st.one_of(st.text(min_size=1, max_size=10), st.sampled_from(
    ["name", "map", "x", "y", "door", "center", "width", "number", "legs", "behavior", "until", "in_room",
     "sampling", "matching", "alpha", "sensors", "hallways", "rooms", "obstacles", "size", "goal_room"]))
_values = st.recursive(
    _scalars,
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(_keys, inner, max_size=4),
    max_leaves=16,
)
_tables = st.dictionaries(_keys, _values, max_size=6)


@st.composite
def _mutated(draw: st.DrawFn, base: dict[str, Any]) -> dict[str, Any]:
    """A valid document with 1-3 random edits: a value replaced, a key deleted, or a key added."""
    data = copy.deepcopy(base)
    for _ in range(draw(st.integers(1, 3))):
        node: Any = data
        while True:
            items = list(node.items()) if isinstance(node, dict) else list(enumerate(node))
            if not items:
                break
            key, value = draw(st.sampled_from(items))
            if isinstance(value, dict | list) and value and draw(st.booleans()):
                node = value
                continue
            action = draw(st.sampled_from(["replace", "delete", "add"]))
            if action == "replace":
                node[key] = draw(_values)
            elif action == "delete":
                del node[key]
            elif isinstance(node, dict):
                node[draw(_keys)] = draw(_values)
            else:
                node.append(draw(_values))
            break
    return data


@pytest.mark.parametrize("kind", ["config", "map", "route"])
@FUZZ
@given(data=st.binary(max_size=300))
def test_fuzz_random_bytes(tmp_path: Path, kind: str, data: bytes) -> None:
    path = tmp_path / f"fuzz_{kind}.toml"
    path.write_bytes(data)
    _only_documented(kind, path)


@pytest.mark.parametrize("kind", ["config", "map", "route"])
@FUZZ
@given(doc=_tables)
def test_fuzz_random_toml(tmp_path: Path, kind: str, doc: dict[str, Any]) -> None:
    path = tmp_path / f"fuzz_{kind}.toml"
    path.write_text(tomli_w.dumps(doc), encoding="utf-8")
    _only_documented(kind, path)


@pytest.mark.parametrize("kind", ["config", "map", "route"])
@FUZZ
@given(st.data())
def test_fuzz_mutated_valid_files(tmp_path: Path, kind: str, data: st.DataObject) -> None:
    doc = data.draw(_mutated(VALID[kind]))
    path = tmp_path / f"fuzz_{kind}.toml"
    path.write_text(tomli_w.dumps(doc), encoding="utf-8")
    _only_documented(kind, path)


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["config", "map", "route"])
@settings(max_examples=3000, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.data())
def test_fuzz_mutated_valid_files_long(tmp_path: Path, kind: str, data: st.DataObject) -> None:
    doc = data.draw(st.one_of(_mutated(VALID[kind]), _tables))
    path = tmp_path / f"fuzz_{kind}.toml"
    path.write_text(tomli_w.dumps(doc), encoding="utf-8")
    _only_documented(kind, path)


# ---------------------------------------------------------------- memory files through the CLI


def _memory(path: Path, n: int = 3) -> None:
    with EpisodicMemory.open(path, 32) as mem:
        for p in range(n):
            mem.append_episode(expected_episode(p, 40))


def _other_version(path: Path) -> None:
    _memory(path)
    conn = sqlite3.connect(path)
    conn.execute("PRAGMA user_version = 7")
    conn.close()


def _foreign(path: Path) -> None:
    conn = sqlite3.connect(path)
    conn.execute("CREATE TABLE notes(id INTEGER PRIMARY KEY, text TEXT)")
    conn.commit()
    conn.close()


def _truncated(path: Path) -> None:
    _memory(path, 20)
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 3])


def _other_m(path: Path) -> None:
    with EpisodicMemory.open(path, 8) as mem:
        mem.append_episode(Episode(observations=np.ones((2, 8)), behaviors=[0, 1], rewards=[0.0, 1.0],
                                   goal=np.ones(8)))


def _malformed_schema(path: Path) -> None:
    """The stored CREATE TABLE of 'episodes' broken: SQLite's error then quotes it over several lines."""
    _memory(path)
    conn = sqlite3.connect(path)
    conn.execute("PRAGMA writable_schema = ON")
    conn.execute("UPDATE sqlite_master SET sql = 'CREATE TABLE episodes(id INTEGER,\n  \"broken NOT NULL\n)' "
                 "WHERE name = 'episodes'")
    conn.commit()
    conn.close()


MEMORY_CASES = {
    "malformed schema": (_malformed_schema, "malformed database schema"),
    "other schema version": (_other_version, "schema version 7"),
    "another program's SQLite": (_foreign, "not an episodic-air memory"),
    "truncated": (_truncated, "truncated"),
    "random bytes": (lambda p: p.write_bytes(np.random.default_rng(4).bytes(5000)), "not an SQLite database"),
    "8 readings, not 32": (_other_m, "m = 8"),
}


@pytest.mark.parametrize("command", ["inspect", "train", "run"])
@pytest.mark.parametrize("case", list(MEMORY_CASES))
def test_bad_memory_file_through_the_cli(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], case: str, command: str
) -> None:
    make, needle = MEMORY_CASES[case]
    path = tmp_path / "mem.sqlite"
    make(path)
    before = path.read_bytes()
    argv = {"inspect": ["inspect", str(path), "--json"],
            "train": ["train", "--memory", str(path), *TINY],
            "run": ["run", "--memory", str(path), "--out", str(tmp_path / "out"), *TINY]}[command]
    code = main(argv)
    err = capsys.readouterr().err.strip()
    if command == "inspect" and case == "8 readings, not 32":
        assert code == 0  # inspecting any episodic-air memory is fine
        return
    assert code == 2, err
    assert err.startswith("episodic-air: error:") and len(err.splitlines()) == 1 and "mem.sqlite" in err, err
    if command != "run" or case != "8 readings, not 32":
        assert needle in err, err
    assert path.read_bytes() == before  # refused files are left alone


@FUZZ
@given(flips=st.lists(st.tuples(st.integers(0, 10**9), st.integers(1, 255)), min_size=1, max_size=8))
def test_fuzz_corrupted_memory_through_inspect(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], flips: list[tuple[int, int]]
) -> None:
    """Random bytes of a valid memory file XORed: ``inspect --json`` prints valid JSON or one error line."""
    clean = tmp_path / "clean.sqlite"
    if not clean.exists():
        _memory(clean, 4)
    data = bytearray(clean.read_bytes())
    for pos, mask in flips:
        data[pos % len(data)] ^= mask
    path = tmp_path / "flipped.sqlite"
    path.write_bytes(bytes(data))
    for suffix in ("-wal", "-shm"):
        Path(f"{path}{suffix}").unlink(missing_ok=True)
    capsys.readouterr()
    code = main(["inspect", str(path), "--json"])
    out, err = capsys.readouterr()
    if code == 0:
        info = json.loads(out)
        assert all(len(e["goal"]) == info["m"] for e in info["episodes"])
    else:
        assert code == 2 and err.startswith("episodic-air: error:") and len(err.strip().splitlines()) == 1, err


# ---------------------------------------------------------------- CLI arguments


CLI_CASES: list[tuple[list[str], str]] = [
    (["train", "--memory", "{tmp}", *TINY], "is a directory"),
    (["train", "--memory", "{tmp}/no/dir/m.sqlite", *TINY], "no directory"),
    (["train", "--memory", "{tmp}/m.sqlite", "--route", "nowhere"], "route file not found"),
    (["train", "--memory", "{tmp}/m.sqlite", "--route", "{tmp}"], "route file not found"),
    (["train", "--memory", "{tmp}/m.sqlite", "--config", "{tmp}/none.toml", *TINY], "config file not found"),
    (["train", "--memory", "{tmp}/m.sqlite", "--config", "{tmp}", *TINY], "cannot read the config file"),
    (["train", "--memory", "{tmp}/m.sqlite", "--config", "{tmp}/sensor99.toml", *TINY], "sampling.sensors"),
    (["train", "--memory", "{tmp}/m.sqlite", "--config", "{tmp}/sigma2.toml", *TINY], "likelihood.sigma"),
    (["run", "--memory", "{tmp}/none.sqlite", *TINY], "no such memory file"),
    (["inspect", "{tmp}/none.sqlite"], "no such memory file"),
    (["inspect", "{tmp}"], "is a directory"),
]


@pytest.mark.parametrize(("argv", "needle"), CLI_CASES, ids=[n for _, n in CLI_CASES])
def test_cli_user_errors_are_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], needle: str
) -> None:
    (tmp_path / "sensor99.toml").write_text("[sampling]\nsensors = [99]\n")  # valid TOML, wrong for m = 32
    (tmp_path / "sigma2.toml").write_text("[likelihood]\nsigma = [1.0, 2.0]\n")
    code = main([a.replace("{tmp}", str(tmp_path)) for a in argv])
    err = capsys.readouterr().err.strip()
    assert code == 2 and err.startswith("episodic-air: error:") and len(err.splitlines()) == 1, err
    assert needle in err, err


@pytest.mark.parametrize("argv", [["train"], ["train", "--memory", "m", "--seed", "x"], ["bogus"],
                                  ["demo", "--demos", "0"], ["demo", "--demos", "two"], ["inspect"]])
def test_cli_usage_errors_exit_2(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "error:" in err and len(err.strip().splitlines()) == 1, err


def _route_file(tmp_path: Path, goal_room: int, behavior: str) -> Path:
    route = tmp_path / "route.toml"
    route.write_text(f"name = 'r'\nmap = 'tiny'\nstart_room = 1\ngoal_room = {goal_room}\n"
                     f"[[legs]]\nbehavior = '{behavior}'\nuntil = {{ in_room = 2 }}\n")
    return route



def test_cli_route_with_a_goal_room_not_on_the_map(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    route = _route_file(tmp_path, 99, "wander")
    assert main(["train", "--memory", str(tmp_path / "m.sqlite"), "--route", str(route)]) == 2
    assert "99" in capsys.readouterr().err



def test_cli_route_with_an_unknown_behavior(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    route = _route_file(tmp_path, 2, "fly")
    assert main(["train", "--memory", str(tmp_path / "m.sqlite"), "--route", str(route)]) == 2
    assert "fly" in capsys.readouterr().err



def test_cli_negative_seed_names_the_option(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["train", "--memory", str(tmp_path / "m.sqlite"), "--seed", "-1", *TINY]) == 2
    assert "seed" in capsys.readouterr().err


# ---------------------------------------------------------------- every documented refusal leaves nothing behind

REFUSALS: list[tuple[str, list[str], str]] = [
    # (case, argv ({d}: the scratch folder), what the one line must say)
    ("train: sensor_max of 2 values", ["train", "--memory", "{d}/m.sqlite", "--config", "{d}/max2.toml", *TINY],
     "max2.toml: config key 'sampling.sensor_max'"),
    ("train: fallback_behavior 99", ["train", "--memory", "{d}/m.sqlite", "--config", "{d}/fb99.toml", *TINY],
     "fb99.toml: config key 'selection.fallback_behavior'"),
    ("train: a key the config lacks", ["train", "--memory", "{d}/m.sqlite", "--config", "{d}/kappa.toml", *TINY],
     "kappa.toml"),
    ("train: an unknown room", ["train", "--memory", "{d}/m.sqlite", "--map", "office", "--from", "11", "--to", "2"],
     "room 11 is not on map 'office'"),
    ("train: --from eight", ["train", "--memory", "{d}/m.sqlite", "--map", "tiny", "--from", "eight", "--to", "2"],
     "--from: expected a room number"),
    ("train: a negative seed", ["train", "--memory", "{d}/m.sqlite", "--seed", "-1", *TINY], "--seed"),
    ("train: a corrupt memory", ["train", "--memory", "{d}/bad.sqlite", *TINY], "bad.sqlite"),
    ("train: a corrupt route ledger", ["train", "--memory", "{d}/new.sqlite", *TINY], "not a route ledger"),
    ("demo: --demos 0", ["demo", "--out", "{d}/demo", "--demos", "0"], "--demos: expected an integer >= 1"),
    ("demo: --out is a file", ["demo", "--out", "{d}/max2.toml", *TINY], "exists and is not a folder"),
    ("demo: a bad config", ["demo", "--out", "{d}/demo", "--config", "{d}/fb99.toml", *TINY],
     "selection.fallback_behavior"),
    ("run: a corrupt memory", ["run", "--memory", "{d}/bad.sqlite", "--out", "{d}/out", *TINY], "bad.sqlite"),
    ("run: a bad config", ["run", "--memory", "{d}/good.sqlite", "--out", "{d}/out", "--config", "{d}/max2.toml",
                           *TINY], "sampling.sensor_max"),
    ("run: a malformed pose", ["run", "--memory", "{d}/good.sqlite", "--out", "{d}/out", "--map", "tiny", "--to",
                               "2", "--start", "1,2"], "--start: expected X,Y,YAW_DEG"),
    ("run: a pose off the floor", ["run", "--memory", "{d}/good.sqlite", "--out", "{d}/out", "--map", "tiny",
                                   "--to", "2", "--start", "30,0,0"], "not on the floor of map 'tiny'"),
    ("run: --remember sometimes", ["run", "--memory", "{d}/good.sqlite", "--out", "{d}/out", "--remember",
                                   "sometimes", *TINY], "--remember: invalid choice"),
    ("errands: a corrupt memory", ["errands", "--memory", "{d}/bad.sqlite", "--map", "tiny", "--plan", "1,2",
                                   "--out", "{d}/out"], "bad.sqlite"),
    ("errands: a bad config", ["errands", "--memory", "{d}/m.sqlite", "--map", "tiny", "--plan", "1,2",
                               "--config", "{d}/fb99.toml", "--out", "{d}/out"], "selection.fallback_behavior"),
    ("errands: a malformed plan", ["errands", "--memory", "{d}/m.sqlite", "--map", "tiny", "--plan", "1,two",
                                   "--out", "{d}/out"], "--plan"),
    ("errands: a leg without a route", ["errands", "--memory", "{d}/m.sqlite", "--map", "tiny", "--plan", "1,3",
                                        "--out", "{d}/out"], "leg 1 -> 3"),
    ("errands: --demos 0", ["errands", "--memory", "{d}/m.sqlite", "--map", "tiny", "--plan", "1,2", "--demos", "0",
                            "--out", "{d}/out"], "--demos"),
    ("errands: a corrupt summary", ["errands", "--memory", "{d}/m.sqlite", "--map", "tiny", "--plan", "1,2",
                                    "--out", "{d}/old"], "not an errands summary"),
    ("inspect: a corrupt memory", ["inspect", "{d}/bad.sqlite"], "bad.sqlite"),
    ("inspect: no such file", ["inspect", "{d}/none.sqlite"], "no such memory file"),
    ("map: an unknown map", ["map", "nowhere"], "'nowhere' is neither a shipped map"),
    ("evaluate: --trials 0", ["evaluate", "--trials", "0", "--out", "{d}/ev"], "--trials"),
    ("evaluate: an unknown condition", ["evaluate", "--trials", "1", "--conditions", "moon", "--out", "{d}/ev"],
     "unknown condition 'moon'"),
    ("evaluate: an unknown controller", ["evaluate", "--trials", "1", "--controllers", "hal", "--out", "{d}/ev"],
     "unknown controller 'hal'"),
    ("evaluate: a malformed variant", ["evaluate", "--trials", "1", "--variant", "x", "--out", "{d}/ev"],
     "--variant: expected NAME=CONFIG"),
    ("a command that does not exist", ["bogus"], "invalid choice: 'bogus'"),
]


def _scratch(d: Path) -> None:
    """The files the refusals point at: bad configs, a corrupt memory, a good one, a corrupt ledger and summary."""
    (d / "max2.toml").write_text("[sampling]\nsensor_max = [5.0, 5.0]\n")
    (d / "fb99.toml").write_text("[selection]\nfallback_behavior = 99\n")
    (d / "kappa.toml").write_text("[matching]\nkappa = 7\n")
    (d / "bad.sqlite").write_bytes(b"not a database at all" * 50)
    (d / "new.sqlite.routes.json").write_text("[1, 2")
    (d / "old").mkdir()
    (d / "old" / "summary.json").write_text("{not json")
    _memory(d / "good.sqlite", 2)


def _tree(d: Path) -> dict[str, bytes]:
    return {str(p.relative_to(d)): (p.read_bytes() if p.is_file() else b"<dir>") for p in sorted(d.rglob("*"))}


@pytest.fixture(scope="module")
def scratch(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("refusals")
    _scratch(d)
    return d


@pytest.mark.parametrize(("case", "argv", "needle"), REFUSALS, ids=[c for c, _, _ in REFUSALS])
def test_every_refusal_exits_2_with_one_line_and_leaves_the_folder_byte_identical(
    scratch: Path, capsys: pytest.CaptureFixture[str], case: str, argv: list[str], needle: str
) -> None:
    before = _tree(scratch)
    code = main([a.replace("{d}", str(scratch)) for a in argv])
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert code == 2, (case, err)
    assert len(lines) == 1 and "error:" in lines[0] and needle in lines[0], (case, err)
    assert _tree(scratch) == before, case  # no file or folder created or changed, no -wal or -shm


def test_a_damaged_schema_text_is_one_error_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Each byte of the first table's schema text made invalid UTF-8 in turn: ``inspect`` prints valid JSON
    or one error line naming the file, never an internal error (a damaged schema's text reaches Python
    as a UnicodeDecodeError, not as an SQLite error)."""
    clean = tmp_path / "clean.sqlite"
    _memory(clean, 4)
    raw = clean.read_bytes()
    start = raw.index(b"CREATE TABLE")
    decode_errors = 0
    for pos in range(start + 13, start + 13 + 120):
        data = bytearray(raw)
        data[pos] ^= 0x80  # an ASCII byte with its high bit set: a lone UTF-8 continuation byte
        path = tmp_path / "flipped.sqlite"
        path.write_bytes(bytes(data))
        capsys.readouterr()
        code = main(["inspect", str(path), "--json"])
        out, err = capsys.readouterr()
        if code == 0:
            json.loads(out)
            continue
        assert code == 2 and err.startswith("episodic-air: error:") and len(err.strip().splitlines()) == 1, err
        assert "flipped.sqlite" in err
        decode_errors += "codec can't decode" in err
    assert decode_errors > 0  # the sweep reaches the decoding path
