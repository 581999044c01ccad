"""Where repetitions run: in-process, a local process pool, or a Ray cluster.

A repetition is a module-level function of one picklable task (its seed and settings) that
returns a picklable result and reads no clock, so the three runners give identical results for
the same tasks; only the wall time differs. Results come back in task order.

* :class:`InProcessRunner` -- a plain loop (what the timing figures use for their measurements).
* :class:`PoolRunner` -- ``concurrent.futures.ProcessPoolExecutor`` (``--workers N``), the default.
  Each worker runs its native thread pools (OpenMP, BLAS) on one thread: N workers already use N
  cores, and scikit-learn's OpenMP trees in two workers on two cores spent most of their time spinning
  (try ``evaluate --trials 2 --controllers bc-gbt --conditions nominal`` with OMP_NUM_THREADS=2).
* :class:`RayRunner` -- ``ray`` (an optional extra, ``pip install 'episodic-air[ray]'``), imported
  only when used: ``address="auto"`` joins a running cluster, ``"HOST:PORT"`` a given head node,
  ``"local"`` starts a private local instance with ``num_cpus`` CPUs. The package must be
  installed on every node.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Protocol, TypeVar

__all__ = ["InProcessRunner", "PoolRunner", "RayRunner", "Runner", "THREAD_VARIABLES", "make_runner",
           "one_thread_per_worker"]

T = TypeVar("T")
R = TypeVar("R")


class Runner(Protocol):
    """Maps a repetition over its tasks; results in task order."""

    name: str

    def map(self, fn: Callable[[T], R], tasks: Sequence[T]) -> list[R]:
        """``[fn(t) for t in tasks]``, wherever the runner runs them."""
        ...

    def describe(self) -> str:
        """A short human-readable description (for the report)."""
        ...


class InProcessRunner:
    """Runs every task in this process, one after the other."""

    name = "in-process"

    def map(self, fn: Callable[[T], R], tasks: Sequence[T]) -> list[R]:
        """``[fn(t) for t in tasks]``."""
        return [fn(t) for t in tasks]

    def describe(self) -> str:
        """'in-process'."""
        return self.name


THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
"""The environment variables that size the native thread pools a worker's libraries start."""


def one_thread_per_worker() -> None:
    """A pool worker's start-up: its native thread pools get one thread, unless the user set their
    size. Run before the task's modules load (OpenMP and BLAS read these when they load)."""
    for name in THREAD_VARIABLES:
        os.environ.setdefault(name, "1")


class PoolRunner:
    """A local ``ProcessPoolExecutor`` of ``workers`` processes (spawned: no forked threads)."""

    name = "process-pool"

    def __init__(self, workers: int = 2) -> None:
        if workers < 1:
            raise ValueError(f"--workers: expected an integer >= 1, got {workers}")
        self.workers = workers

    def map(self, fn: Callable[[T], R], tasks: Sequence[T]) -> list[R]:
        """Run the tasks on the pool; one task is run in-process (no pool start-up for nothing)."""
        if len(tasks) <= 1 or self.workers == 1:
            return [fn(t) for t in tasks]
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=min(self.workers, len(tasks)), mp_context=ctx,
                                 initializer=one_thread_per_worker) as pool:
            return list(pool.map(fn, tasks))

    def describe(self) -> str:
        """'process-pool (N workers)'."""
        return f"{self.name} ({self.workers} workers)"


class RayRunner:
    """Tasks as Ray remote functions on a cluster (``address``) or a private local instance."""

    name = "ray"

    def __init__(self, address: str = "auto", num_cpus: int | None = None) -> None:
        self.address = address
        self.num_cpus = num_cpus
        self._ray: Any = None

    def _init(self) -> Any:
        if self._ray is not None:
            return self._ray
        try:
            import ray
        except ImportError as exc:  # pragma: no cover - depends on the extra
            raise ValueError("--ray-address needs ray: pip install 'episodic-air[ray]'") from exc
        if not ray.is_initialized():
            if self.address == "local":
                ray.init(num_cpus=self.num_cpus, include_dashboard=False, log_to_driver=False)
            else:
                ray.init(address=self.address, log_to_driver=False)
        self._ray = ray
        return ray

    def map(self, fn: Callable[[T], R], tasks: Sequence[T]) -> list[R]:
        """Submit every task, then gather the results in task order."""
        ray = self._init()
        remote = ray.remote(num_cpus=1)(fn)
        return list(ray.get([remote.remote(t) for t in tasks]))

    def shutdown(self) -> None:
        """Disconnect (and stop a private local instance)."""
        if self._ray is not None:
            self._ray.shutdown()
            self._ray = None

    def describe(self) -> str:
        """'ray (address)'."""
        return f"{self.name} ({self.address})"


def make_runner(workers: int = 2, ray_address: str | None = None) -> Runner:
    """The runner the CLI flags ask for: Ray if ``ray_address``, else a pool (in-process if 1 worker)."""
    if ray_address:
        return RayRunner(ray_address, num_cpus=workers)
    if workers == 1:
        return InProcessRunner()
    return PoolRunner(workers)
