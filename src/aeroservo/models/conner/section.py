"""Conner's section as a model (:class:`ConnerSection`, built by :func:`build_conner`): the
disconnected physical basis, the rational approximation of Theodorsen's matrix, the plants of
Eq. (6), the free-play simulation and its checks (harmonic balance, flutter by root locus and
p-k). Equations in :mod:`aeroservo.models.conner`."""

from __future__ import annotations

import dataclasses
import os
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike

from aeroservo._checks import positive_number, real_number
from aeroservo.aero.theodorsen import TheodorsenSection
from aeroservo.analysis.flutter import FlutterPoint, RootLocus, flutter_points, root_locus
from aeroservo.analysis.harmonic import (
    HarmonicSolution,
    StateSpaceHarmonicPlant,
    harmonic_balance,
    solve_at_amplitude,
)
from aeroservo.ase.plant import aeroelastic_plant
from aeroservo.ase.statespace import StateSpaceModel
from aeroservo.errors import ExtrapolationWarning, ModelError
from aeroservo.models.conner.describing_function import HarmonicBalanceLCO, freeplay_amplitude_ratio
from aeroservo.models.conner.harmonic import TheodorsenHarmonicPlant
from aeroservo.models.conner.parameters import (
    DOFS,
    FLAP,
    Actuator,
    ConnerParameters,
    FloatArray,
    _actuator,
    default_parameters_path,
    fit_k_max,
)
from aeroservo.nonlinear.elements import FreePlay
from aeroservo.nonlinear.simulate import SimulationResult, simulate
from aeroservo.rfa import RFA, Constraints, ErrorReport, MinimumState, Roger
from aeroservo.structure.model import Dof
from aeroservo.structure.modes import ModalBasis, SpringRow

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

    def freeplay(self, gap: float | None = None, preload: float = 0.0) -> FreePlay:
        """The flap free play (Eq. 10): ``FreePlay("delta_flap", "M_flap", K_beta, gap,
        preload=preload)``, half-gap ``gap`` in rad (default ``params.delta``, 2.12 deg),
        ``preload`` a constant hinge moment on the flap in every region (N m per metre of
        span, the unit of ``M_flap``; positive in the sense of beta; default 0)."""
        g = self.params.delta if gap is None else real_number("gap", gap)
        p = real_number("preload (flap preload, N m per m of span)", preload)
        return FreePlay(output=f"delta_{FLAP}", input=f"M_{FLAP}",
                        stiffness=self.params.K_beta, gap=g, preload=p)

    def initial_state(self, plant: StateSpaceModel, **values: float) -> FloatArray:
        """State vector of ``plant`` with the named displacements or rates set (``h``,
        ``alpha``, ``beta``, ``h_dot``, ...; m, rad, m/s, rad/s), all else zero."""
        x = np.zeros(plant.n_states)
        for name, val in values.items():
            x[plant.state_index(name)] = real_number(name, val)
        return x

    def simulate(self, speed: float, *, duration: float = DURATION, dt: float = TIME_STEP,
                 gap: float | None = None, disturbance: float = DISTURBANCE,
                 outputs: Sequence[str] = DOFS, state: ArrayLike | None = None,
                 return_states: bool = False, preload: float = 0.0) -> SimulationResult:
        """Free-play time history at ``speed`` (m/s): the disconnected plant closed by
        :meth:`freeplay` (the aircraft's integrator, :func:`~aeroservo.nonlinear.simulate`,
        exact and event-driven), released at rest from :math:`\\alpha(0) =`
        ``disturbance`` times the half-gap, or started from ``state``.

        ``state`` is a state vector of the disconnected plant (structural displacements,
        rates and aerodynamic lag states, in :meth:`plant`'s order), e.g. the last state of a
        run at another speed (``result.x[-1]`` of a run with ``return_states=True``): the
        plants of all speeds share the basis and the lag roots (scaled by V/b), so the
        displacements and rates keep their meaning and the lag states (the wake's memory) are
        carried over as they are; a step of the speed then starts from the cycle reached
        before it, as in a wind tunnel.

        With no preload the closed loop is positively homogeneous in (state, gap): scaling
        the gap and the initial state by the same factor scales the whole response by it
        (the initial disturbance is given relative to the gap for this reason), so RMS values
        divided by the gap are independent of it. A preload (``preload`` != 0) breaks this:
        it is a fixed moment, not scaled with the gap.

        Parameters
        ----------
        speed : airspeed, m/s.
        duration : simulated time, s (> 0).
        dt : output time step, s (> 0, at most duration / 10).
        gap : half-gap, rad (default ``params.delta``; > 0).
        disturbance : alpha(0) / gap (finite, not 0).
        outputs : plant outputs to record (default h, alpha, beta).
        state : initial state (finite, the plant's number of states); overrides
            ``disturbance``.
        return_states : also return the states at the output times.
        preload : constant hinge moment on the flap (N m per metre of span, the unit of
            ``M_flap``; positive in the sense of beta), in every region of the free play
            (:meth:`freeplay`); default 0.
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
        if state is None:
            x0 = self.initial_state(plant, alpha=dist * g)
        else:
            x0 = np.asarray(state, dtype=float)
            if x0.shape != (plant.n_states,) or not np.all(np.isfinite(x0)):
                raise ModelError(f"state: expected {plant.n_states} finite values (the states "
                                 f"of the disconnected plant), got shape {x0.shape}")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ExtrapolationWarning)
            return simulate(plant, t, x0, elements=[self.freeplay(g, preload)],
                            outputs=list(outputs), return_states=return_states)


    # ----------------------------------------------------------------------------------------
    def harmonic_plant(self, speed: float, *, gap: float | None = None, rfa: bool = False,
                       preload: float = 0.0
                       ) -> TheodorsenHarmonicPlant | StateSpaceHarmonicPlant:
        """The disconnected section at ``speed`` (m/s) closed by :meth:`freeplay` (half-gap
        ``gap`` rad, default ``params.delta``; flap ``preload`` N m per metre of span, default
        0: a constant force of the element, which the mean of the dual-input describing
        function carries, :mod:`aeroservo.nonlinear.describing`), as a harmonic-balance plant
        (:class:`~aeroservo.analysis.harmonic.HarmonicPlant`): on the exact Theodorsen matrix
        (:class:`~aeroservo.models.conner.harmonic.TheodorsenHarmonicPlant`), or with
        ``rfa=True`` on the rational approximation, i.e. the frequency response
        :math:`C(i\\omega I - A)^{-1}B + D` of :meth:`plant` ``(speed, "disconnected")``
        (:class:`~aeroservo.analysis.harmonic.StateSpaceHarmonicPlant`). Outputs ``h``,
        ``alpha``, ``beta``."""
        fp = self.freeplay(gap, preload)
        if rfa:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ExtrapolationWarning)
                return StateSpaceHarmonicPlant(self.plant(speed, "disconnected"), (fp,), DOFS)
        return TheodorsenHarmonicPlant(self.params, speed, fp)

    # ----------------------------------------------------------------------------------------
    def cycle_state(self, solution: HarmonicSolution, speed: float, phase: float = 0.0
                    ) -> FloatArray:
        """A state of the disconnected RFA plant (:meth:`plant`, all states: displacements,
        rates and the aerodynamic lag states) on the harmonic cycle ``solution`` at
        ``speed`` (m/s), at phase ``phase`` (rad) of the flap motion: the plant's response to
        the free-play moment's mean and first harmonic
        (:meth:`~aeroservo.analysis.harmonic.StateSpaceHarmonicPlant.cycle_state`), e.g. the
        ``state=`` of :meth:`simulate` to start a time simulation on the cycle."""
        plant = self.harmonic_plant(speed, rfa=True)
        return plant.cycle_state(solution.omega, solution.forces_mean, solution.forces_first,
                                 phase)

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

        solved by the general harmonic balance
        (:func:`~aeroservo.analysis.harmonic.harmonic_balance` on :meth:`harmonic_plant`,
        Newton with the analytic Jacobian) from the amplitude of ``stiffness_ratio``
        (N/K_beta, :func:`freeplay_amplitude_ratio`) and ``frequency_hz``. The cycle is
        stable where the flutter speed of the equivalent linear system rises with N (a
        larger amplitude stiffens the flap and damps the motion). ModelError if Newton does
        not converge or ends outside 0 < N < K_beta."""
        v = positive_number("speed", speed)
        kr0 = real_number("stiffness_ratio", stiffness_ratio)
        if not 0.0 < kr0 < 1.0:
            raise ModelError(f"stiffness_ratio: expected 0 < N/K_beta < 1, got {kr0}")
        p = self.params
        sol = harmonic_balance(self.harmonic_plant(v), frequency_hz=positive_number(
            "frequency_hz", frequency_hz), amplitudes=[freeplay_amplitude_ratio(kr0) * p.delta],
            case=f"conner section at {v} m/s")
        kr = -sol.gains[0] / p.K_beta
        if not 0.0 < kr < 1.0:
            raise ModelError(f"harmonic_balance at {v} m/s: the cycle found has N/K_beta = "
                             f"{kr:.4g}, outside (0, 1)")
        y1 = np.array([sol.output_amplitudes[i] * np.exp(1j * sol.output_phases[i])
                       for i in range(3)])
        return HarmonicBalanceLCO(speed=v, stiffness_ratio=kr,
                                  amplitude_ratio=sol.amplitudes[0] / p.delta,
                                  frequency_hz=sol.frequency_hz, shape=y1 / y1[2])

    def equivalent_flutter(self, stiffness_ratio: float, *, speed: float = 6.7,
                           frequency_hz: float = 4.2) -> tuple[float, float]:
        """Flutter speed (m/s) and frequency (Hz) of the section with the flap spring replaced
        by :math:`N = ` ``stiffness_ratio`` :math:`\\cdot K_\\beta` (0 <= ratio <= 1): the
        harmonic balance with the flap amplitude fixed at the A of N
        (:func:`freeplay_amplitude_ratio`; N = 0 as the limit N -> 0+, N = K_beta by the
        linear spring). Below N = K_beta/2 the inverse form of the balance is solved
        (:math:`H^{-1} = N`: H has a pole at N = 0, the disconnected flutter point), above
        it the direct form (:math:`1 = HN`: :math:`H^{-1}` has poles at the modes of the
        clamped-flap section, near the connected flutter point). and the speed free
        (:func:`~aeroservo.analysis.harmonic.solve_at_amplitude`), from ``speed``,
        ``frequency_hz``: the describing-function branch of limit cycles, :math:`V(A)`.
        ModelError if Newton does not converge."""
        kr = real_number("stiffness_ratio", stiffness_ratio)
        if not 0.0 <= kr <= 1.0:
            raise ModelError(f"stiffness_ratio: expected 0 <= N/K_beta <= 1, got {kr}")
        d = self.params.delta
        if kr == 0.0:
            # N = 0 is a pole of the disconnected plant's H (no force to balance): taken as
            # the limit N -> 0+, at N = 1e-12 K_beta (the speed moves by ~1e-12 of itself)
            amp, gap = freeplay_amplitude_ratio(1e-12) * d, d
        elif kr == 1.0:
            amp, gap = d, 0.0
        else:
            amp, gap = freeplay_amplitude_ratio(kr) * d, d
        v, sol = solve_at_amplitude(lambda u: self.harmonic_plant(u, gap=gap), amp,
                                    parameter=positive_number("speed", speed),
                                    frequency_hz=positive_number("frequency_hz", frequency_hz),
                                    case=f"equivalent flutter at N/K_beta = {kr}",
                                    inverse=kr < 0.5)
        return v, sol.frequency_hz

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
    """The disconnected basis in physical coordinates (:mod:`aeroservo.models.conner`)."""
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
