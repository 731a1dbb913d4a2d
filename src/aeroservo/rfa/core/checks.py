"""Data checks and weights shared by the RFA methods: the tabulated data
(:func:`check_data`), the default term weights (:func:`term_weights`, :func:`check_weights`)
and the constraints' requirements on the data (:func:`find_k`, :func:`check_steady_imag`)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from aeroservo.errors import ModelError
from aeroservo.rfa.core.approximation import ComplexArray, FloatArray

#: Relative tolerance used to find a constraint's reduced frequency among the data's.
_K_MATCH_RTOL = 1e-9
#: Largest |Im Q(0)| (relative to max |Q|) accepted with the steady constraint.
_STEADY_IMAG_RTOL = 1e-6


def check_data(
    k: ArrayLike, Q: ArrayLike, reference_length: float
) -> tuple[FloatArray, ComplexArray, float]:
    """Validate tabulated aerodynamic data and return them as float/complex arrays.

    Parameters
    ----------
    k : array_like, shape (n_k,)
        Reduced frequencies, strictly increasing, >= 0.
    Q : array_like of complex, shape (n_k, n_rows, n_cols)
        Generalized aerodynamic forces per unit dynamic pressure.
    reference_length : float
        Reference length L [m] (> 0).

    Returns
    -------
    k, Q, reference_length
        Copies as float64 / complex128 arrays and a float.

    Raises
    ------
    ModelError
        On non-finite values, wrong shapes, negative or non-increasing k.
    """
    try:
        k_arr = np.array(k, dtype=np.float64, copy=True)
    except (TypeError, ValueError) as exc:
        raise ModelError("k: expected a 1-D array of real reduced frequencies") from exc
    if k_arr.ndim != 1 or k_arr.size == 0:
        raise ModelError(f"k: expected a non-empty 1-D array, got shape {k_arr.shape}")
    if not np.all(np.isfinite(k_arr)):
        raise ModelError("k: contains NaN or inf")
    if np.any(k_arr < 0.0):
        bad = int(np.flatnonzero(k_arr < 0.0)[0])
        raise ModelError(f"k: reduced frequencies must be >= 0, k[{bad}] = {k_arr[bad]!r}")
    if np.any(np.diff(k_arr) <= 0.0):
        bad = int(np.flatnonzero(np.diff(k_arr) <= 0.0)[0])
        raise ModelError(
            f"k: must be strictly increasing, k[{bad}] = {k_arr[bad]!r} >= "
            f"k[{bad + 1}] = {k_arr[bad + 1]!r}"
        )
    try:
        q = np.array(Q, dtype=np.complex128, copy=True)
    except (TypeError, ValueError) as exc:
        raise ModelError("Q: expected a complex array of shape (n_k, n_rows, n_cols)") from exc
    if q.ndim != 3:
        raise ModelError(f"Q: expected shape (n_k, n_rows, n_cols), got {q.shape}")
    if q.shape[0] != k_arr.size:
        raise ModelError(
            f"Q: first dimension {q.shape[0]} does not match the {k_arr.size} reduced frequencies"
        )
    if q.shape[1] == 0 or q.shape[2] == 0:
        raise ModelError(f"Q: has no terms, shape {q.shape}")
    if not np.all(np.isfinite(q)):
        bad = np.argwhere(~np.isfinite(q))[0]
        raise ModelError(
            f"Q: contains NaN or inf (first at k index {bad[0]}, term ({bad[1]}, {bad[2]}))"
        )
    try:
        length = float(reference_length)
    except (TypeError, ValueError) as exc:
        raise ModelError("reference_length: expected a number") from exc
    if not (math.isfinite(length) and length > 0.0):
        raise ModelError(f"reference_length: expected a finite value > 0, got {length!r}")
    return k_arr, q, length


def term_weights(Q: ArrayLike, floor: float = 0.01) -> FloatArray:
    """Default weights: each term normalized by its largest magnitude.

    .. math::

        W_{ijl} = 1 / \\max\\left(\\max_l |Q_{ij}(ik_l)|,\\ \\varepsilon \\max_{ijl}|Q_{ij}(ik_l)|
        \\right)

    so that every term counts alike in the least-squares error, while terms much smaller than
    the largest one (relative size below ``floor`` = :math:`\\varepsilon`) are not blown up.
    (Karpel & Hoadley, NASA TP-3025, 1991, use this kind of normalization.)

    Parameters
    ----------
    Q : array_like of complex, shape (n_k, n_rows, n_cols)
    floor : float
        Relative floor :math:`\\varepsilon \\in (0, 1]`.

    Returns
    -------
    ndarray, shape (n_k, n_rows, n_cols)
    """
    q = np.asarray(Q, dtype=np.complex128)
    if q.ndim != 3:
        raise ModelError(f"Q: expected shape (n_k, n_rows, n_cols), got {q.shape}")
    floor = float(floor)
    if not (0.0 < floor <= 1.0):
        raise ModelError(f"floor: expected a value in (0, 1], got {floor!r}")
    mag = np.abs(q).max(axis=0)
    largest = float(mag.max()) if mag.size else 0.0
    if largest == 0.0:
        return np.ones(q.shape)
    scale = np.maximum(mag, floor * largest)
    return np.broadcast_to(1.0 / scale, q.shape).copy()


def check_weights(weights: ArrayLike | None, Q: ComplexArray) -> FloatArray:
    """Return the weights of a fit: the default :func:`term_weights` when ``weights`` is None,
    otherwise the validated user array of shape (n_k, n_rows, n_cols) (finite, >= 0)."""
    if weights is None:
        return term_weights(Q)
    try:
        w = np.array(weights, dtype=np.float64, copy=True)
    except (TypeError, ValueError) as exc:
        raise ModelError("weights: expected a real array of shape (n_k, n_rows, n_cols)") from exc
    if w.shape != Q.shape:
        raise ModelError(f"weights: expected shape {Q.shape} (that of Q), got {w.shape}")
    if not np.all(np.isfinite(w)):
        raise ModelError("weights: contains NaN or inf")
    if np.any(w < 0.0):
        bad = np.argwhere(w < 0.0)[0]
        raise ModelError(
            f"weights: must be >= 0, got {w[tuple(bad)]!r} at k index {bad[0]}, "
            f"term ({bad[1]}, {bad[2]})"
        )
    return w


def find_k(k: FloatArray, value: float, what: str) -> int:
    """Index of ``value`` in the data's reduced frequencies ``k``; ModelError if absent."""
    hits = np.flatnonzero(np.isclose(k, value, rtol=_K_MATCH_RTOL, atol=1e-12))
    if hits.size == 0:
        raise ModelError(
            f"{what}: the constraint at k = {value!r} needs that reduced frequency in the data "
            f"(data k range [{k[0]!r}, {k[-1]!r}], {k.size} values)"
        )
    return int(hits[0])


def check_steady_imag(k: FloatArray, Q: ComplexArray) -> None:
    """For the steady constraint: k[0] must be 0 and Im Q(0) negligible."""
    if k[0] != 0.0:
        raise ModelError(
            f"Constraints.steady: the steady constraint needs k = 0 in the data "
            f"(smallest k is {k[0]!r})"
        )
    scale = float(np.abs(Q).max())
    imag = np.abs(Q[0].imag)
    if scale > 0 and float(imag.max()) > _STEADY_IMAG_RTOL * scale:
        bad = np.unravel_index(int(np.argmax(imag)), imag.shape)
        raise ModelError(
            f"Q: Im Q(k=0) of term ({bad[0]}, {bad[1]}) is {Q[0][bad].imag!r}; the steady "
            "constraint needs a real Q at k = 0 (the approximation is real there)"
        )
