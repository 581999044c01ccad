"""Read a rosbag2 (MCAP or sqlite3) into a :class:`~episodic_air.logs.robot_log.RobotLog`, with ``rosbags``.

The :class:`~episodic_air.logs.topics.LogSpec` names the topics. Readings of any count and range:
``sensor_msgs/Range`` topics (each a reading, ``max_range`` its full scale) or one
``sensor_msgs/LaserScan`` (each ray a reading, ``range_max`` the full scale, NaN/inf read as
``range_max``), then the bumpers (a ``std_msgs/UInt16`` bitmask of ``n_bumpers`` bits or a
``std_msgs/(U)Int8MultiArray``, full scale 1). Ticks are the behavior topic's messages; the other
topics are held at their latest message stamped at or before each tick.

Every problem is a :class:`~episodic_air.logs.topics.LogError` naming the bag and the topic.
"""

from __future__ import annotations

import json
import math
from bisect import bisect_right
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from episodic_air.logs.robot_log import RobotLog
from episodic_air.logs.topics import LogError, LogSpec

__all__ = ["read_bag"]

_TYPESTORE = get_typestore(Stores.ROS2_HUMBLE)  # for bags without definitions; a bag's own ones win
_RANGE, _SCAN = "sensor_msgs/msg/Range", "sensor_msgs/msg/LaserScan"
_BUMPER_TYPES = ("std_msgs/msg/UInt16", "std_msgs/msg/Int8MultiArray", "std_msgs/msg/UInt8MultiArray")


def _messages(reader: AnyReader, topics: set[str], source: str) -> dict[str, list[tuple[int, Any]]]:
    conns = [c for c in reader.connections if c.topic in topics]
    out: dict[str, list[tuple[int, Any]]] = {t: [] for t in topics}
    for conn, stamp, raw in reader.messages(connections=conns):
        try:
            out[conn.topic].append((stamp, reader.deserialize(raw, conn.msgtype)))
        except Exception as exc:  # rosbags raises several kinds on a corrupt message
            raise LogError(f"{source}: topic {conn.topic}: cannot decode a {conn.msgtype} message ({exc})") from None
    for msgs in out.values():
        msgs.sort(key=lambda sm: sm[0])
    return out


def _held(msgs: list[tuple[int, Any]], ticks: list[int], source: str, topic: str) -> list[Any]:
    """The latest message at or before each tick (zero-order hold)."""
    stamps = [s for s, _ in msgs]
    out = []
    for t in ticks:
        k = bisect_right(stamps, t) - 1
        if k < 0:
            raise LogError(f"{source}: topic {topic}: no message at or before the first tick (t = {t} ns)")
        out.append(msgs[k][1])
    return out


def _range_value(msg: Any) -> float:
    r = float(msg.range)
    return float(msg.max_range) if not math.isfinite(r) else r


def read_bag(path: str | Path, spec: LogSpec | None = None) -> RobotLog:
    """The robot log recorded in the rosbag2 folder (or ``.mcap``/``.db3`` file) at ``path``."""
    spec = spec or LogSpec()
    p = Path(path)
    source = str(p)
    if not p.exists():
        raise LogError(f"{source}: no such bag")
    try:
        reader = AnyReader([p], default_typestore=_TYPESTORE)
        reader.open()
    except Exception as exc:  # rosbags: ReaderError and friends
        raise LogError(f"{source}: not a readable rosbag2 ({exc})") from None
    try:
        types = {c.topic: c.msgtype for c in reader.connections}
        wanted: dict[str, tuple[str, ...]] = {spec.behavior: ("std_msgs/msg/String",)}
        for t in spec.ranges:
            wanted[t] = (_RANGE,)
        if spec.scan:
            wanted[spec.scan] = (_SCAN,)
        if not spec.ranges and not spec.scan:
            raise LogError(f"{source}: the topic spec names no range topics and no scan")
        optional = {t: ty for t, ty in ((spec.bumpers, _BUMPER_TYPES), (spec.goal_reached, ("std_msgs/msg/Bool",)),
                                        (spec.info, ("std_msgs/msg/String",))) if t}
        for topic in wanted:
            if topic not in types:
                known = ", ".join(sorted(types)) or "none"
                raise LogError(f"{source}: topic {topic}: not in the bag (topics: {known})")
        for topic, ok in {**wanted, **{t: v for t, v in optional.items() if t in types}}.items():
            if types[topic] not in ok:
                raise LogError(f"{source}: topic {topic}: expected {' or '.join(ok)}, got {types[topic]}")
        msgs = _messages(reader, set(wanted) | {t for t in optional if t in types}, source)
    finally:
        reader.close()
    beh = msgs[spec.behavior]
    if not beh:
        raise LogError(f"{source}: topic {spec.behavior}: no messages (no ticks)")
    ticks = [s for s, _ in beh]
    labels = [str(m.data) for _, m in beh]
    columns: list[np.ndarray] = []
    full_scale: list[float] = []
    for topic in spec.ranges:
        held = _held(msgs[topic], ticks, source, topic)
        columns.append(np.array([_range_value(m) for m in held]))
        full_scale.append(float(held[0].max_range))
    if spec.scan:
        held = _held(msgs[spec.scan], ticks, source, spec.scan)
        n = len(held[0].ranges)
        for k, m in enumerate(held):
            if len(m.ranges) != n:
                raise LogError(f"{source}: topic {spec.scan}: message {k} has {len(m.ranges)} ranges, "
                               f"the first had {n} (ranges of mismatched length)")
        scan = np.array([np.asarray(m.ranges, dtype=np.float64) for m in held])
        top = np.array([float(m.range_max) for m in held])[:, None]
        scan = np.where(np.isfinite(scan), np.minimum(scan, top), top)
        columns.extend(scan.T)
        full_scale.extend([float(held[0].range_max)] * n)
    bumpers: tuple[int, ...] = ()
    if spec.bumpers and spec.bumpers in msgs:
        held = _held(msgs[spec.bumpers], ticks, source, spec.bumpers)
        if types[spec.bumpers] == "std_msgs/msg/UInt16":
            bits = np.array([[(int(m.data) >> k) & 1 for k in range(spec.n_bumpers)] for m in held], dtype=np.float64)
        else:
            n = len(held[0].data)
            for k, m in enumerate(held):
                if len(m.data) != n:
                    raise LogError(f"{source}: topic {spec.bumpers}: message {k} has {len(m.data)} bumpers, "
                                   f"the first had {n} (mismatched length)")
            bits = (np.array([np.asarray(m.data, dtype=np.float64) for m in held]) > 0).astype(np.float64)
        bumpers = tuple(range(len(columns), len(columns) + bits.shape[1]))
        columns.extend(bits.T)
        full_scale.extend([1.0] * bits.shape[1])
    readings = np.stack(columns, axis=1)
    bad = np.argwhere(~np.isfinite(readings) | (readings < 0))
    if bad.size:
        k, i = (int(v) for v in bad[0])
        raise LogError(f"{source}: tick {k}, reading {i}: {readings[k, i]} is not a range >= 0")
    ends: dict[int, bool] = {}
    if spec.goal_reached and spec.goal_reached in msgs:
        for stamp, m in msgs[spec.goal_reached]:
            k = bisect_right(ticks, stamp) - 1
            ends[max(k, 0)] = bool(m.data)
    info: dict[str, Any] = {}
    if spec.info and spec.info in msgs and msgs[spec.info]:
        try:
            info = json.loads(msgs[spec.info][0][1].data)
        except json.JSONDecodeError as exc:
            raise LogError(f"{source}: topic {spec.info}: not JSON ({exc})") from None
    goal = info.get("goal") or {}
    sensor_max = spec.sensor_max or tuple(info.get("sensor_max") or full_scale)
    sampling = spec.sampling_sensors if spec.sampling_sensors is not None else info.get("sampling_sensors")
    vector = goal.get("vector")
    return RobotLog(
        source=source,
        readings=readings,
        labels=labels,
        ends=ends,
        sensor_max=tuple(float(v) for v in sensor_max),
        sampling_sensors=None if sampling is None else tuple(int(i) for i in sampling),
        bumpers=bumpers if spec.bumper_readings is None else spec.bumper_readings,
        convention=spec.convention or info.get("convention", "demonstration"),
        initial_label=info.get("initial_behavior"),
        goal_name=spec.goal or goal.get("name"),
        goal_vector=None if vector is None else np.asarray(vector, dtype=np.float64),
        label_topic=spec.behavior,
    )
