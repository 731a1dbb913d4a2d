"""The first-harmonic describing function of the flap free play
(:func:`freeplay_describing_function`, its inverse :func:`freeplay_amplitude_ratio`) and the
limit cycle it predicts (:class:`HarmonicBalanceLCO`, from
:meth:`~aeroservo.models.conner.ConnerSection.harmonic_balance`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.optimize
from numpy.typing import ArrayLike

from aeroservo._checks import real_number
from aeroservo.errors import ModelError
from aeroservo.nonlinear.describing import describing_function
from aeroservo.nonlinear.elements import FreePlay

#: the free play of unit stiffness and half-gap (the describing function in A/delta, N/K)
_UNIT_FREEPLAY = FreePlay("beta", "M", stiffness=1.0, gap=1.0)


def freeplay_describing_function(amplitude_ratio: ArrayLike) -> np.ndarray:
    """First-harmonic describing function of the free-play spring, :math:`N(A)/K_\\beta`.

    For :math:`\\beta = A\\sin\\omega t` through a spring of stiffness :math:`K_\\beta` with
    free play of half-gap :math:`\\delta` (moment 0 for :math:`|\\beta| \\le \\delta`,
    :math:`K_\\beta(\\beta \\mp \\delta)` outside), the first Fourier coefficient of the moment
    is :math:`N(A)\\,A` with, for :math:`A \\ge \\delta` and :math:`x = \\delta/A`,

    .. math::

        \\frac{N(A)}{K_\\beta} = 1 - \\frac{2}{\\pi}\\left(\\arcsin x + x\\sqrt{1 - x^2}\\right)

    (0 for :math:`A \\le \\delta`; e.g. Gelb & Vander Velde, *Multiple-input describing
    functions*, 1968, the dead-zone nonlinearity; Conner et al. 1997 cite the describing-function
    studies of free play). ``amplitude_ratio`` is :math:`A/\\delta` (>= 0)."""
    r = np.asarray(amplitude_ratio, dtype=float)
    if np.any(~np.isfinite(r)) or np.any(r < 0.0):
        raise ModelError("amplitude_ratio: expected finite values >= 0")
    # the unit free play u = -(s -+ 1) of aeroservo.nonlinear.describing: N/K = -gain
    return -describing_function(_UNIT_FREEPLAY, r).gain


def freeplay_amplitude_ratio(stiffness_ratio: float) -> float:
    """Inverse of :func:`freeplay_describing_function`: the :math:`A/\\delta` (> 1) at which
    :math:`N(A)/K_\\beta` equals ``stiffness_ratio`` (0 < ratio < 1)."""
    kr = real_number("stiffness_ratio", stiffness_ratio)
    if not 0.0 < kr < 1.0:
        raise ModelError(f"stiffness_ratio: expected 0 < N/K_beta < 1, got {kr}")
    # N/K_beta in terms of x = delta/A decreases from 1 (x = 0) to 0 (x = 1)
    x = scipy.optimize.brentq(
        lambda x: (float(freeplay_describing_function(1.0 / x)) if x > 0.0 else 1.0) - kr,
        0.0, 1.0, xtol=1e-15, rtol=4.0 * np.finfo(float).eps)
    return 1.0 / x


@dataclass(frozen=True)
class HarmonicBalanceLCO:
    """A limit cycle of the free-play section by the describing function (first harmonic).

    Attributes
    ----------
    speed : airspeed, m/s.
    stiffness_ratio : equivalent flap stiffness :math:`N(A)/K_\\beta`.
    amplitude_ratio : flap amplitude over the half-gap, :math:`A/\\delta`.
    frequency_hz : frequency of the cycle, Hz.
    shape : complex amplitudes of (h, alpha, beta) with beta = 1 (m/rad, rad/rad, 1).
    """

    speed: float
    stiffness_ratio: float
    amplitude_ratio: float
    frequency_hz: float
    shape: np.ndarray = field(repr=False)
