"""Rational function approximation (RFA) of generalized aerodynamic forces (Eq. 7).

.. math::

    \\tilde Q(ik) = A_0 + A_1 (ik) + A_2 (ik)^2 + D\\,(ikI - R)^{-1} E\\,(ik),
    \\qquad k = \\omega L / V

Methods are small strategy objects with a ``fit(k, Q, reference_length, *, constraints,
weights) -> RFA`` method:

- :class:`Roger` -- Roger (AGARD-CP-228, 1977), term-by-term least squares with prescribed
  (optionally optimized) lag roots; ``n_lags * n_cols`` lag states.
- :class:`MinimumState` -- Karpel (J. Aircraft 19(3), 1982), lag states shared by all terms,
  alternating least squares with optimized roots; optionally with complex-conjugate lag pairs
  (``n_complex_pairs``, 2 x 2 blocks of R, :mod:`aeroservo.rfa.pairs`).

>>> import numpy as np
>>> from aeroservo.rfa import Constraints, MinimumState
>>> k = np.linspace(0.0, 1.0, 21)
>>> Q = (2.0 - 0.4j * k / (1j * k + 0.2))[:, None, None]
>>> rfa = MinimumState(n_lags=1).fit(k, Q, 1.0, constraints=Constraints(steady=True))
>>> rfa.n_states, bool(np.allclose(rfa.lag_roots, [0.2], rtol=1e-3))
(1, True)
"""

from aeroservo.rfa.core import (
    RFA,
    Constraints,
    ErrorReport,
    FitInfo,
    check_data,
    term_weights,
)
from aeroservo.rfa.minimum_state import MinimumState
from aeroservo.rfa.roger import Roger
from aeroservo.rfa.roots import default_lag_roots
from aeroservo.rfa.rows import fit_output_rows

__all__ = [
    "RFA",
    "Constraints",
    "ErrorReport",
    "FitInfo",
    "MinimumState",
    "Roger",
    "check_data",
    "default_lag_roots",
    "fit_output_rows",
    "term_weights",
]
