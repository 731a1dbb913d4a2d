"""Theodorsen's circulation function C(k) (:func:`theodorsen_function`)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import hankel2

from aeroservo.aero.theodorsen.checks import _reduced_frequencies

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


#: Below this k, C(k) = 1 to double precision (|C - 1| ~ k |ln k|); Hankel functions overflow
#: near k = 1e-308.
_K_SMALL = 1e-200
#: Above this k, the asymptotic expansion of C(k) is used (AMOS fails for very large arguments).
_K_LARGE = 1e7


def theodorsen_function(k: ArrayLike) -> np.complex128 | ComplexArray:
    """Theodorsen's circulation function C(k) = F(k) + i G(k).

    .. math::

        C(k) = \\frac{H_1^{(2)}(k)}{H_1^{(2)}(k) + i\\, H_0^{(2)}(k)},

    with :math:`H_n^{(2)}` the Hankel functions of the second kind ([1]_; [3]_, ch. 5; time
    dependence :math:`e^{i\\omega t}`). The limits are used exactly:
    :math:`C(0) = 1`, and for :math:`k > 10^7` the asymptotic expansion
    :math:`C \\simeq 1/2 - i/(8k) + 1/(16k^2) + 7i/(128k^3)`, so :math:`C(k) \\to 1/2`.

    Parameters
    ----------
    k : array_like
        Reduced frequency :math:`k = \\omega b / V` (``b`` semi-chord), real, finite, >= 0.

    Returns
    -------
    complex or ndarray of complex
        C(k), with the shape of ``k`` (a NumPy complex scalar for a scalar ``k``).

    Raises
    ------
    ModelError
        If any ``k`` is negative, NaN, infinite or complex.

    References
    ----------
    .. [1] T. Theodorsen, NACA Report 496, 1935.
    .. [3] D. H. Hodges and G. A. Pierce, 2011, chapter 5.
    """
    kk = _reduced_frequencies(k)
    out = np.ones(kk.shape, dtype=np.complex128)
    mid = (kk >= _K_SMALL) & (kk <= _K_LARGE)
    if np.any(mid):
        km = kk[mid]
        h1 = hankel2(1, km)
        h0 = hankel2(0, km)
        out[mid] = h1 / (h1 + 1j * h0)
    big = kk > _K_LARGE
    if np.any(big):
        z = 1.0 / kk[big]
        out[big] = 0.5 - 0.125j * z + z**2 / 16.0 + 7j / 128.0 * z**3
    return out[()] if out.ndim == 0 else out
