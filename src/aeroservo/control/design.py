"""PI roll-rate controller design on the linear plant without free play (reference paper
Sec. VI: "the PI controller was designed to guarantee acceptable closed-loop stability
margins for the no-free-play case").

**Loop.** Broken at the actuator command :math:`\\delta_{cmd}` (right +, left -; actuators
connected, flexible modes and aerodynamic lags included): :math:`G(s) = p/\\delta_{cmd}`
(:func:`~aeroservo.control.loop.loop_transfer`) and :math:`L(s) = (k_p + k_i/s)\\,G(s)`.

**Objective.** Among the gains of a documented log grid that give a stable loop with gain
margin :math:`\\ge` ``gain_margin_db`` (upper and lower, :mod:`aeroservo.control.margins`) and
phase margin :math:`\\ge` ``phase_margin_deg`` over every gain crossover, minimize the
integral squared tracking error against the reference model for a unit pilot step,

.. math::

    J = \\int_0^\\infty (p_{ref} - p)^2\\,dt
      = \\frac{1}{\\pi}\\int_0^\\infty \\left| \\frac{H_{ref}(i\\omega)}
        {i\\omega\\,(1 + L(i\\omega))} \\right|^2 d\\omega,
    \\qquad H_{ref}(s) = \\frac{\\omega_r^2}{s^2 + 2\\zeta_r\\omega_r s + \\omega_r^2}

(Parseval; the loop has integral action, so the error decays). :math:`J/T` is the square of
the issue's ``roll_rate_tracking_rms`` over a run of length T. Candidates are ranked by the
grid estimates (frequency response on :func:`~aeroservo.control.margins.frequency_grid`,
crossings interpolated, closed-loop eigenvalues with the open loop's fixed modes matched),
and the best one is accepted only after its margins are recomputed exactly (Brent's method on
the exact response, eigenvectors for the fixed modes); the search is deterministic.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from aeroservo._checks import positive_number, real_number
from aeroservo._numpy import trapezoid
from aeroservo.ase.statespace import StateSpaceModel
from aeroservo.control.blocks import pi_controller
from aeroservo.control.loop import DEFAULT_ACTUATOR, ActuatorParameters, loop_transfer
from aeroservo.control.margins import (
    FIXED_MODE_TOL,
    NEUTRAL_TOL,
    LoopMargins,
    frequency_grid,
    loop_margins,
    margins_from_response,
)
from aeroservo.errors import ModelError, SolverError

__all__ = ["DEFAULT_KI", "DEFAULT_KP", "PIDesign", "StepMetrics", "design_pi", "step_metrics"]

#: default proportional gains searched (rad of actuator command per rad/s of roll rate)
DEFAULT_KP = tuple(float(x) for x in np.geomspace(1e-3, 10.0, 41))
#: default integral gains searched (rad per rad of roll-angle error, i.e. 1/s x kp units)
DEFAULT_KI = tuple(float(x) for x in np.geomspace(1e-3, 100.0, 51))


@dataclass(frozen=True)
class PIDesign:
    """Result of :func:`design_pi`.

    Attributes
    ----------
    kp, ki : the chosen gains.
    margins : exact :class:`~aeroservo.control.margins.LoopMargins` of the chosen loop.
    tracking_ise : the objective J ((rad/s)^2 s) for a unit pilot step (grid estimate).
    gain_margin_target_db, phase_margin_target_deg : the requirements.
    candidates : grid size.
    margin_candidates : pairs whose grid-estimated margins meet the requirements.
    checked : pairs of those examined, in increasing objective, until one had a stable loop
        and exact margins meeting the requirements (the chosen one is the last).
    open_loop_unstable : unstable eigenvalues of G that the loop sees (1/s).
    fixed_unstable : unstable eigenvalues the loop cannot move (e.g. symmetric modes).
    """

    kp: float
    ki: float
    margins: LoopMargins
    tracking_ise: float
    gain_margin_target_db: float
    phase_margin_target_deg: float
    candidates: int
    margin_candidates: int
    checked: int
    open_loop_unstable: tuple[complex, ...]
    fixed_unstable: tuple[complex, ...]

    @property
    def closed_loop_max_real(self) -> float:
        """Largest real part of the closed-loop eigenvalues (1/s), fixed modes included."""
        return self.margins.stability.max_real

    @property
    def loop_max_real(self) -> float:
        """Largest real part of the loop's own closed-loop eigenvalues (1/s)."""
        return self.margins.stability.max_real_loop

    def as_dict(self) -> dict:
        return {"kp": self.kp, "ki": self.ki, "tracking_ise": self.tracking_ise,
                "gain_margin_target_db": self.gain_margin_target_db,
                "phase_margin_target_deg": self.phase_margin_target_deg,
                "candidates": self.candidates, "margin_candidates": self.margin_candidates,
                "checked": self.checked,
                "open_loop_unstable": [[z.real, z.imag] for z in self.open_loop_unstable],
                **self.margins.as_dict()}


def _modal_split(a: np.ndarray, b: np.ndarray, c: np.ndarray, band: float
                 ) -> tuple[list[complex], list[complex]]:
    """Unstable eigenvalues of (a, b, c) beyond ``band``: (seen by the loop, fixed)."""
    import scipy.linalg

    lam, wl, vr = scipy.linalg.eig(a, left=True, right=True)
    seen, fixed = [], []
    nb, nc = np.linalg.norm(b), np.linalg.norm(c)
    for j in np.flatnonzero(lam.real > band):
        w, v = wl[:, j], vr[:, j]
        ctrb = abs(np.vdot(w, b)) / (np.linalg.norm(w) * nb)
        obsv = abs(c @ v) / (np.linalg.norm(v) * nc)
        (fixed if min(ctrb, obsv) < FIXED_MODE_TOL else seen).append(complex(lam[j]))
    return seen, fixed


def _stable_fast(a: np.ndarray, b: np.ndarray, c: np.ndarray, kp: float, ki: float,
                 band: float, fixed: Sequence[complex]) -> bool:
    """Closed-loop eigenvalues of the PI loop beyond the band are all fixed modes."""
    n = a.shape[0]
    acl = np.zeros((n + 1, n + 1))
    acl[:n, :n] = a - kp * np.outer(b, c)
    acl[:n, n] = ki * b
    acl[n, :n] = -c
    lam = np.linalg.eigvals(acl)
    bad = lam[lam.real > band]
    left = list(fixed)
    for z in bad:
        if not left:
            return False
        d = [abs(z - f) for f in left]
        j = int(np.argmin(d))
        if d[j] > 1e-6 * max(abs(left[j]), 1.0):
            return False
        left.pop(j)
    return True


def _values(name: str, values: Sequence[float], allow_zero: bool) -> np.ndarray:
    try:
        arr = [real_number(f"{name}[{i}]", v) for i, v in enumerate(values)]
    except TypeError:
        raise ModelError(f"design_pi: {name} must be a sequence of numbers") from None
    if not arr:
        raise ModelError(f"design_pi: {name} is empty")
    for i, v in enumerate(arr):
        if v < 0.0 or (v == 0.0 and not allow_zero):
            raise ModelError(f"design_pi: {name}[{i}] = {v} must be "
                             f"{'>= 0' if allow_zero else '> 0'}")
    return np.array(sorted(set(arr)))


def design_pi(plant: StateSpaceModel, *, k_theta: float,
              actuator: ActuatorParameters = DEFAULT_ACTUATOR,
              gain_margin_db: float = 6.0, phase_margin_deg: float = 45.0,
              kp_values: Sequence[float] = DEFAULT_KP, ki_values: Sequence[float] = DEFAULT_KI,
              reference_omega: float = 5.0, reference_zeta: float = 0.7,
              roll_rate: str = "roll_rate", surface: str = "aileron") -> PIDesign:
    """PI roll-rate gains meeting the stated margins at the actuator input (module docstring).

    Parameters
    ----------
    plant : asymmetric plant, actuators disconnected (see
        :func:`~aeroservo.control.loop.roll_rate_loop`).
    k_theta : actuator spring stiffness (N m/rad); the design loop has the actuators
        connected, no free play.
    actuator : third-order actuator parameters.
    gain_margin_db, phase_margin_deg : requirements (> 0): both the gain increase and the gain
        reduction that destabilize the loop must exceed the gain margin.
    kp_values, ki_values : the candidate gains (kp > 0, ki >= 0); default :data:`DEFAULT_KP`
        (41 values, 1e-3 to 10, log-spaced) x :data:`DEFAULT_KI` (51 values, 1e-3 to 100).
    reference_omega, reference_zeta : reference model of the objective (paper: 5 rad/s, 0.7).
    roll_rate : name of the plant's roll-rate output.
    surface : the roll actuator (a mirrored actuator of the plant).

    Returns
    -------
    PIDesign

    Raises
    ------
    ModelError
        bad arguments. SolverError: no candidate meets the requirements.
    """
    gm_req = positive_number("design_pi: gain_margin_db", gain_margin_db)
    pm_req = positive_number("design_pi: phase_margin_deg", phase_margin_deg)
    if pm_req >= 180.0:
        raise ModelError(f"design_pi: phase_margin_deg must be < 180, got {pm_req}")
    wr = positive_number("design_pi: reference_omega", reference_omega)
    zr = positive_number("design_pi: reference_zeta", reference_zeta)
    kps = _values("kp_values", kp_values, allow_zero=False)
    kis = _values("ki_values", ki_values, allow_zero=True)
    g = loop_transfer(plant, k_theta=k_theta, actuator=actuator, roll_rate=roll_rate,
                      surface=surface)
    a = np.asarray(g.A)
    b = np.asarray(g.B)[:, 0]
    c = np.asarray(g.C)[0]
    if np.any(g.D != 0.0):
        raise ModelError("design_pi: the loop transfer has a feedthrough (expected none)")
    lam = np.linalg.eigvals(a)
    band = NEUTRAL_TOL * max(float(np.max(np.abs(lam))), 1.0)
    seen, fixed = _modal_split(a, b, c, band)

    omega = frequency_grid(a)
    gc = g.to_control()
    resp = np.asarray(gc(1j * omega)).reshape(-1)
    s = 1j * omega
    href = wr * wr / (s * s + 2.0 * zr * wr * s + wr * wr)
    gain_factor = 10.0 ** (gm_req / 20.0)
    ranked = []
    for kp in kps:
        for ki in kis:
            lval = (kp + ki / s) * resp
            _, kpc, _, pm = margins_from_response(omega, lval)
            if np.any((kpc > 1.0 / gain_factor) & (kpc < gain_factor)):
                continue
            if pm.size and np.min(np.abs(pm)) < pm_req:
                continue
            e2 = np.abs(href / (s * (1.0 + lval))) ** 2
            ise = (omega[0] * e2[0] + trapezoid(e2, omega)) / math.pi
            ranked.append((float(ise), float(kp), float(ki)))
    ranked.sort()
    n_cand = len(kps) * len(kis)
    for checked, (ise, kp, ki) in enumerate(ranked, start=1):
        if not _stable_fast(a, b, c, kp, ki, band, fixed):
            continue
        m = loop_margins(g, pi_controller(kp, ki), omega=omega)
        if m.meets(gm_req, pm_req):
            return PIDesign(kp=kp, ki=ki, margins=m, tracking_ise=ise,
                            gain_margin_target_db=gm_req, phase_margin_target_deg=pm_req,
                            candidates=n_cand, margin_candidates=len(ranked),
                            checked=checked, open_loop_unstable=tuple(seen),
                            fixed_unstable=tuple(fixed))
    raise SolverError(f"design_pi: none of the {n_cand} (kp, ki) pairs gives a stable loop "
                      f"with GM >= {gm_req} dB and PM >= {pm_req} deg")


@dataclass(frozen=True)
class StepMetrics:
    """Closed-loop response to a pilot roll-rate step.

    Attributes
    ----------
    amplitude : the step (rad/s).
    settling_time : first time after which |p - amplitude| <= tolerance x |amplitude| to the
        end of the run (s); inf if it never settles within the run.
    tolerance : settling band (fraction of the command).
    overshoot : max(p)/amplitude - 1 (fraction).
    final_error : |p(t_end) - amplitude| / |amplitude|.
    tracking_rms : RMS of (p - p_ref) over the run divided by the amplitude.
    t, roll_rate, p_ref : the time history (s, rad/s).
    """

    amplitude: float
    settling_time: float
    tolerance: float
    overshoot: float
    final_error: float
    tracking_rms: float
    t: np.ndarray
    roll_rate: np.ndarray
    p_ref: np.ndarray


def step_metrics(loop: StateSpaceModel, *, amplitude: float = 1.0, t_end: float = 10.0,
                 n_points: int = 5001, tolerance: float = 0.05,
                 roll_rate: str = "roll_rate") -> StepMetrics:
    """Step response of a linear roll-rate loop (:func:`~aeroservo.control.roll_rate_loop`,
    ``free_play=False``) to ``p_cmd = amplitude`` from t = 0, by python-control's
    ``forced_response`` (exact for a step: zero-order hold), and its settling time (band
    ``tolerance``), overshoot and tracking RMS (the issue's ``roll_rate_tracking_rms``)."""
    import control

    if not isinstance(loop, StateSpaceModel):
        raise ModelError(f"step_metrics: loop must be a StateSpaceModel, got "
                         f"{type(loop).__name__}")
    amp = real_number("step_metrics: amplitude", amplitude)
    if amp == 0.0:
        raise ModelError("step_metrics: amplitude must be nonzero")
    t_end = positive_number("step_metrics: t_end", t_end)
    tol = positive_number("step_metrics: tolerance", tolerance)
    if isinstance(n_points, bool) or not isinstance(n_points, int) or n_points < 3:
        raise ModelError(f"step_metrics: n_points must be an integer >= 3, got {n_points!r}")
    sub = loop.select(inputs=["p_cmd"], outputs=[roll_rate, "p_ref"])
    t = np.linspace(0.0, t_end, n_points)
    res = control.forced_response(sub.to_control(), T=t, U=np.full(t.size, amp))
    y = np.asarray(res.outputs)
    p, pref = y[0], y[1]
    out = np.abs(p - amp) > tol * abs(amp)
    if out[-1]:
        settle = math.inf
    else:
        last = np.flatnonzero(out)
        settle = float(t[last[-1] + 1]) if last.size else 0.0
    err = (p - pref) / amp
    rms = math.sqrt(float(trapezoid(err * err, t)) / t_end)
    return StepMetrics(amplitude=amp, settling_time=settle, tolerance=tol,
                       overshoot=float(np.max(p / amp) - 1.0),
                       final_error=float(abs(p[-1] - amp) / abs(amp)), tracking_rms=rms,
                       t=t, roll_rate=p, p_ref=pref)
