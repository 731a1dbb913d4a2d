"""The typical section's generalized aerodynamic force matrix Q(ik)
(:class:`TheodorsenSection`, :func:`section_matrix`); conventions in
:mod:`aeroservo.aero.theodorsen`."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aeroservo._checks import real_number as _real_float
from aeroservo.aero.theodorsen.checks import _hinge, _reduced_frequencies, _semi_chord
from aeroservo.aero.theodorsen.flap import flap_coefficients
from aeroservo.aero.theodorsen.function import theodorsen_function

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


@dataclass(frozen=True)
class TheodorsenSection:
    """Theodorsen aerodynamics of a typical section with optional trailing-edge flap.

    The generalized aerodynamic force matrix per unit dynamic pressure and unit span (degrees of
    freedom, signs and units: :mod:`aeroservo.aero.theodorsen`) has Theodorsen's structure

    .. math::

        Q(ik) = (ik)^2 A_2 + (ik) A_1 + A_0
                + C(k)\\, r \\left(s_0 + ik\\, s_1\\right)^T,

    where the first three terms are the noncirculatory (apparent-mass) loads plus the
    quasi-steady flap terms that Theodorsen groups with them, and the last one is the
    circulatory part: :math:`w_{3/4}/V = (s_0 + ik\\,s_1)^T x` is Theodorsen's quasi-steady
    three-quarter-chord normal velocity (his :math:`Q`; positive when it gives positive lift),
    :math:`q\\,C(k)\\,r\\,w_{3/4}/V` the loads of the circulatory lift acting at the quarter
    chord. In dimensional form ([1]_; [2]_, ch. 5; [3]_, ch. 5 for the
    2-DOF case):

    .. math::

        L &= \\pi\\rho b^2\\left[\\ddot h + V\\dot\\alpha - b a\\ddot\\alpha
              - \\tfrac{V}{\\pi} T_4 \\dot\\beta - \\tfrac{b}{\\pi} T_1 \\ddot\\beta\\right]
             + 2\\pi\\rho V b\\, C(k)\\, w_{3/4}, \\qquad P = -L, \\\\
        M_\\alpha &= \\pi\\rho b^2\\left[b a \\ddot h - V b(\\tfrac12 - a)\\dot\\alpha
              - b^2(\\tfrac18 + a^2)\\ddot\\alpha
              - \\tfrac{V^2}{\\pi}(T_4 + T_{10})\\beta
              + \\tfrac{V b}{\\pi}\\left(-T_1 + T_8 + (c - a)T_4
                - \\tfrac12 T_{11}\\right)\\dot\\beta
              + \\tfrac{b^2}{\\pi}\\left(T_7 + (c - a)T_1\\right)\\ddot\\beta\\right] \\\\
          &\\quad + 2\\pi\\rho V b^2 (a + \\tfrac12)\\, C(k)\\, w_{3/4}, \\\\
        M_\\beta &= -\\rho b^2\\left[\\left(-2T_9 - T_1 + T_4(a - \\tfrac12)\\right)
              V b \\dot\\alpha
              + 2 T_{13} b^2 \\ddot\\alpha + \\tfrac{V^2}{\\pi}(T_5 - T_4 T_{10})\\beta
              - \\tfrac{V b}{2\\pi} T_4 T_{11} \\dot\\beta - \\tfrac{b^2}{\\pi} T_3 \\ddot\\beta
              - b T_1 \\ddot h\\right] - \\rho V b^2 T_{12}\\, C(k)\\, w_{3/4}, \\\\
        w_{3/4} &= \\dot h + V\\alpha + b(\\tfrac12 - a)\\dot\\alpha + \\tfrac{V}{\\pi}T_{10}\\beta
              + \\tfrac{b}{2\\pi} T_{11}\\dot\\beta .

    Without a flap (``c=None``) the matrices are the 2x2 (h, alpha) blocks, which do not
    depend on ``c``.

    Parameters
    ----------
    b : float
        Semi-chord, m (> 0).
    a : float
        Elastic axis aft of mid-chord, in semi-chords.
    c : float or None
        Flap hinge aft of mid-chord, in semi-chords, ``-1 < c < 1``; None for no flap.

    References
    ----------
    .. [1] T. Theodorsen, NACA Report 496, 1935.
    .. [2] R. L. Bisplinghoff, H. Ashley and R. L. Halfman, *Aeroelasticity*, 1955, chapter 5.
    .. [3] D. H. Hodges and G. A. Pierce, 2011, chapter 5.
    """

    b: float
    a: float
    c: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "b", _semi_chord("TheodorsenSection.b", self.b))
        object.__setattr__(self, "a", _real_float("TheodorsenSection.a", self.a))
        if self.c is not None:
            object.__setattr__(self, "c", _hinge("TheodorsenSection.c", self.c))

    @property
    def ndof(self) -> int:
        """Number of degrees of freedom: 2 (h, alpha) or 3 (h, alpha, beta)."""
        return 2 if self.c is None else 3

    def _scale(self) -> FloatArray:
        """Diagonal of D in Q = D Qn D, Qn acting on (h/b, alpha, beta) and giving
        (P/(q b), M_alpha/(q b^2), M_beta/(q b^2))."""
        return np.array([1.0, self.b, self.b][: self.ndof])

    def noncirculatory(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Real coefficient matrices ``(A2, A1, A0)`` of :math:`(ik)^2, ik, 1` in Q(ik).

        :math:`A_2 = -2 M_a/(\\rho b^2)` with :math:`M_a` the apparent-mass matrix of the fluid
        (loads :math:`-M_a \\ddot x`): symmetric (Hessian of the fluid kinetic energy) and
        negative definite.
        """
        a = self.a
        pi = math.pi
        a2 = np.zeros((3, 3))
        a1 = np.zeros((3, 3))
        a0 = np.zeros((3, 3))
        # plunge row: P/(q b) = -L/(q b)
        a2[0, :2] = (-2.0 * pi, 2.0 * pi * a)
        a1[0, 1] = -2.0 * pi
        # pitch row: M_alpha/(q b^2)
        a2[1, :2] = (2.0 * pi * a, -2.0 * pi * (0.125 + a * a))
        a1[1, 1] = -2.0 * pi * (0.5 - a)
        if self.c is not None:
            t = flap_coefficients(self.c, a=a)
            c = self.c
            a2[0, 2] = 2.0 * t.T1
            a1[0, 2] = 2.0 * t.T4
            a2[1, 2] = 2.0 * (t.T7 + (c - a) * t.T1)
            a1[1, 2] = 2.0 * (-t.T1 + t.T8 + (c - a) * t.T4 - 0.5 * t.T11)
            a0[1, 2] = -2.0 * (t.T4 + t.T10)
            # flap row: M_beta/(q b^2)
            a2[2, :] = (2.0 * t.T1, -4.0 * t.T13, 2.0 * t.T3 / pi)
            a1[2, 1] = 2.0 * (2.0 * t.T9 + t.T1 - t.T4 * (a - 0.5))
            a1[2, 2] = t.T4 * t.T11 / pi
            a0[2, 2] = -2.0 * (t.T5 - t.T4 * t.T10) / pi
        n = self.ndof
        d = self._scale()
        dd = np.outer(d, d)
        return (a2[:n, :n] * dd, a1[:n, :n] * dd, a0[:n, :n] * dd)

    def circulatory(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Real vectors ``(r, s0, s1)`` of the circulatory part :math:`C(k)\\,r(s_0 + ik s_1)^T`.

        :math:`(s_0 + ik s_1)^T x` is the three-quarter-chord downwash over V (``s`` in 1/m for
        h, dimensionless for the angles); ``r`` holds the generalized forces per q of a unit
        value of it: :math:`-4\\pi b`, :math:`4\\pi b^2(a + 1/2)`, :math:`-2 b^2 T_{12}`.
        """
        a = self.a
        b = self.b
        r = np.array([-4.0 * math.pi * b, 4.0 * math.pi * b * b * (a + 0.5), 0.0])
        s0 = np.array([0.0, 1.0, 0.0])
        s1 = np.array([1.0 / b, 0.5 - a, 0.0])
        if self.c is not None:
            t = flap_coefficients(self.c, a=a)
            r[2] = -2.0 * b * b * t.T12
            s0[2] = t.T10 / math.pi
            s1[2] = t.T11 / (2.0 * math.pi)
        n = self.ndof
        return r[:n], s0[:n], s1[:n]

    def matrix(self, k: ArrayLike) -> ComplexArray:
        """Q(ik) per unit dynamic pressure and unit span at reduced frequency ``k``.

        Parameters
        ----------
        k : array_like
            Reduced frequency :math:`\\omega b/V` (this section's semi-chord), finite, >= 0.

        Returns
        -------
        ndarray of complex, shape ``k.shape + (n, n)``
            ``n = 2`` (h, alpha) or 3 (h, alpha, beta); units in
            :mod:`aeroservo.aero.theodorsen`.
        """
        kk = _reduced_frequencies(k)
        ck = np.asarray(theodorsen_function(kk))[..., None, None]
        p = (1j * kk)[..., None, None]
        a2, a1, a0 = self.noncirculatory()
        r, s0, s1 = self.circulatory()
        return p * p * a2 + p * a1 + a0 + ck * (np.outer(r, s0) + p * np.outer(r, s1))


def section_matrix(k: ArrayLike, *, b: float, a: float, c: float | None = None) -> ComplexArray:
    """Theodorsen generalized aerodynamic force matrix Q(ik) of a typical section.

    Shorthand for ``TheodorsenSection(b=b, a=a, c=c).matrix(k)``: the forces
    :math:`\\{P, M_\\alpha, M_\\beta\\} = q\\,Q(ik)\\,\\{h, \\alpha, \\beta\\}` per unit span, with
    h (m) positive down, alpha nose up, beta trailing edge down, P = -L positive down (see
    :mod:`aeroservo.aero.theodorsen` and :class:`TheodorsenSection` for the equations,
    Theodorsen 1935).

    Parameters
    ----------
    k : array_like
        Reduced frequency :math:`\\omega b/V`, finite, >= 0.
    b : float
        Semi-chord, m.
    a : float
        Elastic axis aft of mid-chord, semi-chords.
    c : float or None
        Flap hinge aft of mid-chord, semi-chords; None (default) for the 2x2 (h, alpha) case.

    Returns
    -------
    ndarray of complex, shape ``k.shape + (n, n)``, n = 2 or 3
    """
    return TheodorsenSection(b=b, a=a, c=c).matrix(k)
