"""f_L, the Gaussian likelihood shared by Eq 9, 12 and 22 -- always in log space.

The paper calls f_L "a Gaussian-based likelihood function" returning the likelihood of a sample
given a measurement. We use an unnormalised Gaussian kernel per sensor,

    log k_s(x, y) = -1/2 ((x_s - y_s) / sigma_s)^2,

so that each factor lies in (0, 1]. Two forms are derived from it:

* the **similarity** in [0, 1] (Eq 9 and 22): ``exp(mean_s log k_s)``. The per-sensor mean makes
  thresholds such as theta_rho independent of the number of sensors m (a product of 32 kernels
  underflows and would make every threshold meaningless);
* the **sensor model** log p(o | e) (Eq 12): ``sum_s log k_s`` (the product of the Gaussians, as
  the paper), or the mean over sensors divided by a temperature (a departure); the whole sensor
  model is the config's ``likelihood`` section (:class:`~episodic_air.config.LikelihoodConfig`).
  With ``likelihood.outlier`` = w > 0 (a departure), each sensor's log-kernel is truncated,
  ``max(log k_s, -ln((1 - w) / w))`` (:func:`robust_log_kernel`, the hard maximum of the
  Gaussian-outlier mixture): a sensor that disagrees costs at most ln((1 - w) / w).

:class:`SensorModel` evaluates the log-likelihood of one observation against *all* stored events
with one matrix-vector product: with readings pre-scaled by 1/sigma,
``||x - o||^2 = ||x||^2 - 2 x.o + ||o||^2``, where ``||x||^2`` is cached per event. That keeps the
sensor model a single BLAS pass over the readings, the O(n) memory-bandwidth floor.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from episodic_air.config import Aggregation

__all__ = ["SensorModel", "log_kernel", "robust_cap", "robust_log_kernel", "sensor_scale", "sigma_vector", "similarity"]

FloatArray = NDArray[np.float64]


def sigma_vector(sigma: tuple[float, ...] | ArrayLike, m: int) -> FloatArray:
    """The per-sensor sigma of f_L as an (m,) array; one value is broadcast to all sensors."""
    s = np.asarray(sigma, dtype=np.float64).reshape(-1)
    if s.size == 1:
        return np.full(m, float(s[0]))
    if s.size != m:
        raise ValueError(f"likelihood.sigma: expected 1 or m={m} values, got {s.size}")
    return s


def log_kernel(sample: ArrayLike, measurement: ArrayLike, sigma: ArrayLike) -> FloatArray:
    """Per-sensor log f_L terms ``-1/2 ((x - y) / sigma)^2`` (broadcasting over leading axes)."""
    x = np.asarray(sample, dtype=np.float64)
    y = np.asarray(measurement, dtype=np.float64)
    d = (x - y) / np.asarray(sigma, dtype=np.float64)
    out: FloatArray = -0.5 * d * d
    return out


def robust_cap(outlier: float) -> float:
    """ln((1 - w) / w): the most one sensor can cost in the robust sensor model (w in (0, 1/2));
    ``inf`` for w = 0 (the Gaussian: no cap)."""
    if outlier <= 0.0:
        return math.inf
    return math.log1p(-outlier) - math.log(outlier)


def robust_log_kernel(sample: ArrayLike, measurement: ArrayLike, sigma: ArrayLike, outlier: float) -> FloatArray:
    """Per-sensor ``max(log k_s, -ln((1 - w) / w))``: the robust sensor model's log-kernel (departure).

    The truncated quadratic of robust estimation: the hard maximum of the log of the Gaussian-outlier
    mixture ``(1 - w) k_s + w`` (shifted by ln(1 - w), which every event shares), within ln 2 of it
    everywhere -- the beam model's uniform "random reading" term (Thrun, Burgard and Fox,
    *Probabilistic Robotics*, 6.3). A sonar that an unseen box blocks, or that a swerve turns into
    a side opening, costs at most ln((1 - w) / w) however far its reading is from the stored one,
    so a few such sonars cannot outvote the rest. ``w = 0`` gives :func:`log_kernel`.
    """
    return np.maximum(log_kernel(sample, measurement, sigma), -robust_cap(outlier))


def sensor_scale(m: int, aggregation: Aggregation, temperature: float) -> float:
    """The factor of the summed log-kernels in Eq 12: 1 / T (``sum``) or 1 / (m T) (``mean``)."""
    return 1.0 / ((m if aggregation == "mean" else 1) * temperature)


def similarity(sample: ArrayLike, measurement: ArrayLike, sigma: ArrayLike) -> FloatArray | float:
    """f_L as a similarity in [0, 1] (Eq 9, 22): exp of the per-sensor mean log-kernel.

    Broadcasts over leading axes: ``similarity(g_cur, goals (k, m), sigma)`` gives (k,) values.
    """
    val = np.exp(np.mean(log_kernel(sample, measurement, sigma), axis=-1))
    if np.ndim(val) == 0:
        return float(val)
    return np.asarray(val, dtype=np.float64)


class SensorModel:
    """log p(o_tau | e_q) of Eq 12 for a block of stored observations, one gemv per call.

    No copy of the readings is made: with w = 1/sigma^2,
    ``sum_s w_s (x_s - o_s)^2 = sum_s w_s x_s^2 - 2 x.(w o) + sum_s w_s o_s^2``, and only the first
    term is cached per event (n floats). The readings stay a view into the memory's arrays.

    Parameters
    ----------
    observations:
        (n, m) stored readings o_[e_q] (a view into the memory's columnar array).
    sigma:
        (m,) per-sensor sigma of f_L.
    aggregation, temperature:
        ``sum`` gives the paper's product of Gaussians; ``mean`` divides by m; both are then
        divided by ``temperature``.
    outlier:
        w of the robust per-sensor kernel (:func:`robust_log_kernel`); 0: the Gaussian, one gemv. The
        truncation is not a quadratic form, so it costs a pass over the (n, m) readings.
    """

    def __init__(
        self,
        observations: FloatArray,
        sigma: FloatArray,
        aggregation: Aggregation = "sum",
        temperature: float = 1.0,
        outlier: float = 0.0,
    ) -> None:
        obs = np.asarray(observations, dtype=np.float64)
        if obs.ndim != 2 or obs.shape[1] != sigma.shape[0]:
            raise ValueError(f"SensorModel: expected observations (n, {sigma.shape[0]}), got {obs.shape}")
        self.observations = obs
        self.weights: FloatArray = 1.0 / (sigma * sigma)
        self.sq_norms: FloatArray = (obs * obs) @ self.weights
        self.scale = sensor_scale(obs.shape[1], aggregation, temperature)
        self.factor = -0.5 * self.scale
        self.sigma = sigma
        self.outlier = outlier

    def __len__(self) -> int:
        return int(self.observations.shape[0])

    def log_likelihood(self, observation: FloatArray, out: FloatArray | None = None) -> FloatArray:
        """(n,) log p(o | e_q) for every stored event q (Eq 12, in log space)."""
        if self.outlier > 0.0:  # the robust model: truncated per sensor, no quadratic form to expand
            ll = np.sum(robust_log_kernel(self.observations, observation, self.sigma, self.outlier), axis=1, out=out)
            ll *= self.scale
            return ll
        wo = observation * self.weights
        d2 = np.subtract(self.sq_norms, 2.0 * (self.observations @ wo), out=out)
        d2 += float(observation @ wo)
        # The expansion can round a true 0 to a tiny negative number; distances are >= 0.
        np.maximum(d2, 0.0, out=d2)
        d2 *= self.factor
        return d2
