"""Shared pieces of the rational function approximations (RFA) of Eq. 7.

This package holds what Roger's and the minimum-state methods have in common: the result object
:class:`RFA`, the fit options :class:`Constraints`, the data checks, the default term weights
and the error metrics (:class:`ErrorReport`).

All approximations have the form of Eq. 7 of the reference paper,

.. math::

    \\tilde Q(ik) = A_0 + A_1 (ik) + A_2 (ik)^2 + D\\,(ik I - R)^{-1} E\\,(ik),
    \\qquad k = \\omega L / V,

with real coefficient matrices and a real, stable lag matrix :math:`R` (every eigenvalue with a
negative real part): diagonal for real lag roots, block diagonal with 2 x 2 blocks
:math:`[[\\sigma, \\omega], [-\\omega, \\sigma]]` for complex-conjugate lag pairs
(:mod:`aeroservo.rfa.pairs`). In the time domain the lag states obey
:math:`\\dot x_a = E\\dot\\xi + (V/L) R x_a`.

References
----------
.. [1] K. L. Roger, "Airplane math modeling methods for active control design", AGARD-CP-228,
   1977.
.. [2] M. Karpel, "Design for active flutter suppression and gust alleviation using state-space
   aeroelastic modeling", J. Aircraft 19(3), 1982, pp. 221-227.
.. [3] S. H. Tiffany and W. M. Adams, "Nonlinear programming extensions to rational function
   approximation methods for unsteady aerodynamic forces", NASA TP-2776, 1988.
"""


# A package of one concept per module: approximation (RFA, FitInfo, ErrorReport),
# constraints (Constraints), checks (data checks and weights).
# (the array aliases stay importable from here)
from aeroservo.rfa.core.approximation import (  # noqa: F401
    RFA,
    ComplexArray,
    ErrorReport,
    FitInfo,
    FloatArray,
)
from aeroservo.rfa.core.checks import (  # noqa: F401
    check_data,
    check_steady_imag,
    check_weights,
    find_k,
    term_weights,
)
from aeroservo.rfa.core.constraints import Constraints

__all__ = [
    "RFA",
    "Constraints",
    "ErrorReport",
    "FitInfo",
    "check_data",
    "check_weights",
    "term_weights",
]
