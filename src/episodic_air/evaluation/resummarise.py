"""Re-summarise a stored ``evaluation.json`` from its own trial rows, and redraw its picture.

An evaluation's ``conditions`` block is a pure function of its ``trials`` rows
(:func:`~episodic_air.evaluation.evaluate.summarise`), so a change in how rows are summarised reaches a
committed result without running a trial: ``python -m episodic_air.evaluation.resummarise FILE...``
rewrites each FILE's ``conditions`` and ``settings.intervals`` (the rows and every other field untouched)
and draws its picture beside it, FILE with ``.png`` (:func:`~episodic_air.evaluation.picture.plot`;
``--no-picture`` for a result that has none).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from episodic_air.evaluation.evaluate import INTERVALS_NOTE, summarise
from episodic_air.evaluation.picture import plot

__all__ = ["main", "resummarised", "resummarise"]

_TRIAL_FIELDS = ("condition", "controller", "success", "path_length_m", "shortest_path_m", "time_s",
                 "matching_us_median")


def resummarised(result: Any, where: str) -> dict[str, Any]:
    """``result`` (a loaded ``evaluation.json``) with its summary recomputed from its ``trials`` rows.

    Raises ``ValueError`` (one line naming ``where``, the row and the field) on a result without rows or a
    row without a field the summary reads.
    """
    if not isinstance(result, dict) or not isinstance(result.get("trials"), list) or not result["trials"]:
        raise ValueError(f"{where}: expected an object with a non-empty 'trials' list")
    for i, row in enumerate(result["trials"]):
        missing = [f for f in _TRIAL_FIELDS if not isinstance(row, dict) or f not in row]
        if missing:
            raise ValueError(f"{where}: trials[{i}]: missing {', '.join(missing)}")
        if row["success"] and not (isinstance(row["shortest_path_m"], int | float) and row["shortest_path_m"] > 0):
            raise ValueError(f"{where}: trials[{i}].shortest_path_m: expected a number > 0, got "
                             f"{row['shortest_path_m']!r}")
    out = dict(result)
    out["conditions"] = summarise(result["trials"])
    if isinstance(out.get("settings"), dict):
        out["settings"] = {**out["settings"], "intervals": INTERVALS_NOTE}
    return out


def resummarise(path: Path, picture: bool = True) -> dict[str, Any]:
    """Rewrite ``path`` (an ``evaluation.json``) with :func:`resummarised`; with ``picture``, draw its ``.png``.

    Nothing is written when the file cannot be read or its rows are incomplete (``OSError``/``ValueError``).
    """
    result = resummarised(json.loads(path.read_text(encoding="utf-8")), str(path))
    _write(path, result, picture)
    return result


def _write(path: Path, result: dict[str, Any], picture: bool) -> None:
    """Write ``result`` to ``path`` as :func:`~episodic_air.evaluation.evaluate.evaluate` does, and its picture."""
    path.write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    if picture:
        plot(result, path.with_suffix(".png"))


def main(argv: Sequence[str] | None = None) -> int:
    """Re-summarise each FILE in place and redraw its picture; a bad FILE is one line and exit status 2."""
    ap = argparse.ArgumentParser(prog="python -m episodic_air.evaluation.resummarise", description=main.__doc__)
    ap.add_argument("files", type=Path, nargs="+", help="evaluation.json files")
    ap.add_argument("--no-picture", action="store_true", help="rewrite the JSON only, draw no picture")
    args = ap.parse_args(argv)
    loaded = []
    for f in args.files:  # check every file before writing any
        try:
            loaded.append((f, resummarised(json.loads(f.read_text(encoding="utf-8")), str(f))))
        except (OSError, ValueError) as exc:  # json.JSONDecodeError is a ValueError
            msg = str(exc)
            print(f"resummarise: {msg if msg.startswith(str(f)) else f'{f}: {msg}'}", file=sys.stderr)
            return 2
    for f, result in loaded:
        _write(f, result, not args.no_picture)
        print(f"wrote {f}" + ("" if args.no_picture else f", {f.with_suffix('.png')}"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
