"""Theodorsen strip theory: the strips of a lifting surface (:class:`StripSet`) and their
section matrices (:func:`strip_matrices`)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aeroservo.aero.theodorsen.checks import _hinge, _reduced_frequencies, _semi_chord
from aeroservo.aero.theodorsen.section import TheodorsenSection
from aeroservo.errors import ModelError

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


def _strip_array(name: str, value: ArrayLike, n: int | None) -> FloatArray:
    try:
        arr = np.array(value, dtype=np.float64, copy=True)
    except (TypeError, ValueError) as exc:
        raise ModelError(f"StripSet.{name}: expected a real 1-D array, got {value!r}") from exc
    if arr.ndim != 1 or arr.size == 0:
        raise ModelError(f"StripSet.{name}: expected a non-empty 1-D array, got shape {arr.shape}")
    if n is not None and arr.size != n:
        raise ModelError(f"StripSet.{name}: expected {n} entries (one per strip), got {arr.size}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise ModelError(f"StripSet.{name}[{bad[0]}]: expected a finite number, got {arr[bad[0]]}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class StripSet:
    """Aerodynamic strips of a lifting surface for Theodorsen strip theory.

    Each strip is a typical section (:mod:`aeroservo.aero.theodorsen`) of span ``width``
    centred at spanwise coordinate ``y``; its degrees of freedom are the plunge (down) and
    pitch (nose up) of its elastic axis and, if it has a flap, the flap rotation (trailing
    edge down).

    Parameters
    ----------
    y : array_like, shape (n,)
        Spanwise position of each strip centre, m (bookkeeping for mode-shape interpolation).
    width : array_like, shape (n,)
        Strip widths, m (> 0).
    b : array_like, shape (n,)
        Semi-chords, m (> 0).
    a : array_like, shape (n,)
        Elastic-axis positions aft of mid-chord, semi-chords.
    c : sequence of (float or None), optional
        Flap hinge position of each strip in semi-chords (``-1 < c < 1``), None for a strip
        without flap. If omitted, no strip has a flap and the section matrices are 2x2.
    """

    y: FloatArray
    width: FloatArray
    b: FloatArray
    a: FloatArray
    c: tuple[float | None, ...] | None = None

    def __post_init__(self) -> None:
        y = _strip_array("y", self.y, None)
        n = y.size
        width = _strip_array("width", self.width, n)
        b = _strip_array("b", self.b, n)
        a = _strip_array("a", self.a, n)
        for name, arr in (("width", width), ("b", b)):
            bad = np.flatnonzero(arr <= 0.0)
            if bad.size:
                raise ModelError(f"StripSet.{name}[{bad[0]}]: must be > 0, got {arr[bad[0]]}")
        object.__setattr__(self, "y", y)
        object.__setattr__(self, "width", width)
        object.__setattr__(self, "b", b)
        object.__setattr__(self, "a", a)
        if self.c is not None:
            if isinstance(self.c, (str, bytes)) or not isinstance(self.c, Sequence | np.ndarray):
                raise ModelError(
                    f"StripSet.c: expected a sequence of hinge positions or None, got {self.c!r}"
                )
            if len(self.c) != n:
                raise ModelError(
                    f"StripSet.c: expected {n} entries (one per strip), got {len(self.c)}"
                )
            c = tuple(
                None if ci is None else _hinge(f"StripSet.c[{i}]", ci)
                for i, ci in enumerate(self.c)
            )
            object.__setattr__(self, "c", c)

    @property
    def n_strips(self) -> int:
        """Number of strips."""
        return int(self.y.size)

    @property
    def ndof(self) -> int:
        """Degrees of freedom per strip: 2 without flaps, 3 if ``c`` is given."""
        return 2 if self.c is None else 3


def strip_matrices(strips: StripSet, k: ArrayLike, *, b_ref: float) -> ComplexArray:
    """Per-strip Theodorsen matrices :math:`\\Delta y_j\\, Q_j(i k_j)` for strip theory.

    Strip ``j`` gets the section matrix of :class:`TheodorsenSection` (semi-chord ``b_j``,
    elastic axis ``a_j``, hinge ``c_j``) at its local reduced frequency, times its width:

    .. math::

        Q^{strip}_j(ik) = \\Delta y_j\\, Q^{sec}_j\\!\\left(i k \\frac{b_j}{b_{ref}}\\right),
        \\qquad k = \\frac{\\omega b_{ref}}{V},

    so that the strip's loads are :math:`\\{P_j, M_{\\alpha j}, M_{\\beta j}\\} = q\\,Q^{strip}_j
    \\{h_j, \\alpha_j, \\beta_j\\}` (N, N m, N m; h in m positive down at the strip's elastic
    axis, angles in rad). Generalized aerodynamic forces follow from mode shapes as
    :math:`Q_{hh} = \\sum_j \\Phi_j^T Q^{strip}_j \\Phi_j` (Bisplinghoff, Ashley & Halfman 1955,
    ch. 5; Hodges & Pierce 2011, ch. 5; Theodorsen 1935). Strips without flap (``c_j`` None
    in a set that has flaps) get zero flap rows and columns.

    Parameters
    ----------
    strips : StripSet
        The strips.
    k : array_like
        Reduced frequency based on ``b_ref``, finite, >= 0.
    b_ref : float
        Reference length of the reduced frequency, m (the model's reference semi-chord).

    Returns
    -------
    ndarray of complex, shape ``k.shape + (n_strips, n, n)``, n = ``strips.ndof``
    """
    if not isinstance(strips, StripSet):
        raise ModelError(f"strips: expected a StripSet, got {type(strips).__name__}")
    b_ref = _semi_chord("b_ref", b_ref)
    kk = _reduced_frequencies(k)
    n = strips.ndof
    out = np.zeros((*kk.shape, strips.n_strips, n, n), dtype=np.complex128)
    for j in range(strips.n_strips):
        bj = float(strips.b[j])
        cj = None if strips.c is None else strips.c[j]
        sec = TheodorsenSection(b=bj, a=float(strips.a[j]), c=cj)
        m = sec.ndof
        out[..., j, :m, :m] = strips.width[j] * sec.matrix(kk * (bj / b_ref))
    return out
