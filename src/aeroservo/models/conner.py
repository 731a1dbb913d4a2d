"""The typical section with flap free play of Conner, Tang, Dowell & Virgin (1997).

A rigid airfoil of semi-chord ``b`` on a plunge spring and a pitch spring at the elastic axis,
with a trailing-edge flap on a hinge spring that has free play, in incompressible flow (the
wind-tunnel model of Conner et al. [1]_; Tang, Conner & Dowell [2]_). It is built with exactly
the machinery of the aircraft (reference paper, Eqs. 6-11): Theodorsen's exact aerodynamic
matrix (:class:`~aeroservo.aero.theodorsen.TheodorsenSection`), a rational approximation of
it (Eq. 7, :mod:`aeroservo.rfa`), the direct-force plant of Eq. (6)
(:func:`~aeroservo.ase.plant.aeroelastic_plant`) with the hinge moment ``M_flap`` as input
and the flap rotation ``delta_flap`` as output, and the free play as a nonlinear feedback
element (:class:`~aeroservo.nonlinear.FreePlay`, Eq. 10) around the *disconnected* plant.

Equations of motion
-------------------
Degrees of freedom :math:`x = \\{h, \\alpha, \\beta\\}` with the signs of
:mod:`aeroservo.aero.theodorsen`: plunge of the elastic axis positive down (m), pitch nose up
and flap rotation relative to the wing trailing edge down (rad). Per unit span,

.. math::

    M\\ddot x + B\\dot x + K x = q\\,Q(ik)\\,x + \\{0, 0, 1\\}^T M_{flap},

.. math::

    M = \\begin{bmatrix} m_t & S_\\alpha & S_\\beta \\\\
          S_\\alpha & I_\\alpha & I_\\beta + b(c - a) S_\\beta \\\\
          S_\\beta & I_\\beta + b(c - a) S_\\beta & I_\\beta \\end{bmatrix},
    \\qquad K = \\mathrm{diag}(K_h, K_\\alpha, K_\\beta),

the mass matrix of Theodorsen & Garrick [3]_ (their Eq. 1 with
:math:`S_\\alpha = m b x_\\alpha`, :math:`S_\\beta = m b x_\\beta`,
:math:`I_\\beta + b(c - a)S_\\beta = m b^2 [r_\\beta^2 + (c - a)x_\\beta]`, as in
:class:`~aeroservo.models.typical_section.TypicalSection`) and of Conner et al. [1]_ (their
Eq. 1), except that the plunge inertia is the *total* plunging mass :math:`m_t` (wing, flap
and the supports that move with them in the tunnel), while the static unbalances
:math:`S_\\alpha, S_\\beta` and inertias are those of the wing and flap alone (Conner et al.,
Table 1; Tang et al. [2]_).

Damping. Conner et al. give modal damping ratios :math:`\\zeta_h, \\zeta_\\alpha,
\\zeta_\\beta` measured on the uncoupled degrees of freedom; the damping is viscous, per
degree of freedom,
:math:`B = \\mathrm{diag}(2\\zeta_i\\sqrt{K_{ii} M_{ii}}) = \\mathrm{diag}(2\\zeta_i
\\omega_i M_{ii})` with the *connected* uncoupled frequencies
:math:`\\omega_i = \\sqrt{K_{ii}/M_{ii}}` (4.59, 8.38 and 17.4 Hz). The flap's viscous damping
is a property of its hinge bearing: it stays the same inside the free-play zone, where the
spring force vanishes, so :math:`B` is built once from the connected stiffness and used for
the connected, the disconnected and the free-play plants alike (the plant's own
``damping=`` option would derive :math:`\\omega_\\beta` from the disconnected stiffness, i.e.
zero, and drop the flap damping).

Coordinates (a documented choice). The "modal" basis of the plant is the physical one: the
generalized coordinates :math:`\\xi` are :math:`(h, \\alpha, \\beta)` themselves, with
:math:`M_{hh} = M` and :math:`K_{hh} = \\mathrm{diag}(K_h, K_\\alpha, 0)` (flap spring
removed: the *disconnected* basis, the soft-actuator basis of the reference paper). The
basis's shapes map them onto two nodes (body axes x aft, y right, z up): node 1 on the
elastic axis (:math:`t_z = -h`, :math:`r_y = \\alpha`) and node 2 on the hinge line
(:math:`t_z = -h - (c - a) b\\,\\alpha`, :math:`r_y = \\alpha + \\beta`, the flap's absolute
rotation); the flap spring ``flap`` is the relative rotation :math:`r_{y,2} - r_{y,1} =
\\beta`. Its eigenvalues are those of the pencil :math:`(K_{hh}, M_{hh})` (the plant uses them
only to check the reduced-frequency range).

Plants. ``plant(V, "disconnected")`` is Eq. (6) of this basis with input ``M_flap``;
``plant(V, "connected")`` closes it with the nominal spring,
:math:`M_{flap} = -K_\\beta\\,\\delta_{flap}` (Eq. 10 with zero free play), and the free-play
system is the disconnected plant with :meth:`ConnerSection.freeplay`,
:math:`M_{flap} = -K_\\beta(\\beta \\mp \\delta)` outside the gap :math:`|\\beta| \\le \\delta`,
0 inside. The outputs are ``h`` (m, down), ``alpha``, ``beta`` (rad), their rates
``h_dot``, ``alpha_dot``, ``beta_dot`` and ``delta_flap`` (= beta, the free-play element's
controlling signal).

Aerodynamics. Theodorsen's matrix is :math:`Q(ik) = Q_{nc}(ik) + C(k)\\,r\\,s^T(ik)`: a
quadratic polynomial in :math:`ik` (non-circulatory) plus Theodorsen's function times a
rank-one matrix (circulatory lift at the quarter chord times the three-quarter-chord
downwash, Theodorsen 1935). A rational approximation whose lag states are shared by all
terms (Karpel's Minimum-State method, :class:`~aeroservo.rfa.MinimumState`) therefore
represents it with as many lag states as roots, which is what R. T. Jones' two-lag
approximation of :math:`C(k)` does in Conner's own model; Roger's method would need three
states per root (one per column) for the same accuracy. The default is
:data:`RFA_METHOD` (4 lag states, k = 0 matched exactly), fitted on
:math:`0 \\le k \\le k_{max}` with :math:`k_{max}` chosen so that every structural mode
stays inside the fitted range with a margin over the model's speed range (see
:func:`fit_k_max`).

Describing function. :meth:`ConnerSection.harmonic_balance` and
:meth:`ConnerSection.equivalent_flutter` solve the first-harmonic balance of the free-play
section on the exact Theodorsen matrix (the spring replaced by its describing function
:func:`freeplay_describing_function`): an independent check of the simulated limit cycles
(no RFA, no time integration). The flutter speed of the equivalent linear system first falls
with the equivalent flap stiffness N (from the K_beta = 0 flutter point, 6.73 m/s, 4.21 Hz, to
a fold at 3.82 m/s, N = 0.05 K_beta, 4.50 Hz), then rises: the stable cycles, with N above the
fold's, are at 4.5-5 Hz on the low-frequency branch, and a small disturbance grows into one
only above 6.73 m/s (bistability below).

References
----------
.. [1] M. D. Conner, D. M. Tang, E. H. Dowell and L. N. Virgin, "Nonlinear behavior of a
   typical airfoil section with control surface freeplay: a numerical and experimental
   study", Journal of Fluids and Structures 11 (1997) 89-109.
.. [2] D. M. Tang, M. D. Conner and E. H. Dowell, "Reduced-order aerodynamic model and its
   application to a nonlinear aeroelastic system", Journal of Aircraft 35(2), 1998; and
   AIAA Journal 36(7), 1998.
.. [3] T. Theodorsen and I. E. Garrick, "Mechanism of flutter: a theoretical and experimental
   investigation of the flutter problem", NACA Report 685, 1940.
.. [4] M. Karpel, "Design for active flutter suppression and gust alleviation using
   state-space aeroelastic modeling", Journal of Aircraft 19(3), 1982.
"""

from __future__ import annotations

import dataclasses
import math
import os
import tomllib
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
import scipy.linalg
import scipy.optimize
from numpy.typing import ArrayLike, NDArray

from aeroservo._checks import positive_number, real_number
from aeroservo.aero.theodorsen import TheodorsenSection
from aeroservo.analysis.flutter import FlutterPoint, RootLocus, flutter_points, root_locus
from aeroservo.ase.plant import aeroelastic_plant
from aeroservo.ase.statespace import StateSpaceModel
from aeroservo.errors import ExtrapolationWarning, ModelError
from aeroservo.nonlinear.elements import FreePlay
from aeroservo.nonlinear.simulate import SimulationResult, simulate
from aeroservo.rfa import RFA, Constraints, ErrorReport, MinimumState, Roger
from aeroservo.structure.model import Dof
from aeroservo.structure.modes import ModalBasis, SpringRow

__all__ = [
    "DISTURBANCE",
    "DOFS",
    "DURATION",
    "RFA_METHOD",
    "SPEED_RANGE",
    "TIME_STEP",
    "ConnerParameters",
    "ConnerSection",
    "HarmonicBalanceLCO",
    "build_conner",
    "default_parameters_path",
    "fit_k_max",
    "freeplay_amplitude_ratio",
    "freeplay_describing_function",
]

FloatArray = NDArray[np.float64]
Actuator = Literal["connected", "disconnected"]

#: the degrees of freedom (and plant output names), in order
DOFS = ("h", "alpha", "beta")
#: name of the flap hinge spring: plant input ``M_flap``, output ``delta_flap``
FLAP = "flap"
#: airspeeds the model is meant for, m/s (the experiment spans about 5.5-22 m/s)
SPEED_RANGE = (3.0, 30.0)
#: the fitted k covers this multiple of the highest connected in-vacuo frequency at the
#: lowest speed of SPEED_RANGE
FREQUENCY_MARGIN = 1.5
#: default rational approximation: Minimum-State, 4 shared lag states (see the module notes)
RFA_METHOD = MinimumState(n_lags=4)
#: reduced frequencies of the fit: k = 0 and this many points, log-spaced from 1e-3 k_max
N_FIT = 80
#: initial disturbance of the free-play simulations: pitch alpha(0) = DISTURBANCE * delta, all
#: else at rest (a release from a small pitch angle, well inside the gap's scale)
DISTURBANCE = 0.1
#: default duration (s) and output step (s) of the free-play simulations: 100 s are 500-1100
#: cycles of the LCOs (about 5 Hz below, 11 Hz above the change of branch near 0.53 U_F), the
#: first half of which is left to the transient. The step resolves the cycles of an 11 Hz
#: oscillation to the 1e-3 of the LCO classifier (:func:`aeroservo.nonlinear.lco.analyze_lco`
#: needs rtol > (2 pi f dt)^2 / 50, here 6e-4 at 11.3 Hz)
DURATION = 100.0
TIME_STEP = 0.0025
#: node ids of the basis: elastic axis and hinge line
NODE_EA, NODE_HINGE = 1, 2


def default_parameters_path() -> Path:
    """``conner1997/parameters.toml`` of the validation data packaged with aeroservo
    (:func:`aeroservo.validation.data.path`)."""
    from aeroservo.validation.data import path

    return path("conner1997", "parameters.toml")


# ---------------------------------------------------------------------------------------------
# Parameters
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ConnerParameters:
    """Physical parameters of Conner's section, per unit span, SI units (angles in rad).

    Attributes
    ----------
    b : semi-chord, m.
    a : elastic axis aft of mid-chord, semi-chords.
    c : hinge line aft of mid-chord, semi-chords.
    m_t : total plunging mass, kg/m.
    S_alpha, S_beta : static unbalances about the elastic axis and the hinge, kg m/m
        (positive: centre of mass aft).
    I_alpha, I_beta : inertias about the elastic axis and the hinge, kg m^2/m.
    K_h, K_alpha, K_beta : spring stiffnesses, N/m/m and N m/rad/m (K_beta outside the gap).
    zeta_h, zeta_alpha, zeta_beta : damping ratios of the uncoupled degrees of freedom.
    delta : free-play half-gap, rad (the total gap is 2 delta).
    rho : air density, kg/m^3.
    """

    b: float
    a: float
    c: float
    m_t: float
    S_alpha: float
    S_beta: float
    I_alpha: float
    I_beta: float
    K_h: float
    K_alpha: float
    K_beta: float
    zeta_h: float
    zeta_alpha: float
    zeta_beta: float
    delta: float
    rho: float

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, real_number(f"ConnerParameters.{f.name}",
                                                         getattr(self, f.name)))
        for name in ("b", "m_t", "I_alpha", "I_beta", "K_h", "K_alpha", "K_beta", "rho"):
            positive_number(f"ConnerParameters.{name}", getattr(self, name))
        for name in ("zeta_h", "zeta_alpha", "zeta_beta", "delta"):
            if getattr(self, name) < 0.0:
                raise ModelError(f"ConnerParameters.{name}: expected a value >= 0, got "
                                 f"{getattr(self, name)}")
        if not -1.0 <= self.a <= 1.0:
            raise ModelError(f"ConnerParameters.a: elastic axis must be on the chord "
                             f"(-1 <= a <= 1), got {self.a}")
        if not -1.0 < self.c < 1.0:
            raise ModelError(f"ConnerParameters.c: hinge must satisfy -1 < c < 1, got {self.c}")
        if np.linalg.eigvalsh(self.mass_matrix()).min() <= 0.0:
            raise ModelError("ConnerParameters: the mass matrix is not positive definite "
                             "(check m_t, S_alpha, S_beta, I_alpha, I_beta)")

    @classmethod
    def from_toml(cls, path: str | os.PathLike[str] | None = None) -> ConnerParameters:
        """Read ``[geometry]``, ``[mass]``, ``[stiffness]``, ``[damping]``, ``[freeplay]``
        (``delta_deg``, half-gap in degrees) and ``[air]`` of a ``parameters.toml`` (default
        :func:`default_parameters_path`)."""
        p = Path(path) if path is not None else default_parameters_path()
        try:
            with p.open("rb") as fh:
                data = tomllib.load(fh)
        except (OSError, tomllib.TOMLDecodeError) as exc:
            raise ModelError(f"Conner parameters: cannot read {p}: {exc}") from exc
        wanted = {
            "geometry": ("b", "a", "c"),
            "mass": ("m_t", "S_alpha", "S_beta", "I_alpha", "I_beta"),
            "stiffness": ("K_h", "K_alpha", "K_beta"),
            "damping": ("zeta_h", "zeta_alpha", "zeta_beta"),
            "freeplay": ("delta_deg",),
            "air": ("rho",),
        }
        values: dict[str, object] = {}
        for table, names in wanted.items():
            t = data.get(table)
            if not isinstance(t, dict):
                raise ModelError(f"Conner parameters: {p} has no [{table}] table")
            missing = [n for n in names if n not in t]
            if missing:
                raise ModelError(f"Conner parameters: {p} [{table}] lacks {missing}")
            values.update({n: t[n] for n in names})
        delta_deg = real_number(f"Conner parameters: {p} [freeplay] delta_deg",
                                values.pop("delta_deg"))
        return cls(**values, delta=math.radians(delta_deg))  # type: ignore[arg-type]

    # ----------------------------------------------------------------------------------------
    def mass_matrix(self) -> FloatArray:
        """M of the module docstring (Theodorsen & Garrick 1940; Conner et al. 1997)."""
        m_ab = self.I_beta + self.b * (self.c - self.a) * self.S_beta
        return np.array([[self.m_t, self.S_alpha, self.S_beta],
                         [self.S_alpha, self.I_alpha, m_ab],
                         [self.S_beta, m_ab, self.I_beta]])

    def stiffness_matrix(self, actuator: Actuator = "connected") -> FloatArray:
        """diag(K_h, K_alpha, K_beta) connected, diag(K_h, K_alpha, 0) disconnected."""
        kb = self.K_beta if _actuator(actuator) == "connected" else 0.0
        return np.diag([self.K_h, self.K_alpha, kb])

    def uncoupled_frequencies(self) -> FloatArray:
        """Connected uncoupled frequencies :math:`\\sqrt{K_{ii}/M_{ii}}`, rad/s."""
        return np.sqrt(np.diag(self.stiffness_matrix()) / np.diag(self.mass_matrix()))

    def damping_matrix(self) -> FloatArray:
        """:math:`B = \\mathrm{diag}(2\\zeta_i\\omega_i M_{ii})`, the connected uncoupled
        frequencies :math:`\\omega_i` (module docstring), N s/m, N m s/rad per span."""
        zeta = np.array([self.zeta_h, self.zeta_alpha, self.zeta_beta])
        return np.diag(2.0 * zeta * self.uncoupled_frequencies() * np.diag(self.mass_matrix()))

    def connected_frequencies_hz(self) -> FloatArray:
        """Coupled in-vacuo natural frequencies of the connected section, Hz, ascending."""
        w2 = scipy.linalg.eigvalsh(self.stiffness_matrix(), self.mass_matrix())
        return np.sqrt(np.maximum(w2, 0.0)) / (2.0 * math.pi)


def _actuator(value: object) -> Actuator:
    if value not in ("connected", "disconnected"):
        raise ModelError(f"actuator {value!r}: expected 'connected' or 'disconnected'")
    return value  # type: ignore[return-value]


def fit_k_max(params: ConnerParameters, speed_range: tuple[float, float] = SPEED_RANGE,
              margin: float = FREQUENCY_MARGIN) -> float:
    """Upper end of the fitted reduced frequencies,
    :math:`k_{max} = 2\\pi\\,(\\text{margin}\\cdot f_{max})\\,b / V_{min}`, with
    :math:`f_{max}` the highest coupled in-vacuo frequency of the connected section (the flap
    mode, 19.4 Hz) and :math:`V_{min}` the lowest speed of ``speed_range``: every structural
    mode of every plant in the speed range (the aerodynamic coupling lowers the flap
    frequency, the free-play plants move between the connected and disconnected ones) lies
    inside the fitted range, with ``margin`` (default 1.5) to spare for the flap's response at
    its own frequency."""
    v_min = positive_number("speed_range[0]", speed_range[0])
    f_max = float(params.connected_frequencies_hz()[-1])
    return 2.0 * math.pi * positive_number("margin", margin) * f_max * params.b / v_min


def freeplay_describing_function(amplitude_ratio: ArrayLike) -> np.ndarray:
    """First-harmonic describing function of the free-play spring, :math:`N(A)/K_\\beta`.

    For :math:`\\beta = A\\sin\\omega t` through a spring of stiffness :math:`K_\\beta` with
    free play of half-gap :math:`\\delta` (moment 0 for :math:`|\\beta| \\le \\delta`,
    :math:`K_\\beta(\\beta \\mp \\delta)` outside), the first Fourier coefficient of the moment
    is :math:`N(A)\\,A` with, for :math:`A \\ge \\delta` and :math:`x = \\delta/A`,

    .. math::

        \\frac{N(A)}{K_\\beta} = 1 - \\frac{2}{\\pi}\\left(\\arcsin x + x\\sqrt{1 - x^2}\\right)

    (0 for :math:`A \\le \\delta`; e.g. Gelb & Vander Velde, *Multiple-input describing
    functions*, 1968, the dead-zone nonlinearity; Conner et al. 1997 cite the describing-function
    studies of free play). ``amplitude_ratio`` is :math:`A/\\delta` (>= 0)."""
    r = np.asarray(amplitude_ratio, dtype=float)
    if np.any(~np.isfinite(r)) or np.any(r < 0.0):
        raise ModelError("amplitude_ratio: expected finite values >= 0")
    x = np.clip(1.0 / np.maximum(r, 1.0), 0.0, 1.0)
    return 1.0 - (2.0 / math.pi) * (np.arcsin(x) + x * np.sqrt(1.0 - x * x))


def freeplay_amplitude_ratio(stiffness_ratio: float) -> float:
    """Inverse of :func:`freeplay_describing_function`: the :math:`A/\\delta` (> 1) at which
    :math:`N(A)/K_\\beta` equals ``stiffness_ratio`` (0 < ratio < 1)."""
    kr = real_number("stiffness_ratio", stiffness_ratio)
    if not 0.0 < kr < 1.0:
        raise ModelError(f"stiffness_ratio: expected 0 < N/K_beta < 1, got {kr}")
    # N/K_beta in terms of x = delta/A decreases from 1 (x = 0) to 0 (x = 1)
    x = scipy.optimize.brentq(
        lambda x: 1.0 - (2.0 / math.pi) * (math.asin(x) + x * math.sqrt(1.0 - x * x)) - kr,
        0.0, 1.0, xtol=1e-15, rtol=4.0 * np.finfo(float).eps)
    return 1.0 / x


@dataclass(frozen=True)
class HarmonicBalanceLCO:
    """A limit cycle of the free-play section by the describing function (first harmonic).

    Attributes
    ----------
    speed : airspeed, m/s.
    stiffness_ratio : equivalent flap stiffness :math:`N(A)/K_\\beta`.
    amplitude_ratio : flap amplitude over the half-gap, :math:`A/\\delta`.
    frequency_hz : frequency of the cycle, Hz.
    shape : complex amplitudes of (h, alpha, beta) with beta = 1 (m/rad, rad/rad, 1).
    """

    speed: float
    stiffness_ratio: float
    amplitude_ratio: float
    frequency_hz: float
    shape: np.ndarray = field(repr=False)


# ---------------------------------------------------------------------------------------------
# The model
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class ConnerSection:
    """Conner's section: parameters, the disconnected physical basis, the RFA and plants.

    Built by :func:`build_conner`.

    Attributes
    ----------
    params : the physical parameters.
    basis : the disconnected basis (physical coordinates h, alpha, beta; spring ``flap``).
    rfa : rational approximation of Theodorsen's matrix (reference length b).
    k_fit : reduced frequencies of the fit.
    source : where the parameters came from.
    """

    params: ConnerParameters
    basis: ModalBasis
    rfa: RFA
    k_fit: FloatArray = field(repr=False)
    source: str = ""

    @property
    def aero(self) -> TheodorsenSection:
        """Theodorsen aerodynamics (b, a, c) of the section."""
        p = self.params
        return TheodorsenSection(b=p.b, a=p.a, c=p.c)

    @property
    def k_max(self) -> float:
        """Largest fitted reduced frequency."""
        return float(np.max(self.k_fit))

    def gaf(self, k: ArrayLike) -> np.ndarray:
        """Theodorsen's Q(ik) per unit span and dynamic pressure, DOFs (h, alpha, beta),
        :math:`k = \\omega b/V`."""
        return self.aero.matrix(k)

    def fit_error(self, k: ArrayLike | None = None) -> ErrorReport:
        """Error of the RFA against the exact matrix at ``k`` (default the fitted k)."""
        kk = self.k_fit if k is None else np.asarray(k, dtype=float)
        return self.rfa.error_report(self.gaf(kk), kk)

    # ----------------------------------------------------------------------------------------
    def plant(self, speed: float, actuator: Actuator = "disconnected") -> StateSpaceModel:
        """Eq. (6) at airspeed ``speed`` (m/s), flap spring ``"connected"`` (nominal K_beta,
        no free play) or ``"disconnected"`` (K_beta = 0; the plant of the free-play
        simulations). Inputs ``M_flap`` (N m per span, hinge moment on the flap); outputs
        ``h``, ``alpha``, ``beta``, ``h_dot``, ``alpha_dot``, ``beta_dot``, ``delta_flap``."""
        act = _actuator(actuator)
        v = positive_number("speed", speed)
        p = aeroelastic_plant(self.basis, self.rfa, velocity=v, density=self.params.rho,
                              actuators=(FLAP,), Bhh=self.params.damping_matrix(),
                              name=f"conner {act}", k_max=self.k_max)
        names = {f"xi_{i + 1}": d for i, d in enumerate(DOFS)}
        names.update({f"xi_dot_{i + 1}": f"{d}_dot" for i, d in enumerate(DOFS)})
        p = dataclasses.replace(p, outputs=tuple(names.get(o, o) for o in p.outputs),
                                states=tuple(names.get(s, s) for s in p.states))
        if act == "disconnected":
            return p
        return p.feedback({(f"M_{FLAP}", f"delta_{FLAP}"): -self.params.K_beta},
                          name="conner connected")

    def state_family(self, actuator: Actuator = "connected"):
        """``V -> A(V)`` of :meth:`plant`, for :func:`~aeroservo.analysis.root_locus`."""
        act = _actuator(actuator)

        def system_at(v: float) -> np.ndarray:
            return self.plant(v, act).A

        return system_at

    def freeplay(self, gap: float | None = None) -> FreePlay:
        """The flap free play (Eq. 10): ``FreePlay("delta_flap", "M_flap", K_beta, gap)``,
        half-gap ``gap`` in rad (default ``params.delta``, 2.12 deg)."""
        g = self.params.delta if gap is None else real_number("gap", gap)
        return FreePlay(output=f"delta_{FLAP}", input=f"M_{FLAP}",
                        stiffness=self.params.K_beta, gap=g)

    def initial_state(self, plant: StateSpaceModel, **values: float) -> FloatArray:
        """State vector of ``plant`` with the named displacements or rates set (``h``,
        ``alpha``, ``beta``, ``h_dot``, ...; m, rad, m/s, rad/s), all else zero."""
        x = np.zeros(plant.n_states)
        for name, val in values.items():
            x[plant.state_index(name)] = real_number(name, val)
        return x

    def simulate(self, speed: float, *, duration: float = DURATION, dt: float = TIME_STEP,
                 gap: float | None = None, disturbance: float = DISTURBANCE,
                 outputs: Sequence[str] = DOFS) -> SimulationResult:
        """Free-play time history at ``speed`` (m/s): the disconnected plant closed by
        :meth:`freeplay` (the aircraft's integrator, :func:`~aeroservo.nonlinear.simulate`,
        exact and event-driven), released at rest from :math:`\\alpha(0) =`
        ``disturbance`` times the half-gap.

        With no preload the closed loop is positively homogeneous in (state, gap): scaling
        the gap and the initial state by the same factor scales the whole response by it
        (the initial disturbance is given relative to the gap for this reason), so RMS values
        divided by the gap are independent of it.

        Parameters
        ----------
        speed : airspeed, m/s.
        duration : simulated time, s (> 0).
        dt : output time step, s (> 0, at most duration / 10).
        gap : half-gap, rad (default ``params.delta``; > 0).
        disturbance : alpha(0) / gap (finite, not 0).
        outputs : plant outputs to record (default h, alpha, beta).
        """
        dur = positive_number("duration", duration)
        step = positive_number("dt", dt)
        if step > dur / 10.0:
            raise ModelError(f"dt: output step {step} s is too coarse for a duration of {dur} s "
                             "(need dt <= duration / 10)")
        g = self.params.delta if gap is None else positive_number("gap", gap)
        dist = real_number("disturbance", disturbance)
        if dist == 0.0:
            raise ModelError("disturbance: must not be 0 (the section would stay at rest)")
        n = round(dur / step)
        t = np.linspace(0.0, n * step, n + 1)
        plant = self.plant(speed, "disconnected")
        x0 = self.initial_state(plant, alpha=dist * g)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ExtrapolationWarning)
            return simulate(plant, t, x0, elements=[self.freeplay(g)], outputs=list(outputs))


    # ----------------------------------------------------------------------------------------
    def harmonic_balance(self, speed: float, *, stiffness_ratio: float = 0.09,
                         frequency_hz: float = 4.8) -> HarmonicBalanceLCO:
        """The limit cycle at ``speed`` (m/s) by the describing function on the *exact*
        Theodorsen matrix (no RFA, no time integration): an independent check of
        :meth:`simulate`.

        With the free-play spring replaced by its describing function
        (:func:`freeplay_describing_function`), a harmonic cycle of frequency
        :math:`\\omega` and flap amplitude A exists where

        .. math::

            \\det\\left[-\\omega^2 M + i\\omega B + \\mathrm{diag}(K_h, K_\\alpha, N(A))
            - q\\,Q(i\\omega b/V)\\right] = 0,

        two real equations for the two unknowns :math:`N(A)` and :math:`\\omega`, solved by
        Newton's method (``scipy.optimize.fsolve``) from ``stiffness_ratio`` (N/K_beta) and
        ``frequency_hz``; A follows from :func:`freeplay_amplitude_ratio`. The cycle is stable
        where the flutter speed of the equivalent linear system rises with N (a larger
        amplitude stiffens the flap and damps the motion). ModelError if Newton does not
        converge or ends outside 0 < N < K_beta."""
        v = positive_number("speed", speed)
        p = self.params

        def dyn(kr: float, w: float) -> np.ndarray:
            return self._harmonic_matrix(v, w, kr)

        def residual(x: np.ndarray) -> list[float]:
            d = np.linalg.det(dyn(x[0], x[1])) / float(np.linalg.det(p.stiffness_matrix()))
            return [d.real, d.imag]

        x0 = [real_number("stiffness_ratio", stiffness_ratio),
              2.0 * math.pi * positive_number("frequency_hz", frequency_hz)]
        sol, _, ier, msg = scipy.optimize.fsolve(residual, x0, full_output=True, xtol=1e-12)
        kr, w = float(sol[0]), abs(float(sol[1]))
        if ier != 1 or max(abs(r) for r in residual(sol)) > 1e-9 or not 0.0 < kr < 1.0:
            raise ModelError(f"harmonic_balance at {v} m/s: no cycle found from N/K_beta = "
                             f"{x0[0]}, {frequency_hz} Hz ({msg.strip()}; ended at N/K_beta = "
                             f"{kr:.4g}, {w / (2 * math.pi):.4g} Hz)")
        _, _, vh = np.linalg.svd(dyn(kr, w))
        shape = vh[-1].conj()
        return HarmonicBalanceLCO(speed=v, stiffness_ratio=kr,
                                  amplitude_ratio=freeplay_amplitude_ratio(kr),
                                  frequency_hz=w / (2.0 * math.pi), shape=shape / shape[2])
    def _harmonic_matrix(self, speed: float, omega: float, stiffness_ratio: float
                         ) -> np.ndarray:
        """:math:`-\\omega^2 M + i\\omega B + \\mathrm{diag}(K_h, K_\\alpha, N) - q\\,Q(ik)`,
        N = ``stiffness_ratio`` K_beta, exact Theodorsen matrix."""
        p = self.params
        k = np.diag([p.K_h, p.K_alpha, stiffness_ratio * p.K_beta])
        q = 0.5 * p.rho * speed * speed
        return (-omega * omega * p.mass_matrix() + 1j * omega * p.damping_matrix() + k
                - q * self.gaf(abs(omega) * p.b / speed))

    def equivalent_flutter(self, stiffness_ratio: float, *, speed: float = 6.7,
                           frequency_hz: float = 4.2) -> tuple[float, float]:
        """Flutter speed (m/s) and frequency (Hz) of the section with the flap spring replaced
        by :math:`N = ` ``stiffness_ratio`` :math:`\\cdot K_\\beta` (0 <= ratio <= 1), from
        the determinant of :meth:`harmonic_balance` solved for (V, omega) by Newton from
        ``speed``, ``frequency_hz``: the describing-function branch of limit cycles,
        :math:`V(A)` with :math:`N = N(A)` (:func:`freeplay_describing_function`). ModelError
        if Newton does not converge."""
        kr = real_number("stiffness_ratio", stiffness_ratio)
        if not 0.0 <= kr <= 1.0:
            raise ModelError(f"stiffness_ratio: expected 0 <= N/K_beta <= 1, got {kr}")
        scale = float(np.linalg.det(self.params.stiffness_matrix()))

        def residual(x: np.ndarray) -> list[float]:
            d = np.linalg.det(self._harmonic_matrix(x[0], x[1], kr)) / scale
            return [d.real, d.imag]

        x0 = [positive_number("speed", speed),
              2.0 * math.pi * positive_number("frequency_hz", frequency_hz)]
        sol, _, ier, msg = scipy.optimize.fsolve(residual, x0, full_output=True, xtol=1e-12)
        if ier != 1 or sol[0] <= 0.0 or max(abs(r) for r in residual(sol)) > 1e-9:
            raise ModelError(f"equivalent_flutter at N/K_beta = {kr}: no flutter point found "
                             f"from {speed} m/s, {frequency_hz} Hz ({msg.strip()})")
        return float(sol[0]), abs(float(sol[1])) / (2.0 * math.pi)

    # ----------------------------------------------------------------------------------------
    def root_locus(self, speeds: ArrayLike, actuator: Actuator = "connected") -> RootLocus:
        """Tracked roots of :meth:`plant` over ``speeds`` (m/s)."""
        with warnings.catch_warnings():
            # below ~3 m/s the fitted range is exceeded by design; the points are classified
            warnings.simplefilter("ignore", ExtrapolationWarning)
            return root_locus(self.state_family(actuator), np.asarray(speeds, dtype=float),
                              reference_length=self.params.b)

    def flutter(self, speeds: ArrayLike, actuator: Actuator = "connected"
                ) -> list[FlutterPoint]:
        """Flutter and divergence points of the state-space plant over ``speeds`` (m/s):
        crossings refined on the plant family, those beyond the fitted k left out."""
        locus = self.root_locus(speeds, actuator)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ExtrapolationWarning)
            pts = flutter_points(locus, self.state_family(actuator), refine_max_k=self.k_max)
        return [p for p in pts if p.reduced_frequency is None
                or p.reduced_frequency <= self.k_max]

    def pk(self, speeds: ArrayLike, actuator: Actuator = "connected",
           k: ArrayLike | None = None) -> list[FlutterPoint]:
        """The same points by the p-k method on the exact Theodorsen matrix tabulated at
        ``k`` (default: 0 and 200 log-spaced points to 1.3 k_max), same M, B, K."""
        from aeroservo.analysis.pk import pk_analysis

        kk = (np.concatenate([[0.0], np.geomspace(1e-4, 1.3 * self.k_max, 200)])
              if k is None else np.asarray(k, dtype=float))
        p = self.params
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ExtrapolationWarning)
            res = pk_analysis(p.mass_matrix(), p.damping_matrix(), p.stiffness_matrix(actuator),
                              kk, self.gaf(kk), reference_length=p.b, rho=p.rho,
                              speeds=np.asarray(speeds, dtype=float))
        return flutter_points(res.locus)


def _basis(params: ConnerParameters) -> ModalBasis:
    """The disconnected basis in physical coordinates (module docstring)."""
    p = params
    mhh = p.mass_matrix()
    khh = p.stiffness_matrix("disconnected")
    w2 = np.sort(np.maximum(scipy.linalg.eigvalsh(khh, mhh), 0.0))
    shapes = np.zeros((12, 3))
    shapes[2] = (-1.0, 0.0, 0.0)                      # node 1 tz = -h
    shapes[4] = (0.0, 1.0, 0.0)                       # node 1 ry = alpha
    shapes[6 + 2] = (-1.0, -(p.c - p.a) * p.b, 0.0)   # node 2 tz = -h - (c - a) b alpha
    shapes[6 + 4] = (0.0, 1.0, 1.0)                   # node 2 ry = alpha + beta
    row = shapes[6 + 4] - shapes[4]                   # beta
    spring = SpringRow(FLAP, 0.0, row, Dof(NODE_HINGE, 5), Dof(NODE_EA, 5))
    return ModalBasis(eigenvalues=w2, shapes=shapes, Mhh=mhh, Khh=khh,
                      node_ids=(NODE_EA, NODE_HINGE), springs=(spring,),
                      name="conner physical (h, alpha, beta), flap disconnected")


def build_conner(
    parameters: ConnerParameters | str | os.PathLike[str] | None = None,
    *,
    rfa_method: MinimumState | Roger = RFA_METHOD,
    k: Sequence[float] | np.ndarray | None = None,
) -> ConnerSection:
    """Conner's section with its rational approximation.

    Parameters
    ----------
    parameters : ConnerParameters, a path to a ``parameters.toml`` or None (default:
        :func:`default_parameters_path`).
    rfa_method : the RFA method (default :data:`RFA_METHOD`); fitted with the steady forces
        matched exactly (k = 0 constraint), unit weights (no rigid-body modes here).
    k : reduced frequencies of the fit (default: 0 and ``N_FIT`` log-spaced points from
        1e-3 k_max to k_max, :func:`fit_k_max`).
    """
    if isinstance(parameters, ConnerParameters):
        params, source = parameters, "parameters given"
    elif parameters is not None and not isinstance(parameters, str | os.PathLike):
        raise ModelError(f"parameters: expected ConnerParameters, a path or None, got "
                         f"{type(parameters).__name__}")
    else:
        path = Path(parameters) if parameters is not None else default_parameters_path()
        params, source = ConnerParameters.from_toml(path), f"parameters: {path}"
    if not isinstance(rfa_method, MinimumState | Roger):
        raise ModelError(f"rfa_method: expected a MinimumState or Roger instance, got "
                         f"{type(rfa_method).__name__}")
    if k is None:
        k_max = fit_k_max(params)
        kk = np.concatenate([[0.0], np.geomspace(1e-3 * k_max, k_max, N_FIT)])
    else:
        kk = np.asarray(k, dtype=float)
        if kk.ndim != 1 or kk.size < 4 or not np.all(np.isfinite(kk)) or kk[0] != 0.0 \
                or np.any(np.diff(kk) <= 0):
            raise ModelError("k: expected at least 4 finite, strictly increasing reduced "
                             "frequencies starting at 0")
    aero = TheodorsenSection(b=params.b, a=params.a, c=params.c)
    rfa = rfa_method.fit(kk, aero.matrix(kk), params.b, constraints=Constraints(steady=True))
    return ConnerSection(params=params, basis=_basis(params), rfa=rfa, k_fit=kk, source=source)
