"""Time histories as CSV: one writer for every command that writes them.

The file has a header row of ``<signal>_<unit>`` column names (``t_s`` first; units written
without spaces, ``/`` as ``per`` and ``^`` dropped, e.g. ``roll_rate_radpers``,
``HM_aileron_right_Nm``) and one row per sample, every value with all its digits
(``repr``), so that a file reads back to the same floats. Angles (units starting with
``rad``) may be written in degrees (``angles="deg"``: the values and the unit change
together). The file is written atomically (:mod:`aeroservo.io.atomic`).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from aeroservo.errors import ModelError
from aeroservo.io.atomic import write_text_atomic

__all__ = ["column_name", "time_series_csv", "write_time_series"]


def column_name(signal: str, unit: str) -> str:
    """The CSV column name of ``signal`` in ``unit``."""
    return f"{signal}_{unit.replace(' ', '').replace('/', 'per').replace('^', '')}"


def time_series_csv(t: np.ndarray, signals: Mapping[str, np.ndarray],
                    units: Mapping[str, str], *, angles: str = "rad") -> str:
    """The CSV text of time history ``t`` (s) with ``signals`` in SI ``units`` (every signal
    needs one); ``angles``: ``"rad"`` or ``"deg"`` for signals whose unit starts with rad."""
    if angles not in ("rad", "deg"):
        raise ModelError(f"angles {angles!r}: expected 'rad' or 'deg'")
    t = np.asarray(t, dtype=float)
    heads, cols = ["t_s"], [t]
    for name, y in signals.items():
        if name not in units:
            raise ModelError(f"time series: no unit for signal {name!r}")
        unit = units[name]
        y = np.asarray(y, dtype=float)
        if y.shape != t.shape:
            raise ModelError(f"time series: signal {name!r} has {y.size} samples for "
                             f"{t.size} times")
        if angles == "deg" and unit.startswith("rad"):
            y = np.degrees(y)
            unit = "deg" + unit[3:]
        heads.append(column_name(name, unit))
        cols.append(y)
    data = np.column_stack(cols)
    lines = [",".join(heads)]
    lines += [",".join(repr(float(v)) for v in row) for row in data]
    return "\n".join(lines) + "\n"


def write_time_series(path: str | os.PathLike[str], t: np.ndarray,
                      signals: Mapping[str, np.ndarray], units: Mapping[str, str], *,
                      angles: str = "rad") -> Path:
    """Write :func:`time_series_csv` to ``path`` atomically; returns the path."""
    text = time_series_csv(t, signals, units, angles=angles)
    write_text_atomic(path, text)
    return Path(path)
