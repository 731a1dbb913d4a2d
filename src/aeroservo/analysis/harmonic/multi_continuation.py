"""Pseudo-arclength continuation of multi-harmonic limit cycles in a parameter
(:func:`continue_multi_branch`, :class:`MultiBranch`), with the Floquet stability of every
point (:func:`~aeroservo.analysis.harmonic.floquet.cycle_monodromy`) and the folds located.

The unknowns :math:`x` of :func:`~aeroservo.analysis.harmonic.multi_harmonic_balance`
(frequency, reference amplitude, the other harmonics' real and imaginary parts, the offsets;
mean rows divided by a fixed scale) and the parameter :math:`p` are continued along the
branch's arclength in the scaled coordinates :math:`y = (x / x_s, p / p_s)`
(:math:`x_s`: the start's frequency, reference amplitude for the amplitudes and offsets, 1
for the normalised harmonics; :math:`p_s` the start's parameter): tangent :math:`t` the
null vector of :math:`[\\partial R/\\partial y]` (the parameter column by central
differences, step :math:`10^{-6} p`), predictor :math:`y + h t`, corrector Newton on
:math:`R(y) = 0,\\ t\\cdot(y - y_{pred}) = 0` (Keller 1977). A fold is where the
parameter component of the tangent changes sign; it is refined by the secant of that
component over the arclength; the cycle there is the first point past it.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from aeroservo.analysis.harmonic.floquet import FloquetStability, cycle_monodromy
from aeroservo.analysis.harmonic.multi import (
    MultiHarmonicSolution,
    _evaluate,
    _growth,
    _Multi,
)
from aeroservo.analysis.harmonic.plant import HarmonicPlant
from aeroservo.analysis.harmonic.solve import _check_plant
from aeroservo.analysis.harmonic.statespace import StateSpaceHarmonicPlant
from aeroservo.errors import ModelError

__all__ = ["MultiBranch", "continue_multi_branch"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class MultiBranch:
    """A branch of multi-harmonic cycles.

    Attributes
    ----------
    values : the parameter at the points, in continuation order.
    solutions : the cycles (:class:`~aeroservo.analysis.harmonic.MultiHarmonicSolution`).
    stability : their Floquet multipliers (monodromy matrix); None where the plant is not a
        :class:`~aeroservo.analysis.harmonic.StateSpaceHarmonicPlant` (e.g. the exact
        Theodorsen plant: no states, no monodromy matrix).
    folds : parameter values of the folds (tangent's parameter component through 0).
    fold_solutions : the cycles there.
    fold_points : index (into ``values``) of the first point past each fold.
    stop : why the continuation ended.
    """

    values: tuple[float, ...]
    solutions: tuple[MultiHarmonicSolution, ...] = field(repr=False)
    stability: tuple[FloquetStability | None, ...] = field(repr=False)
    folds: tuple[float, ...]
    fold_solutions: tuple[MultiHarmonicSolution, ...] = field(repr=False)
    fold_points: tuple[int, ...]
    stop: str


class _Problem:
    def __init__(self, family: Callable[[float], HarmonicPlant],
                 start: MultiHarmonicSolution, p0: float) -> None:
        self.family = family
        n = len(start.elements)
        self.lay = _Multi(n, start.reference, start.harmonics, start.samples)
        a = float(abs(start.coefficients[start.reference, 0]))
        self.scale = a
        self.xs = np.ones(2 + 2 * len(self.lay.pairs) + n)
        self.xs[0], self.xs[1] = start.omega, a
        self.xs[2 + 2 * len(self.lay.pairs):] = a
        self.ps = abs(p0)
        self.cache: dict[float, tuple] = {}

    def plant(self, p: float) -> tuple:
        if p not in self.cache:
            pl = self.family(p)
            h0, s_bar, _ = _check_plant(pl)
            if len(self.cache) > 64:
                self.cache.clear()
            self.cache[p] = (pl, h0, s_bar)
        return self.cache[p]

    def residual(self, y: np.ndarray, jacobian: bool = True) -> tuple[np.ndarray, np.ndarray]:
        x, p = y[:-1] * self.xs, float(y[-1] * self.ps)
        pl, h0, s_bar = self.plant(p)
        res, jx, _ = _evaluate(pl, self.lay, x, self.scale, h0, s_bar, jacobian=jacobian)
        if not jacobian:
            return res, np.zeros(0)
        dp = 1e-6 * abs(p)
        rp = []
        for q in (p + dp, p - dp):
            pq, hq, sq = self.plant(q)
            rp.append(_evaluate(pq, self.lay, x, self.scale, hq, sq, jacobian=False)[0])
        col = (rp[0] - rp[1]) / (2.0 * dp) * self.ps
        return res, np.column_stack([jx * self.xs[None, :], col])

    def solution(self, y: np.ndarray, res: np.ndarray, jy: np.ndarray,
                 elements: tuple[str, ...]
                 ) -> tuple[MultiHarmonicSolution, FloquetStability | None]:
        x, p = y[:-1] * self.xs, float(y[-1] * self.ps)
        pl = self.plant(p)[0]
        omega, a_r, z, b = self.lay.unpack(x)
        jac = jy[:, :-1] / self.xs[None, :]
        n, kk = self.lay.n, self.lay.kk
        sol = MultiHarmonicSolution(
            frequency_hz=omega / (2.0 * math.pi), harmonics=kk, coefficients=a_r * z,
            offsets=tuple(float(v) for v in b), elements=elements, reference=self.lay.r,
            outputs=(), output_coefficients=np.zeros((0, kk), complex), output_means=(),
            residual=float(np.max(np.abs(res))), converged=True, iterations=0, jacobian=jac,
            growth_rate=_growth(jac, n, kk, a_r), samples=self.lay.samples)
        stab = cycle_monodromy(sol, pl) if isinstance(pl, StateSpaceHarmonicPlant) else None
        return sol, stab


def _tangent(jy: np.ndarray, prev: np.ndarray | None) -> np.ndarray:
    _, _, vh = np.linalg.svd(jy)
    t = vh[-1]
    t = t / np.linalg.norm(t)
    if prev is not None and float(t @ prev) < 0.0:
        t = -t
    return t


def continue_multi_branch(family: Callable[[float], HarmonicPlant],
                          start: MultiHarmonicSolution, parameter: float, *,
                          bounds: tuple[float, float], direction: float = 1.0,
                          step: float = 0.01, max_step: float = 0.05, min_step: float = 1e-5,
                          max_points: int = 200, max_folds: int | None = None,
                          tol: float = 1e-10, case: str = "") -> MultiBranch:
    """Continue the multi-harmonic cycle ``start`` of ``family(parameter)`` in the parameter
    (module notes) until it leaves ``bounds``, the step falls below ``min_step`` or
    ``max_points`` points are computed.

    Parameters
    ----------
    family : the plant at a parameter value (e.g. an airspeed in m/s); the Floquet
        multipliers need a :class:`~aeroservo.analysis.harmonic.StateSpaceHarmonicPlant`.
    start : a converged cycle of ``family(parameter)``.
    parameter : its parameter value.
    bounds : (low, high) of the parameter.
    direction : +1 to start towards higher parameter values, -1 lower.
    step, max_step, min_step : initial, largest and smallest arclength steps (scaled units:
        a step of 0.01 moves the parameter by at most 1 % of ``parameter``).
    max_points : most points.
    max_folds : stop at the point past this many folds (default: never).
    tol : Newton tolerance on the residual's max norm.
    case : a label for messages.
    """
    where = f" ({case})" if case else ""
    if not (bounds[0] < parameter < bounds[1]):
        raise ModelError(f"multi-harmonic continuation{where}: the start {parameter} is not "
                         f"inside the bounds {bounds}")
    if not (0.0 < min_step <= step <= max_step):
        raise ModelError(f"multi-harmonic continuation{where}: need 0 < min_step <= step <= "
                         f"max_step")
    prob = _Problem(family, start, parameter)
    x0 = prob.lay.pack(start.omega, float(abs(start.coefficients[start.reference, 0])),
                       start.coefficients / abs(start.coefficients[start.reference, 0]),
                       np.array(start.offsets))
    y = np.append(x0 / prob.xs, parameter / prob.ps)
    res, jy = prob.residual(y)
    if float(np.max(np.abs(res))) > 1e3 * tol:
        raise ModelError(f"multi-harmonic continuation{where}: the start is not a solution "
                         f"(residual {np.max(np.abs(res)):.3g})")
    t = _tangent(jy, None)
    if t[-1] * direction < 0.0:
        t = -t
    sol, fl = prob.solution(y, res, jy, start.elements)
    values, sols, stab = [parameter], [sol], [fl]
    folds: list[float] = []
    fold_sols: list[MultiHarmonicSolution] = []
    fold_idx: list[int] = []
    h = step
    stop = f"{max_points} points"
    while len(values) < max_points:
        yp = y + h * t
        yc = yp.copy()
        ok = False
        for _ in range(12):
            try:
                r, j = prob.residual(yc)
            except ModelError:
                break
            nr = float(np.max(np.abs(r)))
            if nr <= tol:
                ok = True
                break
            big = np.vstack([j, t])
            try:
                dy = np.linalg.solve(big, -np.append(r, t @ (yc - yp)))
            except np.linalg.LinAlgError:
                break
            yc = yc + dy
            if not np.all(np.isfinite(yc)) or yc[0] <= 0.0 or yc[1] <= 0.0:
                break
        if not ok:
            h *= 0.5
            if h < min_step:
                stop = f"step below {min_step} at {y[-1] * prob.ps:.6g}"
                break
            continue
        tn = _tangent(j, t)
        p_new = float(yc[-1] * prob.ps)
        s_new, f_new = prob.solution(yc, r, j, start.elements)
        if t[-1] * tn[-1] < 0.0:
            # fold between y and yc: secant of the parameter component over the arclength
            frac = t[-1] / (t[-1] - tn[-1])
            folds.append(float((y[-1] + frac * (yc[-1] - y[-1])) * prob.ps))
            fold_sols.append(s_new)
            fold_idx.append(len(values))
        y, t = yc, tn
        values.append(p_new)
        sols.append(s_new)
        stab.append(f_new)
        if not (bounds[0] <= p_new <= bounds[1]):
            stop = f"left the bounds at {p_new:.6g}"
            break
        if max_folds is not None and len(folds) >= max_folds:
            stop = f"{len(folds)} fold(s)"
            break
        h = min(max_step, 1.5 * h)
    log.debug("multi-harmonic continuation%s: %d points, %d folds, %s", where, len(values),
              len(folds), stop)
    return MultiBranch(values=tuple(values), solutions=tuple(sols), stability=tuple(stab),
                       folds=tuple(folds), fold_solutions=tuple(fold_sols),
                       fold_points=tuple(fold_idx), stop=stop)
