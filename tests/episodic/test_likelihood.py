import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from episodic_air.episodic.likelihood import SensorModel, sigma_vector, similarity


def naive_loglik(obs: np.ndarray, o: np.ndarray, sigma: np.ndarray) -> np.ndarray:
    out = np.zeros(obs.shape[0])
    for q in range(obs.shape[0]):
        out[q] = sum(-0.5 * ((obs[q, s] - o[s]) / sigma[s]) ** 2 for s in range(obs.shape[1]))
    return out


def test_sensor_model_matches_naive_sum(rng: np.random.Generator) -> None:
    obs = rng.uniform(0, 5, (40, 32))
    sigma = rng.uniform(0.2, 1.0, 32)
    o = rng.uniform(0, 5, 32)
    np.testing.assert_allclose(SensorModel(obs, sigma).log_likelihood(o), naive_loglik(obs, o, sigma), rtol=1e-11)


def test_sensor_model_mean_and_temperature(rng: np.random.Generator) -> None:
    obs = rng.uniform(0, 5, (10, 8))
    sigma = np.full(8, 0.5)
    o = obs[3] + 0.1
    got = SensorModel(obs, sigma, "mean", 0.1).log_likelihood(o)
    np.testing.assert_allclose(got, naive_loglik(obs, o, sigma) / 8 / 0.1, rtol=1e-11)


def test_exact_match_is_zero_not_negative_rounding() -> None:
    obs = np.full((3, 32), 4.999)
    got = SensorModel(obs, np.full(32, 0.05)).log_likelihood(obs[0].copy())
    assert np.all(got <= 0.0)
    np.testing.assert_allclose(got, 0.0, atol=1e-9)


def test_similarity_closed_form() -> None:
    # Two sensors, sigma 1: log kernels -0.5 and -2 -> mean -1.25.
    assert math.isclose(similarity([0.0, 0.0], [1.0, 2.0], [1.0, 1.0]), math.exp(-1.25))
    assert similarity([1.0, 2.0], [1.0, 2.0], [1.0, 1.0]) == 1.0


@settings(max_examples=50, deadline=None)
@given(
    arrays(np.float64, 32, elements=st.floats(0, 5)),
    arrays(np.float64, (4, 32), elements=st.floats(0, 5)),
)
def test_similarity_in_unit_interval(a: np.ndarray, b: np.ndarray) -> None:
    s = similarity(a, b, sigma_vector((0.05,), 32))
    assert np.all((s >= 0.0) & (s <= 1.0))


def test_robust_kernel_closed_form_and_bounds() -> None:
    from episodic_air.episodic.likelihood import robust_log_kernel

    x = np.array([0.0, 1.0, 2.0, 50.0, 1e6])
    np.testing.assert_allclose(robust_log_kernel(x, 0.0), -x)  # w = 0: the Gaussian
    w = 0.2  # the cap is ln(0.8 / 0.2) = ln 4 = 1.386...
    np.testing.assert_allclose(robust_log_kernel(x, w), [0.0, -1.0, -math.log(4.0), -math.log(4.0), -math.log(4.0)],
                               rtol=1e-15)
    # within ln 2 of the mixture it is the hard maximum of (shifted by ln(1 - w), common to all events)
    mixture = np.log((1 - w) * np.exp(-x) + w) - math.log(1 - w)
    assert np.all(robust_log_kernel(x, w) <= mixture + 1e-15)
    assert np.all(mixture - robust_log_kernel(x, w) <= math.log(2.0) + 1e-15)
    assert np.all(np.diff(robust_log_kernel(x, w)) <= 0.0)  # non-increasing, flat at the cap


def test_robust_sensor_model_matches_naive_loop(rng: np.random.Generator) -> None:
    obs = rng.uniform(0, 5, (12, 6))
    sigma = rng.uniform(0.3, 0.9, 6)
    o = rng.uniform(0, 5, 6)
    for agg, temp, w in (("sum", 1.0, 0.05), ("mean", 0.1, 0.2)):
        model = SensorModel(obs, sigma, agg, temp, w)  # type: ignore[arg-type]
        scale = 1.0 / ((6 if agg == "mean" else 1) * temp)
        cap = math.log((1 - w) / w)
        want = [-scale * sum(min(0.5 * ((obs[q, s] - o[s]) / sigma[s]) ** 2, cap) for s in range(6)) for q in range(12)]
        np.testing.assert_allclose(model.log_likelihood(o), want, rtol=1e-12)
        out = np.empty(12)
        assert model.log_likelihood(o, out=out) is out
        np.testing.assert_allclose(out, want, rtol=1e-12)
        # some readings are truncated and some not: the test sees both branches
        x = 0.5 * ((obs - o) / sigma) ** 2
        assert (x > cap).any() and (x < cap).any()


def test_one_dropout_does_not_overrule_the_other_sensors() -> None:
    """The true event with one sonar reading max range (a dropout) against a look-alike that is a
    little off on every sensor: the Gaussian picks the look-alike, the robust mixture the true event."""
    true = np.full(8, 1.0)
    look_alike = np.full(8, 1.6)
    o = true.copy()
    o[3] = 5.0  # the dropout
    obs = np.stack([true, look_alike])
    sigma = np.full(8, 0.5)
    gauss = SensorModel(obs, sigma, "mean", 0.1).log_likelihood(o)
    robust = SensorModel(obs, sigma, "mean", 0.1, 0.05).log_likelihood(o)
    assert gauss[1] > gauss[0]
    assert robust[0] > robust[1]
