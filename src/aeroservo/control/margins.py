"""Stability margins of a SISO loop that may be open-loop unstable, flexible modes included.

With the loop transfer :math:`L(s)` (negative feedback, critical point -1), the closed loop
with the loop gain multiplied by :math:`\\kappa > 0` has a pole on the imaginary axis only
where :math:`L(i\\omega) = -1/\\kappa`, i.e. at a crossing of the negative real axis (phase
crossover :math:`\\omega_{pc}`, critical gain :math:`\\kappa_j = -1/L(i\\omega_{pc,j})`).
Between consecutive critical gains the number of unstable closed-loop poles is constant
(Nyquist: the encirclements of :math:`-1/\\kappa` change only when it crosses the curve), so

* the closed loop is checked *directly* at :math:`\\kappa = 1` (its eigenvalues), which
  replaces counting the encirclements against the open-loop unstable poles and holds for an
  unstable open loop as well;
* the upper gain margin is :math:`\\min\\{\\kappa_j > 1\\}` and the lower (gain-reduction)
  margin :math:`1/\\max\\{\\kappa_j < 1\\}`, both in dB; the gain margin is the smaller;
* the phase margin is :math:`\\min_j |\\angle L(i\\omega_{gc,j}) + 180^\\circ|` over *all*
  gain crossovers :math:`|L(i\\omega_{gc,j})| = 1` (a phase lag or lead of that size puts
  a closed-loop pole on the axis), including those of lightly damped flexible modes.

Modes of the closed loop that the loop can neither excite nor see (uncontrollable from the
loop input or unobservable in its output: *fixed modes*, e.g. the symmetric modes of the
aircraft in an antisymmetric roll loop) do not move with the loop gain; they are reported
apart and do not count against the loop's stability. Eigenvalues with
:math:`\\mathrm{Re}\\,\\lambda \\le` ``neutral_tol`` :math:`\\max|\\lambda|` (the free
aircraft's rigid-body roots at round-off, heading, roll angle, ...) count as neutral, as in
:mod:`aeroservo.studies.flutter`.

Frequency responses and closed loops come from python-control (``StateSpace.__call__``,
``control.feedback``); crossings are bracketed on a grid refined around every lightly damped
pole and solved by Brent's method on the exact response.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from scipy.optimize import brentq

from aeroservo.ase.statespace import StateSpaceModel
from aeroservo.errors import ModelError

__all__ = ["LoopMargins", "StabilityCheck", "closed_loop_stability", "frequency_grid",
           "loop_margins"]

#: relative modal controllability/observability below which a mode is fixed (not in the loop):
#: structurally fixed modes (e.g. symmetric modes in an antisymmetric loop) come out at
#: round-off, 1e-17 and below; slow modes seen only weakly (their rate outputs scale with
#: lambda) at 1e-8 and above
FIXED_MODE_TOL = 1e-12
#: neutral band of eigenvalues, relative to the largest eigenvalue modulus (the growth
#: tolerance of the UAV flutter analysis, :data:`aeroservo.studies.flutter.GROWTH_TOL`)
NEUTRAL_TOL = 1e-6


@dataclass(frozen=True)
class StabilityCheck:
    """Closed-loop eigenvalue check.

    Attributes
    ----------
    stable : no loop eigenvalue beyond the neutral band.
    max_real : largest real part of all closed-loop eigenvalues (1/s).
    max_real_loop : largest real part of the loop's eigenvalues, the fixed modes left out
        (1/s; -inf when every mode is fixed).
    fixed_unstable : unstable eigenvalues that the loop cannot move (fixed modes).
    neutral_band : the Re threshold used (1/s).
    """

    stable: bool
    max_real: float
    max_real_loop: float
    fixed_unstable: tuple[complex, ...]
    neutral_band: float


@dataclass(frozen=True)
class LoopMargins:
    """Margins of a SISO loop (module docstring for the definitions).

    Attributes
    ----------
    gain_margin_db : min(upper, lower) gain margin (dB); inf when no phase crossover.
    gain_margin_upper_db, gain_margin_lower_db : 20 log10 of the gain increase / reduction
        that destabilizes the loop (inf when none does).
    phase_margin_deg : smallest |phase + 180 deg| over the gain crossovers (inf if none).
    phase_crossovers : frequencies (rad/s) where L crosses the negative real axis.
    critical_gains : -1/L there (loop-gain factors that put a pole on the axis).
    gain_crossovers : frequencies (rad/s) where |L| = 1.
    phase_margins_deg : phase + 180 deg at each gain crossover, wrapped to (-180, 180].
    crossover_frequency : the lowest gain crossover (rad/s), the loop's bandwidth measure.
    stability : the closed-loop eigenvalue check at nominal gain.
    """

    gain_margin_db: float
    gain_margin_upper_db: float
    gain_margin_lower_db: float
    phase_margin_deg: float
    phase_crossovers: tuple[float, ...]
    critical_gains: tuple[float, ...]
    gain_crossovers: tuple[float, ...]
    phase_margins_deg: tuple[float, ...]
    crossover_frequency: float
    stability: StabilityCheck

    @property
    def stable(self) -> bool:
        return self.stability.stable

    def meets(self, gain_margin_db: float, phase_margin_deg: float) -> bool:
        """Stable with at least these margins."""
        return (self.stable and self.gain_margin_db >= gain_margin_db
                and self.phase_margin_deg >= phase_margin_deg)

    def as_dict(self) -> dict:
        """Plain numbers for JSON output (inf as None)."""
        def num(x: float) -> float | None:
            return None if not math.isfinite(x) else float(x)

        return {"gain_margin_db": num(self.gain_margin_db),
                "gain_margin_upper_db": num(self.gain_margin_upper_db),
                "gain_margin_lower_db": num(self.gain_margin_lower_db),
                "phase_margin_deg": num(self.phase_margin_deg),
                "phase_crossovers_rad_s": [float(w) for w in self.phase_crossovers],
                "gain_crossovers_rad_s": [float(w) for w in self.gain_crossovers],
                "crossover_frequency_rad_s": num(self.crossover_frequency),
                "stable": self.stable,
                "max_real_eigenvalue": float(self.stability.max_real),
                "max_real_loop_eigenvalue": float(self.stability.max_real_loop),
                "fixed_unstable_modes": [[float(z.real), float(z.imag)]
                                         for z in self.stability.fixed_unstable]}


def _siso(model: object, what: str) -> StateSpaceModel:
    if not isinstance(model, StateSpaceModel):
        raise ModelError(f"{what}: expected a StateSpaceModel, got {type(model).__name__}")
    if len(model.inputs) != 1 or len(model.outputs) != 1:
        raise ModelError(f"{what}: {model.name!r} must be SISO, has inputs "
                         f"{list(model.inputs)} and outputs {list(model.outputs)}")
    return model


def frequency_grid(a: np.ndarray, *, lower: float = 1e-4, upper: float | None = None,
                   points_per_decade: int = 200) -> np.ndarray:
    """Frequencies (rad/s) for bracketing the crossings of a system with matrix ``a``:
    a log grid from ``lower`` to ``upper`` (default 10 x the largest eigenvalue modulus),
    plus, around each lightly damped pole :math:`\\lambda = \\sigma + i\\omega_d`
    (damping < 0.3), the points :math:`\\omega_d + c\\,|\\sigma|`,
    :math:`c \\in \\{0, \\pm 0.1, \\pm 0.3, \\pm 1, \\pm 3, \\pm 10\\}`, so that the phase
    swing of a resonance (width ~ 2|sigma|) is never stepped over."""
    ev = np.linalg.eigvals(np.asarray(a, dtype=float))
    scale = float(np.max(np.abs(ev))) if ev.size else 1.0
    hi = 10.0 * max(scale, 10.0 * lower) if upper is None else float(upper)
    if not (lower > 0.0 and hi > lower):
        raise ModelError(f"frequency_grid: need 0 < lower < upper, got {lower}, {hi}")
    n = max(int(points_per_decade * math.log10(hi / lower)), 2)
    grid = [np.geomspace(lower, hi, n)]
    c = np.array([0.0, 0.1, -0.1, 0.3, -0.3, 1.0, -1.0, 3.0, -3.0, 10.0, -10.0])
    for lam in ev:
        if lam.imag > 0.0 and abs(lam.real) < 0.3 * abs(lam):
            w = lam.imag + c * max(abs(lam.real), 1e-9 * lam.imag)
            grid.append(w[(w > lower) & (w < hi)])
    return np.unique(np.concatenate(grid))


def closed_loop_stability(closed: StateSpaceModel, *, neutral_tol: float = NEUTRAL_TOL,
                          fixed_tol: float = FIXED_MODE_TOL) -> StabilityCheck:
    """Eigenvalue check of a SISO closed loop (input: the loop's reference or injection
    point, output: the loop's measured signal): an eigenvalue beyond the neutral band whose
    mode is uncontrollable from the input or unobservable in the output (relative modal
    controllability :math:`|w^H b|/(|w||b|)` or observability :math:`|c v|/(|c||v|)` below
    ``fixed_tol``) is a fixed mode; any other makes the loop unstable. Inside the neutral
    band the classification only feeds ``max_real_loop`` (near-degenerate rigid-body roots
    and slow modes seen at round-off may fall either way) and never decides stability."""
    closed = _siso(closed, "closed_loop_stability")
    a = np.asarray(closed.A)
    lam, wl, vr = scipy.linalg.eig(a, left=True, right=True)
    band = neutral_tol * max(float(np.max(np.abs(lam))), 1.0) if lam.size else 0.0
    b = np.asarray(closed.B)[:, 0]
    c = np.asarray(closed.C)[0]
    nb, nc = np.linalg.norm(b), np.linalg.norm(c)
    fixed: list[complex] = []
    loop_max = -math.inf
    for j in range(lam.size):
        z = complex(lam[j])
        w, v = wl[:, j], vr[:, j]
        ctrb = abs(np.vdot(w, b)) / (np.linalg.norm(w) * nb) if nb > 0 else 0.0
        obsv = abs(c @ v) / (np.linalg.norm(v) * nc) if nc > 0 else 0.0
        if min(ctrb, obsv) < fixed_tol:
            if z.real > band:
                fixed.append(z)
        else:
            loop_max = max(loop_max, z.real)
    fixed.sort(key=lambda z: -z.real)
    return StabilityCheck(stable=bool(loop_max <= band), max_real=float(np.max(lam.real)),
                          max_real_loop=float(loop_max), fixed_unstable=tuple(fixed),
                          neutral_band=float(band))


def _crossings(omega: np.ndarray, values: np.ndarray,
               f: Callable[[np.ndarray], np.ndarray],
               exact: Callable[[float], float] | None) -> np.ndarray:
    """Roots of the real function f(values) between grid points where it changes sign,
    by Brent's method on ``exact`` (or linear interpolation in log omega without it)."""
    g = f(values)
    idx = np.flatnonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0)
    out = []
    for i in idx:
        if exact is None:
            u = g[i] / (g[i] - g[i + 1])
            out.append(float(np.exp(np.log(omega[i]) + u * np.log(omega[i + 1] / omega[i]))))
        else:
            out.append(brentq(exact, omega[i], omega[i + 1], xtol=1e-14 * omega[i],
                              rtol=1e-13, maxiter=200))
    return np.array(out)


def margins_from_response(omega: np.ndarray, response: np.ndarray,
                          evaluate: Callable[[float], complex] | None = None,
                          endpoints: Sequence[tuple[float, float]] | None = None
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Phase crossovers, critical gains, gain crossovers and wrapped phase margins (deg) of
    a loop from its frequency response on a grid; ``evaluate(w) -> L(iw)`` refines the
    crossings (Brent), else they are interpolated. ``endpoints``: (frequency, real L) at
    omega = 0 and infinity where L is finite there (a crossing of the negative real axis
    at an end of the frequency axis)."""
    ex_im = None if evaluate is None else (lambda w: evaluate(w).imag)
    ex_mag = None if evaluate is None else (lambda w: abs(evaluate(w)) - 1.0)
    wpc = _crossings(omega, response, np.imag, ex_im)
    if evaluate is None:
        lpc = np.interp(wpc, omega, response.real) if wpc.size else np.zeros(0)
    else:
        lpc = np.array([evaluate(w).real for w in wpc])
    if endpoints is not None:  # L real at omega = 0 (no pole there) and at infinity
        for w_end, l_end in endpoints:
            if math.isfinite(l_end):
                wpc = np.append(wpc, w_end)
                lpc = np.append(lpc, l_end)
    keep = lpc < 0.0
    wpc, kpc = wpc[keep], -1.0 / lpc[keep]
    wgc = _crossings(omega, response, lambda v: np.abs(v) - 1.0, ex_mag)
    if evaluate is None:
        lgc = (np.interp(wgc, omega, response.real)
               + 1j * np.interp(wgc, omega, response.imag)) if wgc.size else np.zeros(0)
    else:
        lgc = np.array([evaluate(w) for w in wgc])
    pm = np.degrees(np.angle(-lgc)) if wgc.size else np.zeros(0)  # angle(L) + 180, wrapped
    return wpc, kpc, wgc, pm


def summarize(wpc: np.ndarray, kpc: np.ndarray, wgc: np.ndarray, pm: np.ndarray,
              stability: StabilityCheck) -> LoopMargins:
    """:class:`LoopMargins` from the crossings."""
    above = kpc[kpc > 1.0]
    below = kpc[kpc < 1.0]
    up = 20.0 * math.log10(float(above.min())) if above.size else math.inf
    lo = -20.0 * math.log10(float(below.max())) if below.size else math.inf
    if np.any(kpc == 1.0):
        up = lo = 0.0
    return LoopMargins(gain_margin_db=min(up, lo), gain_margin_upper_db=up,
                       gain_margin_lower_db=lo,
                       phase_margin_deg=float(np.min(np.abs(pm))) if pm.size else math.inf,
                       phase_crossovers=tuple(float(w) for w in wpc),
                       critical_gains=tuple(float(k) for k in kpc),
                       gain_crossovers=tuple(float(w) for w in wgc),
                       phase_margins_deg=tuple(float(p) for p in pm),
                       crossover_frequency=float(wgc.min()) if wgc.size else math.nan,
                       stability=stability)


def loop_margins(plant: StateSpaceModel, controller: StateSpaceModel, *,
                 omega: np.ndarray | None = None, neutral_tol: float = NEUTRAL_TOL
                 ) -> LoopMargins:
    """Gain and phase margins of the loop L(s) = K(s) G(s) broken at the plant input.

    Parameters
    ----------
    plant : SISO G (e.g. :func:`aeroservo.control.loop_transfer`: roll rate per actuator
        command).
    controller : SISO K (e.g. :func:`aeroservo.control.pi_controller`), negative feedback:
        u = K (r - y).
    omega : frequencies (rad/s) bracketing the crossings (default :func:`frequency_grid` of
        the loop).
    neutral_tol : neutral band of the closed-loop eigenvalues (relative).

    Returns
    -------
    LoopMargins
    """
    import control

    g = _siso(plant, "loop_margins: plant")
    k = _siso(controller, "loop_margins: controller")
    loop = control.series(k.to_control(), g.to_control())
    closed = control.feedback(loop, 1)
    cl = StateSpaceModel(closed.A, closed.B, closed.C, closed.D,
                         states=[f"x{i}" for i in range(closed.nstates)], inputs=["r"],
                         outputs=["y"], name="closed loop")
    stab = closed_loop_stability(cl, neutral_tol=neutral_tol)
    w = frequency_grid(np.asarray(loop.A)) if omega is None else np.asarray(omega, float)
    resp = np.asarray(loop(1j * w)).reshape(-1)

    def evaluate(x: float) -> complex:
        return complex(np.asarray(loop(1j * x)).reshape(-1)[0])

    ends = [(math.inf, float(np.asarray(loop.D).reshape(-1)[0]))]
    a = np.asarray(loop.A)
    if a.size == 0:
        ends.append((0.0, ends[0][1]))
    else:
        try:
            l0 = (np.asarray(loop.D) - np.asarray(loop.C) @ np.linalg.solve(
                a, np.asarray(loop.B))).reshape(-1)[0]
            if np.linalg.cond(a) < 1e12:
                ends.append((0.0, float(l0)))
        except np.linalg.LinAlgError:  # a pole at s = 0 (integral action): L(0) infinite
            pass
    return summarize(*margins_from_response(w, resp, evaluate, ends), stab)
