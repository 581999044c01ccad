"""Every run as a ROS 2 bag: each topic read back with rosbags and checked against the run record."""

from __future__ import annotations

import json
import math
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore
from ruamel.yaml import YAML  # rosbags' own YAML library (no PyYAML in the install)

from episodic_air.logs.topics import sonar_topic
from episodic_air.world.pioneer import SONAR_POSES

TS = get_typestore(Stores.ROS2_HUMBLE)


def _read(path: Any) -> tuple[dict[str, list[tuple[int, Any]]], dict[str, str], Any]:
    out: dict[str, list[tuple[int, Any]]] = defaultdict(list)
    with Reader(path) as r:
        types = {c.topic: c.msgtype for c in r.connections}
        for conn, stamp, raw in r.messages():
            out[conn.topic].append((stamp, TS.deserialize_cdr(raw, conn.msgtype)))
    meta = YAML(typ="safe").load((Path(path) / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    return out, types, meta


def _yaw(q: Any) -> float:
    return 2.0 * math.atan2(q.z, q.w)


@pytest.mark.parametrize("which", ["demo", "drive"])
def test_every_topic_matches_the_run_record(runs: Any, which: str) -> None:
    rec = getattr(runs, which)
    msgs, types, meta = _read(getattr(runs, f"{which}_bag"))
    n = len(rec.readings)
    assert n == len(rec.poses) + 1  # a reached run: start reading, one per tick, the arrival reading
    readings = np.array(rec.readings)
    assert meta["version"] == 8 and meta["storage_identifier"] == "mcap"
    qos = {t["topic_metadata"]["name"]: t["topic_metadata"]["offered_qos_profiles"]
           for t in meta["topics_with_message_count"]}
    assert isinstance(qos["/tf_static"], str)  # version 8: the profiles are a YAML string
    assert YAML(typ="safe").load(qos["/tf_static"])[0]["durability"] == 1 and qos["/odom"] == ""  # transient local
    for i in range(16):
        got = msgs[sonar_topic(i)]
        assert types[sonar_topic(i)] == "sensor_msgs/msg/Range" and len(got) == n
        np.testing.assert_allclose([m.range for _, m in got], readings[:, i], rtol=0, atol=1e-6)  # float32
        assert all(m.header.frame_id == f"sonar_{i:02d}" and m.max_range == 5.0 for _, m in got)
        assert [s for s, _ in got] == [t * 100_000_000 for t in range(n)]
    bumpers = [m.data for _, m in msgs["/bumpers"]]
    naive = [sum(2**k for k in range(16) if readings[t, 16 + k] > 0.5) for t in range(n)]
    assert bumpers == naive
    twist = msgs["/cmd_vel"]
    assert len(twist) == len(rec.commands) == n - 1
    np.testing.assert_array_equal([(m.linear.x, m.angular.z) for _, m in twist], rec.commands)
    truth = [rec.start_pose, *rec.poses]
    odom = msgs["/odom"]
    assert len(odom) == n
    for (_, m), (x, y, yaw) in zip(odom, truth, strict=True):
        assert (m.pose.pose.position.x, m.pose.pose.position.y) == (x, y)
        assert abs(math.remainder(_yaw(m.pose.pose.orientation) - yaw, 2 * math.pi)) < 1e-12
    tf = msgs["/tf"]
    assert len(tf) == n
    assert [(m.transforms[0].transform.translation.x, m.transforms[0].child_frame_id) for _, m in tf] == \
        [(p[0], "base_link") for p in truth]
    (stamp, static), = msgs["/tf_static"]
    assert stamp == 0 and len(static.transforms) == 16
    for tr, (x, y, h) in zip(static.transforms, SONAR_POSES, strict=True):
        assert tr.header.frame_id == "base_link"
        assert (tr.transform.translation.x, tr.transform.translation.y) == pytest.approx((x, y), abs=1e-12)
        assert abs(math.remainder(_yaw(tr.transform.rotation) - h, 2 * math.pi)) < 1e-12
    # The ARIA table of DESIGN.md, in mm and degrees: sonar 1 is at (114, 119), heading 50.
    assert (static.transforms[1].transform.translation.x, math.degrees(_yaw(static.transforms[1].transform.rotation))) \
        == pytest.approx((0.114, 50.0))
    names = {i: b.name for i, b in runs.agent.by_id.items()}
    labels = [m.data for _, m in msgs["/air/behavior"]]
    expected = rec.log.executed if which == "demo" else [*rec.behaviors, rec.behaviors[-1]]
    assert labels == [names[b] for b in expected]
    events = [(s, json.loads(m.data)) for s, m in msgs["/air/events"]]
    sampled = [(step, d) for step, d in rec.log.decisions if d.event is not None]
    assert len(events) == len(sampled) == rec.log.events - 1  # rec.log.events also counts the arrival event
    assert [(s // 100_000_000, e["tick"], e["reason"]) for s, e in events] == \
        [(step, d.event.tick, d.event.reason) for step, d in sampled]
    beliefs = [json.loads(m.data) for _, m in msgs["/air/belief"]]
    matched = [d for _, d in rec.log.decisions if d.matches]
    assert len(beliefs) == len(matched)
    assert (len(beliefs) > 0) == (which == "drive")  # a demonstration never matches
    for b, d in zip(beliefs, matched, strict=True):
        assert [(x["episode"], x["event"], x["entropy"], x["peak"]) for x in b["matches"]] == \
            [(m.episode_id, m.event, m.entropy, m.peak) for m in d.matches]
        assert b["behavior"] == names[d.behavior]
    (stamp, done), = msgs["/air/goal_reached"]
    assert done.data is True and stamp == (n - 1) * 100_000_000
    info = json.loads(msgs["/air/log_info"][0][1].data)
    assert info["sampling_sensors"] == [0, 7, 8, 15] and info["goal"]["name"] == "room2"
    np.testing.assert_array_equal(info["goal"]["vector"], runs.agent.goal.vector)
