"""Theodorsen's flap geometry coefficients T1 ... T14 (:class:`FlapCoefficients`,
:func:`flap_coefficients`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from aeroservo._checks import real_number as _real_float
from aeroservo.aero.theodorsen.checks import _hinge


@dataclass(frozen=True)
class FlapCoefficients:
    """Theodorsen's flap geometry coefficients :math:`T_1 \\dots T_{14}` ([1]_, p. 11; [2]_).

    With :math:`s = \\sqrt{1 - c^2}` and :math:`\\phi = \\arccos c` (hinge at ``c``, elastic axis
    at ``a``, both in semi-chords aft of mid-chord):

    .. math::

        T_1 &= -\\tfrac13 s (2 + c^2) + c\\phi \\\\
        T_2 &= c(1 - c^2) - s(1 + c^2)\\phi + c\\phi^2 \\\\
        T_3 &= -(\\tfrac18 + c^2)\\phi^2 + \\tfrac14 c s \\phi (7 + 2c^2)
               - \\tfrac18 (1 - c^2)(5c^2 + 4) \\\\
        T_4 &= -\\phi + c s \\\\
        T_5 &= -(1 - c^2) - \\phi^2 + 2 c s \\phi \\\\
        T_6 &= T_2 \\\\
        T_7 &= -(\\tfrac18 + c^2)\\phi + \\tfrac18 c s (7 + 2c^2) \\\\
        T_8 &= -\\tfrac13 s (2c^2 + 1) + c\\phi \\\\
        T_9 &= \\tfrac12 \\left[\\tfrac13 s^3 + a T_4\\right] \\\\
        T_{10} &= s + \\phi \\\\
        T_{11} &= \\phi (1 - 2c) + s (2 - c) \\\\
        T_{12} &= s (2 + c) - \\phi (2c + 1) \\\\
        T_{13} &= \\tfrac12 \\left[-T_7 - (c - a) T_1\\right] \\\\
        T_{14} &= \\tfrac1{16} + \\tfrac12 a c

    These are Theodorsen's own definitions (his sign conventions: flap positive trailing edge
    down); :math:`T_9, T_{13}, T_{14}` depend on ``a``. For :math:`c \\to 1` (no flap) all but
    :math:`T_9, T_{13}, T_{14}` vanish. :math:`T_2, T_6, T_{14}` do not appear in the loads of
    :class:`TheodorsenSection` and are given for completeness.

    References
    ----------
    .. [1] T. Theodorsen, NACA Report 496, 1935.
    .. [2] R. L. Bisplinghoff, H. Ashley and R. L. Halfman, *Aeroelasticity*, 1955, chapter 5.
    """

    c: float
    a: float
    T1: float
    T2: float
    T3: float
    T4: float
    T5: float
    T6: float
    T7: float
    T8: float
    T9: float
    T10: float
    T11: float
    T12: float
    T13: float
    T14: float


def flap_coefficients(c: float, *, a: float) -> FlapCoefficients:
    """Theodorsen's coefficients :math:`T_1 \\dots T_{14}` for a hinge at ``c`` (see
    :class:`FlapCoefficients` for the formulas, NACA Report 496, 1935).

    Parameters
    ----------
    c : float
        Hinge position aft of mid-chord in semi-chords, ``-1 < c < 1``.
    a : float
        Elastic-axis position aft of mid-chord in semi-chords (enters T9, T13, T14).

    Returns
    -------
    FlapCoefficients

    Raises
    ------
    ModelError
        If ``c`` is not in (-1, 1) or ``a`` is not finite.
    """
    c = _hinge("c", c)
    a = _real_float("a", a)
    s = math.sqrt(1.0 - c * c)
    phi = math.acos(c)
    t1 = -s * (2.0 + c * c) / 3.0 + c * phi
    t2 = c * (1.0 - c * c) - s * (1.0 + c * c) * phi + c * phi * phi
    t3 = (
        -(0.125 + c * c) * phi * phi
        + 0.25 * c * s * phi * (7.0 + 2.0 * c * c)
        - 0.125 * (1.0 - c * c) * (5.0 * c * c + 4.0)
    )
    t4 = -phi + c * s
    t5 = -(1.0 - c * c) - phi * phi + 2.0 * c * s * phi
    t7 = -(0.125 + c * c) * phi + 0.125 * c * s * (7.0 + 2.0 * c * c)
    t8 = -s * (2.0 * c * c + 1.0) / 3.0 + c * phi
    t9 = 0.5 * (s**3 / 3.0 + a * t4)
    t10 = s + phi
    t11 = phi * (1.0 - 2.0 * c) + s * (2.0 - c)
    t12 = s * (2.0 + c) - phi * (2.0 * c + 1.0)
    t13 = 0.5 * (-t7 - (c - a) * t1)
    t14 = 1.0 / 16.0 + 0.5 * a * c
    return FlapCoefficients(
        c=c,
        a=a,
        T1=t1,
        T2=t2,
        T3=t3,
        T4=t4,
        T5=t5,
        T6=t2,
        T7=t7,
        T8=t8,
        T9=t9,
        T10=t10,
        T11=t11,
        T12=t12,
        T13=t13,
        T14=t14,
    )
