"""Argparse types for counts, shared by the commands and the experiment scripts: a bad value is
argparse's one-line error (exit status 2) naming the option. The standard library only."""

from __future__ import annotations

import argparse

__all__ = ["nonneg_int", "positive_int"]


def _int_at_least(low: int, text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        v = low - 1
    if v < low:
        raise argparse.ArgumentTypeError(f"expected an integer >= {low}, got {text!r}")
    return v


def positive_int(text: str) -> int:
    """An argparse type: an integer >= 1."""
    return _int_at_least(1, text)


def nonneg_int(text: str) -> int:
    """An argparse type: an integer >= 0."""
    return _int_at_least(0, text)
