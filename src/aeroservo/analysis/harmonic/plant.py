"""The linear part of a harmonic-balance problem: :class:`HarmonicPlant`.

A harmonic-balance (describing-function) analysis splits a system into a *linear*
time-invariant part and ``n`` memoryless piecewise-linear elements
(:mod:`aeroservo.nonlinear.elements`, reference paper Eqs. 8, 10, 11). Element ``j`` reads its
controlling signal :math:`s_j` (a plant output minus an optional command) and feeds back the
force :math:`u_j = f_j(s_j)` into a plant input. Seen from the elements, the linear part is a
map from the element forces :math:`u = (u_1 \\dots u_n)` to the controlling signals
:math:`s = (s_1 \\dots s_n)`; in steady periodic motion with the first harmonic only,

.. math::

    u(t) = U_0 + \\operatorname{Re}(U_1 e^{i\\omega t}) \\;\\Longrightarrow\\;
    s(t) = S_0 + \\operatorname{Re}(S_1 e^{i\\omega t}), \\qquad
    S_1 = H(\\omega)\\,U_1, \\qquad S_0 = H_0\\,U_0 + \\bar s ,

with :math:`H(\\omega)` the complex frequency response from the element inputs to the element
outputs (``harmonic``), :math:`H_0` its static gain and :math:`\\bar s` the mean of the
controlling signals when all element forces are zero (trim, constant commands, preloads
carried by the plant: ``mean``). Other signals of interest (displacements, loads,
accelerations) follow the same way: :math:`Y_1 = G(\\omega) U_1`,
:math:`Y_0 = G_0 U_0 + \\bar y` (``output_harmonic``, ``output_mean``).

Conventions
-----------
- The element's own stiffness is part of :math:`f_j`, not of :math:`H`: the plant is the
  *disconnected* one (the soft-actuator plant of the reference paper), closed only by the
  elements. A free play ``FreePlay(k, gap)`` contributes its whole law
  :math:`u = -k(s \\mp \\delta)`; the plant does not contain :math:`k`.
- Row/column ``j`` of :math:`H` belongs to ``elements[j]``: column ``j`` is the response to a
  unit force at ``elements[j].input``, row ``j`` the controlling signal
  ``elements[j].output`` (minus ``elements[j].command`` if any) of the element.
- Units are those of the signals (e.g. rad per N m for a hinge rotation over a hinge moment);
  :math:`\\omega` in rad/s, > 0.
- :math:`H(\\omega)` must be analytic in :math:`s = i\\omega` (a causal linear system): the
  solvers use :math:`\\partial H/\\partial\\sigma = -i\\,\\partial H/\\partial\\omega` at
  :math:`s = i\\omega` (Cauchy-Riemann) to assess the stability of a cycle.

A plant may in addition provide ``harmonic_derivative(omega) -> dH/domega`` (complex
``(n, n)``) and ``output_harmonic_derivative(omega)`` (``(m, n)``); the solver
(:mod:`aeroservo.analysis.harmonic.solve`) uses them when present, and otherwise
differentiates ``harmonic`` numerically (central differences with Richardson extrapolation).

Implementations: any disconnected state-space plant
(:class:`~aeroservo.analysis.harmonic.StateSpaceHarmonicPlant`: the rational approximation of
the aerodynamics); the Conner section on the exact Theodorsen matrix
(:class:`~aeroservo.models.conner.harmonic.TheodorsenHarmonicPlant`, or
:meth:`~aeroservo.models.conner.ConnerSection.harmonic_plant`); the aircraft plants
(:class:`~aeroservo.studies.harmonic.LoopHarmonicPlant`).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from aeroservo.nonlinear.elements import Element

__all__ = ["HarmonicPlant"]


@runtime_checkable
class HarmonicPlant(Protocol):
    """The linear part seen by n piecewise-linear elements, in the frequency domain.

    The elements read the controlling signals s_j and feed back forces u_j = f_j(s_j)
    (:mod:`aeroservo.nonlinear.elements`). For u = U0 + Re(U1 e^{i w t}) the steady response
    is s = S0 + Re(S1 e^{i w t}) with S1 = harmonic(w) @ U1 and S0 = H0 @ U0 + s_bar.

    Attributes
    ----------
    elements : the n elements (:class:`~aeroservo.nonlinear.FreePlay` /
        :class:`~aeroservo.nonlinear.PiecewiseLinear`), in the order of the rows and columns
        of :meth:`harmonic` and :meth:`mean`.
    outputs : names of the m other recovered signals (rows of :meth:`output_harmonic` and
        :meth:`output_mean`; may be empty).
    """

    elements: tuple[Element, ...]
    outputs: tuple[str, ...]

    def harmonic(self, omega: float) -> np.ndarray:
        """H(omega): complex (n, n), S1 = H @ U1, for omega > 0 (rad/s)."""
        ...

    def mean(self) -> tuple[np.ndarray, np.ndarray]:
        """(H0, s_bar): the static gain (n, n) real and the mean (n,) of the controlling
        signals with all element forces zero; S0 = H0 @ U0 + s_bar."""
        ...

    def output_harmonic(self, omega: float) -> np.ndarray:
        """G(omega): complex (m, n), Y1 = G @ U1 for the signals :attr:`outputs`."""
        ...

    def output_mean(self) -> tuple[np.ndarray, np.ndarray]:
        """(G0, y_bar): real (m, n) and (m,), Y0 = G0 @ U0 + y_bar."""
        ...
