"""The Python engine of :func:`aeroservo.nonlinear.simulate`: the documented algorithm
(module docstring of :mod:`aeroservo.nonlinear.simulate`) written plainly, the oracle the
compiled engine (:mod:`aeroservo.nonlinear.compiled_driver`) is checked against, and the
fallback for regions propagated with the dense exponential (ill-conditioned eigenvectors) or
too many region combinations."""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from aeroservo.nonlinear.closure import _Closure, _Counters
from aeroservo.nonlinear.regions import _Forcing, _Region
from aeroservo.nonlinear.results import Event, SimulationResult, SimulationStats

_GRID_PER_STEP = 64  # grid sub-intervals per propagation step (switch detection)
_SAMPLE_CHUNK = 2048  # output samples evaluated at once (memory bound n x chunk)
_GROWTH_PER_STEP = 2.0  # max Re(lambda) * step: e^2 growth per step at most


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


def _detect(reg: _Region, z: np.ndarray, g: _Forcing, length: float, t_c: float,
            lower: list[float], upper: list[float], tol: np.ndarray, counters: _Counters):
    """First time tau in (0, length] where some element's s leaves [lower, upper] by more
    than tol; returns (tau, element, side) with side +1 through upper, -1 through lower, or
    None. See the module docstring of :mod:`aeroservo.nonlinear.simulate` for the
    certificates."""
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
