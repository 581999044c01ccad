"""Start-up of the command line: ``--help``, two commands' ``--help`` and a refusal, against a bare ``python -c pass``.

Every case is started as a fresh process, all of them in turn, ``ROUNDS`` times; each figure is the fastest
of its runs (the least disturbed by the machine's other work), and each target is on its ratio to the bare
interpreter. ``--help`` builds every command's parser; ``import --help`` and ``replay --help`` are the
commands whose options once lived in their library modules; the refusal is ``train`` to a room the map
does not have, refused after parsing. None may load numba, MuJoCo, matplotlib, scikit-learn or Ray
(``tests/test_cli.py`` checks the modules themselves); the refusal loads numpy and the light modules.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

__all__ = ["CASES", "ROUNDS", "run"]

ROUNDS = 15
CASES = {  # figure prefix -> (what is printed, the arguments of episodic-air, the exit status expected)
    "startup_help": ("episodic-air --help", ["--help"], 0),
    "startup_import_help": ("episodic-air import --help", ["import", "--help"], 0),
    "startup_replay_help": ("episodic-air replay --help", ["replay", "--help"], 0),
    "startup_refusal": ("episodic-air train --map office --from 99 --to 2 (refused)",
                        ["train", "--memory", "m.sqlite", "--map", "office", "--from", "99", "--to", "2"], 2),
}


def _seconds(argv: list[str], cwd: str, status: int = 0) -> float:
    t0 = time.perf_counter()
    done = subprocess.run(argv, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    elapsed = time.perf_counter() - t0
    if done.returncode != status:
        raise RuntimeError(f"{' '.join(argv)}: exit status {done.returncode}, expected {status}")
    return elapsed


def run() -> dict[str, float]:
    """``startup_python_ms``; for each case of :data:`CASES` its ``*_ms`` and ``*_over_python``."""
    cli = str(Path(sys.executable).with_name("episodic-air"))
    times: dict[str, list[float]] = {"startup_python": [], **{k: [] for k in CASES}}
    with tempfile.TemporaryDirectory() as scratch:  # where the refusal would have put its memory file
        for _ in range(ROUNDS):
            times["startup_python"].append(_seconds([sys.executable, "-c", "pass"], scratch))
            for key, (_, args, status) in CASES.items():
                times[key].append(_seconds([cli, *args], scratch, status))
    fig = {f"{key}_ms": min(t) * 1e3 for key, t in times.items()}
    bare = fig["startup_python_ms"]
    for key, (what, _, _) in CASES.items():
        fig[f"{key}_over_python"] = fig[f"{key}_ms"] / bare
        print(f"{what}: {fig[f'{key}_over_python']:.2f}x ({fig[f'{key}_ms']:.1f} ms; python -c pass {bare:.1f} ms)")
    return fig


if __name__ == "__main__":
    run()
