"""The configuration's size: its settings, and how many of them are departures off in both presets.

``python -m benchmarks.config_size`` prints one JSON object: ``settings`` (the leaf fields of
:class:`~episodic_air.config.AIRConfig`, per section too) and ``off_by_default``: the settings of
departures that neither the ``paper`` nor the ``default`` configuration uses -- those of the
``experimental`` section (plug-ins), and any of the departures measured and not adopted that is
still a field (:data:`DEPARTURES`, the list of the redesign issue). It reads whichever
``episodic_air`` is importable, so ``PYTHONPATH=OTHER/src python -m benchmarks.config_size`` sizes
another checkout.
"""

from __future__ import annotations

import json
from dataclasses import fields, is_dataclass
from typing import Any

from episodic_air.config import default_config, paper_config

__all__ = ["DEPARTURES", "config_size", "main"]

DEPARTURES = frozenset({
    "sampling.rms_floor", "sampling.detector", "sampling.spread_window", "sampling.spread_floor",
    "sampling.threshold", "sampling.cusum_drift", "sampling.anticipate", "sampling.predict_ticks",
    "recollection.reached_only", "matching.duration_sigma", "matching.duration_offset", "matching.duration_floor",
    "matching.duration_stay", "matching.elapsed_sigma", "matching.elapsed_floor",
    "matching.relocalise", "matching.relocalise_nats", "matching.relocalise_patience", "selection.combine",
    "recovery.redraw_share",
})
"""The departures that were measured and not adopted, by their key before they were retired.
(``matching.outlier`` was retired, then re-measured and adopted as ``likelihood.outlier``.)"""


def _leaves(obj: Any, prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for f in fields(obj):
        value = getattr(obj, f.name)
        key = f"{prefix}{f.name}"
        if is_dataclass(value):
            out.update(_leaves(value, key + "."))
        else:
            out[key] = value
    return out


def config_size() -> dict[str, Any]:
    """The figures :func:`main` prints."""
    paper, default = _leaves(paper_config()), _leaves(default_config())
    off = sorted(k for k in paper if (k.startswith("experimental.") or k in DEPARTURES) and paper[k] == default[k])
    sections: dict[str, int] = {}
    for k in paper:
        sections[k.split(".")[0]] = sections.get(k.split(".")[0], 0) + 1
    return {"settings": len(paper), "sections": sections, "off_by_default": len(off), "off_by_default_names": off}


def main() -> None:
    print(json.dumps(config_size()))


if __name__ == "__main__":
    main()
