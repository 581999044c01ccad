"""CSV robot logs: one row per control tick, read into (and written from) a :class:`RobotLog`.

Format: a header row, then one row per tick. The behavior column (``behavior`` unless told)
holds the label of the tick (see :mod:`~episodic_air.logs.robot_log` for its convention); an
optional ``goal_reached`` column marks with 1 (or ``true``) the tick where an episode reached its
goal, 0 or empty elsewhere; an optional ``time`` column is ignored. Every other column is a
reading, in column order: ranges of any count and unit, bumpers as 0/1.

Full scales (``sampling.sensor_max``) come from the topic spec (``sensor_max``), else from the
log itself: each column's largest value (1 for a column that never leaves 0). Which readings are
bumpers (0/1, not ranges) comes from the spec's ``bumper_readings`` (default: none).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from episodic_air.logs.robot_log import RobotLog
from episodic_air.logs.topics import LogError, LogSpec

__all__ = ["GOAL_COLUMN", "TIME_COLUMN", "read_csv", "write_csv"]

GOAL_COLUMN = "goal_reached"
TIME_COLUMN = "time"
_TRUE, _FALSE = {"1", "true", "yes"}, {"", "0", "false", "no"}


def read_csv(path: str | Path, spec: LogSpec | None = None, behavior_column: str = "behavior") -> RobotLog:
    """The robot log in the CSV file at ``path``; errors name the file, the row (line) and the column."""
    spec = spec or LogSpec()
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise LogError(f"{p}: no such CSV log") from None
    except UnicodeDecodeError as exc:
        raise LogError(f"{p}: not UTF-8 text ({exc})") from None
    except OSError as exc:
        raise LogError(f"{p}: cannot read ({exc.strerror or exc})") from None
    rows = list(csv.reader(text.splitlines()))
    if not rows:
        raise LogError(f"{p}: empty file (expected a header row)")
    header = [h.strip() for h in rows[0]]
    if behavior_column not in header:
        raise LogError(f"{p}: row 1: no behavior column '{behavior_column}' (columns: {', '.join(header)})")
    b_col = header.index(behavior_column)
    g_col = header.index(GOAL_COLUMN) if GOAL_COLUMN in header else None
    skip = {b_col, g_col, header.index(TIME_COLUMN) if TIME_COLUMN in header else None}
    reading_cols = [i for i in range(len(header)) if i not in skip]
    if not reading_cols:
        raise LogError(f"{p}: row 1: no reading columns besides '{behavior_column}'")
    readings: list[list[float]] = []
    labels: list[str] = []
    ends: dict[int, bool] = {}
    lines: list[int] = []
    for line, row in enumerate(rows[1:], start=2):
        if not row or all(not c.strip() for c in row):
            continue
        if len(row) != len(header):
            raise LogError(f"{p}: row {line}: {len(row)} fields, the header has {len(header)}")
        values = []
        for i in reading_cols:
            cell = row[i].strip()
            try:
                v = float(cell)
            except ValueError:
                v = math.nan
            if not math.isfinite(v):
                raise LogError(f"{p}: row {line}, column '{header[i]}': expected a finite number, got {cell!r}")
            values.append(v)
        label = row[b_col].strip()
        if not label:
            raise LogError(f"{p}: row {line}, column '{behavior_column}': empty behavior label")
        if g_col is not None:
            mark = row[g_col].strip().lower()
            if mark not in _TRUE | _FALSE:
                raise LogError(f"{p}: row {line}, column '{GOAL_COLUMN}': expected 0 or 1, got {row[g_col]!r}")
            if mark in _TRUE:
                ends[len(labels)] = True
        readings.append(values)
        labels.append(label)
        lines.append(line)
    if not labels:
        raise LogError(f"{p}: no data rows after the header")
    arr = np.array(readings, dtype=np.float64)
    bumpers = spec.bumper_readings or ()
    bad = [i for i in bumpers if i >= arr.shape[1]]
    if bad:
        raise LogError(f"{p}: bumper_readings: reading {bad[0]} is out of range for {arr.shape[1]} readings")
    if spec.sensor_max is not None:
        scale = spec.sensor_max
    else:
        top = arr.max(axis=0)
        scale = tuple(float(v) if v > 0 else 1.0 for v in top)
    return RobotLog(
        source=str(p),
        readings=arr,
        labels=labels,
        ends=ends,
        sensor_max=tuple(scale),
        sampling_sensors=spec.sampling_sensors,
        bumpers=tuple(bumpers),
        convention=spec.convention or "demonstration",
        goal_name=spec.goal,
        rows=tuple(lines),
    )


def write_csv(path: str | Path, readings: np.ndarray, labels: Sequence[str], reached_at: int | None = None,
              columns: Sequence[str] | None = None, behavior_column: str = "behavior", digits: int = 4) -> Path:
    """Write a log in the format :func:`read_csv` reads (``reached_at``: the goal tick, if any;
    ``digits``: decimals kept, 17 significant digits for ``digits=0``: exact)."""
    arr = np.asarray(readings, dtype=np.float64)
    names = list(columns) if columns is not None else [f"r{i}" for i in range(arr.shape[1])]
    out = Path(path)
    with out.open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow([TIME_COLUMN, *names, behavior_column, GOAL_COLUMN])
        for t, (row, label) in enumerate(zip(arr, labels, strict=True)):
            cells = [repr(float(v)) if digits == 0 else f"{v:.{digits}f}".rstrip("0").rstrip(".") for v in row]
            w.writerow([f"{t * 0.1:.1f}", *cells, label,
                        1 if t == reached_at else 0])
    return out
