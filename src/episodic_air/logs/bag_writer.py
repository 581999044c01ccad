"""Every run as a ROS 2 bag (rosbag2, MCAP storage, metadata version 8), written with ``rosbags``.

:func:`write_run_bag` turns an :class:`~episodic_air.agent.RunRecord` into a bag that ``ros2 bag``,
Foxglove or ``rosbags`` read. One message set per control tick t (stamp t x 0.1 s, from 0):

============================  ==========================  ====================================================
topic                         type                        content
============================  ==========================  ====================================================
``/sonar/00`` .. ``/sonar/15``  sensor_msgs/msg/Range       reading t of each sonar (frame ``sonar_NN``, 0-5 m, 15 deg)
``/bumpers``                  std_msgs/msg/UInt16         the 16 bumper sectors, bit k = sector k pressed
``/cmd_vel``                  geometry_msgs/msg/Twist     (v, omega) sent at tick t (none on the arrival tick)
``/odom``                     nav_msgs/msg/Odometry       ground-truth pose at reading t (``map`` -> ``base_link``)
``/tf``                       tf2_msgs/msg/TFMessage      the same pose as a transform
``/tf_static``                tf2_msgs/msg/TFMessage      once: ``base_link`` -> each ``sonar_NN`` (ARIA poses)
``/air/behavior``             std_msgs/msg/String         the behavior label of tick t (see RobotLog conventions)
``/air/events``               std_msgs/msg/String (JSON)  each sampled event: tick, reason, RMS, reward
``/air/belief``               std_msgs/msg/String (JSON)  at each matching: per recalled episode the matched
                                                          event, argmax, entropy, peak; the chosen behavior
``/air/goal_reached``         std_msgs/msg/Bool           once, at the last tick: reached (true) or given up
``/air/log_info``             std_msgs/msg/String (JSON)  once: convention, goal, sensor ranges, sampling sensors
============================  ==========================  ====================================================

No standard message holds an event or a belief, so those are JSON in a String (documented keys).
Ranges are float32 on the wire (the Range message), everything else float64.
"""

from __future__ import annotations

import json
import math
import shutil
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Literal

import numpy as np
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from episodic_air.episodes import RunRecord
from episodic_air.logs.topics import (
    BEHAVIOR_TOPIC,
    BELIEF_TOPIC,
    BUMPER_TOPIC,
    CMD_VEL_TOPIC,
    EVENTS_TOPIC,
    GOAL_REACHED_TOPIC,
    INFO_TOPIC,
    ODOM_TOPIC,
    TF_STATIC_TOPIC,
    TF_TOPIC,
    sonar_frame,
    sonar_topic,
)
from episodic_air.world.pioneer import (
    CONTROL_DT,
    N_SONARS,
    SONAR_BEAM_WIDTH,
    SONAR_HEIGHT,
    SONAR_MAX_RANGE,
    SONAR_POSES,
)

__all__ = ["BAG_VERSION", "TYPESTORE", "bag_stamp_ns", "bumper_mask", "write_agent_bag", "write_run_bag"]

BAG_VERSION: Literal[8, 9] = 8
"""rosbag2 metadata version written: 8 keeps ``offered_qos_profiles`` a string, as Humble/Iron parse it
(version 9 made it a YAML list, which readers before Jazzy reject)."""
TYPESTORE = get_typestore(Stores.ROS2_HUMBLE)
"""Message definitions (Humble's; Range, Twist, Odometry, TFMessage are unchanged since)."""
MAP_FRAME, BASE_FRAME = "map", "base_link"
ULTRASOUND = 0  # sensor_msgs/Range radiation_type
_FOREVER = QosTime(2147483647, 4294967295)  # what rclcpp records for an infinite duration
LATCHED = Qos(QosHistory.KEEP_LAST, 1, QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL, _FOREVER, _FOREVER,
              QosLiveliness.AUTOMATIC, _FOREVER, False)
"""The QoS offered on the once-only topics (``/tf_static``, ``/air/log_info``): transient local, as a tf
static broadcaster's, so ``ros2 bag play`` gives them to subscribers that join late."""


def bag_stamp_ns(tick: int) -> int:
    """The bag time of control tick ``tick`` (ns): ticks are 0.1 s apart from time 0."""
    return int(round(tick * CONTROL_DT * 1e9))


def _msg(name: str, **fields: Any) -> Any:
    return TYPESTORE.types[name](**fields)


def _header(tick: int, frame: str) -> Any:
    ns = bag_stamp_ns(tick)
    stamp = _msg("builtin_interfaces/msg/Time", sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)
    return _msg("std_msgs/msg/Header", stamp=stamp, frame_id=frame)


def _quaternion(yaw: float) -> Any:
    return _msg("geometry_msgs/msg/Quaternion", x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))


def _vector(x: float = 0.0, y: float = 0.0, z: float = 0.0) -> Any:
    return _msg("geometry_msgs/msg/Vector3", x=float(x), y=float(y), z=float(z))


def _transform(tick: int, parent: str, child: str, x: float, y: float, z: float, yaw: float) -> Any:
    tf = _msg("geometry_msgs/msg/Transform", translation=_vector(x, y, z), rotation=_quaternion(yaw))
    return _msg("geometry_msgs/msg/TransformStamped", header=_header(tick, parent), child_frame_id=child, transform=tf)


def _odometry(tick: int, pose: tuple[float, float, float]) -> Any:
    x, y, yaw = pose
    point = _msg("geometry_msgs/msg/Point", x=float(x), y=float(y), z=0.0)
    p = _msg("geometry_msgs/msg/PoseWithCovariance", pose=_msg("geometry_msgs/msg/Pose", position=point,
             orientation=_quaternion(yaw)), covariance=np.zeros(36))
    twist = _msg("geometry_msgs/msg/Twist", linear=_vector(), angular=_vector())
    t = _msg("geometry_msgs/msg/TwistWithCovariance", twist=twist, covariance=np.zeros(36))
    return _msg("nav_msgs/msg/Odometry", header=_header(tick, MAP_FRAME), child_frame_id=BASE_FRAME, pose=p, twist=t)


def _string(payload: Any) -> Any:
    text = payload if isinstance(payload, str) else json.dumps(payload, separators=(",", ":"))
    return _msg("std_msgs/msg/String", data=text)


def bumper_mask(bumpers: Sequence[float] | np.ndarray) -> int:
    """The 16 bumper readings as a bitmask: bit k set when sector k is pressed (> 0.5)."""
    return sum(1 << k for k, b in enumerate(bumpers) if b > 0.5)


def _labels(record: RunRecord, names: Mapping[int, str], convention: str) -> list[str]:
    """The behavior label of each step tick under ``convention`` (see RobotLog)."""
    if convention == "demonstration":
        ids = record.log.executed
    else:  # AIR's selection; the arrival tick selects nothing and keeps the last one
        ids = [record.behaviors[t] if t < len(record.behaviors) else record.log.executed[t]
               for t in range(len(record.readings))]
    return [names[int(b)] for b in ids]


def write_run_bag(
    path: str | Path,
    record: RunRecord,
    names: Mapping[int, str],
    *,
    convention: str = "air",
    goal: tuple[str, Sequence[float]] | None = None,
    sensor_max: Sequence[float] = (SONAR_MAX_RANGE,) * N_SONARS + (1.0,) * N_SONARS,
    sampling_sensors: Sequence[int] = (),
    overwrite: bool = True,
) -> Path:
    """Write ``record`` as a rosbag2 folder at ``path`` (MCAP); returns ``path``.

    ``names``: behavior id -> label (a name of the behavior library). ``convention``: ``"air"`` for
    AIR's own drive, ``"demonstration"`` for a demonstrated run (what ``/air/behavior`` means).
    ``goal``: the goal's name and perceptual vector, stored in ``/air/log_info`` with the sensor
    ranges and the sampling sensors, so that an import rebuilds the same episodes.
    """
    if convention not in ("air", "demonstration"):
        raise ValueError(f"write_run_bag: convention: expected 'air' or 'demonstration', got {convention!r}")
    if not record.readings or record.start_pose is None:
        raise ValueError("write_run_bag: the run record has no per-tick readings (not recorded by AIRAgent._run?)")
    out = Path(path)
    if out.exists():
        if not overwrite:
            raise ValueError(f"{out}: exists")
        shutil.rmtree(out) if out.is_dir() else out.unlink()
    out.parent.mkdir(parents=True, exist_ok=True)
    labels = _labels(record, names, convention)
    n_steps = len(record.readings)
    ts = TYPESTORE
    with Writer(out, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP) as w:
        conns: dict[str, Any] = {}

        def put(topic: str, msgtype: str, tick: int, msg: Any, latched: bool = False) -> None:
            if topic not in conns:
                conns[topic] = w.add_connection(topic, msgtype, typestore=ts,
                                                offered_qos_profiles=[LATCHED] if latched else ())
            w.write(conns[topic], bag_stamp_ns(tick), ts.serialize_cdr(msg, msgtype))

        info = {
            "robot": "pioneer-2dx (episodic-air simulator)",
            "convention": convention,
            "initial_behavior": names[int(record.log.executed[0])],
            "goal": None if goal is None else {"name": goal[0], "vector": [float(v) for v in goal[1]]},
            "sensor_max": [float(v) for v in sensor_max],
            "sampling_sensors": [int(i) for i in sampling_sensors],
            "readings": [sonar_topic(i) for i in range(N_SONARS)] + [f"{BUMPER_TOPIC}[{k}]" for k in range(16)],
        }
        put(INFO_TOPIC, "std_msgs/msg/String", 0, _string(info), latched=True)
        statics = [_transform(0, BASE_FRAME, sonar_frame(i), float(x), float(y), SONAR_HEIGHT, float(h))
                   for i, (x, y, h) in enumerate(SONAR_POSES)]
        put(TF_STATIC_TOPIC, "tf2_msgs/msg/TFMessage", 0, _msg("tf2_msgs/msg/TFMessage", transforms=statics),
            latched=True)
        for t in range(n_steps):
            o = np.asarray(record.readings[t], dtype=np.float64)
            for i in range(N_SONARS):
                put(sonar_topic(i), "sensor_msgs/msg/Range", t, _msg(
                    "sensor_msgs/msg/Range", header=_header(t, sonar_frame(i)), radiation_type=ULTRASOUND,
                    field_of_view=float(SONAR_BEAM_WIDTH), min_range=0.0, max_range=float(SONAR_MAX_RANGE),
                    range=float(o[i])))
            put(BUMPER_TOPIC, "std_msgs/msg/UInt16", t, _msg("std_msgs/msg/UInt16", data=bumper_mask(o[N_SONARS:])))
            pose = record.pose_at_reading(t)
            put(ODOM_TOPIC, "nav_msgs/msg/Odometry", t, _odometry(t, pose))
            put(TF_TOPIC, "tf2_msgs/msg/TFMessage", t, _msg("tf2_msgs/msg/TFMessage", transforms=[
                _transform(t, MAP_FRAME, BASE_FRAME, pose[0], pose[1], 0.0, pose[2])]))
            put(BEHAVIOR_TOPIC, "std_msgs/msg/String", t, _string(labels[t]))
            if t < len(record.commands):
                v, om = record.commands[t]
                put(CMD_VEL_TOPIC, "geometry_msgs/msg/Twist", t,
                    _msg("geometry_msgs/msg/Twist", linear=_vector(v), angular=_vector(z=om)))
        for step, d in record.log.decisions:
            if d.event is not None:
                put(EVENTS_TOPIC, "std_msgs/msg/String", step, _string({
                    "tick": d.event.tick, "reason": d.event.reason, "rms": d.event.rms, "reward": d.reward}))
            if d.matches:
                put(BELIEF_TOPIC, "std_msgs/msg/String", step, _string({
                    "tick": step,
                    "matches": [{"episode": m.episode_id, "event": m.event, "argmax": m.argmax,
                                 "entropy": m.entropy, "peak": m.peak, "matched": m.matched} for m in d.matches],
                    "behavior": names[int(d.behavior)],
                    "fallback": bool(d.selection.fallback) if d.selection is not None else False}))
        put(GOAL_REACHED_TOPIC, "std_msgs/msg/Bool", n_steps - 1, _msg("std_msgs/msg/Bool", data=bool(record.success)))
    return out


def write_agent_bag(path: str | Path, agent: Any, record: RunRecord, convention: str = "air") -> Path:
    """:func:`write_run_bag` with the labels, goal and sensors of the :class:`~episodic_air.agent.AIRAgent`
    that made ``record`` (what ``demo``, ``run``, ``errands`` and ``evaluate --record`` call)."""
    cfg = agent.episodic.config.sampling
    names = {i: b.name for i, b in agent.by_id.items()}
    return write_run_bag(path, record, names, convention=convention, goal=(agent.goal.name, agent.goal.vector),
                         sensor_max=cfg.sensor_max, sampling_sensors=cfg.sensors)
