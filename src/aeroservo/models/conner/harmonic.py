"""Conner's section as a :class:`~aeroservo.analysis.harmonic.HarmonicPlant` on the *exact*
Theodorsen matrix (:class:`TheodorsenHarmonicPlant`; no rational approximation, no time
integration).

The disconnected section (flap spring removed, the free play closes it) per unit span:

.. math::

    Z(\\omega)\\,X = e_\\beta\\,M_{flap}, \\qquad
    Z(\\omega) = -\\omega^2 M + i\\omega B + K_{dis} - q\\,Q(i\\omega b/V),

so from the hinge moment to the flap rotation (the free play's controlling signal) and to
:math:`(h, \\alpha, \\beta)`

.. math::

    H(\\omega) = e_\\beta^T Z^{-1} e_\\beta, \\qquad G(\\omega) = Z^{-1} e_\\beta, \\qquad
    H_0 = e_\\beta^T Z(0)^{-1} e_\\beta,

with :math:`dZ/d\\omega = -2\\omega M + iB - q\\,(b/V)\\,dQ/dk` and, from
:math:`Q = A_2 (ik)^2 + A_1 ik + A_0 + C(k) r (s_0 + ik s_1)^T`,

.. math::

    \\frac{dQ}{dk} = -2k A_2 + i A_1 + C'(k)\\, r(s_0 + ik s_1)^T + i C(k)\\, r s_1^T,
    \\qquad C'(k) = i\\,\\frac{H_0^2 + H_1^2 - H_0 H_1/k}{(H_1 + i H_0)^2}

(:math:`H_n = H_n^{(2)}(k)`, from :math:`H_0' = -H_1`, :math:`H_1' = H_0 - H_1/k`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import hankel2

from aeroservo._checks import positive_number
from aeroservo.aero.theodorsen import TheodorsenSection
from aeroservo.aero.theodorsen.function import theodorsen_function
from aeroservo.errors import ModelError
from aeroservo.models.conner.parameters import DOFS, ConnerParameters
from aeroservo.nonlinear.elements import Element, FreePlay

__all__ = ["TheodorsenHarmonicPlant", "theodorsen_derivative"]


def theodorsen_derivative(k: float) -> complex:
    """dC/dk of Theodorsen's function at reduced frequency k > 0 (module notes)."""
    kk = positive_number("k", k)
    h0, h1 = hankel2(0, kk), hankel2(1, kk)
    return complex(1j * (h0 * h0 + h1 * h1 - h0 * h1 / kk) / (h1 + 1j * h0) ** 2)


@dataclass(frozen=True, eq=False)
class TheodorsenHarmonicPlant:
    """The disconnected Conner section at airspeed ``speed`` (m/s), closed by ``element``
    (default: the section's free play), on the exact Theodorsen matrix.

    ``outputs`` are ``h``, ``alpha``, ``beta`` (m, rad, rad)."""

    params: ConnerParameters
    speed: float
    element: FreePlay
    outputs: tuple[str, ...] = DOFS

    def __post_init__(self) -> None:
        object.__setattr__(self, "speed", positive_number("speed", self.speed))
        if not isinstance(self.element, FreePlay):
            raise ModelError(f"TheodorsenHarmonicPlant: element must be the flap's FreePlay, "
                             f"got {type(self.element).__name__}")
        if tuple(self.outputs) != DOFS:
            raise ModelError(f"TheodorsenHarmonicPlant: outputs are {DOFS}")
        p = self.params
        aero = TheodorsenSection(b=p.b, a=p.a, c=p.c)
        # the matrices of Q(ik) = A2 (ik)^2 + A1 ik + A0 + C(k) r (s0 + ik s1)^T, once
        object.__setattr__(self, "_nc", aero.noncirculatory())
        object.__setattr__(self, "_circ", aero.circulatory())
        object.__setattr__(self, "_m", p.mass_matrix())
        object.__setattr__(self, "_b", p.damping_matrix())
        object.__setattr__(self, "_k", p.stiffness_matrix("disconnected"))

    def _gaf(self, k: float) -> np.ndarray:
        """Theodorsen's Q(ik) (as :meth:`TheodorsenSection.matrix`)."""
        a2, a1, a0 = self._nc
        r, s0, s1 = self._circ
        ik = 1j * k
        return (ik * ik * a2 + ik * a1 + a0
                + complex(theodorsen_function(k)) * np.outer(r, s0 + ik * s1))

    @property
    def elements(self) -> tuple[Element, ...]:
        """The flap free play (one element)."""
        return (self.element,)

    def _q(self) -> float:
        return 0.5 * self.params.rho * self.speed * self.speed

    def dynamic_matrix(self, omega: float) -> np.ndarray:
        """Z(omega) of the disconnected section (N/m, N m/rad per span)."""
        w = float(omega)
        k = abs(w) * self.params.b / self.speed
        return -w * w * self._m + 1j * w * self._b + self._k - self._q() * self._gaf(k)

    def _dz(self, omega: float) -> np.ndarray:
        p = self.params
        w = float(omega)
        k = w * p.b / self.speed
        a2, a1, _ = self._nc
        r, s0, s1 = self._circ
        ck = complex(theodorsen_function(k))
        dq = (-2.0 * k * a2 + 1j * a1 + theodorsen_derivative(k) * np.outer(r, s0 + 1j * k * s1)
              + 1j * ck * np.outer(r, s1))
        return -2.0 * w * self._m + 1j * self._b - self._q() * (p.b / self.speed) * dq

    def _column(self, omega: float) -> np.ndarray:
        w = float(omega)
        if not np.isfinite(w) or w <= 0.0:
            raise ModelError(f"conner harmonic plant: omega must be finite and > 0 rad/s, "
                             f"got {w}")
        return np.linalg.solve(self.dynamic_matrix(w), np.array([0.0, 0.0, 1.0]))

    def harmonic(self, omega: float) -> np.ndarray:
        """H = e_beta^T Z^-1 e_beta (rad per N m per span), (1, 1)."""
        return self._column(omega)[2:].reshape(1, 1)

    def harmonic_derivative(self, omega: float) -> np.ndarray:
        """dH/domega = -e^T Z^-1 Z' Z^-1 e."""
        g = self._column(omega)
        z = self.dynamic_matrix(omega)
        return -np.linalg.solve(z, self._dz(omega) @ g)[2:].reshape(1, 1)

    def output_harmonic(self, omega: float) -> np.ndarray:
        """G = Z^-1 e_beta, (3, 1) for (h, alpha, beta)."""
        return self._column(omega).reshape(3, 1)

    def output_harmonic_derivative(self, omega: float) -> np.ndarray:
        """dG/domega = -Z^-1 Z' Z^-1 e."""
        g = self._column(omega)
        return -np.linalg.solve(self.dynamic_matrix(omega), self._dz(omega) @ g).reshape(3, 1)

    def _static(self) -> np.ndarray:
        z0 = np.real(self.dynamic_matrix(0.0))
        try:
            return np.linalg.solve(z0, np.array([0.0, 0.0, 1.0]))
        except np.linalg.LinAlgError:
            raise ModelError(f"conner harmonic plant at {self.speed} m/s: the disconnected "
                             "section has no static equilibrium (divergence)") from None

    def mean(self) -> tuple[np.ndarray, np.ndarray]:
        """(H0, 0): no trim and no mean input in the plant; a flap preload is a constant
        force of the element (``FreePlay.preload``), which reaches the mean through the
        describing function's mean :math:`F_0` (:mod:`aeroservo.nonlinear.describing`):
        :math:`b = H_0 F_0(a, b)`."""
        return self._static()[2:].reshape(1, 1), np.zeros(1)

    def output_mean(self) -> tuple[np.ndarray, np.ndarray]:
        """(G0 (3, 1), 0)."""
        return self._static().reshape(3, 1), np.zeros(3)
