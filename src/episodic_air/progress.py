"""Progress of long commands on stderr: a tqdm bar in a terminal, plain periodic lines in a log.

:class:`Progress` counts done units of a known total (trials, legs, demonstrations, simulated
seconds). On a terminal it is a tqdm bar; otherwise (a pipe, a log file, a test) it writes one plain
line ``DESC: DONE/TOTAL UNIT (P%), ELAPSED s, ETA s`` at most every ``every_s`` seconds and one when it
closes, so a log shows that the command is alive without filling up with carriage returns.
:class:`TimedSimulation` wraps a simulation so that a drive advances a bar by simulated seconds,
without the loop that runs it (:func:`~episodic_air.episodes.run_leg`) knowing.
"""

from __future__ import annotations

import sys
import time
from types import TracebackType
from typing import Any, TextIO

from episodic_air.robot import CONTROL_DT

__all__ = ["Progress", "TimedSimulation"]


class Progress:
    """``done`` of ``total`` units, shown on ``stream`` (default stderr) as described in the module doc."""

    def __init__(self, total: float, desc: str, unit: str = "", *, stream: TextIO | None = None,
                 every_s: float = 10.0, enabled: bool = True) -> None:
        self.total, self.desc, self.unit = float(total), desc, unit
        self.done = 0.0
        self.stream = stream if stream is not None else sys.stderr
        self.every_s = every_s
        self.enabled = enabled
        self._t0 = time.monotonic()
        self._last = self._t0
        self._bar: Any = None
        if enabled and self.stream.isatty():
            from tqdm import tqdm  # imported here, not at the top: only a terminal needs it

            self._bar = tqdm(total=self.total, desc=desc, unit=unit or "it", file=self.stream, leave=True)

    def update(self, n: float = 1.0, note: str | None = None) -> None:
        """``n`` more units done; ``note`` (e.g. a finished condition's line) is printed on a line of its own."""
        self.done = min(self.total, self.done + n)
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.update(n)
            if note:
                self._bar.write(note, file=self.stream)
            return
        if note:
            print(f"{self.desc}: {note}", file=self.stream, flush=True)
        now = time.monotonic()
        if now - self._last >= self.every_s:
            self._last = now
            self._line(now)

    def _line(self, now: float) -> None:
        elapsed = now - self._t0
        frac = self.done / self.total if self.total > 0 else 1.0
        eta = f", ETA {elapsed * (1 - frac) / frac:.0f} s" if 0.05 <= frac < 1 else ""  # too early: no guess
        unit = f" {self.unit}" if self.unit else ""
        print(f"{self.desc}: {self.done:.0f}/{self.total:.0f}{unit} ({frac:.0%}), {elapsed:.0f} s{eta}",
              file=self.stream, flush=True)

    def close(self) -> None:
        """The last line (or the bar's end)."""
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        else:
            self._line(time.monotonic())
        self.enabled = False

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()


class TimedSimulation:
    """A simulation whose every step advances ``progress`` by the simulated seconds it took.

    Everything else (``reset``, ``observation``, ``truth``, ...) is the wrapped simulation's own.
    """

    def __init__(self, sim: Any, progress: Progress) -> None:
        self._sim = sim
        self._progress = progress

    def reset(self, *args: Any, **kwargs: Any) -> Any:
        return self._sim.reset(*args, **kwargs)

    def step(self, v: float, omega: float) -> Any:
        obs = self._sim.step(v, omega)
        self._progress.update(CONTROL_DT)  # one control tick of simulated time
        return obs

    @property
    def observation(self) -> Any:
        return self._sim.observation

    @property
    def truth(self) -> Any:
        return self._sim.truth

    def __getattr__(self, name: str) -> Any:
        return getattr(self._sim, name)
