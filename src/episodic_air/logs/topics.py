"""The topics of a robot log and the TOML that names them (``import``/``replay --topics FILE.toml``).

One home for the topic names our bags use (:mod:`~episodic_air.logs.bag_writer` writes them, the
readers default to them) and for the user's description of somebody else's log:

.. code-block:: toml

    ranges = ["/sonar/00", "/sonar/01"]   # sensor_msgs/Range topics, in reading order ...
    scan = "/scan"                        # ... or one sensor_msgs/LaserScan (its ranges, in order)
    bumpers = "/bumpers"                  # optional: std_msgs/UInt16 bitmask or a (U)Int8MultiArray
    n_bumpers = 16                        # bits read from a UInt16 bitmask
    behavior = "/air/behavior"            # std_msgs/String: the behavior label of each tick
    goal_reached = "/air/goal_reached"    # optional std_msgs/Bool: ends an episode (reached or not)
    info = "/air/log_info"                # optional std_msgs/String (JSON): what our bags say of themselves
    convention = "demonstration"          # or "air": see RobotLog
    goal = "goal"                         # the goal's name when the log does not name one
    sensor_max = [5.0]                    # full scale per reading (one value: all); overrides the log
    sampling_sensors = [0, 7]             # readings that drive Eq 8; overrides the log (default: all)
    bumper_readings = [16, 17]            # CSV: the readings that are bumpers (0/1); a bag: its bumper topic
    [labels]                              # optional: a log's label -> a behavior of the library
    fwd = "follow_hallway"

Ticks are the messages of the behavior topic; every other topic is read at the latest message
stamped at or before the tick (zero-order hold), so topics of other rates line up.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from episodic_air.errors import EpisodicAirError

__all__ = [
    "BEHAVIOR_TOPIC",
    "BELIEF_TOPIC",
    "BUMPER_TOPIC",
    "CMD_VEL_TOPIC",
    "EVENTS_TOPIC",
    "GOAL_REACHED_TOPIC",
    "INFO_TOPIC",
    "LogError",
    "LogSpec",
    "ODOM_TOPIC",
    "TF_STATIC_TOPIC",
    "TF_TOPIC",
    "load_spec",
    "sonar_frame",
    "sonar_topic",
]

Convention = Literal["demonstration", "air"]

BUMPER_TOPIC = "/bumpers"
CMD_VEL_TOPIC = "/cmd_vel"
ODOM_TOPIC = "/odom"
TF_TOPIC = "/tf"
TF_STATIC_TOPIC = "/tf_static"
BEHAVIOR_TOPIC = "/air/behavior"
EVENTS_TOPIC = "/air/events"
BELIEF_TOPIC = "/air/belief"
GOAL_REACHED_TOPIC = "/air/goal_reached"
INFO_TOPIC = "/air/log_info"


def sonar_topic(i: int) -> str:
    """The Range topic of sonar ``i`` (ARIA order)."""
    return f"/sonar/{i:02d}"


def sonar_frame(i: int) -> str:
    """The tf frame of sonar ``i``."""
    return f"sonar_{i:02d}"


class LogError(EpisodicAirError):
    """A robot log (bag or CSV) or its topic spec cannot be used; the message names file, topic or row."""


@dataclass(frozen=True)
class LogSpec:
    """Which topics of a bag hold what (defaults: the topics our own bags write)."""

    ranges: tuple[str, ...] = tuple(sonar_topic(i) for i in range(16))
    scan: str | None = None
    bumpers: str | None = BUMPER_TOPIC
    n_bumpers: int = 16
    behavior: str = BEHAVIOR_TOPIC
    goal_reached: str | None = GOAL_REACHED_TOPIC
    info: str | None = INFO_TOPIC
    convention: Convention | None = None
    goal: str | None = None
    sensor_max: tuple[float, ...] | None = None
    sampling_sensors: tuple[int, ...] | None = None
    bumper_readings: tuple[int, ...] | None = None
    labels: dict[str, str] = field(default_factory=dict)


_KEYS = {f for f in LogSpec.__dataclass_fields__}


def _spec_from_dict(data: dict[str, Any], source: str) -> LogSpec:
    def fail(key: str, problem: str) -> LogError:
        return LogError(f"{source}: key '{key}': {problem}")

    unknown = sorted(set(data) - _KEYS)
    if unknown:
        raise fail(unknown[0], f"unknown key (known: {', '.join(sorted(_KEYS))})")
    kw: dict[str, Any] = {}
    for key, value in data.items():
        if key == "ranges":
            if not (isinstance(value, list) and value and all(isinstance(v, str) for v in value)):
                raise fail(key, f"expected a non-empty list of topic names, got {value!r}")
            kw[key] = tuple(value)
        elif key in ("scan", "bumpers", "behavior", "goal_reached", "info", "goal"):
            if not isinstance(value, str) or not value:
                raise fail(key, f"expected a topic or name (a string; \"\" is not one), got {value!r}")
            kw[key] = value
        elif key == "convention":
            if value not in ("demonstration", "air"):
                raise fail(key, f"expected 'demonstration' or 'air', got {value!r}")
            kw[key] = value
        elif key == "n_bumpers":
            if not isinstance(value, int) or isinstance(value, bool) or not 1 <= value <= 16:
                raise fail(key, f"expected an integer in [1, 16], got {value!r}")
            kw[key] = value
        elif key == "sensor_max":
            vals = [value] if isinstance(value, int | float) and not isinstance(value, bool) else value
            ok = isinstance(vals, list) and vals and all(
                isinstance(v, int | float) and not isinstance(v, bool) and v > 0 for v in vals)
            if not ok:
                raise fail(key, f"expected a positive number or a list of them, got {value!r}")
            kw[key] = tuple(float(v) for v in vals)
        elif key in ("sampling_sensors", "bumper_readings"):
            ok = isinstance(value, list) and all(isinstance(v, int) and not isinstance(v, bool) and v >= 0
                                                 for v in value)
            if not ok:
                raise fail(key, f"expected a list of reading indices >= 0, got {value!r}")
            kw[key] = tuple(value)
        elif key == "labels":
            if not isinstance(value, dict) or not all(isinstance(v, str) for v in value.values()):
                raise fail(key, f"expected a table of label = \"behavior name\", got {value!r}")
            kw[key] = dict(value)
    if "scan" in kw and "ranges" not in kw:
        kw["ranges"] = ()  # a scan replaces the default Range topics
    return LogSpec(**kw)


def load_spec(path: str | Path | None) -> LogSpec:
    """The topic spec of ``path`` (TOML), or the defaults (our own bags) for ``None``."""
    if path is None:
        return LogSpec()
    p = Path(path)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise LogError(f"{p}: topic spec not found") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise LogError(f"{p}: not valid TOML ({exc})") from None
    except OSError as exc:
        raise LogError(f"{p}: cannot read the topic spec ({exc.strerror or exc})") from None
    return _spec_from_dict(data, str(p))
