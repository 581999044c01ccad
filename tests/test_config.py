import itertools
from pathlib import Path

import pytest

from episodic_air.config import (
    AIRConfig,
    ConfigError,
    config_from_dict,
    config_to_dict,
    default_config,
    load_config,
    paper_config,
    save_config,
)
from episodic_air.experiments.ablation import STEPS as ABLATION_STEPS


def test_roundtrip(tmp_path: Path) -> None:
    cfg = AIRConfig().with_(matching__transitions="full", recollection__k=7, likelihood__sigma=(0.3, 0.7))
    save_config(cfg, tmp_path / "c.toml")
    assert load_config(tmp_path / "c.toml") == cfg


def test_a_file_names_the_preset_it_changes(tmp_path: Path) -> None:
    # without a preset the file's keys sit on the paper's values; with one, on that preset's
    (tmp_path / "floor.toml").write_text("[matching]\nepsilon_m = 0.01\n", encoding="utf-8")
    (tmp_path / "default_floor.toml").write_text('preset = "default"\n[matching]\nepsilon_m = 0.01\n', encoding="utf-8")
    assert load_config(tmp_path / "floor.toml") == paper_config().with_(matching__epsilon_m=0.01)
    assert load_config(tmp_path / "default_floor.toml") == default_config().with_(matching__epsilon_m=0.01)
    (tmp_path / "bad.toml").write_text('preset = "defualt"\n', encoding="utf-8")
    with pytest.raises(ConfigError, match=r"bad.toml: config key 'preset': expected 'paper' or 'default'") as err:
        load_config(tmp_path / "bad.toml")
    assert len(str(err.value).splitlines()) == 1


def test_unknown_key_named() -> None:
    with pytest.raises(ConfigError, match="matching.bogus"):
        config_from_dict({"matching": {"bogus": 1}})
    with pytest.raises(ConfigError, match="'nope'"):
        config_from_dict({"nope": {}})


@pytest.mark.parametrize(
    ("section", "key", "value"),
    [
        ("matching", "kappa_m", 1.5),
        ("matching", "transitions", "sparse"),
        ("recollection", "k", 0),
        ("sampling", "lam", 1.0),
        ("likelihood", "sigma", [-1.0]),
        ("matching", "theta_h", "high"),
        ("likelihood", "aggregation", "median"),
        ("likelihood", "temperature", 0.0),
        ("experimental", "threshold", -1.0),
        ("experimental", "event_test", "cusum"),
        ("experimental", "twin_sensors", [0, 15, 7]),
        ("experimental", "twin_sensors", [0, 0]),
    ],
)
def test_out_of_range_named(section: str, key: str, value: object) -> None:
    with pytest.raises(ConfigError, match=f"{section}.{key}"):
        config_from_dict({section: {key: value}})


def test_bad_file_named(tmp_path: Path) -> None:
    p = tmp_path / "bad.toml"
    p.write_text("matching = [", encoding="utf-8")
    with pytest.raises(ConfigError, match="bad.toml"):
        load_config(p)


# ---------------------------------------------------------------- fields derived from the robot


def test_robot_fields_unset_by_default_and_round_trip(tmp_path: Path) -> None:
    from episodic_air.config import default_config, paper_config

    for preset in (paper_config(), default_config()):
        assert preset.sampling.sensor_max == () and preset.selection.fallback_behavior is None
        save_config(preset, tmp_path / "p.toml")
        text = (tmp_path / "p.toml").read_text(encoding="utf-8")
        assert "fallback_behavior" not in text  # TOML has no null: unset is absent
        assert load_config(tmp_path / "p.toml") == preset
    chosen = AIRConfig().with_(sampling__sensor_max=(4.0,) * 32, selection__fallback_behavior=3)
    save_config(chosen, tmp_path / "c.toml")
    back = load_config(tmp_path / "c.toml")
    assert back == chosen and back.selection.fallback_behavior == 3 and back.sampling.sensor_max == (4.0,) * 32


def test_unset_fields_without_a_robot() -> None:
    from episodic_air.config import UNSET_FALLBACK_BEHAVIOR, UNSET_SENSOR_MAX, SamplingConfig, SelectionConfig

    assert SamplingConfig().full_scale == (UNSET_SENSOR_MAX,) == (5.0,)
    assert SamplingConfig(sensor_max=(2.0, 3.0)).full_scale == (2.0, 3.0)
    assert SelectionConfig().fallback == UNSET_FALLBACK_BEHAVIOR == 0
    assert SelectionConfig(fallback_behavior=4).fallback == 4
    with pytest.raises(ConfigError, match="selection.fallback_behavior"):
        config_from_dict({"selection": {"fallback_behavior": -1}})
    with pytest.raises(ConfigError, match="sampling.sensor_max"):
        config_from_dict({"sampling": {"sensor_max": [5.0, 0.0]}})


def test_pioneer_derives_only_what_is_unset() -> None:
    from episodic_air.agent_config import air_config_for_pioneer, with_fallback_behavior
    from episodic_air.robot import READING_FULL_SCALE

    assert air_config_for_pioneer(AIRConfig()).sampling.sensor_max == READING_FULL_SCALE
    mine = AIRConfig().with_(sampling__sensor_max=(4.0,))
    assert air_config_for_pioneer(mine) == mine  # the user's value is kept, not replaced
    with pytest.raises(ConfigError, match=r"sampling.sensor_max.*expected 1 or 32 values.*got 5") as err:
        air_config_for_pioneer(AIRConfig().with_(sampling__sensor_max=(5.0,) * 5))
    assert len(str(err.value).splitlines()) == 1
    ids = {"wander": 0, "exit_room": 1, "turn_right": 2}
    assert with_fallback_behavior(AIRConfig(), ids, "turn_right").selection.fallback_behavior == 2
    kept = AIRConfig().with_(selection__fallback_behavior=1)
    assert with_fallback_behavior(kept, ids, "wander") == kept
    with pytest.raises(ConfigError, match=r"selection.fallback_behavior.*0 \(wander\), 1 \(exit_room\).*got 7"):
        with_fallback_behavior(AIRConfig().with_(selection__fallback_behavior=7), ids, "wander")


def test_agent_uses_the_users_values(tmp_path: Path) -> None:
    from episodic_air.agent import AIRAgent
    from episodic_air.memory import EpisodicMemory
    from episodic_air.world.maps import load_map

    office = load_map("tiny")
    scale = tuple(float(v) for v in range(1, 33))
    agent = AIRAgent(EpisodicMemory(32), office, 2, AIRConfig().with_(sampling__sensor_max=scale,
                                                                      selection__fallback_behavior=2))
    assert agent.episodic.config.sampling.sensor_max == scale
    assert agent.episodic.config.selection.fallback_behavior == 2
    derived = AIRAgent(EpisodicMemory(32), office, 2, AIRConfig())
    assert derived.episodic.config.selection.fallback_behavior == derived.ids["wander"]


def test_cli_refuses_a_config_that_does_not_fit_the_robot(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from episodic_air.cli import main

    cfg = tmp_path / "c.toml"
    cfg.write_text("[sampling]\nsensor_max = [5.0, 1.0]\n", encoding="utf-8")
    mem = tmp_path / "m.sqlite"
    assert main(["train", "--memory", str(mem), "--config", str(cfg), "--route", "tiny_room1_to_room2"]) == 2
    err = capsys.readouterr().err
    assert "sampling.sensor_max" in err and "got 2" in err and len(err.strip().splitlines()) == 1


SHIPPED = sorted((Path(__file__).resolve().parents[1] / "configs").glob("*.toml"))


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_every_shipped_config_loads_and_round_trips(path: Path, tmp_path: Path) -> None:
    cfg = load_config(path)
    save_config(cfg, tmp_path / "again.toml")
    assert load_config(tmp_path / "again.toml") == cfg


def test_shipped_configs_are_found() -> None:
    assert len(SHIPPED) >= 6 and any(p.name == "1_paper.toml" for p in SHIPPED)


def _changed(a: AIRConfig, b: AIRConfig) -> set[str]:
    da, db = config_to_dict(a), config_to_dict(b)
    return {f"{sec}.{k}" for sec in da | db for k in da.get(sec, {}) | db.get(sec, {})
            if da.get(sec, {}).get(k) != db.get(sec, {}).get(k)}


def test_the_ablation_runs_from_the_paper_to_the_default() -> None:
    # the ablation's steps are cumulative: the first is the paper, the last the default, and each
    # step changes something (a departure added to the default and not here would fail this)
    folder = SHIPPED[0].parent
    steps = [load_config(folder / f"{step}.toml") for step in ABLATION_STEPS]
    assert steps[0] == paper_config() and steps[-1] == default_config()
    assert all(_changed(a, b) for a, b in itertools.pairwise(steps))
    assert _changed(steps[-2], steps[-1]) == {"matching.kappa_m"}


def test_the_eq20_config_is_the_default_but_for_eq20() -> None:
    eq20 = load_config(SHIPPED[0].parent / "default_eq20.toml")
    assert _changed(eq20, default_config()) == {"selection.rule"} and eq20.selection.rule == "eq20"


@pytest.mark.parametrize(("text", "needle"), [
    ("[matching]\naggregation = 'mean'\n",
     "config key 'matching.aggregation': moved, write it as 'likelihood.aggregation'"),
    ("[matching]\ntemperature = 0.1\n", "write it as 'likelihood.temperature'"),
    ("[matching]\noutlier = 0.05\n", "write it as 'likelihood.outlier'"),
    ("[sampling]\ndetector = 'robust_peak'\n", "write it as 'experimental.event_test'"),
    ("[sampling]\nthreshold = 6.0\n", "write it as 'experimental.threshold'"),
])
def test_moved_keys_name_the_new_key(text: str, needle: str) -> None:
    import tomllib

    with pytest.raises(ConfigError, match=needle.replace("(", r"\(").replace(".", r"\.")) as err:
        config_from_dict(tomllib.loads(text))
    assert len(str(err.value).splitlines()) == 1


@pytest.mark.parametrize("key", ["sampling.rms_floor", "sampling.anticipate", "sampling.predict_ticks",
                                 "recollection.reached_only", "matching.duration_sigma", "matching.elapsed_sigma",
                                 "matching.relocalise", "selection.combine",
                                 "recovery.redraw_share"])
def test_retired_keys_say_so(key: str) -> None:
    section, name = key.split(".")
    with pytest.raises(ConfigError, match=f"config key '{key}': removed .*docs/experimental.md"):
        config_from_dict({section: {name: 0}})


def test_the_moved_sensor_model_loads_from_its_new_section() -> None:
    cfg = config_from_dict({"likelihood": {"aggregation": "mean", "temperature": 0.1}})
    assert (cfg.likelihood.aggregation, cfg.likelihood.temperature) == ("mean", 0.1)


def test_the_core_holds_no_departure_measured_and_not_adopted() -> None:
    """Every departure measured and not adopted is refused when loading (retired) or lives in the
    experimental section (moved there), and the only settings off in both presets are the plug-ins'."""
    from dataclasses import fields

    from benchmarks.config_size import DEPARTURES, config_size

    from episodic_air.config import MOVED_KEYS, RETIRED_KEYS, ExperimentalConfig

    moved_to_plugins = {k for k, v in MOVED_KEYS.items() if v.startswith("experimental.")}
    assert DEPARTURES == RETIRED_KEYS | moved_to_plugins
    size = config_size()
    assert size["off_by_default_names"] == sorted(f"experimental.{f.name}" for f in fields(ExperimentalConfig))
    assert size["settings"] == sum(size["sections"].values()) == 47
    for key in DEPARTURES:
        section, name = key.split(".")
        with pytest.raises(ConfigError, match=key):
            config_from_dict({section: {name: 1}})
