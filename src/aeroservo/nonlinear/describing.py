"""Dual-input describing functions of the piecewise-linear elements.

For an element :math:`u = f(s)` (:mod:`aeroservo.nonlinear.elements`) driven by a biased
sinusoid

.. math::

    s(\\theta) = b + a\\sin\\theta, \\qquad a \\ge 0,

the force is periodic in :math:`\\theta`; its mean and first harmonic are

.. math::

    F_0(a, b) = \\frac{1}{2\\pi}\\int_0^{2\\pi} f(b + a\\sin\\theta)\\,d\\theta, \\qquad
    F_1(a, b) = \\frac{1}{\\pi}\\int_0^{2\\pi} f(b + a\\sin\\theta)\\sin\\theta\\,d\\theta,

and the cosine coefficient vanishes (:math:`f` is single valued: the integrand of the cosine
coefficient is odd about :math:`\\theta = \\pi/2`). So
:math:`u \\approx F_0 + F_1 \\sin\\theta = F_0 + N_1 (s - b)` with the first-harmonic gain
:math:`N_1 = F_1/a` (the *dual-input describing function*, Gelb & Vander Velde [1]_, ch. 5;
the bias describing function is :math:`F_0`). In complex form, for
:math:`s = b + \\operatorname{Re}(S e^{i\\omega t})`, :math:`|S| = a`, the force is
:math:`u \\approx F_0 + \\operatorname{Re}(N_1 S e^{i\\omega t})`.

Closed form by segments
-----------------------
A continuous piecewise-linear law with breakpoints :math:`\\beta_i`, slopes :math:`K_r` and
slope jumps :math:`\\Delta K_i = K_i - K_{i-1}` is, about the region :math:`r` holding
:math:`b` (a breakpoint belongs to the region above it),

.. math::

    f(s) = K_r s + c_r + \\sum_{\\beta_i > b} \\Delta K_i\\,(s - \\beta_i)_+
                     + \\sum_{\\beta_i \\le b} \\Delta K_i\\,(\\beta_i - s)_+ ,

each ramp reaching towards the far side of the bias; with :math:`d_i = -|b - \\beta_i| \\le 0`
and :math:`\\sigma_i = +1` above, :math:`-1` below (:math:`d_i = \\sigma_i(b - \\beta_i)`),
the ramp term is
:math:`\\Delta K_i (d_i + a\\sin\\theta')_+` with :math:`\\theta' = \\theta` above and
:math:`\\theta + \\pi` below. For the unit ramp :math:`(d + a\\sin\\theta)_+` and
:math:`x = d/a`, :math:`|x| < 1` (it is 0 for :math:`x \\le -1`, :math:`d + a\\sin\\theta`
for :math:`x \\ge 1`), integration over :math:`\\theta \\in (-\\arcsin x, \\pi + \\arcsin x)`
gives

.. math::

    R_0 = \\frac{d}{2} + \\frac{d\\arcsin x + a\\sqrt{1 - x^2}}{\\pi}, \\qquad
    R_1 = \\frac{a}{2} + \\frac{a\\arcsin x + d\\sqrt{1 - x^2}}{\\pi},

with the derivatives :math:`\\partial R_0/\\partial d = 1/2 + \\arcsin(x)/\\pi`,
:math:`\\partial R_0/\\partial a = \\sqrt{1 - x^2}/\\pi`,
:math:`\\partial R_1/\\partial d = 2\\sqrt{1 - x^2}/\\pi`,
:math:`\\partial R_1/\\partial a = 1/2 + (\\arcsin x - x\\sqrt{1 - x^2})/\\pi`
(continuous at :math:`|x| = 1`: :math:`F_0, F_1` are continuously differentiable for
:math:`a > 0`). Hence

.. math::

    F_0 = K_r b + c_r + \\sum_i \\Delta K_i R_0(a, d_i), \\qquad
    F_1 = K_r a + \\sum_i \\sigma_i \\Delta K_i R_1(a, d_i), \\qquad
    N_1 = K_r + \\sum_i \\sigma_i \\Delta K_i\\, g_1(d_i/a),

:math:`g_1(x) = R_1/a`. Breakpoints out of reach (:math:`|b - \\beta_i| \\ge a`) contribute
exactly nothing, so the result is exact in floating point far from them. For the symmetric
free play (:math:`b = 0`, gap :math:`\\delta`, stiffness :math:`k`) this is the classical
:math:`N_1 = -k[1 - (2/\\pi)(\\arcsin x + x\\sqrt{1 - x^2})]`, :math:`x = \\delta/a`.

The limit :math:`a \\to 0` is the local slope, :math:`N_1 = K_r` (the mean of the two slopes
when :math:`b` sits exactly on a breakpoint), :math:`F_0 = f(b)`.

References
----------
.. [1] A. Gelb and W. E. Vander Velde, *Multiple-Input Describing Functions and Nonlinear
   System Design*, McGraw-Hill, 1968 (ch. 5, the two-sinusoid/bias-plus-sinusoid input).
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from aeroservo.errors import ModelError
from aeroservo.nonlinear.elements import Element, FreePlay, PiecewiseLinear

__all__ = ["DescribingFunction", "describing_function"]


@dataclass(frozen=True)
class DescribingFunction:
    """Dual-input describing function of one element at amplitudes a and biases b.

    All fields are arrays of the broadcast shape of ``(a, b)``; units: force (element input
    units) for ``mean``/``first``, force per unit s for ``gain``.

    Attributes
    ----------
    amplitude, bias : a >= 0 and b (units of s).
    mean : F_0(a, b), the mean force.
    first : F_1(a, b), the first-harmonic force amplitude in phase with s - b.
    gain : N_1 = F_1 / a (a = 0: the local slope; on a breakpoint the mean of the two).
    mean_da, mean_db, first_da, first_db : the partial derivatives of F_0 and F_1.
    gain_da, gain_db : the partial derivatives of N_1 (a > 0, or a = 0 away from a
        breakpoint, where they are 0).
    """

    amplitude: np.ndarray
    bias: np.ndarray
    mean: np.ndarray
    first: np.ndarray
    gain: np.ndarray
    mean_da: np.ndarray
    mean_db: np.ndarray
    first_da: np.ndarray
    first_db: np.ndarray
    gain_da: np.ndarray
    gain_db: np.ndarray


def _law(element: Element) -> tuple[str, tuple[float, ...], tuple[float, ...],
                                   tuple[float, ...]]:
    if not isinstance(element, FreePlay | PiecewiseLinear):
        raise ModelError(f"describing_function: expected a FreePlay or PiecewiseLinear "
                         f"element, got {type(element).__name__}")
    return element.label, element.breakpoints, element.slopes, element.values


def _one(bps: tuple[float, ...], slopes: tuple[float, ...], values: tuple[float, ...],
         a: float, b: float, label: str) -> tuple[float, ...]:
    """(F0, F1, N1, dF0/da, dF0/db, dF1/da, dF1/db, dN1/da, dN1/db) at one (a, b)."""
    r = bisect.bisect_right(bps, b)
    k_r = slopes[r]
    f0, f1, gain = k_r * b + values[r], k_r * a, k_r
    f0_a, f0_b, f1_a, f1_b, g_a, g_b = 0.0, k_r, k_r, 0.0, 0.0, 0.0
    pi = math.pi
    for i, beta in enumerate(bps):
        dk = slopes[i + 1] - slopes[i]
        if dk == 0.0:
            continue
        sigma = 1.0 if beta > b else -1.0
        d = -abs(b - beta)            # = sigma (b - beta) <= 0
        if a > 0.0:
            x = d / a
        elif d < 0.0:
            continue                   # out of reach: contributes nothing
        else:
            raise ModelError(f"describing_function({label}): amplitude 0 exactly on the "
                             f"breakpoint {beta}: the gain is not differentiable in the bias "
                             "there")
        if x <= -1.0:
            continue                   # out of reach
        asn = math.asin(x)
        sq = math.sqrt(max(1.0 - x * x, 0.0))
        f0 += dk * (0.5 * d + (d * asn + a * sq) / pi)
        f1 += sigma * dk * (0.5 * a + (a * asn + d * sq) / pi)
        gain += sigma * dk * (0.5 + (asn + x * sq) / pi)
        f0_a += dk * sq / pi
        f0_b += sigma * dk * (0.5 + asn / pi)           # d d_i / d b = sigma_i
        f1_a += sigma * dk * (0.5 + (asn - x * sq) / pi)
        f1_b += dk * 2.0 * sq / pi
        g1p = 2.0 * sq / pi                              # d g1 / dx
        g_a += sigma * dk * g1p * (-x / a)               # dx/da = -x/a
        g_b += dk * g1p / a                              # dx/db = sigma/a
    return f0, f1, gain, f0_a, f0_b, f1_a, f1_b, g_a, g_b


def describing_function(element: Element, amplitude: ArrayLike, bias: ArrayLike = 0.0
                        ) -> DescribingFunction:
    """Mean, first harmonic and gain of ``element`` for s = bias + amplitude sin(theta),
    with their derivatives in amplitude and bias (closed form by segments, module notes).

    Parameters
    ----------
    element : a :class:`~aeroservo.nonlinear.FreePlay` or
        :class:`~aeroservo.nonlinear.PiecewiseLinear` (any continuous piecewise-linear law:
        free play, trimmed free play of Eq. 11, bilinear, preload, stops).
    amplitude : a >= 0, finite (units of the controlling signal s); broadcast with ``bias``.
    bias : b, finite (units of s).

    Raises
    ------
    ModelError
        non-finite or negative amplitudes, non-finite biases, or a = 0 exactly on a
        breakpoint (where the gain's derivative in b does not exist).
    """
    label, bps, slopes, values = _law(element)
    a = np.asarray(amplitude, dtype=float)
    b = np.asarray(bias, dtype=float)
    if not np.all(np.isfinite(a)) or np.any(a < 0.0):
        raise ModelError(f"describing_function({label}): amplitude must be finite and "
                         f">= 0, got {a.tolist()}")
    if not np.all(np.isfinite(b)):
        raise ModelError(f"describing_function({label}): bias must be finite, got "
                         f"{b.tolist()}")
    a, b = np.broadcast_arrays(a, b)
    vals = np.array([_one(bps, slopes, values, float(ai), float(bi), label)
                     for ai, bi in zip(a.ravel().tolist(), b.ravel().tolist(), strict=True)],
                    dtype=float).reshape(-1, 9)
    out = [vals[:, i].reshape(a.shape) for i in range(9)]
    return DescribingFunction(amplitude=a.astype(float), bias=b.astype(float), mean=out[0],
                              first=out[1], gain=out[2], mean_da=out[3], mean_db=out[4],
                              first_da=out[5], first_db=out[6], gain_da=out[7],
                              gain_db=out[8])
