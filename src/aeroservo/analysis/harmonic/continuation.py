"""Pseudo-arclength continuation of harmonic-balance limit cycles in a parameter
(:func:`continue_branch` -> :class:`LCOBranch`), folds (:class:`Fold`), the cycle at a given
amplitude with the parameter free (:func:`solve_at_amplitude`), and the gap scaling of a
branch (:func:`scale_branch`).

Continuation
------------
With the harmonic-balance unknowns :math:`x` (:mod:`~aeroservo.analysis.harmonic.solve`)
and the parameter :math:`p` (e.g. the airspeed), the branch is the curve
:math:`R(x, p) = 0` in :math:`X = (x, p)`, :math:`3n` equations in :math:`3n + 1` unknowns.
Variables are scaled (:math:`\\omega` by the first frequency, amplitudes and offsets by the
first reference amplitude, :math:`p` by its first value). From a point :math:`X_k` with unit
tangent :math:`t_k` (:math:`[R_x\\; R_p]\\,t_k = 0`, oriented as :math:`t_{k-1}`), the
predictor is :math:`X_k + \\Delta s\\, t_k` and the corrector solves by Newton

.. math::

    R(X) = 0, \\qquad t_k \\cdot (X - X_k) = \\Delta s

(Keller's pseudo-arclength method; Allgower & Georg, *Introduction to Numerical Continuation
Methods*, 1990, ch. 2; Doedel's AUTO). The step is halved when the corrector fails and grown
when it converges fast. :math:`R_p` comes from central differences of the family in
:math:`p` (the corrector only needs a good Jacobian: the points solve :math:`R = 0` to the
tolerance regardless).

Folds
-----
At a fold (turning point) the branch turns back in :math:`p`: the tangent's parameter
component :math:`t_p` changes sign. Between two points where it does, the fold is located
by Brent's method on :math:`t_p(\\sigma)` along :math:`t_k \\cdot (X - X_k) = \\sigma`; the
stability (:attr:`HarmonicSolution.growth_rate`) changes sign there too, as it must on a
branch of one element (a fold is where :math:`\\partial R/\\partial x` is singular).

Gap scaling
-----------
Let every element law scale with a factor :math:`g > 0`,
:math:`f_g(s) = g\\,f(s/g)` (breakpoints, offsets and preloads times :math:`g`, slopes kept),
and let the plant have no mean input (:math:`\\bar s = 0`, :math:`\\bar y = 0`: no trim,
no constant command). The harmonic-balance equations are then invariant under
:math:`(a, b, U) \\to g\\,(a, b, U)` (:math:`N_g(g a, g b) = N(a, b)`,
:math:`F_{0,g}(g a, g b) = g F_0(a, b)`), so the branch for :math:`g` is the branch for 1
with amplitudes, offsets, forces and outputs times :math:`g`, frequencies and stability
unchanged: :func:`scale_branch` does exactly that instead of recomputing. For the free play
without preload or offset this is the gap: amplitude proportional to the gap.
"""

from __future__ import annotations

import dataclasses
import logging
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.optimize

from aeroservo.analysis.harmonic.plant import HarmonicPlant
from aeroservo.analysis.harmonic.solve import (
    HarmonicSolution,
    _check_plant,
    _evaluate,
    _Layout,
    _solution,
    harmonic_balance,
)
from aeroservo.errors import ModelError
from aeroservo.nonlinear.elements import Element, FreePlay, PiecewiseLinear

__all__ = ["Fold", "LCOBranch", "continue_branch", "join_branches", "scale_branch",
           "scale_element", "solve_at_amplitude"]

log = logging.getLogger(__name__)

Family = Callable[[float], HarmonicPlant]


@dataclass(frozen=True)
class Fold:
    """A turning point of a branch: parameter value, the cycle there, and between which
    branch points (``after``, ``after + 1``) it lies."""

    parameter: float
    solution: HarmonicSolution
    after: int


@dataclass(frozen=True)
class LCOBranch:
    """A branch of harmonic-balance limit cycles against a parameter.

    Attributes
    ----------
    parameter : name of the parameter (e.g. ``"speed"``) and ``unit``.
    values : the parameter at each point.
    solutions : the cycles (:class:`HarmonicSolution`), in arclength order.
    folds : the turning points located between points.
    elements : the element laws of the family (for :func:`scale_branch`).
    homogeneous : the family has no mean input (s_bar = y_bar = 0 at every point), so the
        branch scales with the element laws (module notes).
    stop : why the continuation ended.
    """

    parameter: str
    unit: str
    values: tuple[float, ...]
    solutions: tuple[HarmonicSolution, ...]
    folds: tuple[Fold, ...]
    elements: tuple[Element, ...]
    homogeneous: bool
    stop: str = ""

    @property
    def stable(self) -> tuple[bool, ...]:
        """Stability of every point (describing-function criterion)."""
        return tuple(s.stable for s in self.solutions)

    @property
    def frequencies_hz(self) -> np.ndarray:
        return np.array([s.frequency_hz for s in self.solutions])

    def amplitudes(self, element: int = 0) -> np.ndarray:
        """Amplitude of element ``element`` at every point."""
        return np.array([s.amplitudes[element] for s in self.solutions])

    def output_amplitudes(self, name: str) -> np.ndarray:
        """Amplitude of the recovered output ``name`` at every point."""
        return np.array([s.output(name)[0] for s in self.solutions])


# --------------------------------------------------------------------------------------------


@dataclass
class _Problem:
    family: Family
    lay: _Layout
    scale: float           # the residual scale of the mean equations (fixed)
    w: np.ndarray          # variable scales of X = (x, p)
    h: float               # parameter step of the finite differences
    inverse: float = 0.0   # > 0: the inverse form of the balance (solve._evaluate)

    def plant(self, p: float) -> tuple[HarmonicPlant, np.ndarray, np.ndarray]:
        pl = self.family(float(p))
        h0, s_bar, _ = _check_plant(pl)
        return pl, h0, s_bar

    def residual(self, xs: np.ndarray, *, jacobian: bool = True
                 ) -> tuple[np.ndarray, np.ndarray | None, tuple]:
        """R and [R_x R_p] in scaled variables; plus (plant, x, J_x, info)."""
        xx = xs * self.w
        x, p = xx[:-1], float(xx[-1])
        pl, h0, s_bar = self.plant(p)
        res, jac, info = _evaluate(pl, self.lay, x, self.scale, h0, s_bar, jacobian=jacobian,
                                   inverse=self.inverse)
        if not jacobian:
            return res, None, (pl, x, None, info)
        hp = self.h * max(abs(p), 1.0)
        rp = []
        for sgn in (1.0, -1.0):
            pl2, h02, sb2 = self.plant(p + sgn * hp)
            rp.append(_evaluate(pl2, self.lay, x, self.scale, h02, sb2, jacobian=False,
                                inverse=self.inverse)[0])
        dr_dp = (rp[0] - rp[1]) / (2.0 * hp)
        full = np.column_stack([jac, dr_dp]) * self.w[None, :]
        return res, full, (pl, x, jac, info)


def _tangent(full: np.ndarray, previous: np.ndarray | None) -> np.ndarray:
    """Unit null vector of the (m, m+1) Jacobian, oriented along ``previous``."""
    _, _, vh = np.linalg.svd(full)
    t = vh[-1]
    if previous is not None and float(t @ previous) < 0.0:
        t = -t
    return t / np.linalg.norm(t)


def _correct(prob: _Problem, xs0: np.ndarray, t: np.ndarray, sigma: float, tol: float,
             max_iter: int = 12) -> tuple[np.ndarray, np.ndarray, tuple] | None:
    """Newton on R = 0, t . (X - X0) = sigma from the predictor; None if it fails."""
    xs = xs0 + sigma * t
    for _ in range(max_iter):
        try:
            res, full, extra = prob.residual(xs)
        except ModelError:
            return None
        g = np.append(res, float(t @ (xs - xs0)) - sigma)
        if np.max(np.abs(res)) <= tol and abs(g[-1]) <= 1e-12:
            return xs, full, extra
        a = np.vstack([full, t])
        try:
            step = np.linalg.solve(a, -g)
        except np.linalg.LinAlgError:
            return None
        xs = xs + step
        if not np.all(np.isfinite(xs)):
            return None
    try:
        res, full, extra = prob.residual(xs)
    except ModelError:
        return None
    return (xs, full, extra) if np.max(np.abs(res)) <= tol else None


def _point(prob: _Problem, extra: tuple, norm: float, labels: tuple[str, ...]
           ) -> HarmonicSolution:
    pl, x, jac, info = extra
    return _solution(pl, prob.lay, x, jac, info, norm, 0, labels, prob.scale)


def continue_branch(family: Family, start: float, *, frequency_hz: float,
                    amplitudes: list[float] | tuple[float, ...] | np.ndarray,
                    phases: list[float] | tuple[float, ...] | None = None,
                    offsets: list[float] | tuple[float, ...] | None = None,
                    bounds: tuple[float, float], direction: float = 1.0,
                    step: float = 0.02, max_step: float = 0.1, max_points: int = 400,
                    amplitude_limit: float = math.inf, parameter: str = "speed",
                    unit: str = "m/s", tol: float = 1e-10, case: str = "") -> LCOBranch:
    """Continue the limit cycle found at ``start`` (guess as for
    :func:`~aeroservo.analysis.harmonic.harmonic_balance`) in the parameter, by
    pseudo-arclength continuation (module notes), until the parameter leaves ``bounds``,
    the reference amplitude exceeds ``amplitude_limit`` (units of s) or falls below 1e-6 of
    its start, or ``max_points``.

    Parameters
    ----------
    family : ``p -> HarmonicPlant`` (e.g. ``lambda v: section.harmonic_plant(v)``).
    start : parameter of the first point (inside ``bounds``).
    bounds : (low, high) of the parameter.
    direction : initial sense of the parameter (+1 up, -1 down).
    step, max_step : initial and largest arclength step (scaled variables).
    parameter, unit : name and unit of the parameter (for the result and plots).
    """
    lo, hi = (float(v) for v in bounds)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi and lo <= start <= hi):
        raise ModelError(f"continuation{' (' + case + ')' if case else ''}: bounds must be "
                         f"finite, low < high, holding start; got {bounds}, start {start}")
    first = harmonic_balance(family(float(start)), frequency_hz=frequency_hz,
                             amplitudes=amplitudes, phases=phases, offsets=offsets,
                             tol=tol, case=case or f"{parameter} = {start} {unit}")
    n = len(first.elements)
    lay = _Layout(n, first.reference)
    a_ref = first.amplitudes[first.reference]
    z = (np.array(first.amplitudes) * np.exp(1j * np.array(first.phases))) / a_ref
    x0 = lay.pack(first.omega, a_ref, z, np.array(first.offsets))
    w = np.concatenate([[first.omega, a_ref], np.ones(2 * (n - 1)), np.full(n, a_ref),
                        [max(abs(float(start)), 1e-3)]])
    prob = _Problem(family, lay, a_ref, w, 1e-6)
    labels = first.elements
    xs = np.append(x0, float(start)) / w
    _, full, extra = prob.residual(xs)
    t = _tangent(full, None)
    if t[-1] * direction < 0.0:
        t = -t
    sols = [first]
    xs_list = [xs]
    tangents = [t]
    homogeneous = _homogeneous(extra[0])
    ds = float(step)
    stop = f"{max_points} points"
    while len(sols) < max_points:
        got = _correct(prob, xs, t, ds, tol)
        if got is None:
            ds *= 0.5
            if ds < 1e-6:
                stop = "step too small (corrector failed)"
                break
            continue
        xn, fulln, extran = got
        p = float(xn[-1] * w[-1])
        tn = _tangent(fulln, t)
        res_n = prob.residual(xn, jacobian=False)[0]
        sol = _point(prob, extran, float(np.max(np.abs(res_n))), labels)
        homogeneous = homogeneous and _homogeneous(extran[0])
        sols.append(sol)
        xs_list.append(xn)
        tangents.append(tn)
        xs, t = xn, tn
        ds = min(1.5 * ds, max_step)
        a_now = sol.amplitudes[lay.r]
        if not lo <= p <= hi:
            stop = f"{parameter} left [{lo}, {hi}]"
            break
        if a_now > amplitude_limit:
            stop = f"amplitude above {amplitude_limit}"
            break
        if a_now < 1e-6 * a_ref:
            stop = "amplitude vanished"
            break
        if _linear(prob.family(p).elements, sol):
            stop = ("the elements no longer reach a breakpoint: the branch ends on a neutral "
                    "oscillation of the linear system they leave (its flutter point)")
            break
    folds = []
    for k in range(len(sols) - 1):
        if tangents[k][-1] * tangents[k + 1][-1] < 0.0:
            fold = _locate_fold(prob, xs_list[k], tangents[k], xs_list[k + 1], k, tol, labels)
            if fold is not None:
                folds.append(fold)
    vals = tuple(float(x[-1] * w[-1]) for x in xs_list)
    log.info("continuation%s: %d points, %d folds (%s)", f" ({case})" if case else "",
             len(sols), len(folds), stop)
    return LCOBranch(parameter=parameter, unit=unit, values=vals, solutions=tuple(sols),
                     folds=tuple(folds), elements=tuple(family(float(start)).elements),
                     homogeneous=homogeneous, stop=stop)


def _linear(elements: tuple[Element, ...], sol: HarmonicSolution, rtol: float = 1e-3
            ) -> bool:
    """Every element's cycle stays within one linear region (to ``rtol`` of its amplitude)."""
    for e, a, b in zip(elements, sol.amplitudes, sol.offsets, strict=True):
        if e.breakpoints and a - min(abs(b - x) for x in e.breakpoints) > rtol * a:
            return False
    return True


def join_branches(down: LCOBranch, up: LCOBranch) -> LCOBranch:
    """One branch from two continuations of the same start point in opposite directions:
    ``down`` reversed, then ``up`` without its first point (the shared start)."""
    if not (down.solutions and up.solutions) or down.values[0] != up.values[0]:
        raise ModelError("join_branches: the two branches must start at the same point")
    n = len(down.solutions)
    folds = [dataclasses.replace(f, after=n - 2 - f.after) for f in reversed(down.folds)]
    folds += [dataclasses.replace(f, after=n - 1 + f.after) for f in up.folds]
    return dataclasses.replace(
        up, values=(*reversed(down.values), *up.values[1:]),
        solutions=(*reversed(down.solutions), *up.solutions[1:]), folds=tuple(folds),
        homogeneous=down.homogeneous and up.homogeneous,
        stop=f"low end: {down.stop}; high end: {up.stop}")


def _homogeneous(plant: HarmonicPlant) -> bool:
    _, s_bar = plant.mean()
    _, y_bar = plant.output_mean()
    return bool(np.all(np.asarray(s_bar) == 0.0) and np.all(np.asarray(y_bar) == 0.0))


def _locate_fold(prob: _Problem, xs0: np.ndarray, t0: np.ndarray, xs1: np.ndarray, k: int,
                 tol: float, labels: tuple[str, ...]) -> Fold | None:
    """The fold between points k and k + 1: root of the tangent's parameter component along
    the arclength coordinate of point k (Brent's method)."""
    cache: dict[float, tuple] = {}

    def tp(sigma: float) -> float:
        if sigma == 0.0:
            return float(t0[-1])
        got = _correct(prob, xs0, t0, sigma, tol)
        if got is None:
            raise ModelError("fold: corrector failed")
        cache[sigma] = got
        return float(_tangent(got[1], t0)[-1])

    s1 = float(t0 @ (xs1 - xs0))
    try:
        sigma = scipy.optimize.brentq(tp, 0.0, s1, xtol=1e-12, rtol=1e-12)
        got = cache.get(sigma) or _correct(prob, xs0, t0, sigma, tol)
    except (ModelError, ValueError):
        return None
    if got is None:
        return None
    xs, _, extra = got
    res = prob.residual(xs, jacobian=False)[0]
    return Fold(parameter=float(xs[-1] * prob.w[-1]),
                solution=_point(prob, extra, float(np.max(np.abs(res))), labels), after=k)


def solve_at_amplitude(family: Family, amplitude: float, *, parameter: float,
                       frequency_hz: float, relative: list[complex] | None = None,
                       offsets: list[float] | None = None, reference: int = 0,
                       tol: float = 1e-11, max_iter: int = 40, case: str = "",
                       inverse: bool = False) -> tuple[float, HarmonicSolution]:
    """The parameter value (and cycle) at which the reference element's amplitude is
    ``amplitude``: the harmonic-balance equations with a_r fixed and the parameter free
    (Newton, the parameter derivative by central differences). With one free play this is
    the flutter speed of the section with the spring replaced by its describing-function
    gain N(amplitude). ``inverse``: solve the inverse form of the balance,
    :math:`H^{-1} z = N \\circ z` (same roots; well conditioned when the elements carry little
    force, i.e. near a pole of H; the solution's residual and Jacobian are then those of
    this form). Returns (parameter, solution)."""
    amp = float(amplitude)
    if not (math.isfinite(amp) and amp > 0.0):
        raise ModelError(f"solve_at_amplitude: amplitude must be finite and > 0, got {amp}")
    p = float(parameter)
    pl = family(p)
    n = len(pl.elements)
    lay = _Layout(n, int(reference))
    z = np.ones(n, dtype=complex) if relative is None else np.asarray(relative, complex)
    b = np.zeros(n) if offsets is None else np.asarray(offsets, float)
    x = lay.pack(2.0 * math.pi * float(frequency_hz), amp, z, b)
    w = np.concatenate([np.ones(3 * n), [max(abs(p), 1e-3)]])
    k_scale = max(max(abs(k) for k in e.slopes) for e in pl.elements) if inverse else 0.0
    prob = _Problem(family, lay, amp, w, 1e-6, k_scale if k_scale > 0.0 else float(inverse))
    xs = np.append(x, p) / w
    labels = tuple(e.label for e in pl.elements)
    where = f" ({case})" if case else ""
    for _ in range(max_iter):
        res, full, extra = prob.residual(xs)
        if np.max(np.abs(res)) <= tol:
            break
        # unknowns: all but a_ref (column 1)
        cols = [c for c in range(full.shape[1]) if c != 1]
        try:
            step = np.linalg.solve(full[:, cols], -res)
        except np.linalg.LinAlgError:
            raise ModelError(f"solve_at_amplitude{where}: singular Jacobian") from None
        full_step = np.zeros_like(xs)
        full_step[cols] = step
        # damped: omega and the parameter change by at most 20 % per iteration
        t = 1.0
        for k in (0, len(xs) - 1):
            if abs(full_step[k]) > 0.2 * abs(xs[k]):
                t = min(t, 0.2 * abs(xs[k]) / abs(full_step[k]))
        xs = xs + t * full_step
        if not np.all(np.isfinite(xs)) or xs[0] <= 0.0 or xs[-1] <= 0.0:
            raise ModelError(f"solve_at_amplitude{where}: Newton left the admissible region "
                             f"(omega > 0, parameter > 0)")
    else:
        raise ModelError(f"solve_at_amplitude{where}: no convergence in {max_iter} "
                         f"iterations (residual {np.max(np.abs(res)):.3g})")
    return float(xs[-1] * w[-1]), _point(prob, extra, float(np.max(np.abs(res))), labels)


# --------------------------------------------------------------------------------------------
# gap scaling


def scale_element(element: Element, factor: float) -> Element:
    """The law :math:`f_g(s) = g f(s/g)`: breakpoints, offset, gap and preload times
    ``factor``, slopes unchanged."""
    g = float(factor)
    if not (math.isfinite(g) and g > 0.0):
        raise ModelError(f"scale_element: factor must be finite and > 0, got {factor}")
    if isinstance(element, FreePlay):
        return dataclasses.replace(element, gap=element.gap * g, offset=element.offset * g,
                                   preload=element.preload * g)
    if isinstance(element, PiecewiseLinear):
        return dataclasses.replace(element, breakpoints=tuple(b * g for b in element.breakpoints),
                                   values=tuple(v * g for v in element.values))
    raise ModelError(f"scale_element: expected a FreePlay or PiecewiseLinear, got "
                     f"{type(element).__name__}")


def _scale_solution(s: HarmonicSolution, g: float) -> HarmonicSolution:
    n = len(s.elements)
    jac = s.jacobian.copy()
    # x = (omega, a_r, z..., b...): a_r and b scale with g; the residual does not (its mean
    # rows are divided by mean_scale, which scales with g too)
    jac[:, 1] /= g
    jac[:, 2 * n:] /= g
    return dataclasses.replace(
        s, amplitudes=tuple(g * v for v in s.amplitudes), offsets=tuple(g * v for v in s.offsets),
        forces_mean=tuple(g * v for v in s.forces_mean),
        forces_first=tuple(g * v for v in s.forces_first),
        output_amplitudes=tuple(g * v for v in s.output_amplitudes),
        output_means=tuple(g * v for v in s.output_means), jacobian=jac,
        mean_scale=g * s.mean_scale)


def scale_branch(branch: LCOBranch, factor: float) -> LCOBranch:
    """The branch of the same family with every element law scaled by ``factor``
    (:func:`scale_element`; for a free play without preload or offset: the gap times
    ``factor``), obtained by scaling ``branch`` instead of recomputing it (module notes:
    amplitudes, offsets, forces and outputs times ``factor``; frequencies, parameter values,
    stability and folds' parameters unchanged).

    Raises
    ------
    ModelError
        if the branch's family has a mean input (trim, command: s_bar or y_bar not 0), which
        does not scale with the elements.
    """
    g = float(factor)
    if not (math.isfinite(g) and g > 0.0):
        raise ModelError(f"scale_branch: factor must be finite and > 0, got {factor}")
    if not branch.homogeneous:
        raise ModelError("scale_branch: the branch's plants have a mean input (s_bar or y_bar "
                         "not 0: trim or commands), which does not scale with the gap; "
                         "recompute the branch instead")
    return dataclasses.replace(
        branch, solutions=tuple(_scale_solution(s, g) for s in branch.solutions),
        folds=tuple(dataclasses.replace(f, solution=_scale_solution(f.solution, g))
                    for f in branch.folds),
        elements=tuple(scale_element(e, g) for e in branch.elements))
