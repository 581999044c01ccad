"""Where commands write: an output folder made only once every check has passed, and atomic JSON files.

A command refuses bad input before it calls :func:`out_dir`, so that a refusal leaves no folder
behind; :func:`atomic_write_json` replaces a file in one step (a temporary file, then ``os.replace``),
so that a kill leaves the old file or the new one, never half of one.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

__all__ = ["atomic_write_json", "check_out_dir", "out_dir"]


def check_out_dir(path: str | Path, option: str = "--out") -> Path:
    """``path`` as an output folder, without creating it: a ValueError naming ``option`` if it is a file."""
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise ValueError(f"{option}: {out} exists and is not a folder")
    return out


def out_dir(path: str | Path, option: str = "--out") -> Path:
    """The output folder ``path``, created with its parents (see :func:`check_out_dir`)."""
    out = check_out_dir(path, option)
    out.mkdir(parents=True, exist_ok=True)
    return out


def atomic_write_json(path: Path, data: Any, indent: int = 2) -> None:
    """Write ``data`` as JSON (with a final newline) to ``path`` in one step."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=indent) + "\n")
    os.replace(tmp, path)
