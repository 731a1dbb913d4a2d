"""The first harmonic of a sampled periodic signal (:func:`first_harmonic`): what a
harmonic-balance amplitude is compared with."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from aeroservo.errors import ModelError

__all__ = ["first_harmonic"]


def first_harmonic(t: ArrayLike, y: ArrayLike, frequency_hz: float, t_start: float,
                   t_end: float) -> tuple[float, float, float]:
    """Mean, first-harmonic amplitude and phase of ``y`` over ``[t_start, t_end]`` at
    ``frequency_hz``:

    .. math::

        \\bar y = \\frac{1}{T}\\int y\\,dt, \\qquad
        Y_1 = \\frac{2}{T}\\int (y - \\bar y)\\,e^{-i\\omega t}\\,dt, \\qquad
        y \\approx \\bar y + |Y_1|\\cos(\\omega t + \\arg Y_1),

    :math:`T = t_{end} - t_{start}` (a whole number of periods, e.g. the cycles found by
    :func:`~aeroservo.nonlinear.lco.analyze_lco`), the integrals by the trapezoidal rule on
    the samples inside the window plus the window's ends interpolated linearly. Returns
    (mean, amplitude >= 0, phase rad)."""
    tt = np.asarray(t, dtype=float)
    yy = np.asarray(y, dtype=float)
    f = float(frequency_hz)
    a, b = float(t_start), float(t_end)
    if tt.ndim != 1 or tt.shape != yy.shape or tt.size < 3:
        raise ModelError("first_harmonic: t and y must be 1-D of the same length (>= 3)")
    if not (math.isfinite(f) and f > 0.0):
        raise ModelError(f"first_harmonic: frequency_hz must be finite and > 0, got {f}")
    if not (tt[0] <= a < b <= tt[-1]):
        raise ModelError(f"first_harmonic: window [{a}, {b}] not inside [{tt[0]}, {tt[-1]}]")
    inside = (tt > a) & (tt < b)
    ts = np.concatenate([[a], tt[inside], [b]])
    ys = np.concatenate([[np.interp(a, tt, yy)], yy[inside], [np.interp(b, tt, yy)]])
    span = b - a
    mean = float(np.trapezoid(ys, ts) / span)
    w = 2.0 * math.pi * f
    y1 = 2.0 / span * np.trapezoid((ys - mean) * np.exp(-1j * w * ts), ts)
    return mean, float(abs(y1)), float(np.angle(y1))
