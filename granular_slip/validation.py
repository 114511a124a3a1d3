"""Checks of user input, with messages that name the parameter and its allowed range."""
import math

import numpy as np


def check_range(name, value, *, low=None, high=None, low_open=False, high_open=False):
    """Return ``value`` as a finite float inside the given bounds, else raise ValueError.

    Parameters
    ----------
    name : str
        Parameter name shown in the message.
    value : float
    low, high : float or None
        Bounds; None for none.
    low_open, high_open : bool
        Whether the bound itself is excluded.
    """
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r} must be a number") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} = {value!r} must be finite")
    below = low is not None and (x <= low if low_open else x < low)
    above = high is not None and (x >= high if high_open else x > high)
    if below or above:
        raise ValueError(f"{name} = {value!r} is out of range: must be in {_interval(low, high, low_open, high_open)}")
    return x


def check_integer(name, value, *, low=None, high=None):
    """Return ``value`` as an int inside [low, high], else raise ValueError."""
    try:
        whole = not isinstance(value, bool) and int(value) == value
    except (TypeError, ValueError, OverflowError):  # None, 'abc', nan, inf
        whole = False
    if not whole:
        raise ValueError(f"{name} = {value!r} must be an integer")
    check_range(name, value, low=low, high=high)
    return int(value)


def check_choice(name, value, choices):
    """Return ``value`` if it is one of ``choices``, else raise ValueError."""
    if value not in choices:
        raise ValueError(f"{name} = {value!r} must be one of {', '.join(map(repr, choices))}")
    return value


def check_vector(name, value):
    """Return ``value`` as a finite float array of shape (2,), else raise ValueError."""
    v = np.asarray(value, dtype=np.float64)
    if v.shape != (2,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{name} = {value!r} must be two finite numbers")
    return v


def _interval(low, high, low_open, high_open):
    left = "(" if low_open or low is None else "["
    right = ")" if high_open or high is None else "]"
    return f"{left}{'-inf' if low is None else low}, {'inf' if high is None else high}{right}"
