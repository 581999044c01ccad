"""Logs in: a recorded :class:`~episodic_air.logs.robot_log.RobotLog` becomes episodes of a memory.

Each episode of the log is recorded the way a demonstration is (``EpisodicSubsystem.step`` with
``select=False``): the same event sampling (Eq 6-8), rewards (Eq 22-23) and closing. The
configuration is the given one with the log's sensors put in: ``sampling.sensor_max`` and
``sampling.sensors`` come from the log or the topic spec (never silently from the Pioneer's;
without either, every reading drives Eq 8, as the paper).

The memory file is touched only after the whole log has been parsed and every episode built in
RAM: an error leaves an existing file byte-identical and creates no new one.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from episodic_air.behavior.subsystem import Behavior, BehaviorLibrary, default_library, manoeuvre_ends
from episodic_air.config import AIRConfig, default_config
from episodic_air.episodic.goals import Goal, GoalRegistry
from episodic_air.logs.csv_log import read_csv
from episodic_air.logs.robot_log import RobotLog
from episodic_air.logs.topics import LogError, load_spec
from episodic_air.memory import Episode, EpisodicMemory, MemoryFileError, inspect_memory

__all__ = ["ImportResult", "build_episodes", "config_for_log", "episodes_equal", "import_log", "label_ids",
           "library_behaviors", "memory_in_ram", "opaque_label", "opaque_spec", "read_log", "refuse_opaque",
           "require_a_change"]

DEFAULT_GOAL = "goal"


@dataclass(frozen=True)
class ImportResult:
    """What an import stored: the new episodes' ids and event counts, and the config it used."""

    episode_ids: list[int]
    events: list[int]
    config: AIRConfig


def config_for_log(log: RobotLog, base: AIRConfig | None = None) -> AIRConfig:
    """``base`` with the log's sensor ranges and sampling sensors (all readings if the log names none)."""
    cfg = base or default_config()
    scale = log.sensor_max or cfg.sampling.sensor_max
    if len(scale) not in (1, log.m):
        raise LogError(f"{log.source}: sensor_max has {len(scale)} values, the log has {log.m} readings")
    sensors = log.sampling_sensors if log.sampling_sensors is not None else ()
    bad = [i for i in sensors if i >= log.m]
    if bad:
        raise LogError(f"{log.source}: sampling sensor {bad[0]} is out of range for {log.m} readings")
    bad = [i for i in log.bumpers if not 0 <= i < log.m]
    if bad:
        raise LogError(f"{log.source}: bumper reading {bad[0]} is out of range for {log.m} readings")
    return cfg.with_(sampling__sensor_max=tuple(scale), sampling__sensors=tuple(sensors))


OPAQUE_KEY = "label"


def opaque_spec(label: str) -> str:
    """The memory's description of a behavior known only by a log's label (no schema: not executable).

    A JSON object, where a behavior of the library is a JSON list of schemata, so the two never meet.
    """
    return json.dumps({OPAQUE_KEY: label}, ensure_ascii=False)


def opaque_label(spec: str) -> str | None:
    """The label of an opaque behavior's ``spec`` (:func:`opaque_spec`), ``None`` for any other spec."""
    if not spec.startswith("{"):
        return None
    try:
        value = json.loads(spec)
    except json.JSONDecodeError:
        return None
    label = value.get(OPAQUE_KEY) if isinstance(value, dict) else None
    return label if isinstance(label, str) else None


def refuse_opaque(specs: Sequence[str], source: str) -> None:
    """A one-line :class:`LogError` when a memory holds behaviors known only by a label (``run`` cannot
    execute them: they name no motor schema)."""
    opaque = [lb for lb in (opaque_label(s) for s in specs) if lb is not None]
    if opaque:
        shown = ", ".join(repr(lb) for lb in opaque[:4]) + (", ..." if len(opaque) > 4 else "")
        raise LogError(f"{source}: {len(opaque)} behavior(s) of this memory name no motor schema ({shown}): "
                       "they came from a log's labels and can be replayed, not executed")


def label_ids(log: RobotLog, library: BehaviorLibrary, labels: Mapping[str, str],
              specs: list[str]) -> tuple[list[int], int]:
    """The behavior id of each tick's label (and of the initial label) in a memory whose specs are ``specs``.

    A label names a behavior of the library, or is mapped to one by ``labels`` (a mapping onto a
    name the library lacks is an error naming the first tick that carries it); any other label is an
    *opaque* behavior (:func:`opaque_spec`): replayable and scoreable, not executable. When every label
    names a library behavior (a log of ours), the library's specs missing from ``specs`` are appended
    in library order first (their ids follow), as :class:`~episodic_air.agent.AIRAgent` registers
    them; opaque behaviors are appended in order of first appearance.
    """
    def resolve(label: str, where: str) -> str:
        name = labels.get(label, label)
        if name in library:
            return library[name].spec
        if label in labels:
            known = ", ".join(library.names())
            raise LogError(f"{log.source}: {where}: label {label!r} is mapped to {name!r}, "
                           f"which names no behavior (known: {known})")
        return opaque_spec(label)

    cache: dict[str, str] = {}
    for k, lb in enumerate(log.labels):
        if lb not in cache:
            cache[lb] = resolve(lb, log.where(k))
    if log.initial_label and log.initial_label not in cache:
        cache[log.initial_label] = resolve(log.initial_label, "initial behavior")
    if all(opaque_label(sp) is None for sp in cache.values()):
        for b in library:  # every behavior of the library, in its order, as AIRAgent numbers them
            if b.spec not in specs:
                specs.append(b.spec)
    for sp in cache.values():
        if sp not in specs:
            specs.append(sp)
    ids = [specs.index(cache[lb]) for lb in log.labels]
    initial = specs.index(cache[log.initial_label]) if log.initial_label else ids[0]
    return ids, initial


def library_behaviors(library: BehaviorLibrary, specs: Sequence[str]) -> dict[int, Behavior]:
    """Memory behavior id -> the library behavior with that spec (opaque or unknown ids are absent)."""
    return {i: b for i, spec in enumerate(specs) for b in library if b.spec == spec}


def build_episodes(log: RobotLog, config: AIRConfig, ids: list[int], initial: int,
                   end_reached: bool = True, library: BehaviorLibrary | None = None,
                   specs: Sequence[str] = ()) -> list[Episode]:
    """The episodes of ``log`` recorded by the episodic subsystem (select=False), in RAM. With the
    ``library`` and the memory's behavior ``specs``, AIR's own logs are recorded with an event where
    a manoeuvre ended (:func:`~episodic_air.behavior.subsystem.manoeuvre_ends`), as AIR sampled one live."""
    # Imported here, not at the top: the episodic subsystem loads numba, and the checks of a log and its
    # memory (read_log, label_ids, import_log's) come first.
    from episodic_air.episodic.subsystem import EpisodicSubsystem

    out: list[Episode] = []
    scratch = EpisodicMemory(log.m)
    for seg in log.segments(end_reached):
        if log.goal_vector is not None and log.goal_vector.shape == (log.m,):
            vector = log.goal_vector
        else:
            vector = log.readings[seg.stop]  # the perceptual goal: what the robot sensed on arrival
        goal = Goal(log.goal_name or DEFAULT_GOAL, vector)
        air = EpisodicSubsystem(config, scratch, GoalRegistry(log.m, [goal]), mu={goal.name: 1.0})
        before = len(scratch)
        seg_ids = ids[seg.start: seg.stop + 1]
        if log.convention == "air":  # AIR's own steps: the behavior selected one tick earlier; an event
            # sampled where a manoeuvre ended, as live (its triggers read the logged sonars)
            readings = log.readings[seg.start: seg.stop + 1]
            runnable = library_behaviors(library, specs) if library else {}
            ends = manoeuvre_ends(readings, [runnable.get(b) for b in seg_ids]) if library else None
            air.record(readings, [initial, *seg_ids[:-1]], reached=seg.reached, switched=ends)
        else:  # a demonstration: the label of each tick, an event forced at each switch of the label
            switched = [False] + [a != b for a, b in zip(seg_ids[1:], seg_ids[:-1], strict=True)]
            air.record(log.readings[seg.start: seg.stop + 1], seg_ids, reached=seg.reached, switched=switched)
        out.extend(scratch.episode(i) for i in range(before, len(scratch)))
    return out


def require_a_change(log: RobotLog) -> None:
    """A one-line :class:`LogError` for a held-out log whose label never changes: no switch to score
    (``replay``; ``import`` takes such a log: a drive that never switched is an episode all the same)."""
    if log.labels and all(lb == log.labels[0] for lb in log.labels):
        raise LogError(f"{log.source}: every one of its {len(log.labels)} ticks has the label "
                       f"{log.labels[0]!r}: no behavior change to score")


def import_log(log: RobotLog, memory_path: str | Path, config: AIRConfig | None = None,
               library: BehaviorLibrary | None = None, labels: Mapping[str, str] | None = None,
               end_reached: bool = True) -> ImportResult:
    """Store the episodes of ``log`` in the memory file (created if needed); all checks come first."""
    library = library or default_library()
    path = Path(memory_path)
    label_ids(log, library, labels or {}, [])  # every label resolved, before the memory is looked at
    specs: list[str] = []
    if path.exists():
        info = inspect_memory(path)  # read-only: a failure below leaves the file as it was
        if info["m"] != log.m:
            raise MemoryFileError(f"{path}: memory stores m = {info['m']} readings, the log {log.source} has {log.m}")
        specs = [info["behaviors"][i] for i in sorted(info["behaviors"])]
    known = len(specs)
    ids, initial = label_ids(log, library, labels or {}, specs)
    cfg = config_for_log(log, config)
    episodes = build_episodes(log, cfg, ids, initial, end_reached, library, specs)
    if not episodes:
        raise LogError(f"{log.source}: no ticks, no episode")
    with EpisodicMemory.open(path, log.m) as memory, memory.provenance("imported"):  # inspect's kind
        for spec in specs[known:]:
            memory.behavior_id(spec)
        assert [memory.behavior_spec(i) for i in range(len(specs))] == specs  # ids line up with the log's
        stored = [memory.append_episode(e) for e in episodes]
    return ImportResult(stored, [len(e) for e in episodes], cfg)


def episodes_equal(a: Episode, b: Episode, atol: float = 0.0) -> bool:
    """Same events (readings within ``atol``, behaviors, rewards, ticks), goal and outcome."""
    return (len(a) == len(b) and a.goal_name == b.goal_name and a.reached == b.reached
            and a.same_ticks(b) and bool(np.array_equal(a.behaviors, b.behaviors))
            and bool(np.allclose(a.observations, b.observations, rtol=0, atol=atol))
            and bool(np.allclose(a.rewards, b.rewards, rtol=0, atol=1e-12))
            and bool(np.allclose(a.goal, b.goal, rtol=0, atol=atol)))


def read_log(bag: str | None, csv_path: str | None, topics: str | None, behavior_column: str = "behavior") -> RobotLog:
    """The log named on the command line (exactly one of ``bag`` and ``csv_path``)."""
    if (bag is None) == (csv_path is None):
        raise LogError("expected exactly one of --bag BAG and --csv FILE")
    spec = load_spec(topics)
    if bag is None:
        return read_csv(str(csv_path), spec, behavior_column)
    # Imported here, not at the top: rosbags takes long to load, and only a bag needs it.
    from episodic_air.logs.bag_reader import read_bag

    return read_bag(bag, spec)


def memory_in_ram(path: str | Path) -> EpisodicMemory:
    """A copy of the memory file in RAM (same behavior ids, same episodes), for ``replay``: it never writes."""
    p = Path(path)
    if not p.exists():
        raise MemoryFileError(f"{p}: no such memory file")
    with EpisodicMemory.open(p, readonly=True, snapshot=True) as disk:  # no -wal/-shm left beside it
        ram = EpisodicMemory(disk.m)
        for i in range(len(disk.behaviors_table())):
            ram.behavior_id(disk.behavior_spec(i))
        for e in disk:
            ram.append_episode(e)
    return ram
