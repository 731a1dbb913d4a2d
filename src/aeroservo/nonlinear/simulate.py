"""Exact event-driven simulation of a linear plant with piecewise-linear feedback elements.

The plant :math:`\\dot x = A x + B u`, :math:`y = C x + D u` (Eq. 6 of the reference paper,
with the direct-force hinge-moment inputs) is closed by elements :math:`u_e = f_e(s_e)`,
:math:`s_e = y_{o_e} - \\delta_{c,e}` (Eqs. 8-11, see :mod:`aeroservo.nonlinear.elements`).
With every element e in its region :math:`r_e` (:math:`u_e = K_e s_e + u_{0,e}`) the closed
loop is linear and time-invariant,

.. math::

    \\dot x = A_r x + B_r w(t) + b_r, \\qquad
    A_r = A + B E K c, \\quad B_r = B P + B E K d, \\quad b_r = B E u_0,

where :math:`w` stacks the external inputs (plant inputs and command signals, piecewise
linear in time), :math:`s = c x + d w`, :math:`E` places the element forces on their plant
inputs and :math:`K = \\mathrm{diag}(K_e)`. (A feedthrough D from an element's input to an
element's controlling output would make an algebraic loop; it is refused.)

**Propagation.** Each region is diagonalized once, :math:`A_r = V \\Lambda V^{-1}` (cached;
regions with the same :math:`A_r`, such as a free play's two contact sides, share it, and a
block-diagonal :math:`A_r` is diagonalized block by block), and on an interval where
:math:`w = w_c + \\tau \\dot w` the modal coordinates :math:`z = V^{-1} x` obey
:math:`\\dot z = \\Lambda z + g_0 + g_1 \\tau` exactly:

.. math::

    z_j(\\tau) = e^{\\lambda_j \\tau} z_j(0) + \\tau\\,\\varphi_1(\\lambda_j\\tau)\\,g_{0,j}
        + \\tau^2 \\varphi_2(\\lambda_j\\tau)\\,g_{1,j}, \\qquad
    \\varphi_1(x) = \\frac{e^x - 1}{x}, \\quad \\varphi_2(x) = \\frac{e^x - 1 - x}{x^2},

so a step costs O(n). Where the eigenvector matrix is ill-conditioned
(:math:`\\kappa(V) >` ``max_condition``, near coalescence or a defective matrix) the region is
propagated with the exponential of the augmented matrix
:math:`\\begin{bmatrix} A_r & g_1 & g_0\\\\ 0 & 0 & 1 \\\\ 0 & 0 & 0\\end{bmatrix}`
(:func:`scipy.linalg.expm`) instead.

**Switching.** A switch happens when some :math:`s_e` leaves its region's interval. On each
step the distance :math:`f(\\tau)` of :math:`s_e` to each bound of its interval is sampled on
a grid fine relative to the fastest mode (:math:`|\\mathrm{Im}\\,\\lambda|\\,h \\le 0.5`); a
sub-interval of length h is certified free of crossings when

.. math::

    \\min(f_a, f_b) - \\tfrac{h^2}{8} \\max|f''| > -\\varepsilon
    \\quad\\text{or}\\quad f' \\text{ has one sign} \\;\\big(\\min(|f'_a|, |f'_b|) >
    \\tfrac{h^2}{8}\\max|f'''|\\big),

with rigorous bounds from :math:`z''(\\tau) = e^{\\Lambda(\\tau - a)} z''(a)`, e.g.
:math:`\\max|f''| \\le \\sum_j |S_j|\\,|z''_j(a)|\\,\\max(1, e^{\\mathrm{Re}\\lambda_j h})`.
Other sub-intervals are bisected until the crossing is bracketed (a sign change of f on a
monotone piece, or past the extremum located by Brent's method on f' on a piece where
f'' has one sign); the switching time is then refined by Brent's method on the exact solution
to about 1e-14 relative. A switch and return between two output samples is therefore found;
a touch that does not go beyond the breakpoint by more than
:math:`\\varepsilon \\approx 10^{-12}` of the signal's amplitude (grazing) is not a switch.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
import scipy.linalg
from scipy.optimize import brentq

from aeroservo._blas import single_thread_blas
from aeroservo.ase.statespace import StateSpaceModel
from aeroservo.errors import ModelError
from aeroservo.nonlinear.elements import FreePlay, PiecewiseLinear

__all__ = ["Event", "SimulationResult", "SimulationStats", "simulate"]

logger = logging.getLogger(__name__)

_GRID_PER_STEP = 64  # grid sub-intervals per propagation step (switch detection)
_SAMPLE_CHUNK = 2048  # output samples evaluated at once (memory bound n x chunk)
_OMEGA_H = 0.5  # |Im lambda| h of the detection grid
_GROWTH_PER_STEP = 2.0  # max Re(lambda) * step: e^2 growth per step at most


# --------------------------------------------------------------------------------------------
# results


class Event(NamedTuple):
    """One switch: ``element`` (index into ``elements``) went from region ``from_region`` to
    ``to_region`` at ``time`` (s). (A named tuple: a long LCO run has tens of thousands of
    switches, and these build ten times faster than frozen dataclasses.)"""

    time: float
    element: int
    from_region: int
    to_region: int


@dataclass(frozen=True)
class SimulationStats:
    """Work done by :func:`simulate`.

    Attributes
    ----------
    steps : propagation steps (intervals between switches, input breakpoints and the
        detection windows).
    events : switches.
    eigendecompositions : distinct region matrices diagonalized (regions that differ only in
        their constant forcing, such as a free play's two contact sides, share one).
    dense_regions : regions propagated with the dense matrix exponential (ill-conditioned
        eigenvectors).
    evaluations : point evaluations of the exact solution in switch refinement.
    """

    steps: int
    events: int
    eigendecompositions: int
    dense_regions: int
    evaluations: int


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Time history of :func:`simulate`.

    Attributes
    ----------
    t : output times reached (s); all the requested times when ``status == "ok"``.
    y : outputs, ``len(t) x len(output_names)``; ``result["name"]`` is one column.
    output_names : names of the columns of ``y``.
    x : states ``len(t) x n`` (None unless ``return_states=True``).
    state_names : names of the states.
    forces : element forces u_e = f_e(s_e), ``len(t) x len(elements)``.
    regions : region of each element at each output time (at a switch instant: the region
        before the switch).
    events : the switches, in time order.
    stats : :class:`SimulationStats`.
    status : ``"ok"``, ``"diverged"`` (|x| exceeded ``max_state``) or ``"max_events"``.
    status_time : time of the divergence or of the last event allowed (None when ok).
    elements : the elements simulated.
    """

    t: np.ndarray
    y: np.ndarray
    output_names: tuple[str, ...]
    x: np.ndarray | None
    state_names: tuple[str, ...]
    forces: np.ndarray
    regions: np.ndarray
    events: tuple[Event, ...]
    stats: SimulationStats
    status: str
    status_time: float | None
    elements: tuple[Any, ...]

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.y[:, self.output_names.index(name)]
        except ValueError:
            raise ModelError(f"simulation result: no output named {name!r} "
                             f"(known: {list(self.output_names)})") from None

    @property
    def ok(self) -> bool:
        return self.status == "ok"


# --------------------------------------------------------------------------------------------
# external signals


class _Signal:
    """A piecewise-linear signal w(t) through (times, values), held constant outside; a time
    given twice is a jump (the right value applies from that time on)."""

    def __init__(self, name: str, times: np.ndarray, values: np.ndarray) -> None:
        self.name = name
        self.times = times
        self.values = values
        dt = np.diff(times)
        with np.errstate(divide="ignore", invalid="ignore"):
            self.slopes = np.where(dt > 0, np.diff(values) / np.where(dt > 0, dt, 1.0), 0.0)

    def at(self, t: float) -> tuple[float, float]:
        """(right-limit value, slope on [t, next breakpoint))."""
        i = int(np.searchsorted(self.times, t, side="right"))
        if i == 0:
            return float(self.values[0]), 0.0
        if i == len(self.times):
            return float(self.values[-1]), 0.0
        k = self.slopes[i - 1]
        return float(self.values[i - 1] + (t - self.times[i - 1]) * k), float(k)


def _as_signal(name: str, spec: object, t: np.ndarray) -> _Signal:
    if isinstance(spec, bool):
        raise ModelError(f"input {name!r}: expected a number, a callable or (times, values)")
    if isinstance(spec, int | float | np.integer | np.floating):
        times, values = np.array([t[0]]), np.array([float(spec)])
    elif callable(spec):
        try:
            values = np.asarray(spec(t), dtype=float)
            if values.shape != t.shape:
                raise ValueError
        except Exception:  # not vectorized: evaluate point by point
            try:
                values = np.array([float(spec(float(ti))) for ti in t])
            except Exception as exc:
                raise ModelError(f"input {name!r}: the callable failed at the output times: "
                                 f"{exc}") from exc
        times = t.copy()
    else:
        try:
            tp, vals = spec  # type: ignore[misc]
            times = np.asarray(tp, dtype=float).ravel()
            values = np.asarray(vals, dtype=float).ravel()
        except (TypeError, ValueError):
            raise ModelError(f"input {name!r}: expected a number, a callable f(t) or a table "
                             f"(times, values), got {type(spec).__name__}") from None
        if times.size == 0 or times.size != values.size:
            raise ModelError(f"input {name!r}: table needs as many values as times (>= 1), "
                             f"got {times.size} times and {values.size} values")
    if not np.all(np.isfinite(times)):
        raise ModelError(f"input {name!r}: non-finite table times")
    if not np.all(np.isfinite(values)):
        bad = int(np.flatnonzero(~np.isfinite(values))[0])
        raise ModelError(f"input {name!r}: non-finite value {values[bad]} at t = {times[bad]}")
    dt = np.diff(times)
    if np.any(dt < 0):
        raise ModelError(f"input {name!r}: table times must be non-decreasing")
    if np.any((dt[:-1] == 0) & (dt[1:] == 0)):
        raise ModelError(f"input {name!r}: a time appears more than twice in the table")
    return _Signal(name, times, values)


# --------------------------------------------------------------------------------------------
# phi functions


_INV_FACT = [1.0 / math.factorial(k) for k in range(24)]


def _uniform_step(tau: np.ndarray, t_abs: float = 0.0) -> float | None:
    """The step h if tau is uniform to the rounding of the absolute times t_abs + tau
    (tau_k = tau_0 + k h), else None."""
    h = (tau[-1] - tau[0]) / (tau.size - 1)
    if not h > 0:
        return None
    dev = np.max(np.abs(tau - (tau[0] + h * np.arange(tau.size))))
    scale = t_abs + max(abs(tau[-1]), abs(tau[0]))
    return h if dev <= 8 * np.finfo(float).eps * scale else None


def _phi_terms(lam: np.ndarray, tau: np.ndarray, ramp: bool
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    r"""Exact scalar-mode propagation terms for x = lam tau (n x K):
    (e^x, tau phi_1(x), tau^2 phi_2(x)), the last only when ``ramp``.

    :math:`\tau\varphi_1 = \mathrm{expm1}(\lambda\tau)/\lambda` (tau when lam = 0) is
    accurate to rounding everywhere with the complex expm1; :math:`\tau^2\varphi_2 =
    (\mathrm{expm1}(x) - x)/\lambda^2` is summed as its Taylor series for |x| < 0.5."""
    x = lam[:, None] * tau[None, :]
    em1 = np.expm1(x)
    e = em1 + 1.0
    zero = lam == 0
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = np.where(zero, 0.0, 1.0 / np.where(zero, 1.0, lam))
    tp1 = em1 * inv[:, None]
    if zero.any():
        tp1[zero] = tau[None, :]
    if not ramp:
        return e, tp1, None
    with np.errstate(divide="ignore", invalid="ignore"):
        t2p2 = (em1 - x) * (inv * inv)[:, None]
    small = np.abs(x) < 0.5
    if small.any():
        xs = x[small]
        rmax = float(np.max(np.abs(xs)))
        nterm = 2
        while nterm < 21 and rmax**nterm * _INV_FACT[nterm + 2] > 1e-18:
            nterm += 1
        p2 = np.full_like(xs, _INV_FACT[nterm + 2])
        for j in range(nterm - 1, -1, -1):
            p2 = p2 * xs + _INV_FACT[j + 2]
        tt = np.broadcast_to(tau[None, :], x.shape)[small]
        t2p2[small] = tt * tt * p2
    return e, tp1, t2p2


# --------------------------------------------------------------------------------------------
# regions


class _Forcing:
    """Forcing of one propagation step in a region's coordinates: g0 + g1 tau."""

    __slots__ = ("cache", "g0", "g1", "ramp", "t_abs", "w0", "w1")

    def __init__(self, g0: np.ndarray, g1: np.ndarray, w0: np.ndarray, w1: np.ndarray) -> None:
        self.g0, self.g1, self.w0, self.w1 = g0, g1, w0, w1
        self.ramp = bool(np.any(g1 != 0.0))
        self.t_abs = 0.0  # |t| at tau = 0: the rounding scale of the sample times
        self.cache: dict[float, np.ndarray] = {}


class _Region:
    """Closed loop of one region combination: x' = A x + Bw w + b; s = c x + d w;
    y = Cy x + Dy w + ey; forces K s + u0."""

    dense = False

    def __init__(self, a, bw, b, c, d, cy, dy, ey, k, u0) -> None:
        self.a, self.bw, self.b = a, bw, b
        self.c, self.d = c, d
        self.cy, self.dy, self.ey = cy, dy, ey
        self.k, self.u0 = k, u0
        self.h0 = math.inf
        self.sigma = 0.0  # largest growth rate

    def _limits(self, lam: np.ndarray, weights: np.ndarray) -> None:
        relevant = weights > 1e-14 * max(float(weights.max(initial=0.0)), 1e-300)
        om = float(np.max(np.abs(lam.imag[relevant]), initial=0.0))
        self.h0 = _OMEGA_H / om if om > 0 else math.inf
        self.sigma = max(float(np.max(lam.real, initial=0.0)), 0.0)


class _ModalRegion(_Region):
    def __init__(self, lam, v, vinv, *args) -> None:
        super().__init__(*args)
        self.lam, self.v, self.vinv = lam, v, vinv
        self.sm = self.c @ v
        self.abs_sm = np.abs(self.sm)
        self.cm = self.cy @ v
        self.gw = vinv @ self.bw
        self.gb = vinv @ self.b
        self.abs_lam = np.abs(lam)
        self.zero = lam == 0
        self.has_zero = bool(self.zero.any())
        self.inv_lam = 1.0 / np.where(self.zero, 1.0, lam)
        self._limits(lam, self.abs_sm.max(axis=0, initial=0.0))

    def enter(self, x: np.ndarray) -> np.ndarray:
        return self.vinv @ x

    def to_x(self, z: np.ndarray) -> np.ndarray:
        return (self.v @ z).real

    def forcing(self, w0: np.ndarray, w1: np.ndarray) -> _Forcing:
        return _Forcing(self.gw @ w0 + self.gb, self.gw @ w1, w0, w1)

    def propagate(self, z: np.ndarray, g: _Forcing, tau: np.ndarray) -> np.ndarray:
        """Modal states at the times tau (n x K)."""
        if not g.ramp and tau.size > 8:
            uniform = _uniform_step(tau, g.t_abs)
            if uniform is not None:
                return self._propagate_uniform(z, g, tau, uniform)
        e, tp1, t2p2 = _phi_terms(self.lam, tau, g.ramp)
        out = e * z[:, None] + tp1 * g.g0[:, None]
        if t2p2 is not None:
            out += t2p2 * g.g1[:, None]
        return out

    def scalar(self, z: np.ndarray, g: _Forcing, e: int, tau: float, deriv: int) -> float:
        """s_e(tau) (deriv 0) or s_e'(tau) (deriv 1), O(n)."""
        if g.ramp:
            zt = self.propagate(z, g, np.array([tau]))[:, 0]
        else:
            x = self.lam * tau
            em1 = np.expm1(x)
            tp1 = em1 * self.inv_lam
            if self.has_zero:
                tp1[self.zero] = tau
            zt = (em1 + 1.0) * z + tp1 * g.g0
        if deriv == 0:
            return float((self.sm[e] @ zt).real + self.d[e] @ (g.w0 + g.w1 * tau))
        z1 = self.lam * zt + g.g0 + g.g1 * tau
        return float((self.sm[e] @ z1).real + self.d[e] @ g.w1)

    def _propagate_uniform(self, z: np.ndarray, g: _Forcing, tau: np.ndarray, h: float
                           ) -> np.ndarray:
        """Constant forcing on a uniform grid: z_k = E^k z_0 + (sum_{i<k} E^i) p_h g0 with
        E = e^{lam h}, p_h = h phi_1(lam h), by cumulative products and sums (exact up to
        rounding, ~k eps)."""
        z0 = z if tau[0] == 0.0 else self.propagate(z, g, tau[:1])[:, 0]
        eh, ph, _ = _phi_terms(self.lam, np.array([h]), False)
        steps = np.empty((self.lam.size, tau.size), dtype=complex)
        steps[:, 0] = 1.0
        steps[:, 1:] = eh
        e = np.cumprod(steps, axis=1)
        acc = np.cumsum(e, axis=1)
        acc[:, 1:] = acc[:, :-1]
        acc[:, 0] = 0.0
        return e * z0[:, None] + (acc * ph) * g.g0[:, None]

    def signals(self, zs: np.ndarray, g: _Forcing, tau: np.ndarray):
        """(s, s', s'', z'') at the times tau for states zs (n x K)."""
        z1 = self.lam[:, None] * zs + g.g0[:, None] + g.g1[:, None] * tau[None, :]
        z2 = self.lam[:, None] * z1 + g.g1[:, None]
        dw = self.d @ g.w0
        s = (self.sm @ zs).real + dw[:, None] + (self.d @ g.w1)[:, None] * tau[None, :]
        s1 = (self.sm @ z1).real + (self.d @ g.w1)[:, None]
        s2 = (self.sm @ z2).real
        return s, s1, s2, z2

    def bounds(self, z2: np.ndarray, h: float):
        """Bounds of |s''|, |s'''|, |s''''| over [tau, tau + h] from z''(tau) (columns)."""
        grow = np.maximum(1.0, np.exp(self.lam.real * h))[:, None]
        a2 = np.abs(z2) * grow
        a3 = a2 * self.abs_lam[:, None]
        a4 = a3 * self.abs_lam[:, None]
        return self.abs_sm @ a2, self.abs_sm @ a3, self.abs_sm @ a4

    def amplitude(self, z: np.ndarray) -> np.ndarray:
        return self.abs_sm @ np.abs(z)

    def outputs(self, zs: np.ndarray, w: np.ndarray):
        y = (self.cm @ zs).real + self.dy @ w + self.ey[:, None]
        s = (self.sm @ zs).real + self.d @ w
        return y, s


class _DenseRegion(_Region):
    dense = True

    def __init__(self, lam, sc, a, bw, b, c, d, cy, dy, ey, k, u0) -> None:
        # propagated in the balanced coordinates x_b = x / sc (exact diagonal scaling):
        # the log-norm of the balanced matrix, which bounds the growth of the signals'
        # derivatives below, is orders of magnitude smaller than that of the physical one
        self.sc = sc
        super().__init__(a / sc[:, None] * sc[None, :], bw / sc[:, None], b / sc, c * sc,
                         d, cy * sc, dy, ey, k, u0)
        a = self.a
        self.n = a.shape[0]
        self.mu = float(np.linalg.eigvalsh(0.5 * (a + a.T)).max())  # log-norm of A_b
        ca = self.c @ a
        self.nc = np.linalg.norm(self.c, axis=1)
        self.nca = np.linalg.norm(ca, axis=1)
        self.nca2 = np.linalg.norm(ca @ a, axis=1)
        self._limits(lam, np.ones(lam.shape))

    def enter(self, x: np.ndarray) -> np.ndarray:
        return np.asarray(x, dtype=float) / self.sc

    def to_x(self, z: np.ndarray) -> np.ndarray:
        return z * (self.sc if z.ndim == 1 else self.sc[:, None])

    def forcing(self, w0: np.ndarray, w1: np.ndarray) -> _Forcing:
        return _Forcing(self.bw @ w0 + self.b, self.bw @ w1, w0, w1)

    def _expm(self, g: _Forcing, dt: float) -> np.ndarray:
        key = float(f"{dt:.14e}")
        phi = g.cache.get(key)
        if phi is None:
            n = self.n
            m = np.zeros((n + 2, n + 2))
            m[:n, :n] = self.a
            m[:n, n] = g.g1
            m[:n, n + 1] = g.g0
            m[n, n + 1] = 1.0
            phi = scipy.linalg.expm(m * dt)
            if len(g.cache) > 64:
                g.cache.clear()
            g.cache[key] = phi
        return phi

    def propagate(self, z: np.ndarray, g: _Forcing, tau: np.ndarray) -> np.ndarray:
        """States at the increasing times tau, by exact augmented-exponential steps."""
        n = self.n
        out = np.empty((n, tau.size))
        xa = np.concatenate([z, [0.0, 1.0]])
        prev = 0.0
        for i, ti in enumerate(tau):
            if ti != prev:
                xa = self._expm(g, float(ti - prev)) @ xa
                xa[n] = ti
                xa[n + 1] = 1.0
                prev = float(ti)
            out[:, i] = xa[:n]
        return out

    def scalar(self, z: np.ndarray, g: _Forcing, e: int, tau: float, deriv: int) -> float:
        ta = np.array([tau])
        xs = self.propagate(z, g, ta)
        s, s1, _, _ = self.signals(xs, g, ta)
        return float(s[e, 0] if deriv == 0 else s1[e, 0])

    def signals(self, xs: np.ndarray, g: _Forcing, tau: np.ndarray):
        x1 = self.a @ xs + g.g0[:, None] + g.g1[:, None] * tau[None, :]
        x2 = self.a @ x1 + g.g1[:, None]
        s = self.c @ xs + (self.d @ g.w0)[:, None] + (self.d @ g.w1)[:, None] * tau[None, :]
        s1 = self.c @ x1 + (self.d @ g.w1)[:, None]
        s2 = self.c @ x2
        return s, s1, s2, x2

    def bounds(self, x2: np.ndarray, h: float):
        nx2 = np.linalg.norm(x2, axis=0) * max(1.0, math.exp(min(self.mu * h, 700.0)))
        return (np.outer(self.nc, nx2), np.outer(self.nca, nx2), np.outer(self.nca2, nx2))

    def amplitude(self, z: np.ndarray) -> np.ndarray:
        return self.nc * float(np.linalg.norm(z))

    def outputs(self, xs: np.ndarray, w: np.ndarray):
        y = self.cy @ xs + self.dy @ w + self.ey[:, None]
        s = self.c @ xs + self.d @ w
        return y, s


# --------------------------------------------------------------------------------------------
# the simulation


@dataclass
class _Counters:
    steps: int = 0
    eig: int = 0
    dense: int = 0
    evals: int = 0


class _Closure:
    """The plant with its elements: builds and caches the regions."""

    def __init__(self, system: StateSpaceModel, elements: tuple, q: int, ext_cols: dict,
                 output_idx: list[int], max_condition: float, counters: _Counters) -> None:
        a, b, c, d = system.A, system.B, system.C, system.D
        n, m = b.shape
        self.n, self.m, self.q = n, m, q
        ne = len(elements)
        self.elements = elements
        self.e_in = np.zeros((m, ne))
        self.c_s = np.zeros((ne, n))
        self.d_s = np.zeros((ne, q))
        for k, el in enumerate(elements):
            self.e_in[system.input_index(el.input), k] = 1.0
            io = system.output_index(el.output)
            self.c_s[k] = c[io]
            self.d_s[k, :m] = d[io]
            if el.command is not None:
                if el.command in system.outputs:
                    ic = system.output_index(el.command)
                    self.c_s[k] -= c[ic]
                    self.d_s[k, :m] -= d[ic]
                else:
                    self.d_s[k, ext_cols[el.command]] -= 1.0
        # algebraic loop: element outputs must not depend on element inputs directly
        loop = self.d_s[:, :m] @ self.e_in
        if np.any(loop != 0.0):
            i, j = np.argwhere(loop != 0.0)[0]
            raise ModelError(f"{system.name}: feedthrough D couples element input "
                             f"{elements[j].input!r} to the controlling output of element "
                             f"{elements[i].label!r} (algebraic loop; not supported)")
        self.a, self.b, self.c = a, b, c
        self.p_w = np.zeros((m, q))
        self.p_w[:, :m] = np.eye(m)
        self.cy = c[output_idx]
        self.dy = d[output_idx]
        self.max_condition = max_condition
        self.counters = counters
        self.cache: dict[tuple[int, ...], _Region] = {}
        self.decompositions: dict[bytes, tuple] = {}

    def _decompose(self, a_r: np.ndarray) -> tuple:
        """(lam, balancing scale, V, V^-1, condition) of A_r; V, V^-1 None when the
        condition exceeds ``max_condition`` (the region then runs dense)."""
        sc = _balancing_scale(a_r)
        self.counters.eig += 1
        # condition number in the 1-norm from the inverse (no SVD)
        cond = math.inf
        try:
            lam, vb, vbinv = _eig_by_blocks(a_r / sc[:, None] * sc[None, :])
            cond = (float(np.linalg.norm(vb, 1) * np.linalg.norm(vbinv, 1)) if self.n
                    else 1.0)
        except np.linalg.LinAlgError:
            lam, vb = np.linalg.eig(a_r / sc[:, None] * sc[None, :])
        if np.isfinite(cond) and cond <= self.max_condition:
            return lam, sc, vb * sc[:, None], vbinv / sc[None, :], cond
        return lam, sc, None, None, cond

    def region(self, r: tuple[int, ...]) -> _Region:
        reg = self.cache.get(r)
        if reg is not None:
            return reg
        ne = len(self.elements)
        k = np.array([self.elements[i].slopes[r[i]] for i in range(ne)], dtype=float)
        u0 = np.array([self.elements[i].values[r[i]] for i in range(ne)], dtype=float)
        bek = self.b @ self.e_in * k if ne else np.zeros((self.n, 0))
        a_r = self.a + bek @ self.c_s
        bw_r = self.b @ self.p_w + bek @ self.d_s
        b_r = self.b @ (self.e_in @ u0) if ne else np.zeros(self.n)
        dek = self.dy @ self.e_in * k if ne else np.zeros((self.dy.shape[0], 0))
        cy_r = self.cy + dek @ self.c_s
        dy_r = self.dy @ self.p_w + dek @ self.d_s
        ey_r = self.dy @ (self.e_in @ u0) if ne else np.zeros(self.dy.shape[0])
        args = (a_r, bw_r, b_r, self.c_s, self.d_s, cy_r, dy_r, ey_r, k, u0)
        # diagonal balancing (exact, powers of 2) first: the physical state units of an
        # aeroelastic plant (modal coordinates, velocities, lag states) differ by orders of
        # magnitude, which alone makes the eigenvectors look ill-conditioned
        # regions with the same slopes (a free play's two contact sides) share A_r: one
        # eigen-decomposition serves them all
        key = k.tobytes()
        dec = self.decompositions.get(key)
        if dec is None:
            dec = self._decompose(a_r)
            self.decompositions[key] = dec
        lam, sc, v, vinv, cond = dec
        if vinv is None:
            logger.info("region %s: eigenvector condition %.3g > %.3g, dense exponential",
                        r, cond, self.max_condition)
            self.counters.dense += 1
            reg: _Region = _DenseRegion(lam, sc, *args)
        else:
            reg = _ModalRegion(lam, v, vinv, *args)
        self.cache[r] = reg
        return reg


def _components(mask: np.ndarray) -> tuple[int, np.ndarray]:
    """Connected components of the graph of the symmetric boolean matrix ``mask``: (number,
    label of every node), components numbered by their smallest node."""
    n = mask.shape[0]
    labels = np.full(n, -1)
    n_comp = 0
    for i in range(n):
        if labels[i] >= 0:
            continue
        member = np.zeros(n, dtype=bool)
        member[i] = True
        frontier = member.copy()
        while frontier.any():
            frontier = mask[frontier].any(axis=0) & ~member
            member |= frontier
        labels[member] = n_comp
        n_comp += 1
    return n_comp, labels


def _eig_by_blocks(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eigenvalues, right eigenvectors and their inverse of ``a``, block by block where ``a``
    is block diagonal up to a permutation (e.g. the symmetric and antisymmetric halves of
    an aircraft whose two free plays are in the same region): four times less work for two
    equal blocks. Entries below ``eps * ||a||_F`` (the size of the eigensolver's own backward
    error; the rounding residue of couplings that cancel) do not couple blocks.

    Raises ``numpy.linalg.LinAlgError`` when an eigenvector matrix is singular."""
    n = a.shape[0]
    if n == 0:
        return np.zeros(0, dtype=complex), np.zeros((0, 0), dtype=complex), np.zeros(
            (0, 0), dtype=complex)
    tiny = np.finfo(float).eps * float(np.linalg.norm(a))
    mask = np.abs(a) > tiny
    n_blocks, labels = _components(mask | mask.T)
    if n_blocks == 1:
        lam, v = np.linalg.eig(a)
        return lam, v, np.linalg.inv(v)
    lam = np.zeros(n, dtype=complex)
    v = np.zeros((n, n), dtype=complex)
    vinv = np.zeros((n, n), dtype=complex)
    pos = 0
    for b in range(n_blocks):
        idx = np.flatnonzero(labels == b)
        lb, vb = np.linalg.eig(a[np.ix_(idx, idx)])
        cols = np.arange(pos, pos + idx.size)
        lam[cols] = lb
        v[np.ix_(idx, cols)] = vb
        vinv[np.ix_(cols, idx)] = np.linalg.inv(vb)
        pos += idx.size
    return lam, v, vinv


def _balancing_scale(a: np.ndarray) -> np.ndarray:
    """Diagonal scaling d (powers of 2) such that ``diag(d)^-1 a diag(d)`` is balanced
    (LAPACK gebal without permutation, :func:`scipy.linalg.matrix_balance`)."""
    if a.shape[0] == 0:
        return np.ones(0)
    _, (sc, _) = scipy.linalg.matrix_balance(a, permute=False, separate=True)
    return np.asarray(sc, dtype=float)


def _validated_times(t: object) -> np.ndarray:
    try:
        tt = np.asarray(t, dtype=float)
    except (TypeError, ValueError):
        raise ModelError("simulate: t must be an array of output times (s)") from None
    if tt.ndim != 1 or tt.size < 2:
        raise ModelError(f"simulate: t must be 1-D with at least 2 times, got shape {tt.shape}")
    if not np.all(np.isfinite(tt)):
        raise ModelError("simulate: output times t contain NaN or inf")
    dt = np.diff(tt)
    if np.any(dt <= 0):
        i = int(np.flatnonzero(dt <= 0)[0])
        raise ModelError(f"simulate: output times must be strictly increasing, got t[{i}] = "
                         f"{tt[i]} and t[{i + 1}] = {tt[i + 1]}")
    return tt


def simulate(
    system: StateSpaceModel,
    t: Sequence[float] | np.ndarray,
    x0: Sequence[float] | np.ndarray | None = None,
    *,
    elements: Sequence[FreePlay | PiecewiseLinear] = (),
    inputs: Mapping[str, float | Callable[[np.ndarray], np.ndarray]
                    | tuple[Sequence[float], Sequence[float]]] | None = None,
    outputs: Sequence[str] | None = None,
    return_states: bool = False,
    max_events: int = 100_000,
    max_state: float = 1e12,
    max_condition: float = 1e8,
    switch_tolerance: float = 1e-12,
    engine: str = "auto",
) -> SimulationResult:
    """Simulate a linear plant closed by piecewise-linear elements, exactly, with events.

    Computes the response of :math:`\\dot x = A x + B u`, :math:`y = C x + D u` with
    :math:`u = w(t) + \\sum_e E_e f_e(s_e)`, :math:`s_e = y_{o_e} - \\delta_{c,e}` (reference
    paper Eqs. 6, 8-11), region by region with the matrix exponential (see the module
    docstring), locating every switch on the exact solution.

    Parameters
    ----------
    system : the linear plant (named inputs and outputs).
    t : output times (s), strictly increasing; the simulation runs from ``t[0]`` to ``t[-1]``.
    x0 : initial state at ``t[0]`` (default zero).
    elements : :class:`~aeroservo.nonlinear.FreePlay` / :class:`PiecewiseLinear` elements;
        an element's force adds to any external input of its plant input.
    inputs : external signals by name: plant inputs, and the command signals of elements
        that are not plant outputs. Each is a number (constant), a table ``(times, values)``
        (linear between the points, held constant outside, a repeated time is a jump;
        integrated exactly), or a callable ``f(t)`` (sampled at the output times and
        integrated exactly as the linear interpolant of those samples). Unset plant inputs
        are zero.
    outputs : names of the plant outputs to return (default all).
    return_states : also return the states at the output times.
    max_events : stop (status ``"max_events"``) after this many switches.
    max_state : stop (status ``"diverged"``) when :math:`\\|x\\|_\\infty` exceeds this value
        (state units); checked after every step, a step growing the solution by e^2 at most.
    max_condition : eigenvector condition number above which a region is propagated with
        the dense augmented matrix exponential instead of its modal form.
    switch_tolerance : relative depth (to the controlling signal's amplitude) by which a
        signal must go beyond a breakpoint to switch; shallower touches are grazing.
    engine : ``"auto"`` (default): the compiled event loop
        (:mod:`aeroservo.nonlinear._kernel`) where every region is modal, else the Python
        one; ``"python"`` forces the Python loop (same algorithm, for cross-checks);
        ``"compiled"`` is ``"auto"`` that logs when it falls back.

    Returns
    -------
    SimulationResult
        outputs (and states) at the output times, element forces and regions, the switching
        events, statistics and the status.

    Raises
    ------
    ModelError
        non-finite or misshaped x0 or inputs, output times not strictly increasing, unknown
        output/input names, an algebraic loop through D.
    """
    if not isinstance(system, StateSpaceModel):
        raise ModelError(f"simulate: system must be a StateSpaceModel, got "
                         f"{type(system).__name__}")
    tt = _validated_times(t)
    n = system.n_states
    if x0 is None:
        x = np.zeros(n)
    else:
        x = np.asarray(x0, dtype=float).ravel()
        if x.shape != (n,):
            raise ModelError(f"simulate: x0 must have {n} entries (states of "
                             f"{system.name!r}), got {x.size}")
        if not np.all(np.isfinite(x)):
            bad = int(np.flatnonzero(~np.isfinite(x))[0])
            raise ModelError(f"simulate: non-finite initial state {system.states[bad]!r} = "
                             f"{x[bad]}")
    els = tuple(elements)
    for el in els:
        if not isinstance(el, FreePlay | PiecewiseLinear):
            raise ModelError(f"simulate: elements must be FreePlay or PiecewiseLinear, got "
                             f"{type(el).__name__}")
        system.output_index(el.output)
        system.input_index(el.input)
    inputs = dict(inputs or {})
    # external signal columns: plant inputs first, then element commands that are not outputs
    ext_cols: dict[str, int] = {name: i for i, name in enumerate(system.inputs)}
    for el in els:
        if el.command is None or el.command in system.outputs or el.command in ext_cols:
            continue
        if el.command not in inputs:
            raise ModelError(f"simulate: command {el.command!r} of element {el.label!r} is "
                             "neither a plant output nor a given input signal")
        ext_cols[el.command] = len(ext_cols)
    for name in inputs:
        if name not in ext_cols:
            raise ModelError(f"simulate: unknown input {name!r} (plant inputs: "
                             f"{list(system.inputs)}; element commands: "
                             f"{[c for c in ext_cols if c not in system.inputs]})")
    q = len(ext_cols)
    signals = [(ext_cols[name], _as_signal(name, spec, tt)) for name, spec in inputs.items()]
    out_names = tuple(system.outputs) if outputs is None else tuple(outputs)
    out_idx = [system.output_index(o) for o in out_names]
    if not (max_events >= 0 and math.isfinite(max_state) and max_state > 0):
        raise ModelError("simulate: max_events must be >= 0 and max_state finite and > 0")

    if engine not in ("auto", "compiled", "python"):
        raise ModelError(f"simulate: engine must be 'auto', 'compiled' or 'python', got "
                         f"{engine!r}")
    args = (system, tt, x, els, signals, q, ext_cols, out_names, out_idx, return_states,
            int(max_events), float(max_state), float(max_condition), float(switch_tolerance))
    with single_thread_blas():
        if engine != "python":
            res = _run_compiled(*args)
            if res is not None:
                return res
            if engine == "compiled":
                logger.info("simulate: a region needs the dense exponential or the element "
                            "regions are too many for the compiled engine; using Python")
        return _run(*args)


def _run(system, tt, x, els, signals, q, ext_cols, out_names, out_idx, return_states,
         max_events, max_state, max_condition, rtol_s) -> SimulationResult:
    counters = _Counters()
    closure = _Closure(system, els, q, ext_cols, out_idx, max_condition, counters)
    n = system.n_states
    ne = len(els)
    nt = tt.size
    t0, tf = float(tt[0]), float(tt[-1])
    knots = sorted({float(k) for _, sig in signals for k in sig.times if t0 < k < tf})
    seg_ends = [*knots, tf]

    y_out = np.zeros((nt, len(out_idx)))
    x_out = np.zeros((nt, n)) if return_states else None
    f_out = np.zeros((nt, ne))
    r_out = np.zeros((nt, ne), dtype=int)
    events: list[Event] = []
    bps = [np.array([-math.inf, *el.breakpoints, math.inf]) for el in els]
    bp_scale = np.array([max((abs(b) for b in el.breakpoints), default=0.0) for el in els])

    def w_at(tc: float) -> tuple[np.ndarray, np.ndarray]:
        w0, w1 = np.zeros(q), np.zeros(q)
        for col, sig in signals:
            v, s = sig.at(tc)
            w0[col] += v
            w1[col] += s
        return w0, w1

    def s_now(reg: _Region, z: np.ndarray, g: _Forcing):
        zz = z[:, None]
        s, s1, _, _ = reg.signals(zz, g, np.zeros(1))
        return s[:, 0], s1[:, 0]

    # initial regions from s(t0) (on a breakpoint: the side s moves to)
    w0, w1 = w_at(t0)
    regions = [0] * ne
    if ne:
        s0 = closure.c_s @ x + closure.d_s @ w0
        regions = [els[e].region_index(float(s0[e])) for e in range(ne)]

    status, status_time = "ok", None
    i_out = 0  # next output sample to fill
    t_c = t0
    reg = closure.region(tuple(regions))
    z = reg.enter(x)

    def record(reg: _Region, z: np.ndarray, g: _Forcing, taus: np.ndarray, i0: int) -> None:
        for c0 in range(0, taus.size, _SAMPLE_CHUNK):
            tau = taus[c0:c0 + _SAMPLE_CHUNK]
            zs = reg.propagate(z, g, tau)
            w = g.w0[:, None] + g.w1[:, None] * tau[None, :]
            y, s = reg.outputs(zs, w)
            sl = slice(i0 + c0, i0 + c0 + tau.size)
            y_out[sl] = y.T
            f_out[sl] = (reg.k[:, None] * s + reg.u0[:, None]).T
            r_out[sl] = regions
            if x_out is not None:
                x_out[sl] = reg.to_x(zs).T

    done = False
    just_switched = -1  # element switched by detection at t_c: its direction is known
    for tb in seg_ends:
        while t_c < tb and not done:
            w0, w1 = w_at(t_c)
            g = reg.forcing(w0, w1)
            g.t_abs = abs(t_c)
            # settle: an element on (or within tolerance of) a bound and moving out switches
            if ne:
                for _ in range(4 * ne * max(len(b) for b in bps)):
                    s, s1 = s_now(reg, z, g)
                    amp = reg.amplitude(z)
                    tol = rtol_s * np.maximum.reduce([amp, np.abs(s), bp_scale,
                                                      np.full(ne, 1e-300)])
                    moved = False
                    for e in range(ne):
                        if e == just_switched:
                            continue
                        lo, hi = bps[e][regions[e]], bps[e][regions[e] + 1]
                        if s[e] - lo < -tol[e] or (s[e] - lo <= tol[e] and s1[e] < 0):
                            new = regions[e] - 1
                        elif hi - s[e] < -tol[e] or (hi - s[e] <= tol[e] and s1[e] > 0):
                            new = regions[e] + 1
                        else:
                            continue
                        events.append(Event(t_c, e, regions[e], new))
                        regions[e] = new
                        moved = True
                    if not moved:
                        break
                    x = reg.to_x(z)
                    reg = closure.region(tuple(regions))
                    z = reg.enter(x)
                    g = reg.forcing(w0, w1)
                    g.t_abs = abs(t_c)
                just_switched = -1
                if len(events) > max_events:
                    status, status_time, done = "max_events", t_c, True
                    break
            if i_out == 0:
                record(reg, z, g, np.zeros(1), 0)
                i_out = 1
            # step length: detection window, growth limit, segment end
            lmax = tb - t_c
            if ne:
                lmax = min(lmax, _GRID_PER_STEP * reg.h0)
            if reg.sigma > 0:
                lmax = min(lmax, _GROWTH_PER_STEP / reg.sigma)
            hit = None
            if ne:
                amp = reg.amplitude(z)
                s, _ = s_now(reg, z, g)
                tol = rtol_s * np.maximum.reduce([amp, np.abs(s), bp_scale, np.full(ne, 1e-300)])
                hit = _detect(reg, z, g, lmax, t_c, [bps[e][regions[e]] for e in range(ne)],
                              [bps[e][regions[e] + 1] for e in range(ne)], tol, counters)
            counters.steps += 1
            if hit is None:
                tau_end = lmax
                t_next = tb if lmax == tb - t_c else t_c + lmax
            else:
                tau_end, e_hit, side = hit
                t_next = t_c + tau_end
            # outputs in (t_c, t_next]
            j = int(np.searchsorted(tt, t_next, side="right"))
            if j > i_out:
                record(reg, z, g, tt[i_out:j] - t_c, i_out)
                i_out = j
            z = reg.propagate(z, g, np.array([tau_end]))[:, 0]
            xn = reg.to_x(z)
            if not np.all(np.isfinite(xn)) or np.max(np.abs(xn), initial=0.0) > max_state:
                status, status_time, done = "diverged", t_next, True
                break
            t_c = t_next
            if hit is not None:
                new = regions[e_hit] + (1 if side > 0 else -1)
                events.append(Event(t_c, e_hit, regions[e_hit], new))
                regions[e_hit] = new
                just_switched = e_hit
                reg = closure.region(tuple(regions))
                z = reg.enter(xn)
                if len(events) > max_events:
                    status, status_time, done = "max_events", t_c, True
                    break
        if done:
            break
    if i_out == 0:  # stopped before the first sample was written
        record(reg, z, reg.forcing(*w_at(t0)), np.zeros(1), 0)
        i_out = 1
    stats = SimulationStats(counters.steps, len(events), counters.eig, counters.dense,
                            counters.evals)
    keep = slice(0, i_out)
    return SimulationResult(
        t=tt[keep].copy(), y=y_out[keep], output_names=out_names,
        x=None if x_out is None else x_out[keep], state_names=tuple(system.states),
        forces=f_out[keep], regions=r_out[keep], events=tuple(events), stats=stats,
        status=status, status_time=status_time, elements=els)


_MAX_COMPILED_COMBINATIONS = 729  # region combinations the compiled engine tabulates


class _Slots:
    """Region data of the compiled engine, one slot per region combination met."""

    def __init__(self, n: int, ne: int, ny: int, q: int, n_slots: int, dt: float | None
                 ) -> None:
        from aeroservo.nonlinear import _kernel as kr

        nl = kr.N_LEVELS
        c = np.complex128
        self.kr = kr
        self.dt = dt
        self.used = 0
        self.nm = np.zeros(n_slots, dtype=np.int64)
        self.lam = np.zeros((n_slots, n), dtype=c)
        self.ilam = np.zeros((n_slots, n), dtype=c)  # 1 / lam (0 where lam = 0)
        self.sm = np.zeros((n_slots, max(ne, 1), n), dtype=c)
        self.cm = np.zeros((n_slots, ny, n), dtype=c)
        self.gw = np.zeros((n_slots, n, q), dtype=c)
        self.gb = np.zeros((n_slots, n), dtype=c)
        self.vf = np.zeros((n_slots, n, n), dtype=c)
        self.vt_re = np.zeros((n_slots, n, n))  # (V folded)^T, real and imaginary parts
        self.vt_im = np.zeros((n_slots, n, n))
        self.wt_re = np.zeros((n_slots, n, n))  # (V^-1 folded)^T
        self.wt_im = np.zeros((n_slots, n, n))
        self.dy = np.zeros((n_slots, ny, q))
        self.ey = np.zeros((n_slots, ny))
        self.kk = np.zeros((n_slots, max(ne, 1)))
        self.u0 = np.zeros((n_slots, max(ne, 1)))
        self.h0 = np.ones(n_slots)
        self.sig = np.zeros(n_slots)
        self.el = np.zeros((n_slots, nl, n), dtype=c)
        self.p1 = np.zeros((n_slots, nl, n), dtype=c)
        self.p2 = np.zeros((n_slots, nl, n), dtype=c)
        self.gr = np.ones((n_slots, nl, n))
        self.es = np.zeros((n_slots, n), dtype=c)
        self.p1s = np.zeros((n_slots, n), dtype=c)
        self.p2s = np.zeros((n_slots, n), dtype=c)
        self.vmax = np.zeros((n_slots, n))
        self.ny, self.ne = ny, ne
        self.soa = np.zeros((n_slots, kr.SOA_ROWS + 2 * (ny + ne), n))
        self.ladders: dict[int, tuple] = {}  # id(eigenvalues) -> (eigenvalues, slot)

    def add(self, reg: _ModalRegion, span: float) -> int:
        """Store a modal region (complex-conjugate pairs folded); returns its slot."""
        r = self.used
        self.used += 1
        lam = reg.lam
        # LAPACK returns exact conjugate pairs for a real matrix: keep Im >= 0, weight 2
        pos, neg = lam.imag > 0, lam.imag < 0
        paired = (pos.sum() == neg.sum() and np.array_equal(
            np.sort_complex(lam[pos]), np.sort_complex(np.conj(lam[neg]))))
        keep = ~neg if paired else np.ones(lam.size, dtype=bool)
        w = np.where(pos, 2.0, 1.0)[keep] if paired else np.ones(lam.size)
        m = int(keep.sum())
        lk = lam[keep]
        self.nm[r] = m
        self.lam[r, :m] = lk
        self.ilam[r, :m] = np.divide(1.0, lk, out=np.zeros_like(lk), where=lk != 0)
        self.sm[r, : reg.sm.shape[0], :m] = reg.sm[:, keep] * w
        self.cm[r, :, :m] = reg.cm[:, keep] * w
        self.gw[r, :m] = reg.gw[keep]
        self.gb[r, :m] = reg.gb[keep]
        vf = reg.v[:, keep] * w
        self.vf[r, :, :m] = vf
        self.vt_re[r, :m] = vf.T.real
        self.vt_im[r, :m] = vf.T.imag
        self.wt_re[r, :, :m] = reg.vinv[keep].T.real
        self.wt_im[r, :, :m] = reg.vinv[keep].T.imag
        self.dy[r] = reg.dy
        self.ey[r] = reg.ey
        self.kk[r, : reg.k.size] = reg.k
        self.u0[r, : reg.u0.size] = reg.u0
        h0 = reg.h0
        if not math.isfinite(h0):
            big = float(np.max(np.abs(lk), initial=0.0))
            h0 = _OMEGA_H / big if big > 0 else max(span, 1e-300) / 64
        self.h0[r] = h0
        self.sig[r] = reg.sigma
        prev = self.ladders.get(id(lam))
        if prev is not None and prev[0] is lam and self.h0[prev[1]] == h0:
            # same eigenvalues as an earlier slot (shared decomposition): same ladder
            q = prev[1]
            for arr in (self.el, self.p1, self.p2, self.gr):
                arr[r] = arr[q]
            for arr in (self.es, self.p1s, self.p2s):
                arr[r] = arr[q]
        else:
            self.ladders[id(lam)] = (lam, r)
            hl = h0 * 2.0 ** (np.arange(self.kr.N_LEVELS) - self.kr.BASE_LEVEL)
            with np.errstate(over="ignore", invalid="ignore"):
                e, p1, p2 = _phi_terms(lk, hl, True)
                self.gr[r, :, :m] = np.maximum(1.0, np.exp(np.minimum(
                    np.outer(hl, lk.real), 700.0)))
            self.el[r, :, :m] = e.T
            self.p1[r, :, :m] = p1.T
            self.p2[r, :, :m] = p2.T
            if self.dt is not None:
                e, p1, p2 = _phi_terms(lk, np.array([self.dt]), True)
                self.es[r, :m] = e[:, 0]
                self.p1s[r, :m] = p1[:, 0]
                self.p2s[r, :m] = p2[:, 0]
        self.vmax[r, :m] = np.max(np.abs(vf), axis=0, initial=0.0)
        soa = self.soa[r]
        for row, val in ((self.kr.SOA_ES, self.es[r]), (self.kr.SOA_P1, self.p1s[r]),
                         (self.kr.SOA_P2, self.p2s[r])):
            soa[row], soa[row + 1] = val.real, val.imag
        rows = np.concatenate([self.cm[r], self.sm[r, : self.ne]])
        soa[self.kr.SOA_ROWS::2] = rows.real
        soa[self.kr.SOA_ROWS + 1::2] = rows.imag
        return r


def _run_compiled(system, tt, x, els, signals, q, ext_cols, out_names, out_idx,
                  return_states, max_events, max_state, max_condition, rtol_s
                  ) -> SimulationResult | None:
    """The compiled event loop (modal regions only); None when it does not apply (numba
    missing, a region with ill-conditioned eigenvectors, too many region combinations)."""
    try:
        from aeroservo.nonlinear import _kernel as kr
    except ImportError:  # pragma: no cover - numba is a dependency
        return None
    ne = len(els)
    nreg = np.array([len(el.breakpoints) + 1 for el in els], dtype=np.int64)
    n_comb = int(np.prod(nreg)) if ne else 1
    if n_comb > _MAX_COMPILED_COMBINATIONS:
        return None
    counters = _Counters()
    closure = _Closure(system, els, q, ext_cols, out_idx, max_condition, counters)
    n = system.n_states
    nt = tt.size
    ny = len(out_idx)
    t0, tf = float(tt[0]), float(tt[-1])
    knots = sorted({float(k) for _, sig in signals for k in sig.times if t0 < k < tf})
    seg_t = np.array([t0, *knots, tf])
    seg_w0 = np.zeros((seg_t.size - 1, q))
    seg_w1 = np.zeros((seg_t.size - 1, q))
    for i_s, ts in enumerate(seg_t[:-1]):
        for col, sig in signals:
            v, sl = sig.at(float(ts))
            seg_w0[i_s, col] += v
            seg_w1[i_s, col] += sl
    dt = _uniform_step(tt - t0, abs(t0)) if nt > 2 else None
    stride = np.ones(max(ne, 1), dtype=np.int64)
    for e in range(1, ne):
        stride[e] = stride[e - 1] * nreg[e - 1]
    slot_of_code = -np.ones(n_comb, dtype=np.int64)
    slots = _Slots(n, ne, ny, q, n_comb, dt)
    width = int(nreg.max(initial=1)) + 1
    bps = np.full((max(ne, 1), width), np.inf)
    for e, el in enumerate(els):
        bps[e, 0] = -np.inf
        bps[e, 1 : len(el.breakpoints) + 1] = el.breakpoints
    bp_scale = np.array([max((abs(b) for b in el.breakpoints), default=0.0) for el in els]
                        or [0.0])

    def ensure(code: int) -> bool:
        if slot_of_code[code] >= 0:
            return True
        regs = tuple(int(code // stride[e] % nreg[e]) for e in range(ne))
        reg = closure.region(regs)
        if reg.dense:
            return False
        slot_of_code[code] = slots.add(reg, tf - t0)
        return True

    # initial regions from s(t0) (on a breakpoint: the side s moves to)
    w0 = seg_w0[0]
    reg_idx = np.zeros(max(ne, 1), dtype=np.int64)[:ne]
    if ne:
        s0 = closure.c_s @ x + closure.d_s @ w0
        reg_idx = np.array([els[e].region_index(float(s0[e])) for e in range(ne)],
                           dtype=np.int64)
    code = int(np.dot(reg_idx, stride[:ne])) if ne else 0
    if not ensure(code):
        return None
    y_out = np.zeros((nt, ny))
    f_out = np.zeros((nt, ne))
    r_out = np.zeros((nt, ne), dtype=np.int64)
    x_out = np.zeros((nt if return_states else 1, n))
    cap = max_events + 16
    ev_t = np.zeros(cap)
    ev_e = np.zeros(cap, dtype=np.int64)
    ev_from = np.zeros(cap, dtype=np.int64)
    ev_to = np.zeros(cap, dtype=np.int64)
    istate = np.zeros(kr.N_ISTATE, dtype=np.int64)
    istate[kr.I_JUST] = -1
    istate[kr.I_LEVEL] = kr.BASE_LEVEL
    fstate = np.array([t0])
    xs = np.array(x, dtype=float)
    d_s = closure.d_s if ne else np.zeros((1, q))
    while True:
        status = kr.run(
            slots.nm, slots.lam, slots.sm[:, :max(ne, 1)], slots.cm, slots.gw, slots.gb,
            slots.vf, slots.vt_re, slots.vt_im, slots.wt_re, slots.wt_im, slots.dy, slots.ey,
            slots.kk, slots.u0, slots.h0, slots.sig,
            slots.el, slots.p1, slots.p2, slots.gr, slots.es, slots.p1s, slots.p2s,
            slots.vmax, np.abs(slots.sm[:, :max(ne, 1)]), np.abs(slots.lam), slots.soa,
            slots.ilam,
            np.ascontiguousarray(d_s, dtype=float), bps, nreg, stride,
            slot_of_code, bp_scale, seg_t, seg_w0, seg_w1, tt, float(dt or 0.0), y_out, f_out,
            r_out, x_out, bool(return_states), ev_t, ev_e, ev_from, ev_to, istate, fstate, xs,
            reg_idx, max_events, max_state, rtol_s)
        if status != kr.NEED_REGION:
            break
        if not ensure(int(istate[kr.I_NEED])):
            return None
    nev = int(istate[kr.I_NEV])
    i_out = int(istate[kr.I_OUT])
    st, st_time = "ok", None
    if status == kr.DIVERGED:
        st, st_time = "diverged", float(fstate[0])
    elif status == kr.MAX_EVENTS:
        st, st_time = "max_events", float(fstate[0])
    events = tuple(map(Event, ev_t[:nev].tolist(), ev_e[:nev].tolist(),
                       ev_from[:nev].tolist(), ev_to[:nev].tolist()))
    stats = SimulationStats(int(istate[kr.I_STEPS]), nev, counters.eig, 0,
                            int(istate[kr.I_EVALS]))
    keep = slice(0, max(i_out, 1))
    return SimulationResult(
        t=tt[keep].copy(), y=y_out[keep], output_names=out_names,
        x=x_out[keep] if return_states else None, state_names=tuple(system.states),
        forces=f_out[keep], regions=r_out[keep].astype(int), events=events, stats=stats,
        status=st, status_time=st_time, elements=els)


# --------------------------------------------------------------------------------------------
# switch detection


def _detect(reg: _Region, z: np.ndarray, g: _Forcing, length: float, t_c: float,
            lower: list[float], upper: list[float], tol: np.ndarray, counters: _Counters):
    """First time tau in (0, length] where some element's s leaves [lower, upper] by more
    than tol; returns (tau, element, side) with side +1 through upper, -1 through lower, or
    None. See the module docstring for the certificates."""
    nsub = 1 if not math.isfinite(reg.h0) else max(1, math.ceil(length / reg.h0 - 1e-9))
    nsub = min(nsub, 4 * _GRID_PER_STEP)
    taus = np.linspace(0.0, length, nsub + 1)
    h = length / nsub
    zs = reg.propagate(z, g, taus)
    s, s1, s2, z2 = reg.signals(zs, g, taus)
    m2, m3, _ = reg.bounds(z2[:, :-1], h)
    lo = np.asarray(lower)[:, None]
    hi = np.asarray(upper)[:, None]
    tl = tol[:, None]
    q = h * h / 8.0
    bad = np.zeros((2, *m2.shape), dtype=bool)
    with np.errstate(invalid="ignore"):
        for iside, (f, f1) in enumerate(((s - lo, s1), (hi - s, -s1))):
            fa, fb, f1a, f1b = f[:, :-1], f[:, 1:], f1[:, :-1], f1[:, 1:]
            fmin = np.minimum(fa, fb)
            c0 = fmin - q * m2 > -tl
            c1 = (f1a * f1b > 0) & (np.minimum(np.abs(f1a), np.abs(f1b)) > q * m3) & (fmin
                                                                                   >= -tl)
            finite = np.isfinite(lo if iside == 0 else hi)
            bad[iside] = ~(c0 | c1) & finite
    if not bad.any():
        return None
    ks = np.flatnonzero(bad.any(axis=(0, 1)))
    for k in ks:
        found = []
        for iside, e in zip(*np.nonzero(bad[:, :, k]), strict=True):
            sign = 1.0 if iside == 0 else -1.0
            bound = lower[e] if iside == 0 else upper[e]
            ref = _Refiner(reg, z, g, int(e), sign, bound, float(tol[e]), t_c, counters)
            pa = (taus[k], s[e, k], s1[e, k], s2[e, k], z2[:, k])
            pb = (taus[k + 1], s[e, k + 1], s1[e, k + 1], s2[e, k + 1], z2[:, k + 1])
            tau = ref.first(pa, pb, 0)
            if tau is not None:
                found.append((tau, int(e), -1 if iside == 0 else 1))
        if found:
            return min(found)
    return None


class _Refiner:
    """Scalar refinement of one bound of one element on one grid interval:
    f(tau) = sign * (s_e(tau) - bound) >= 0 inside the region."""

    def __init__(self, reg, z, g, e, sign, bound, tol, t_c, counters) -> None:
        self.reg, self.z, self.g, self.e = reg, z, g, e
        self.sign, self.bound, self.tol = sign, bound, tol
        self.counters = counters
        self.t_c = t_c

    def point(self, tau: float):
        ta = np.array([tau])
        zs = self.reg.propagate(self.z, self.g, ta)
        s, s1, s2, z2 = self.reg.signals(zs, self.g, ta)
        self.counters.evals += 1
        e = self.e
        return (tau, s[e, 0], s1[e, 0], s2[e, 0], z2[:, 0])

    def _scalar(self, tau: float, deriv: int) -> float:
        self.counters.evals += 1
        return self.reg.scalar(self.z, self.g, self.e, tau, deriv)

    def f_scalar(self, tau: float) -> float:
        return self.sign * (self._scalar(tau, 0) - self.bound)

    def f(self, p) -> float:
        return self.sign * (p[1] - self.bound)

    def _root(self, a: float, b: float, fun) -> float:
        xtol = 1e-14 * max(abs(self.t_c) + abs(b), abs(b - a), 1e-300)
        return brentq(fun, a, b, xtol=xtol, rtol=4 * np.finfo(float).eps, maxiter=200)

    def _crossing(self, a, b) -> float:
        """Root of f in [a[0], b[0]] with f(a) > 0 > f(b) (or a itself if f(a) <= 0)."""
        fa = self.f(a)
        if fa <= 0.0:
            return a[0]
        return self._root(a[0], b[0], self.f_scalar)

    def first(self, pa, pb, depth: int) -> float | None:
        a, b = pa[0], pb[0]
        h = b - a
        fa, fb = self.f(pa), self.f(pb)
        f1a, f1b = self.sign * pa[2], self.sign * pb[2]
        f2a, f2b = self.sign * pa[3], self.sign * pb[3]
        m2, m3, m4 = (float(v[self.e, 0]) for v in self.reg.bounds(pa[4][:, None], h))
        q = h * h / 8.0
        tol = self.tol
        fmin = min(fa, fb)
        if fmin - q * m2 > -tol:
            return None
        monotone = f1a * f1b > 0 and min(abs(f1a), abs(f1b)) > q * m3
        if not monotone and f2a * f2b > 0 and min(abs(f2a), abs(f2b)) > q * m4:
            # f'' of one sign: at most one extremum
            if f1a * f1b >= 0:
                monotone = True
            else:
                sgn = self.sign
                tau_x = self._root(a, b, lambda tau: sgn * self._scalar(tau, 1))
                px = self.point(tau_x)
                fx = self.f(px)
                if f2a > 0:  # minimum of f at tau_x
                    return self._crossing(pa, px) if fx < -tol else None
                # maximum at tau_x: the minimum is at an end
                if fb < -tol:
                    return self._crossing(px, pb)
                return None
        if monotone:
            return self._crossing(pa, pb) if fb < -tol else None
        if h <= 8 * np.finfo(float).eps * max(abs(self.t_c) + abs(b), 1.0) or depth > 60:
            # unresolvable (degenerate tangency): decide on the end values
            return self._crossing(pa, pb) if fb < -tol else None
        pm = self.point(0.5 * (a + b))
        r = self.first(pa, pm, depth + 1)
        if r is not None:
            return r
        return self.first(pm, pb, depth + 1)
