"""``episodic-air map generate``: writes the generator's table as TOML; refusals: one line, exit 2, nothing written."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from episodic_air.buildings import TOPOLOGIES, generate_building
from episodic_air.cli import main
from episodic_air.commands.map_view import TOPOLOGY_NAMES
from tests.test_cli import HEAVY, _probe


def test_topology_names_of_the_parser_are_the_generators() -> None:
    assert TOPOLOGY_NAMES == TOPOLOGIES


def test_generate_writes_the_table_and_map_views_it(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "b.toml"
    assert main(["map", "generate", "--seed", "12", "--topology", "U", "--out", str(out)]) == 0
    assert tomllib.loads(out.read_text(encoding="utf-8")) == generate_building(12, "U")
    said = capsys.readouterr().out
    assert said.startswith(f"wrote {out}: building 12, U, 3 hallways,")
    drawn = tmp_path / "d.toml"
    assert main(["map", "generate", "--seed", "12", "--out", str(drawn)]) == 0
    assert tomllib.loads(drawn.read_text(encoding="utf-8")) == generate_building(12)
    assert main(["map", str(out), "--json"]) == 0  # the written file is an ordinary map
    assert '"building-12"' in capsys.readouterr().out


@pytest.mark.parametrize(("argv", "says"), [
    (["--seed", "-1", "--out", "{d}/b.toml"], "argument --seed: expected an integer >= 0, got '-1'"),
    (["--seed", "x", "--out", "{d}/b.toml"], "argument --seed: expected an integer >= 0, got 'x'"),
    (["--seed", "1", "--topology", "Y", "--out", "{d}/b.toml"], "argument --topology: invalid choice: 'Y'"),
    (["--seed", "1", "--out", "{d}/no/b.toml"], "--out: no folder"),
    (["--seed", "1", "--out", "{d}/b.png"], "--out: expected a .toml file, got"),
    (["--seed", "1", "--out", "{d}/folder.toml"], "is a folder"),
    (["--out", "{d}/b.toml"], "map generate: --seed is required"),
    (["--seed", "1"], "map generate: --out FILE.toml is required"),
    (["--seed", "1", "--json", "--out", "{d}/b.toml"], "--json applies to viewing a map"),
])
def test_generate_refusals_are_one_line_exit_2_nothing_written(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], says: str
) -> None:
    (tmp_path / "folder.toml").mkdir()
    code = main(["map", "generate", *[a.format(d=tmp_path) for a in argv]])
    err = capsys.readouterr().err
    assert code == 2 and says in err and len(err.strip().splitlines()) == 1, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["folder.toml"]


def test_seed_and_topology_are_refused_when_viewing_a_map(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["map", "office", "--seed", "3"]) == 2
    assert "--seed and --topology apply to 'map generate' only" in capsys.readouterr().err


def test_generate_refusal_loads_no_numpy(tmp_path: Path) -> None:
    got = _probe(["map", "generate", "--seed", "1", "--out", "no/b.toml"], tmp_path)
    assert got["code"] == 2 and "--out: no folder no" in got["err"]
    assert [m for m in got["modules"] if m in (*HEAVY, "numpy", "scipy")] == []
