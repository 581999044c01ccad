"""validate_pioneer_observation: the gate for the Pioneer's 32 readings (16 sonar ranges, 16 bumpers)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from episodic_air.episodic.subsystem import ObservationError
from episodic_air.validation import validate_pioneer_observation


def _valid(rng: np.random.Generator) -> np.ndarray:
    return np.concatenate([rng.uniform(0.0, 5.0, 16), rng.integers(0, 2, 16).astype(float)])


def test_valid_observation_passes_unchanged() -> None:
    obs = _valid(np.random.default_rng(0))
    obs[0], obs[1] = 0.0, 5.0  # both ends of the sonar range are fine
    out = validate_pioneer_observation(list(obs))
    assert out.dtype == np.float64 and out.shape == (32,)
    np.testing.assert_array_equal(out, obs)


@pytest.mark.parametrize(
    ("index", "value", "needle"),
    [
        (3, np.nan, "finite"),
        (20, np.inf, "finite"),
        (7, -np.inf, "finite"),
        (5, -0.01, "[0, 5] m"),
        (15, 5.0001, "[0, 5] m"),
        (16, 0.5, "0 or 1"),
        (31, 2.0, "0 or 1"),
        (25, -1.0, "0 or 1"),
    ],
)
def test_bad_reading_is_named_with_expected_and_got(index: int, value: float, needle: str) -> None:
    obs = _valid(np.random.default_rng(1))
    obs[index] = value
    with pytest.raises(ObservationError) as info:
        validate_pioneer_observation(obs)
    msg = str(info.value)
    assert f"reading {index} " in msg and needle in msg and str(value) in msg and "\n" not in msg, msg
    kind = "sonar" if index < 16 else "bumper"
    assert f"{kind} {index if index < 16 else index - 16})" in msg, msg


@pytest.mark.parametrize("obs", [np.zeros(31), np.zeros(33), np.zeros((2, 16)), np.zeros(0), 3.0, "32 numbers"])
def test_wrong_length_or_shape(obs: object) -> None:
    with pytest.raises(ObservationError, match="expected 32 readings|expected 32 numbers"):
        validate_pioneer_observation(obs)  # type: ignore[arg-type]


def test_ragged_input() -> None:
    with pytest.raises(ObservationError, match="expected 32"):
        validate_pioneer_observation([[1.0, 2.0], [3.0]])  # type: ignore[list-item]


def test_observation_error_is_a_value_error() -> None:
    assert issubclass(ObservationError, ValueError)


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), index=st.integers(0, 31),
       value=st.floats(allow_nan=True, allow_infinity=True))
def test_first_bad_reading_reported_against_an_independent_rule(seed: int, index: int, value: float) -> None:
    obs = _valid(np.random.default_rng(seed))
    obs[index] = value
    ok = np.isfinite(value) and ((0.0 <= value <= 5.0) if index < 16 else value in (0.0, 1.0))
    if ok:
        np.testing.assert_array_equal(validate_pioneer_observation(obs), obs)
    else:
        with pytest.raises(ObservationError, match=f"reading {index} "):
            validate_pioneer_observation(obs)
