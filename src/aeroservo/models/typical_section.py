"""The typical section: 2-DOF (plunge, pitch) and 3-DOF (with trailing-edge flap).

A rigid flat-plate airfoil of semi-chord ``b`` on a plunge spring and a pitch spring at the
elastic axis, optionally with a flap on a hinge spring, in incompressible flow with Theodorsen's
exact unsteady aerodynamics (:mod:`aeroservo.aero.theodorsen`, whose degrees of freedom and
signs are used unchanged: ``h`` plunge of the elastic axis in metres, positive down; ``alpha``
pitch, nose up; ``beta`` flap rotation, trailing edge down). Per unit span,

.. math::

    M \\ddot x + K x = q\\, Q(ik)\\, x, \\qquad x = \\{h, \\alpha, \\beta\\}^T,
    \\qquad k = \\omega b / V,

.. math::

    M = m \\begin{bmatrix} 1 & b x_\\theta & b x_\\beta \\\\
        b x_\\theta & b^2 r^2 & b^2 (r_\\beta^2 + (c - a) x_\\beta) \\\\
        b x_\\beta & b^2 (r_\\beta^2 + (c - a) x_\\beta) & b^2 r_\\beta^2 \\end{bmatrix},
    \\qquad
    K = \\mathrm{diag}\\left(m\\,\\omega_h^2,\\ m b^2 r^2 \\omega_\\theta^2,\\
        m b^2 r_\\beta^2 \\omega_\\beta^2\\right),

(Hodges & Pierce 2011 [1]_, ch. 5; Theodorsen & Garrick 1940 [2]_ for the flap terms), with
``m`` the mass per unit span, :math:`x_\\theta` the CG offset aft of the elastic axis and
:math:`x_\\beta` the flap CG offset aft of the hinge (semi-chords),
:math:`r^2 = I_\\theta/(m b^2)`, :math:`r_\\beta^2 = I_\\beta/(m b^2)` (pitch inertia about the
elastic axis, flap inertia about the hinge), :math:`\\omega_h = \\sigma\\,\\omega_\\theta`,
:math:`\\omega_\\beta = \\sigma_\\beta\\,\\omega_\\theta`, and the mass ratio
:math:`\\mu = m/(\\pi\\rho b^2)`, i.e. the air density is :math:`\\rho = m/(\\mu\\pi b^2)`.

Flutter results of the typical section depend only on the non-dimensional parameters: speeds
scale as :math:`U/(b\\,\\omega_\\theta)` and frequencies as :math:`\\omega/\\omega_\\theta`
(:meth:`TypicalSection.speed_ratio`).

References
----------
.. [1] D. H. Hodges and G. A. Pierce, *Introduction to Structural Dynamics and
   Aeroelasticity*, 2nd ed., Cambridge University Press, 2011, chapter 5.
.. [2] T. Theodorsen and I. E. Garrick, "Mechanism of flutter: a theoretical and experimental
   investigation of the flutter problem", NACA Report 685, 1940.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from aeroservo._checks import positive_number as _positive
from aeroservo._checks import real_number as _real
from aeroservo._data import data_path as _data_path
from aeroservo.aero.theodorsen import TheodorsenSection
from aeroservo.errors import ModelError
from aeroservo.io.toml import read_parameters
from aeroservo.rfa import RFA

__all__ = [
    "HODGES_PIERCE_PARAMETERS",
    "Flap",
    "TypicalSection",
    "hodges_pierce_section",
]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

#: Parameters of the Hodges & Pierce (2011, ch. 5) flutter example: a, x_theta, mu, r2, sigma,
#: read from ``[parameters]`` of the packaged ``hodges_pierce/reference.toml``
#: (:mod:`aeroservo.validation.data`).
HODGES_PIERCE_PARAMETERS: tuple[tuple[str, float], ...] = tuple(read_parameters(
    _data_path("hodges_pierce", "reference.toml"), ("a", "x_theta", "mu", "r2", "sigma"),
    "Hodges & Pierce parameters").items())




@dataclass(frozen=True)
class Flap:
    """Trailing-edge flap of a 3-DOF typical section (Theodorsen & Garrick 1940).

    Parameters
    ----------
    c : float
        Hinge position aft of mid-chord, semi-chords, ``-1 < c < 1``.
    x_beta : float
        Flap CG aft of the hinge, semi-chords (static moment :math:`S_\\beta = m b x_\\beta`,
        with ``m`` the mass of the whole section).
    r2_beta : float
        :math:`r_\\beta^2 = I_\\beta/(m b^2)`, flap inertia about the hinge (> 0).
    sigma_beta : float
        :math:`\\omega_\\beta/\\omega_\\theta`, uncoupled flap frequency ratio (>= 0).
    """

    c: float
    x_beta: float
    r2_beta: float
    sigma_beta: float

    def __post_init__(self) -> None:
        c = _real("Flap.c", self.c)
        if not -1.0 < c < 1.0:
            raise ModelError(f"Flap.c: hinge position must satisfy -1 < c < 1, got {c}")
        object.__setattr__(self, "c", c)
        object.__setattr__(self, "x_beta", _real("Flap.x_beta", self.x_beta))
        object.__setattr__(self, "r2_beta", _positive("Flap.r2_beta", self.r2_beta))
        sb = _real("Flap.sigma_beta", self.sigma_beta)
        if sb < 0.0:
            raise ModelError(f"Flap.sigma_beta: expected a value >= 0, got {sb}")
        object.__setattr__(self, "sigma_beta", sb)


@dataclass(frozen=True)
class TypicalSection:
    """A 2-DOF (h, alpha) or 3-DOF (h, alpha, beta) typical section per unit span.

    Parameters
    ----------
    a : float
        Elastic axis aft of mid-chord, semi-chords.
    x_theta : float
        CG aft of the elastic axis, semi-chords.
    mu : float
        Mass ratio :math:`m/(\\pi\\rho b^2)` (> 0).
    r2 : float
        :math:`r^2 = I_\\theta/(m b^2)`, pitch inertia about the elastic axis (> 0).
    sigma : float
        :math:`\\omega_h/\\omega_\\theta` (>= 0).
    b : float
        Semi-chord, m (> 0).
    omega_theta : float
        Uncoupled pitch frequency, rad/s (> 0).
    m : float
        Mass per unit span, kg/m (> 0); with ``mu`` and ``b`` it fixes the density
        :math:`\\rho = m/(\\mu\\pi b^2)`.
    flap : Flap or None
        Flap for the 3-DOF section; None for 2 DOF.

    Raises
    ------
    ModelError
        Non-finite or out-of-range parameters, a mass matrix that is not positive definite.
    """

    a: float
    x_theta: float
    mu: float
    r2: float
    sigma: float
    b: float = 1.0
    omega_theta: float = 1.0
    m: float = 1.0
    flap: Flap | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "a", _real("TypicalSection.a", self.a))
        if not -1.0 <= self.a <= 1.0:
            raise ModelError(f"TypicalSection.a: elastic axis must be on the chord, got {self.a}")
        object.__setattr__(self, "x_theta", _real("TypicalSection.x_theta", self.x_theta))
        for name in ("mu", "r2", "b", "omega_theta", "m"):
            object.__setattr__(self, name, _positive(f"TypicalSection.{name}", getattr(self, name)))
        sigma = _real("TypicalSection.sigma", self.sigma)
        if sigma < 0.0:
            raise ModelError(f"TypicalSection.sigma: expected a value >= 0, got {sigma}")
        object.__setattr__(self, "sigma", sigma)
        if self.flap is not None and not isinstance(self.flap, Flap):
            raise ModelError(f"TypicalSection.flap: expected a Flap or None, got {self.flap!r}")
        mass = self._mass()
        if np.linalg.eigvalsh(mass).min() <= 0.0:
            raise ModelError(
                "TypicalSection: the mass matrix is not positive definite (need r2 > x_theta^2 "
                "and, with a flap, consistent x_beta and r2_beta)"
            )

    # ----------------------------------------------------------------------------------------
    @property
    def ndof(self) -> int:
        """2 (h, alpha) or 3 (h, alpha, beta)."""
        return 2 if self.flap is None else 3

    @property
    def dofs(self) -> tuple[str, ...]:
        """Names of the degrees of freedom: ``("h", "alpha"[, "beta"])``."""
        return ("h", "alpha", "beta")[: self.ndof]

    @property
    def rho(self) -> float:
        """Air density :math:`\\rho = m/(\\mu\\pi b^2)`, kg/m^3."""
        return self.m / (self.mu * math.pi * self.b**2)

    @property
    def omega_h(self) -> float:
        """Uncoupled plunge frequency :math:`\\sigma\\omega_\\theta`, rad/s."""
        return self.sigma * self.omega_theta

    @property
    def aero(self) -> TheodorsenSection:
        """Theodorsen aerodynamics of the section (same b, a and hinge)."""
        return TheodorsenSection(b=self.b, a=self.a, c=None if self.flap is None else self.flap.c)

    def _mass(self) -> FloatArray:
        m, b = self.m, self.b
        mass = np.zeros((3, 3))
        mass[0, 0] = m
        mass[0, 1] = mass[1, 0] = m * b * self.x_theta
        mass[1, 1] = m * b * b * self.r2
        if self.flap is not None:
            f = self.flap
            mass[0, 2] = mass[2, 0] = m * b * f.x_beta
            mass[1, 2] = mass[2, 1] = m * b * b * (f.r2_beta + (f.c - self.a) * f.x_beta)
            mass[2, 2] = m * b * b * f.r2_beta
        n = self.ndof
        return mass[:n, :n]

    @property
    def Mhh(self) -> FloatArray:
        """Mass matrix per unit span (kg/m, kg, kg m), DOFs :attr:`dofs`."""
        return self._mass()

    @property
    def Khh(self) -> FloatArray:
        """Stiffness matrix per unit span: :math:`\\mathrm{diag}(m\\omega_h^2,
        m b^2 r^2\\omega_\\theta^2[, m b^2 r_\\beta^2\\omega_\\beta^2])`."""
        m, b, wt = self.m, self.b, self.omega_theta
        diag = [m * self.omega_h**2, m * b * b * self.r2 * wt**2]
        if self.flap is not None:
            diag.append(m * b * b * self.flap.r2_beta * (self.flap.sigma_beta * wt) ** 2)
        return np.diag(diag)

    @property
    def Bhh(self) -> FloatArray:
        """Structural damping matrix (zero: the typical section is undamped)."""
        return np.zeros((self.ndof, self.ndof))

    def speed_ratio(self, speed: ArrayLike) -> FloatArray | float:
        """Non-dimensional airspeed :math:`U/(b\\,\\omega_\\theta)`."""
        out = np.asarray(speed, dtype=np.float64) / (self.b * self.omega_theta)
        return float(out) if out.ndim == 0 else out

    def gaf(self, k: ArrayLike, reference_length: float | None = None) -> ComplexArray:
        """Theodorsen's Q(ik) per unit dynamic pressure and unit span, DOFs :attr:`dofs`.

        Parameters
        ----------
        k : array_like
            Reduced frequencies :math:`\\omega L/V`, >= 0.
        reference_length : float or None
            L, m; default the semi-chord b (then this is
            :func:`~aeroservo.aero.theodorsen.section_matrix`).

        Returns
        -------
        ndarray of complex, shape ``k.shape + (n, n)``
        """
        length = (
            self.b if reference_length is None else _positive("reference_length", reference_length)
        )
        kk = np.asarray(k, dtype=np.float64) * (self.b / length)
        return self.aero.matrix(kk)

    def divergence_dynamic_pressure(self) -> float | None:
        """Smallest dynamic pressure (Pa) with :math:`\\det(K - q\\,Q(0)) = 0`, None if none.

        Static divergence: the eigenvalues :math:`1/q` of :math:`Q(0)\\,\\xi = (1/q)\\,K\\xi`;
        for the 2-DOF section :math:`q_D = k_\\theta/(2\\pi b^2 (1 + 2a))`, i.e.
        :math:`U_D/(b\\omega_\\theta) = \\sqrt{\\mu r^2/(1 + 2a)}` (Hodges & Pierce 2011, ch. 5).
        """
        kmat = self.Khh
        if np.linalg.matrix_rank(kmat) < self.ndof:
            return 0.0
        inv_q = scipy.linalg.eigvals(self.gaf(0.0).real, kmat)
        cand = [z.real for z in inv_q if abs(z.imag) <= 1e-12 * abs(z) and z.real > 0.0]
        if not cand:
            return None
        return 1.0 / max(cand)

    def divergence_speed(self) -> float | None:
        """Static divergence speed :math:`U_D = \\sqrt{2 q_D/\\rho}`, m/s (None if none)."""
        q_d = self.divergence_dynamic_pressure()
        return None if q_d is None else math.sqrt(2.0 * q_d / self.rho)

    # ----------------------------------------------------------------------------------------
    def state_matrix(self, speed: float, rfa: RFA) -> FloatArray:
        """State matrix :math:`A_{ae}` of Eq. (6) of the reference paper at airspeed V.

        The paper writes the equations with its aerodynamic matrices on the left-hand side
        (:math:`\\bar M = M_{hh} + (qL^2/V^2) A_2`, stiffness :math:`K_{hh} + q A_0`), i.e. its
        :math:`\\tilde Q` is the negative of ours (:math:`M\\ddot\\xi + K\\xi = q\\,Q\\,\\xi`).
        With the RFA of our Q (Eq. 7, :math:`k = \\omega L/V`, ``L = rfa.reference_length``)
        the paper's matrices are :math:`A_i^{p} = -A_i`, :math:`D^{p} = -D`, and

        .. math::

            \\begin{Bmatrix}\\dot\\xi\\\\ \\ddot\\xi\\\\ \\dot x_a\\end{Bmatrix} =
            \\begin{bmatrix} 0 & I & 0 \\\\
              -\\bar M^{-1}(K + qA_0^{p}) & -\\bar M^{-1}(B + \\frac{qL}{V}A_1^{p}) &
              -q\\bar M^{-1}D^{p} \\\\
              0 & E & \\frac{V}{L}R \\end{bmatrix}
            \\begin{Bmatrix}\\xi\\\\ \\dot\\xi\\\\ x_a\\end{Bmatrix},
            \\qquad \\bar M = M + \\frac{qL^2}{V^2}A_2^{p}.

        Parameters
        ----------
        speed : float
            Airspeed V, m/s (> 0).
        rfa : RFA
            Rational approximation of :meth:`gaf` (``n x n``), fitted on
            ``self.gaf(k, rfa.reference_length)``.

        Returns
        -------
        ndarray, shape (2n + n_lag, 2n + n_lag)
        """
        if not isinstance(rfa, RFA):
            raise ModelError(f"rfa: expected an RFA, got {type(rfa).__name__}")
        n = self.ndof
        if (rfa.n_rows, rfa.n_cols) != (n, n):
            raise ModelError(
                f"rfa: expected a {n}x{n} approximation (DOFs {self.dofs}), got "
                f"{rfa.n_rows}x{rfa.n_cols}"
            )
        v = _positive("speed", speed)
        q = 0.5 * self.rho * v * v
        length = rfa.reference_length
        a0p, a1p, a2p, dp = -rfa.A0, -rfa.A1, -rfa.A2, -rfa.D  # the paper's sign
        m_bar = self.Mhh + q * length**2 / v**2 * a2p
        try:
            mbi = np.linalg.inv(m_bar)
        except np.linalg.LinAlgError as exc:
            raise ModelError(f"state_matrix: M_bar is singular at V = {v} m/s") from exc
        n_a = rfa.n_states
        a = np.zeros((2 * n + n_a, 2 * n + n_a))
        a[:n, n : 2 * n] = np.eye(n)
        a[n : 2 * n, :n] = -mbi @ (self.Khh + q * a0p)
        a[n : 2 * n, n : 2 * n] = -mbi @ (self.Bhh + q * length / v * a1p)
        a[n : 2 * n, 2 * n :] = -q * mbi @ dp
        a[2 * n :, n : 2 * n] = rfa.E
        a[2 * n :, 2 * n :] = v / length * rfa.R
        return a

    def state_family(self, rfa: RFA) -> Callable[[float], FloatArray]:
        """``V -> state_matrix(V, rfa)``, for :func:`~aeroservo.analysis.root_locus`."""
        self.state_matrix(1.0, rfa)  # validate once

        def system_at(speed: float) -> FloatArray:
            return self.state_matrix(speed, rfa)

        return system_at


def hodges_pierce_section(
    reference: str | Path | None = None,
    *,
    b: float = 1.0,
    omega_theta: float = 1.0,
    rho: float = 1.225,
) -> TypicalSection:
    """The 2-DOF typical section of Hodges & Pierce's flutter example (2011, ch. 5).

    :math:`a = -1/5`, :math:`x_\\theta = 1/10`, :math:`\\mu = 20`, :math:`r^2 = 6/25`,
    :math:`\\sigma = 2/5`; reference results (exact Theodorsen, ``validation/hodges_pierce``):
    :math:`U_F/(b\\omega_\\theta) \\approx 2.184`, :math:`\\omega_F/\\omega_\\theta \\approx 0.649`,
    divergence :math:`U_D/(b\\omega_\\theta) = 2\\sqrt2`.

    Parameters
    ----------
    reference : path or None
        A ``reference.toml`` with a ``[parameters]`` table (a, x_theta, mu, r2, sigma) to read
        the parameters from; default: :data:`HODGES_PIERCE_PARAMETERS`.
    b : float
        Semi-chord, m (default 1).
    omega_theta : float
        Pitch frequency, rad/s (default 1).
    rho : float
        Air density, kg/m^3 (default 1.225); the mass per unit span is
        :math:`m = \\mu\\pi\\rho b^2`.

    Returns
    -------
    TypicalSection
    """
    params = dict(HODGES_PIERCE_PARAMETERS)
    if reference is not None:
        params = read_parameters(reference, list(params), "reference")
    b = _positive("b", b)
    rho = _positive("rho", rho)
    mass = _positive("mu", params["mu"]) * math.pi * rho * b * b
    return TypicalSection(
        a=params["a"],
        x_theta=params["x_theta"],
        mu=params["mu"],
        r2=params["r2"],
        sigma=params["sigma"],
        b=b,
        omega_theta=omega_theta,
        m=mass,
    )
