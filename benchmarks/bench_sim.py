"""Simulator speed: 10 Hz control ticks per second, headless, all 32 sensors read every tick.

One tick = 10 physics steps of 10 ms (one ``mj_step(..., nstep=10)`` call) + the 80 sonar rays
(rangefinders evaluated once per tick) + the bumper contacts. The robot drives the Room 8 -> Room 2
hallway with sonar noise and dropouts on, weaving so that it also meets walls.

``sim_tick_over_physics``: one tick over the bare ``mj_step(model, data, 10)`` on the same model,
the two called alternately (what the sensors, the actuators and the bookkeeping add to the physics).
"""

from __future__ import annotations

import math
import time

import mujoco
import numpy as np

from benchmarks.bench_matching import _interleaved
from episodic_air.world.maps import load_map
from episodic_air.world.noisy import simulation_with_noise
from episodic_air.world.pioneer import PHYSICS_STEPS_PER_TICK

__all__ = ["run"]


def run(ticks: int = 20_000) -> dict[str, float]:
    """Measure and return ``{"sim_ticks_per_s": ..., "sim_physics_steps_per_s": ...}``."""
    office = load_map("office")
    sim = simulation_with_noise(office, 0)
    rng = np.random.default_rng(0)
    cmds = np.stack([rng.uniform(0.0, 0.5, ticks), rng.uniform(-1.0, 1.0, ticks)], axis=1)
    sim.reset((30.0, 0.0, math.pi))
    for v, w in cmds[:200]:  # warm-up
        sim.step(v, w)
    sim.reset((30.0, 0.0, math.pi))
    t0 = time.perf_counter()
    for k in range(ticks):
        sim.step(cmds[k, 0], cmds[k, 1])
    dt = time.perf_counter() - t0
    rate = ticks / dt
    print(
        f"{ticks} ticks in {dt:.2f} s: {rate:,.0f} ticks/s ({rate * 10:,.0f} physics steps/s), "
        f"{sim.truth.collisions} collisions, {sim.truth.distance:.0f} m driven"
    )
    sim.reset((30.0, 0.0, math.pi))
    state = {"k": 0}

    def tick() -> object:
        k = state["k"] = (state["k"] + 1) % ticks
        return sim.step(cmds[k, 0], cmds[k, 1])

    t_tick, t_phys = _interleaved(tick, lambda: mujoco.mj_step(sim.model, sim.data, PHYSICS_STEPS_PER_TICK), 5_000)
    print(f"one tick {t_tick * 1e6:.0f} us, bare mj_step x10 {t_phys * 1e6:.0f} us: ratio {t_tick / t_phys:.2f}")
    return {"sim_ticks_per_s": rate, "sim_physics_steps_per_s": rate * 10, "sim_tick_us": t_tick * 1e6,
            "physics_only_tick_us": t_phys * 1e6, "sim_tick_over_physics": t_tick / t_phys}


if __name__ == "__main__":
    run()
