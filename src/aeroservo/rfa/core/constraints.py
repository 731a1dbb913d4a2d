"""The fit options shared by the RFA methods: equality constraints and fixed terms
(:class:`Constraints`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from aeroservo.errors import ModelError


@dataclass(frozen=True)
class Constraints:
    """Equality constraints and fixed terms of a fit (Tiffany & Adams [1]_).

    Parameters
    ----------
    steady : bool
        Fit the steady data exactly: :math:`A_0 = \\mathrm{Re}\\,Q(0)`. Requires ``k = 0`` in the
        data, whose imaginary part must vanish (the approximation is real at k = 0).
    match_k : float or None
        A reduced frequency :math:`k_m > 0`, present in the data, at which both the real and the
        imaginary parts of every term are matched exactly.
    zero_A1 : bool
        Fix :math:`A_1 = 0` (e.g. Jones' form of Theodorsen's function).
    zero_A2 : bool
        Fix :math:`A_2 = 0` (no apparent-mass term; common for control and gust columns).

    Notes
    -----
    The constraints are applied term by term, eliminating the polynomial coefficients
    :math:`A_0, A_1, A_2` first. Constraints that the free polynomial coefficients cannot absorb
    (e.g. ``steady`` and ``match_k`` with ``zero_A2``) restrict the lag coefficients; Roger's
    method handles those, the minimum-state method does not.

    References
    ----------
    .. [1] S. H. Tiffany and W. M. Adams, NASA TP-2776, 1988.
    """

    steady: bool = False
    match_k: float | None = None
    zero_A1: bool = False
    zero_A2: bool = False

    def __post_init__(self) -> None:
        for name in ("steady", "zero_A1", "zero_A2"):
            if not isinstance(getattr(self, name), bool | np.bool_):
                raise ModelError(f"Constraints.{name}: expected a bool")
            object.__setattr__(self, name, bool(getattr(self, name)))
        if self.match_k is not None:
            km = float(self.match_k)
            if not (math.isfinite(km) and km > 0.0):
                raise ModelError(
                    f"Constraints.match_k: expected a finite reduced frequency > 0, got {km!r}"
                    " (use steady=True for k = 0)"
                )
            object.__setattr__(self, "match_k", km)

    @property
    def active_terms(self) -> tuple[int, ...]:
        """Indices (0, 1, 2) of the polynomial coefficients A0, A1, A2 that are fitted."""
        terms = [0]
        if not self.zero_A1:
            terms.append(1)
        if not self.zero_A2:
            terms.append(2)
        return tuple(terms)
