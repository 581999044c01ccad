"""Start-up of the command line: ``episodic-air --help`` against a bare ``python -c pass``.

Both are started as fresh processes, alternately, ``ROUNDS`` times; each figure is the fastest of its
runs (the least disturbed by the machine's other work), and the target is on their ratio. ``--help``
builds every command's parser; it must load no numba, MuJoCo, matplotlib, scikit-learn or Ray
(``tests/test_cli.py`` checks the modules themselves).
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

__all__ = ["ROUNDS", "run"]

ROUNDS = 15


def _seconds(argv: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(argv, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def run() -> dict[str, float]:
    """``startup_help_ms``, ``startup_python_ms`` and their ratio ``startup_help_over_python``."""
    cli = str(Path(sys.executable).with_name("episodic-air"))
    bare, helped = [], []
    for _ in range(ROUNDS):
        bare.append(_seconds([sys.executable, "-c", "pass"]))
        helped.append(_seconds([cli, "--help"]))
    fig = {"startup_help_ms": min(helped) * 1e3, "startup_python_ms": min(bare) * 1e3}
    fig["startup_help_over_python"] = fig["startup_help_ms"] / fig["startup_python_ms"]
    print(f"episodic-air --help {fig['startup_help_ms']:.1f} ms, python -c pass {fig['startup_python_ms']:.1f} ms: "
          f"{fig['startup_help_over_python']:.2f}x")
    return fig


if __name__ == "__main__":
    run()
