"""Input checks that name the offending field and the allowed range."""
import math
import numbers


def require_number(name, value):
    """``value`` as a float; ValueError naming ``name`` unless it is a finite real number (not a bool)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        raise ValueError(f"{name}: must be a finite number (got {value!r})")
    return float(value)


def require_positive(name, value, allow_zero=False, hi=1e16, lo=0.0):
    """A finite number in (lo, hi] (or [0, hi] with allow_zero); the bounds keep the numerics in range."""
    value = require_number(name, value)
    too_low = value < lo if lo > 0 else (value < 0 or (value == 0 and not allow_zero))
    if too_low or value > hi:
        low = f"[{lo:g}" if lo > 0 else ("[0" if allow_zero else "(0")
        raise ValueError(f"{name}: must be in {low}, {hi:g}] (got {value:g})")
    return value


def require_range(name, value, lo, hi, open_=False):
    value = require_number(name, value)
    inside = lo < value < hi if open_ else lo <= value <= hi
    if not inside:
        brackets = "()" if open_ else "[]"
        raise ValueError(f"{name}: must be in {brackets[0]}{lo:g}, {hi:g}{brackets[1]} (got {value:g})")
    return value


def require_choice(name, value, choices):
    if value not in choices:
        allowed = ", ".join(repr(c) for c in choices)
        raise ValueError(f"{name}: must be one of {allowed} (got {value!r})")
    return value


def require_int(name, value, lo, hi):
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name}: must be a whole number (got {value!r})")
    if not lo <= value <= hi:
        raise ValueError(f"{name}: must be in [{lo}, {hi}] (got {value})")
    return int(value)


def require_folder(option, path):
    """The rule of every file a command writes: its folder must exist (nothing is created on the way).

    Raises ValueError naming the option, the path and the missing folder (or the folder that is not one).
    """
    import os
    folder = os.path.dirname(os.path.abspath(os.fspath(path)))
    if not os.path.isdir(folder):
        what = "is not a folder" if os.path.exists(folder) else "does not exist"
        raise ValueError(f"{option} {os.fspath(path)}: the folder {folder} {what}")
    return path
