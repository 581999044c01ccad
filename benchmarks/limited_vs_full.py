"""How far the limited band (Eq 13, d = 1..window) is from the full transitions, on simulator episodes.

``python -m benchmarks.limited_vs_full``: two Room 8 -> Room 2 demonstrations (seed 77); the second
one's events are fed to three matchers tracking the first: limited, full, and a limited one given the
full one's prior each step. Prints the largest belief difference, per configuration and window.
Not a ``bench_`` module (``make bench`` does not run it): it measures accuracy, not speed.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from episodic_air.config import default_config, paper_config
from episodic_air.episodic.likelihood import sigma_vector
from episodic_air.episodic.matching import Chain, EventMatcher
from episodic_air.evaluation.controllers import _demonstrations
from episodic_air.routes import load_route
from episodic_air.world.maps import load_map


def main() -> None:
    office = load_map("office")
    route = load_route("room8_to_room2")
    for name, cfg in (("default", default_config()), ("paper", paper_config())):
        mem = _demonstrations(office, route, 77, 2, cfg)
        a, b = mem.episode(0), mem.episode(1)
        sigma = sigma_vector(cfg.likelihood.sigma, 32)
        chain = Chain(0, a.observations, a.behaviors)
        for window in (5, 8):
            mc = dataclasses.replace(cfg.matching, window=window)
            lim = EventMatcher(dataclasses.replace(mc, transitions="limited"), sigma)
            full = EventMatcher(dataclasses.replace(mc, transitions="full"), sigma)
            lim.track([chain])
            full.track([chain])
            drive, one_step = 0.0, 0.0
            for o, beh in zip(b.observations, b.behaviors, strict=True):
                one = EventMatcher(dataclasses.replace(mc, transitions="limited"), sigma)
                one.track([chain])
                one.set_belief(0, full.belief(0))  # the same prior as the full filter
                one.update(o, int(beh))
                lim.update(o, int(beh))
                full.update(o, int(beh))
                drive = max(drive, float(np.abs(lim.belief(0) - full.belief(0)).max()))
                one_step = max(one_step, float(np.abs(one.belief(0) - full.belief(0)).max()))
            print(f"{name} config, window {window}: max |limited - full| one step {one_step:.4f}, "
                  f"over the drive {drive:.4f}")


if __name__ == "__main__":
    main()
