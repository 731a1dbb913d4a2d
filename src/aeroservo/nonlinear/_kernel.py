"""Compiled (numba) event loop of :func:`aeroservo.nonlinear.simulate` for modal regions.

The same algorithm as the Python engine (:mod:`aeroservo.nonlinear.python_engine`; exact modal
propagation, certified switch detection, refinement on the exact solution, described in
:mod:`aeroservo.nonlinear.simulate`), with changes that only affect speed (and rounding):

* complex-conjugate mode pairs are folded (only the eigenvalues with Im >= 0 are carried,
  the pair's weight 2 is in the output rows), which halves the work;
* switch detection marches on a ladder of step lengths :math:`h_0 2^i` whose propagation
  terms are precomputed per region, growing the step while the certificates hold and
  bisecting (refinement) where they do not;
* the whole loop over steps, switches, input segments and output samples runs compiled;
  it returns to Python only to diagonalize a region met for the first time;
* bisection nodes carry the signals at their ends (one evaluation per bisection); Newton
  starts from a Hermite cubic, stops on its own quadratic error estimate, and continues from
  its last exactly known state by a short series (:func:`_state_at`); where several elements
  fail one interval, the likeliest first crossing is refined first and the others only
  before it.

Status codes returned by :func:`run`: 0 done, 1 a new region is needed (its code in
``istate[5]``), 2 diverged, 3 too many events (the event buffers hold max_events + 16).

**Why this module is long.** It is the one module of aeroservo allowed well over ~600 lines:
the compiled loop and every helper it calls must live in one module. The functions are
compiled with ``cache=True``, and numba invalidates a cached function only when *its own*
source file changes: changes to njit helpers imported from another file are not detected,
so the cached ``run`` would keep running the old helper code (numba's documented caching
limitation; module-level constants are frozen into the cache the same way). One file keeps
the cache correct. The Python side (region tabulation, re-entry for new regions) is in
:mod:`aeroservo.nonlinear.compiled_driver`.

**Data layout.** :func:`run` takes six groups (named tuples, typed by numba as
heterogeneous tuples; the loop unpacks them once at entry). Sizes: S slots (one per region
combination, ``n_comb`` = prod of the elements' region counts, at most 729), n states,
N = :data:`N_LEVELS` ladder levels, ne elements (ne' = max(ne, 1): the region and element
arrays keep one row when there is no element), ny outputs, q external signal columns, nt
output times, nseg input segments. All arrays are C-contiguous; "complex" is complex128,
"int" int64, otherwise float64.

:class:`Regions` (slot-indexed; slot r holds one region, filled by the driver when the loop
first needs it; modes ``j < nm[r]`` are valid, conjugate pairs folded to their Im >= 0
member with weight 2 in the rows V, c V, C_y V):

=========================  ==================  =================================================
field                      shape, type         content
=========================  ==================  =================================================
nm                         (S,) int            modes carried
lam, ilam                  (S, n) complex      eigenvalues, 1/lam (0 where lam = 0)
sm                         (S, ne', n) complex element-signal rows c V (weighted)
cm                         (S, ny, n) complex  output rows C_y V (weighted)
gw, gb                     (S, n, q), (S, n)   modal forcing V^-1 B_w, V^-1 b (complex)
vf                         (S, n, n) complex   V (weighted columns): x = Re(vf z)
vt_re, vt_im               (S, n, n)           vf transposed (mode, state), real/imag parts
wt_re, wt_im               (S, n, n)           V^-1 transposed (state, mode), real/imag parts
dy, ey                     (S, ny, q), (S, ny) output feedthrough and constant
kk, u0                     (S, ne')            element slopes and offsets: u_e = kk s_e + u0
h0, sig                    (S,)                base step of the ladder, largest growth rate
el, p1, p2                 (S, N, n) complex   ladder terms e^(lam h), h phi1, h^2 phi2 for
                                               h = h0 2^(level - BASE_LEVEL)
gr                         (S, N, n)           growth bounds max(1, abs(e^(lam h)))
es, p1s, p2s               (S, n) complex      the same terms for the uniform output step dt
vmax                       (S, n)              max_i abs(vf[i, j]) (divergence bound)
asm, alam                  (S, ne', n), (S, n) abs(sm), abs(lam)
soa                        (S, SOA_ROWS +      es, p1s, p2s then the rows of cm and sm, as
                           2 (ny + ne), n)     (real, imag) row pairs (:data:`SOA_ROWS`)
=========================  ==================  =================================================

:class:`Elements`: ``d_s`` (ne', q) feedthrough of the external signals into the element
signals s = c x + d_s w; ``bps`` (ne', width) each element's region bounds -inf, its
breakpoints, +inf (padded with +inf); ``nreg`` (ne,) int regions per element; ``stride``
(ne',) int mixed-radix weights: the code of a region combination is sum(reg_idx * stride);
``slot_of_code`` (n_comb,) int slot of each code (-1: not met yet; the driver fills it between
calls); ``bp_scale`` (ne',) largest breakpoint magnitude (switch tolerance scale).

:class:`Signals`: ``seg_t`` (nseg + 1,) segment ends (the output span cut at every input
breakpoint); ``seg_w0``, ``seg_w1`` (nseg, q) inputs w = w0 + w1 (t - seg_t[i]) on segment
i; ``tt`` (nt,) output times; ``uniform_dt`` their uniform step (0.0: not uniform).

:class:`Outputs` (written): ``y`` (nt, ny) outputs, ``f`` (nt, ne) element forces, ``r``
(nt, ne) int regions, ``x`` (nt, n) states (or (1, n), unused, when ``want_x`` is False);
``ev_t``, ``ev_e``, ``ev_from``, ``ev_to`` (max_events + 16,) the switches (time, element,
from region, to region; float, int, int, int).

:class:`State` (read at entry, written back at every return, so that the loop resumes where
it stopped): ``istate`` (:data:`N_ISTATE`,) int, indexed by the ``I_*`` slots (segment, next
output sample, events, element just switched, needed region code, ladder level, steps,
evaluations); ``fstate`` (1,) the time t_c; ``x`` (n,) the state at t_c; ``reg_idx`` (ne,)
int every element's region.

:class:`Options`: ``max_events`` int, ``max_state`` (the divergence bound on abs(x)) and
``rtol_s`` (the relative switch tolerance).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

# integer state slots
I_SEG, I_OUT, I_NEV, I_JUST, I_STATUS, I_NEED, I_LEVEL, I_STEPS, I_EVALS = range(9)
N_ISTATE = 9
# ladder
N_LEVELS = 48
BASE_LEVEL = 36  # level of h0; levels below resolve h0 / 2^36 in refinement
TOP_LEVEL = N_LEVELS - 1
MAX_DEPTH = 60

DONE, NEED_REGION, DIVERGED, MAX_EVENTS = 0, 1, 2, 3

_C0 = 1.0 / 8.0


# ---- argument groups of :func:`run` (fields: see the module docstring)


class Regions(NamedTuple):
    """Slot-indexed data of the modal regions met so far."""

    nm: np.ndarray
    lam: np.ndarray
    ilam: np.ndarray
    sm: np.ndarray
    cm: np.ndarray
    gw: np.ndarray
    gb: np.ndarray
    vf: np.ndarray
    vt_re: np.ndarray
    vt_im: np.ndarray
    wt_re: np.ndarray
    wt_im: np.ndarray
    dy: np.ndarray
    ey: np.ndarray
    kk: np.ndarray
    u0: np.ndarray
    h0: np.ndarray
    sig: np.ndarray
    el: np.ndarray
    p1: np.ndarray
    p2: np.ndarray
    gr: np.ndarray
    es: np.ndarray
    p1s: np.ndarray
    p2s: np.ndarray
    vmax: np.ndarray
    asm: np.ndarray
    alam: np.ndarray
    soa: np.ndarray


class Elements(NamedTuple):
    """The elements' signal feedthrough, region bounds and region-combination codes."""

    d_s: np.ndarray
    bps: np.ndarray
    nreg: np.ndarray
    stride: np.ndarray
    slot_of_code: np.ndarray
    bp_scale: np.ndarray


class Signals(NamedTuple):
    """Input segments (piecewise-linear external signals) and the output times."""

    seg_t: np.ndarray
    seg_w0: np.ndarray
    seg_w1: np.ndarray
    tt: np.ndarray
    uniform_dt: float


class Outputs(NamedTuple):
    """Output buffers: samples and switching events."""

    y: np.ndarray
    f: np.ndarray
    r: np.ndarray
    x: np.ndarray
    want_x: bool
    ev_t: np.ndarray
    ev_e: np.ndarray
    ev_from: np.ndarray
    ev_to: np.ndarray


class State(NamedTuple):
    """The loop state, carried across re-entries."""

    istate: np.ndarray
    fstate: np.ndarray
    x: np.ndarray
    reg_idx: np.ndarray


class Options(NamedTuple):
    """Stopping criteria and the switch tolerance."""

    max_events: int
    max_state: float
    rtol_s: float


_INV_FACT = np.array([1.0 / math.factorial(k) for k in range(20)])
_PHI_SERIES = 0.1  # |lam tau| below which phi1, phi2 are summed as series
_PHI_TERMS = 12  # 0.1^12 / 12! << 1e-17


@njit(cache=True)
def _absz(z, nm, out):
    """out[j] = |z[j]|, j < nm, in a vectorizable loop (sqrt of re^2 + im^2); hypot only when
    a square over- or underflows."""
    bad = False
    for j in range(nm):
        s = z[j].real * z[j].real + z[j].imag * z[j].imag
        out[j] = math.sqrt(s)
        bad |= (s > 1e290) | ((s < 1e-290) & (s != 0.0))
    if bad:
        for j in range(nm):
            out[j] = abs(z[j])


@njit(cache=True)
def _small(x: complex) -> bool:
    """|x| < _PHI_SERIES without a square root."""
    return x.real * x.real + x.imag * x.imag < _PHI_SERIES * _PHI_SERIES


@njit(cache=True)
def _phi(lam: complex, tau: float):
    """(e^x, tau phi1(x), tau^2 phi2(x)) for x = lam tau, phi1 = (e^x - 1)/x,
    phi2 = (e^x - 1 - x)/x^2; series for |x| < 0.1 (no cancellation)."""
    x = lam * tau
    if _small(x):
        # Horner: phi1 = sum x^k/(k+1)!, phi2 = sum x^k/(k+2)!
        p1 = _INV_FACT[_PHI_TERMS + 1] + 0.0j
        p2 = _INV_FACT[_PHI_TERMS + 2] + 0.0j
        for k in range(_PHI_TERMS - 1, -1, -1):
            p1 = p1 * x + _INV_FACT[k + 1]
            p2 = p2 * x + _INV_FACT[k + 2]
        return 1.0 + x * p1, tau * p1, tau * tau * p2
    e = np.exp(x)
    return e, (e - 1.0) / lam, (e - 1.0 - x) / (lam * lam)


@njit(cache=True)
def _direct(lam, ilam, z, g0, g1, tau, nm, out):
    """out = z(tau) from z at 0 with forcing g0 + g1 tau (exact modal solution)."""
    for j in range(nm):
        if g1[j] == 0.0:
            x = lam[j] * tau
            if _small(x):
                p1 = _INV_FACT[_PHI_TERMS + 1] + 0.0j
                for k in range(_PHI_TERMS - 1, -1, -1):
                    p1 = p1 * x + _INV_FACT[k + 1]
                out[j] = (1.0 + x * p1) * z[j] + tau * p1 * g0[j]
            else:
                e = np.exp(x)
                out[j] = e * z[j] + (e - 1.0) * ilam[j] * g0[j]
        else:
            e, p1, p2 = _phi(lam[j], tau)
            out[j] = e * z[j] + p1 * g0[j] + p2 * g1[j]


@njit(cache=True)
def _ladder_step(el, p1l, p2l, z, g0, g1, tau, nm, out):
    """out = z(tau + h) from z(tau) with precomputed ladder terms of h."""
    for j in range(nm):
        out[j] = el[j] * z[j] + p1l[j] * (g0[j] + g1[j] * tau) + p2l[j] * g1[j]


@njit(cache=True)
def _signals(sm, lam, z, g0, g1, tau, d_s, w0, w1, nm, ne, s, s1, s2, z2, zd):
    """s, s', s'' of every element at tau, z' (modal, in zd) and z'' (in z2) at tau."""
    for j in range(nm):
        v = lam[j] * z[j] + g0[j] + g1[j] * tau
        zd[j] = v
        z2[j] = lam[j] * v + g1[j]
    for e in range(ne):
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        for j in range(nm):
            a0 += (sm[e, j] * z[j]).real
            a1 += (sm[e, j] * zd[j]).real
            a2 += (sm[e, j] * z2[j]).real
        dw0 = 0.0
        dw1 = 0.0
        for c in range(d_s.shape[1]):
            dw0 += d_s[e, c] * (w0[c] + w1[c] * tau)
            dw1 += d_s[e, c] * w1[c]
        s[e] = a0 + dw0
        s1[e] = a1 + dw1
        s2[e] = a2


@njit(cache=True)
def _bounds(asm, alam, az2, grow, nm, e):
    """Bounds of |s''|, |s'''|, |s''''| of element e over an interval from |z''| at its start
    (z'' obeys the homogeneous equation; grow = max(1, |e^{lam h}|))."""
    m2 = 0.0
    m3 = 0.0
    m4 = 0.0
    for j in range(nm):
        a = asm[e, j] * az2[j] * grow[j]
        m2 += a
        a = a * alam[j]
        m3 += a
        m4 += a * alam[j]
    return m2, m3, m4


_NUDGE = 0.05  # max |lam| |d tau| for propagating from the last evaluated state by series


@njit(cache=True)
def _nudge(lam, z, g0, g1, tau, delta, nm, xmax, out):
    """out = z(tau + delta) from z at tau (forcing g0 + g1 tau' from the anchor), exactly
    up to rounding, by the series of e^x, phi1, phi2 (x = lam delta, |x| <= xmax <= _NUDGE),
    with as many terms as xmax needs (3 for Newton corrections of 1e-4)."""
    m = 1
    term = xmax
    while term > 1e-18 and m < 16:
        m += 1
        term = term * xmax / m
    for j in range(nm):
        x = lam[j] * delta
        p1 = _INV_FACT[m + 1] + 0.0j
        for k in range(m - 1, -1, -1):
            p1 = p1 * x + _INV_FACT[k + 1]
        f0 = g0[j] + g1[j] * tau
        if g1[j] == 0.0:
            out[j] = z[j] + x * p1 * z[j] + delta * p1 * f0
        else:
            p2 = _INV_FACT[m + 2] + 0.0j
            for k in range(m - 1, -1, -1):
                p2 = p2 * x + _INV_FACT[k + 2]
            out[j] = z[j] + x * p1 * z[j] + delta * p1 * f0 + delta * delta * p2 * g1[j]


@njit(cache=True)
def _state_at(lam, ilam, z0, g0, g1, tau, nm, rz, rt):
    """rz[0] = z(tau) of the step anchored at z0, rt[0] = tau. From the last state
    (rz[0] at rt[0], rt[0] >= 0) by :func:`_nudge` where rt[1] |tau - rt[0]| < _NUDGE
    (rt[1] = max |lam|): Newton's corrections and the switch point after the last Newton
    step cost no exponentials; otherwise exactly from the anchor."""
    d = tau - rt[0]
    xmax = rt[1] * abs(d)
    if rt[0] >= 0.0 and xmax < _NUDGE:
        if d != 0.0:
            _nudge(lam, rz[0], g0, g1, rt[0], d, nm, xmax, rz[1])
            for j in range(nm):
                rz[0, j] = rz[1, j]
    else:
        _direct(lam, ilam, z0, g0, g1, tau, nm, rz[0])
    rt[0] = tau


@njit(cache=True)
def _derivs(sm, lam, z, g0, g1, tau, d_s, w0, w1, nm, e, deriv, z2):
    """(s_e^(deriv), s_e^(deriv+1), s_e^(deriv+2)) at tau from the modal state z at tau,
    deriv 0 or 1; z2 = z'' (modal) at tau."""
    v0 = 0.0
    v1 = 0.0
    v2 = 0.0
    for j in range(nm):
        zd = lam[j] * z[j] + g0[j] + g1[j] * tau
        zdd = lam[j] * zd + g1[j]
        z2[j] = zdd
        if deriv == 0:
            v0 += (sm[e, j] * z[j]).real
            v1 += (sm[e, j] * zd).real
            v2 += (sm[e, j] * zdd).real
        else:
            v0 += (sm[e, j] * zd).real
            v1 += (sm[e, j] * zdd).real
            v2 += (sm[e, j] * (lam[j] * zdd)).real
    for c in range(d_s.shape[1]):
        if deriv == 0:
            v0 += d_s[e, c] * (w0[c] + w1[c] * tau)
            v1 += d_s[e, c] * w1[c]
        else:
            v0 += d_s[e, c] * w1[c]
    return v0, v1, v2


@njit(cache=True)
def _root(sm, lam, ilam, z0, g0, g1, d_s, w0, w1, nm, e, deriv, sign, bound, a, b, fa, fb,
          xtol, rz, rt, counter, start=-1.0):
    """Root of f(tau) = sign * (s_e^(deriv)(tau) - bound) in [a, b], f(a) f(b) <= 0: Newton
    with the exact derivative, safeguarded by the bracket (bisection when a Newton step
    leaves it), to xtol. f is evaluated on the exact solution of the step anchored at z0
    (tau from the anchor; :func:`_state_at`, which leaves the last state in rz[0], rt[0]).

    Newton's error after a step d from tau is |f''/(2 f')| d^2 to leading order; once that
    is below xtol / 4 the new point is returned without evaluating f there again."""
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    lo, hi, flo = a, b, fa
    tau = start if a < start < b else a - fa * (b - a) / (fb - fa)
    if not (a < tau < b):
        tau = 0.5 * (a + b)
    for _ in range(100):
        _state_at(lam, ilam, z0, g0, g1, tau, nm, rz, rt)
        v, dv, d2v = _derivs(sm, lam, rz[0], g0, g1, tau, d_s, w0, w1, nm, e, deriv, rz[1])
        counter[0] += 1
        f = sign * (v - bound)
        df = sign * dv
        if f == 0.0:
            return tau
        if (f > 0.0) == (flo > 0.0):
            lo, flo = tau, f
        else:
            hi = tau
        newton = df != 0.0
        nxt = tau - f / df if newton else 0.5 * (lo + hi)
        if not (lo < nxt < hi):
            nxt = 0.5 * (lo + hi)
            newton = False
        step = abs(nxt - tau)
        if step <= xtol or hi - lo <= xtol:
            return nxt
        if newton and abs(0.5 * d2v / dv) * step * step <= 0.25 * xtol:
            return nxt
        tau = nxt
    return tau


@njit(cache=True)
def _crossing_root(sm, lam, ilam, z0, g0, g1, d_s, w0, w1, nm, e, sign, bound, a, b, fa, fb,
                   f1a, f1b, xtol, rz, rt, counter, limit=-1.0):
    """First time f = sign (s_e - bound) reaches 0 in [a, b] with f(a) > 0 > f(b) (f
    monotone there); f1a, f1b: f' at the ends, for the starting point (the root of the
    cubic Hermite interpolant, O(h^4) accurate, so that Newton needs one or two steps).

    ``limit`` >= 0: only a crossing before it is wanted (an earlier switch of another
    element was found); returns -1 if f has not crossed by then."""
    if fa <= 0.0:
        return a
    if limit >= 0.0 and limit < b:
        if limit <= a:
            return -1.0
        _state_at(lam, ilam, z0, g0, g1, limit, nm, rz, rt)
        v, dv, _ = _derivs(sm, lam, rz[0], g0, g1, limit, d_s, w0, w1, nm, e, 0, rz[1])
        counter[0] += 1
        fl = sign * (v - bound)
        if fl > 0.0:
            return -1.0
        b = limit
        fb = fl
        f1b = sign * dv
        if fb == 0.0:
            return b
    h = b - a
    r = _root(sm, lam, ilam, z0, g0, g1, d_s, w0, w1, nm, e, 0, sign, bound, a, b, fa, fb, xtol,
              rz, rt, counter, a + _hermite_root(fa, fb, f1a * h, f1b * h) * h)
    return r


@njit(cache=True)
def _hermite_root(fa, fb, da, db):
    """Root u in (0, 1) of the cubic Hermite interpolant p of f on [a, b] (p(0) = fa,
    p(1) = fb, p'(0) = da, p'(1) = db: derivatives times b - a), fa fb < 0: Newton from the
    secant point (O(h^4) accurate for f smooth)."""
    u = fa / (fa - fb)
    c2 = -3.0 * fa + 3.0 * fb - 2.0 * da - db
    c3 = 2.0 * fa - 2.0 * fb + da + db
    for _ in range(6):
        pu = fa + u * (da + u * (c2 + u * c3))
        dpu = da + u * (2.0 * c2 + 3.0 * u * c3)
        if dpu == 0.0:
            break
        un = u - pu / dpu
        if not (0.0 < un < 1.0):
            break
        if abs(un - u) < 1e-15:
            u = un
            break
        u = un
    return u


@njit(cache=True)
def _node(stack_t, stack_h, stack_l, stack_d, stack_f, i, t, h, lev, depth, end, f0, f1, f2):
    """Bisection node i: start t, length h, ladder level, depth, and (f, f', f'') at its
    start (end 0) or its end (end 3)."""
    stack_t[i] = t
    stack_h[i] = h
    stack_l[i] = lev
    stack_d[i] = depth
    stack_f[i, end] = f0
    stack_f[i, end + 1] = f1
    stack_f[i, end + 2] = f2


@njit(cache=True)
def _refine(sm, asm, lam, ilam, alam, el_l, p1_l, p2_l, gr_l, z0, g0, g1, d_s, w0, w1, nm, e,
            sign, bound, tol, tau_a, za, az2_top, f_top, h, level, xtol, stack_t, stack_h,
            stack_l, stack_d, stack_z, stack_az2, stack_f, zm, rz, rt, z2m, grow, counter,
            limit):
    """First crossing of f = sign (s_e - bound) below -tol in [tau_a, tau_a + h], or -1.

    Certified bisection (see the module docstring of simulate.py): an interval is free of
    crossings when min(f_a, f_b) - h^2/8 max|f''| > -tol, or when f' has one sign; where
    f'' has one sign f has at most one extremum, located exactly. ``za`` and ``az2_top`` are
    the state and the modulus of its second derivative at tau_a (modal; tau measured from
    the anchor z0 of the step), ``f_top`` = (f, f', f'') at both ends, as the march found
    them; ``level`` the ladder level of h (-1: not on the ladder). Every node of the
    bisection carries the values at its ends, so each bisection costs one evaluation (at
    the midpoint). ``limit`` >= 0: only crossings before it are wanted."""
    stack_t[0] = tau_a
    stack_h[0] = h
    stack_l[0] = level
    stack_d[0] = 0
    for j in range(nm):
        stack_z[0, j] = za[j]
        stack_az2[0, j] = az2_top[j]
    for i in range(6):
        stack_f[0, i] = f_top[i]
    top = 1
    while top > 0:
        top -= 1
        a = stack_t[top]
        hh = stack_h[top]
        lev = stack_l[top]
        depth = stack_d[top]
        if 0.0 <= limit <= a:  # nodes come left to right: all the rest are later
            return -1.0
        fa = stack_f[top, 0]
        f1a = stack_f[top, 1]
        f2a = stack_f[top, 2]
        fb = stack_f[top, 3]
        f1b = stack_f[top, 4]
        f2b = stack_f[top, 5]
        b = a + hh
        if lev >= 0:
            for j in range(nm):
                grow[j] = gr_l[lev, j]
        else:
            for j in range(nm):
                gv = math.exp(min(lam[j].real * hh, 700.0))
                grow[j] = gv if gv > 1.0 else 1.0
        m2, m3, m4 = _bounds(asm, alam, stack_az2[top], grow, nm, e)
        q = hh * hh * _C0
        fmin = fa if fa < fb else fb
        if fmin - q * m2 > -tol:
            continue
        monotone = f1a * f1b > 0.0 and min(abs(f1a), abs(f1b)) > q * m3
        if not monotone and f2a * f2b > 0.0 and min(abs(f2a), abs(f2b)) > q * m4:
            if f1a * f1b >= 0.0:
                monotone = True
            else:
                # one extremum: the root of f' in (a, b), on the exact solution
                tx = _root(sm, lam, ilam, z0, g0, g1, d_s, w0, w1, nm, e, 1, sign, 0.0, a, b,
                           f1a, f1b, xtol, rz, rt, counter,
                           a + _hermite_root(f1a, f1b, f2a * hh, f2b * hh) * hh)
                _state_at(lam, ilam, z0, g0, g1, tx, nm, rz, rt)
                fx = sign * (_derivs(sm, lam, rz[0], g0, g1, tx, d_s, w0, w1, nm, e, 0, rz[1])[0]
                             - bound)
                counter[0] += 1
                if f2a > 0.0:  # minimum at tx
                    if fx < -tol:
                        return _crossing_root(sm, lam, ilam, z0, g0, g1, d_s, w0, w1, nm, e, sign,
                                              bound, a, tx, fa, fx, f1a, 0.0, xtol, rz, rt,
                                              counter, limit)
                    continue
                if fb < -tol:  # maximum at tx, f decreasing after it
                    return _crossing_root(sm, lam, ilam, z0, g0, g1, d_s, w0, w1, nm, e, sign,
                                          bound, tx, b, fx, fb, 0.0, f1b, xtol, rz, rt, counter,
                                          limit)
                continue
        if monotone:
            if fb < -tol:
                return _crossing_root(sm, lam, ilam, z0, g0, g1, d_s, w0, w1, nm, e, sign, bound,
                                      a, b, fa, fb, f1a, f1b, xtol, rz, rt, counter, limit)
            continue
        if hh <= xtol or depth >= MAX_DEPTH:
            # unresolvable (degenerate tangency): decide on the end values
            if fb < -tol:
                return _crossing_root(sm, lam, ilam, z0, g0, g1, d_s, w0, w1, nm, e, sign, bound,
                                      a, b, fa, fb, f1a, f1b, xtol, rz, rt, counter, limit)
            continue
        # bisect at the midpoint (one evaluation); the right half goes on the stack first
        # so the left half is examined first
        half = 0.5 * hh
        nl = lev - 1 if lev > 0 else -1
        za_ = stack_z[top]
        if nl >= 0:
            _ladder_step(el_l[nl], p1_l[nl], p2_l[nl], za_, g0, g1, a, nm, zm)
        else:
            for j in range(nm):
                e_, p1, p2 = _phi(lam[j], half)
                zm[j] = e_ * za_[j] + p1 * (g0[j] + g1[j] * a) + p2 * g1[j]
        sm_, s1m, s2m = _derivs(sm, lam, zm, g0, g1, a + half, d_s, w0, w1, nm, e, 0, z2m)
        counter[0] += 1
        fm = sign * (sm_ - bound)
        f1m = sign * s1m
        f2m = sign * s2m
        # right child [mid, b] replaces the node; left child [a, mid] above it
        right = top
        left = top + 1
        for j in range(nm):
            stack_z[left, j] = za_[j]
            stack_az2[left, j] = stack_az2[right, j]
        for j in range(nm):
            stack_z[right, j] = zm[j]
        _absz(z2m, nm, stack_az2[right])
        # (the right child keeps the parent's b-values)
        _node(stack_t, stack_h, stack_l, stack_d, stack_f, right, a + half, half, nl,
              depth + 1, 0, fm, f1m, f2m)
        _node(stack_t, stack_h, stack_l, stack_d, stack_f, left, a, half, nl, depth + 1, 0,
              fa, f1a, f2a)
        _node(stack_t, stack_h, stack_l, stack_d, stack_f, left, a, half, nl, depth + 1, 3,
              fm, f1m, f2m)
        top += 2
    return -1.0


@njit(cache=True)
def _side(lo_b, hi_b, e, side):
    """(bound, sign) of element e's lower (side 0) or upper (side 1) breakpoint: the signal
    f = sign (s_e - bound) is positive inside the region."""
    if side == 0:
        return lo_b[e], 1.0
    return hi_b[e], -1.0


@njit(cache=True)
def _forcing(gw, gb, w0, w1, nm, g0, g1):
    """Modal forcing g0 + g1 tau of the inputs w0 + w1 tau: g0 = Gw w0 + gb, g1 = Gw w1."""
    quiet = True
    for c in range(w0.shape[0]):
        if w0[c] != 0.0 or w1[c] != 0.0:
            quiet = False
    if quiet:  # no input on this segment (free LCO, impulse responses)
        for j in range(nm):
            g0[j] = gb[j]
            g1[j] = 0.0
        return
    for j in range(nm):
        acc0 = gb[j]
        acc1 = 0.0 + 0.0j
        for c in range(w0.shape[0]):
            acc0 += gw[j, c] * w0[c]
            acc1 += gw[j, c] * w1[c]
        g0[j] = acc0
        g1[j] = acc1


@njit(cache=True)
def _record_switch(ev_t, ev_e, ev_from, ev_to, nev, t, e, new, reg_idx, stride):
    """Append the switch of element e to region ``new`` at t, update the regions; returns
    (events so far, code of the new region combination)."""
    ev_t[nev] = t
    ev_e[nev] = e
    ev_from[nev] = reg_idx[e]
    ev_to[nev] = new
    reg_idx[e] = new
    code = 0
    for e2 in range(reg_idx.shape[0]):
        code += reg_idx[e2] * stride[e2]
    return nev + 1, code


@njit(cache=True)
def _save(istate, fstate, seg, i_out, nev, just, need, level, t, counter, status):
    """Store the loop state for a re-entry (or the end) and return ``status``."""
    istate[I_SEG] = seg
    istate[I_OUT] = i_out
    istate[I_NEV] = nev
    istate[I_JUST] = just
    istate[I_NEED] = need
    istate[I_LEVEL] = level
    istate[I_EVALS] += counter[0]
    counter[0] = 0
    fstate[0] = t
    return status


@njit(cache=True)
def _to_x(vt_re, vt_im, z, nm, x):
    """x = Re(V z) with V^T stored as real and imaginary parts (nm x n): axpy over the
    contiguous rows (vectorizable; the sum over j runs in the same order for every x_i)."""
    n = x.shape[0]
    for i in range(n):
        x[i] = 0.0
    for j in range(nm):
        zr = z[j].real
        zi = z[j].imag
        for i in range(n):
            x[i] += vt_re[j, i] * zr - vt_im[j, i] * zi


@njit(cache=True)
def _to_z(wt_re, wt_im, x, nm, z, zr, zi):
    """z = W x with W^T stored as real and imaginary parts (n x nm)."""
    n = x.shape[0]
    for j in range(nm):
        zr[j] = 0.0
        zi[j] = 0.0
    for i in range(n):
        xi = x[i]
        for j in range(nm):
            zr[j] += wt_re[i, j] * xi
            zi[j] += wt_im[i, j] * xi
    for j in range(nm):
        z[j] = complex(zr[j], zi[j])


@njit(cache=True)
def run(regions, elements, signals, outputs, state, options):
    """The event loop from the state in ``state`` until the end, a divergence, too many
    events or a region combination without a slot (status codes in the module docstring);
    the argument groups are described there."""
    # regions (slot-indexed)
    nm_r = regions.nm
    lam_r = regions.lam
    ilam_r = regions.ilam
    sm_r = regions.sm
    cm_r = regions.cm
    gw_r = regions.gw
    gb_r = regions.gb
    vf_r = regions.vf
    vt_re = regions.vt_re
    vt_im = regions.vt_im
    wt_re = regions.wt_re
    wt_im = regions.wt_im
    dy_r = regions.dy
    ey_r = regions.ey
    kk_r = regions.kk
    u0_r = regions.u0
    h0_r = regions.h0
    sig_r = regions.sig
    el_r = regions.el
    p1_r = regions.p1
    p2_r = regions.p2
    gr_r = regions.gr
    es_r = regions.es
    p1s_r = regions.p1s
    p2s_r = regions.p2s
    vmax_r = regions.vmax
    asm_r = regions.asm
    alam_r = regions.alam
    soa = regions.soa
    # elements
    d_s = elements.d_s
    bps = elements.bps
    nreg = elements.nreg
    stride = elements.stride
    slot_of_code = elements.slot_of_code
    bp_scale = elements.bp_scale
    # input segments and output times
    seg_t = signals.seg_t
    seg_w0 = signals.seg_w0
    seg_w1 = signals.seg_w1
    tt = signals.tt
    uniform_dt = signals.uniform_dt
    # outputs
    y_out = outputs.y
    f_out = outputs.f
    r_out = outputs.r
    x_out = outputs.x
    want_x = outputs.want_x
    ev_t = outputs.ev_t
    ev_e = outputs.ev_e
    ev_from = outputs.ev_from
    ev_to = outputs.ev_to
    # loop state (read at entry, written back at every return)
    istate = state.istate
    fstate = state.fstate
    x = state.x
    reg_idx = state.reg_idx
    # options
    max_events = options.max_events
    max_state = options.max_state
    rtol_s = options.rtol_s

    n = x.shape[0]
    nmax = lam_r.shape[1]
    ne = reg_idx.shape[0]
    q = seg_w0.shape[1]
    nt = tt.shape[0]
    nseg = seg_t.shape[0] - 1
    counter = np.zeros(1, dtype=np.int64)

    z = np.zeros(nmax, dtype=np.complex128)
    zre_t = np.zeros(nmax)
    zim_t = np.zeros(nmax)
    z0 = np.zeros(nmax, dtype=np.complex128)
    zc = np.zeros(nmax, dtype=np.complex128)
    zb = np.zeros(nmax, dtype=np.complex128)
    zs = np.zeros(nmax, dtype=np.complex128)
    ztmp = np.zeros(nmax, dtype=np.complex128)
    z2a = np.zeros(nmax, dtype=np.complex128)
    z2b = np.zeros(nmax, dtype=np.complex128)
    zdw = np.zeros(nmax, dtype=np.complex128)
    g0 = np.zeros(nmax, dtype=np.complex128)
    g1 = np.zeros(nmax, dtype=np.complex128)
    grow = np.ones(nmax)
    e_l = np.zeros(nmax, dtype=np.complex128)
    p1_l = np.zeros(nmax, dtype=np.complex128)
    p2_l = np.zeros(nmax, dtype=np.complex128)
    sa = np.zeros(max(ne, 1))
    s1a = np.zeros(max(ne, 1))
    s2a = np.zeros(max(ne, 1))
    sb = np.zeros(max(ne, 1))
    s1b = np.zeros(max(ne, 1))
    s2b = np.zeros(max(ne, 1))
    sv = np.zeros(max(ne, 1))
    s1v = np.zeros(max(ne, 1))
    s2v = np.zeros(max(ne, 1))
    tol = np.zeros(max(ne, 1))
    lo_b = np.zeros(max(ne, 1))
    hi_b = np.zeros(max(ne, 1))
    w0 = np.zeros(q)
    w1 = np.zeros(q)
    wv = np.zeros(q)
    stack_t = np.zeros(MAX_DEPTH + 8)
    stack_h = np.zeros(MAX_DEPTH + 8)
    stack_l = np.zeros(MAX_DEPTH + 8, dtype=np.int64)
    stack_z = np.zeros((MAX_DEPTH + 8, nmax), dtype=np.complex128)
    stack_az2 = np.zeros((MAX_DEPTH + 8, nmax))
    az2a = np.zeros(nmax)
    azs = np.zeros(nmax)
    stack_f = np.zeros((MAX_DEPTH + 8, 6))
    f_top = np.zeros(6)
    stack_d = np.zeros(MAX_DEPTH + 8, dtype=np.int64)
    fail_e = np.zeros(2 * max(ne, 1), dtype=np.int64)
    fail_s = np.zeros(2 * max(ne, 1), dtype=np.int64)
    fail_t = np.zeros(2 * max(ne, 1))
    rz = np.zeros((2, nmax), dtype=np.complex128)  # last exactly known state of the step
    rt = np.zeros(2)  # its tau (-1: none), max |lam| of the region
    rz2b = np.zeros(nmax, dtype=np.complex128)
    rgrow = np.ones(nmax)
    rec_w = np.zeros((SOA_ROWS, nmax))

    seg = istate[I_SEG]
    i_out = istate[I_OUT]
    nev = istate[I_NEV]
    just = istate[I_JUST]
    level = istate[I_LEVEL]
    t_c = fstate[0]
    tf = seg_t[nseg]

    code = 0
    for e in range(ne):
        code += reg_idx[e] * stride[e]
    r = slot_of_code[code]
    nm = nm_r[r]
    _to_z(wt_re[r], wt_im[r], x, nm, z, zre_t, zim_t)

    while seg < nseg:
        t_b = seg_t[seg + 1]
        if t_c >= t_b:
            seg += 1
            continue
        # inputs on this segment: w = w0 + w1 tau, tau from t_c
        for c in range(q):
            w1[c] = seg_w1[seg, c]
            w0[c] = seg_w0[seg, c] + seg_w1[seg, c] * (t_c - seg_t[seg])
        lam = lam_r[r]
        ilam = ilam_r[r]
        sm = sm_r[r]
        _forcing(gw_r[r], gb_r[r], w0, w1, nm, g0, g1)
        # ---- settle: an element beyond a bound, or on it and moving out, switches now
        fresh = False  # sv, s1v, s2v, z2a hold the signals at z (no switch since)
        if ne > 0:
            moved_any = True
            guard = 0
            while moved_any and guard < 8 * ne + 8:
                guard += 1
                moved_any = False
                _signals(sm, lam, z, g0, g1, 0.0, d_s, w0, w1, nm, ne, sv, s1v, s2v, z2a, zdw)
                _absz(z, nm, azs)
                for e in range(ne):
                    amp = 0.0
                    for j in range(nm):
                        amp += asm_r[r, e, j] * azs[j]
                    sc = amp
                    if abs(sv[e]) > sc:
                        sc = abs(sv[e])
                    if bp_scale[e] > sc:
                        sc = bp_scale[e]
                    if sc < 1e-300:
                        sc = 1e-300
                    tol[e] = rtol_s * sc
                for e in range(ne):
                    if e == just:
                        continue
                    lo = bps[e, reg_idx[e]]
                    hi = bps[e, reg_idx[e] + 1]
                    new = -1
                    if sv[e] - lo < -tol[e] or (sv[e] - lo <= tol[e] and s1v[e] < 0.0):
                        new = reg_idx[e] - 1
                    elif hi - sv[e] < -tol[e] or (hi - sv[e] <= tol[e] and s1v[e] > 0.0):
                        new = reg_idx[e] + 1
                    if new < 0 or new >= nreg[e]:
                        continue
                    # x in the old region, then the new region
                    _to_x(vt_re[r], vt_im[r], z, nm, x)
                    nev, code = _record_switch(ev_t, ev_e, ev_from, ev_to, nev, t_c, e, new,
                                               reg_idx, stride)
                    if nev > max_events:
                        return _save(istate, fstate, seg, i_out, nev, -1, 0, level, t_c,
                                     counter, MAX_EVENTS)
                    if slot_of_code[code] < 0:
                        return _save(istate, fstate, seg, i_out, nev, -1, code, level, t_c,
                                     counter, NEED_REGION)
                    r = slot_of_code[code]
                    nm = nm_r[r]
                    lam = lam_r[r]
                    ilam = ilam_r[r]
                    sm = sm_r[r]
                    _to_z(wt_re[r], wt_im[r], x, nm, z, zre_t, zim_t)
                    _forcing(gw_r[r], gb_r[r], w0, w1, nm, g0, g1)
                    moved_any = True
                    break
            fresh = not moved_any
        just = -1
        # ---- region data for this step
        alam = alam_r[r]
        asm = asm_r[r]
        rt[0] = -1.0
        amax = 0.0
        for j in range(nm):
            if alam[j] > amax:
                amax = alam[j]
        rt[1] = amax
        for j in range(nm):
            z0[j] = z[j]
        for e in range(ne):
            lo_b[e] = bps[e, reg_idx[e]]
            hi_b[e] = bps[e, reg_idx[e] + 1]
        # ---- the first output sample
        if i_out == 0:
            _record(r, z0, g0, g1, w0, w1, 0.0, lam, nm, cm_r, sm_r, dy_r, ey_r, kk_r, u0_r,
                    d_s, vf_r, reg_idx, y_out, f_out, r_out, x_out, want_x, 0, zs, wv)
            i_out = 1
        # ---- step length
        length = t_b - t_c
        if sig_r[r] > 0.0 and 2.0 / sig_r[r] < length:
            length = 2.0 / sig_r[r]
        hit_tau = -1.0
        hit_e = -1
        hit_side = 0
        if ne > 0:
            xtol = 1e-14 * max(abs(t_c) + length, 1e-300)
            # march from tau = 0
            tau = 0.0
            for j in range(nm):
                zc[j] = z0[j]
            if fresh:
                for e in range(ne):
                    sa[e] = sv[e]
                    s1a[e] = s1v[e]
                    s2a[e] = s2v[e]
            else:
                _signals(sm, lam, zc, g0, g1, 0.0, d_s, w0, w1, nm, ne, sa, s1a, s2a, z2a,
                         zdw)
            _absz(z2a, nm, az2a)
            while tau < length:
                lev = level
                hstep = h0_r[r] * 2.0 ** (lev - BASE_LEVEL)
                final = False
                if tau + hstep >= length:
                    hstep = length - tau
                    final = True
                    for j in range(nm):
                        ee, pp1, pp2 = _phi(lam[j], hstep)
                        e_l[j] = ee
                        p1_l[j] = pp1
                        p2_l[j] = pp2
                        gv = math.exp(lam[j].real * hstep)
                        grow[j] = gv if gv > 1.0 else 1.0
                    _ladder_step(e_l, p1_l, p2_l, zc, g0, g1, tau, nm, zb)
                else:
                    _ladder_step(el_r[r, lev], p1_r[r, lev], p2_r[r, lev], zc, g0, g1, tau,
                                 nm, zb)
                    for j in range(nm):
                        grow[j] = gr_r[r, lev, j]
                _signals(sm, lam, zb, g0, g1, tau + hstep, d_s, w0, w1, nm, ne, sb, s1b, s2b,
                         z2b, zdw)
                counter[0] += 1
                q8 = hstep * hstep * _C0
                found_tau = -1.0
                found_e = -1
                found_side = 0
                failed = False
                definite = False
                n_fail = 0
                for e in range(ne):
                    m2, m3, _ = _bounds(asm, alam, az2a, grow, nm, e)
                    for side in range(2):
                        bound, sign = _side(lo_b, hi_b, e, side)
                        if not math.isfinite(bound):
                            continue
                        fa = sign * (sa[e] - bound)
                        fb = sign * (sb[e] - bound)
                        f1a = sign * s1a[e]
                        f1b = sign * s1b[e]
                        fmin = fa if fa < fb else fb
                        if fmin - q8 * m2 > -tol[e]:
                            continue
                        if (f1a * f1b > 0.0 and min(abs(f1a), abs(f1b)) > q8 * m3
                                and fmin >= -tol[e]):
                            continue
                        failed = True
                        fail_e[n_fail] = e
                        fail_s[n_fail] = side
                        n_fail += 1
                        if fb < -tol[e]:
                            definite = True
                # no proven crossing on a long interval: retry shorter (cheaper than
                # bisecting the long one)
                if n_fail > 0 and not definite and not final and lev > BASE_LEVEL - 2:
                    level = lev - 1
                    continue
                # the likeliest first crossing first (secant estimates): the others then only
                # need checking before it (limit)
                for i_f in range(n_fail):
                    e = fail_e[i_f]
                    if fail_s[i_f] == 0:
                        fa = sa[e] - lo_b[e]
                        fb = sb[e] - lo_b[e]
                    else:
                        fa = hi_b[e] - sa[e]
                        fb = hi_b[e] - sb[e]
                    fail_t[i_f] = fa / (fa - fb) if fa > 0.0 > fb else 2.0
                for i_f in range(1, n_fail):
                    j_f = i_f
                    while j_f > 0 and fail_t[j_f - 1] > fail_t[j_f]:
                        fail_t[j_f - 1], fail_t[j_f] = fail_t[j_f], fail_t[j_f - 1]
                        fail_e[j_f - 1], fail_e[j_f] = fail_e[j_f], fail_e[j_f - 1]
                        fail_s[j_f - 1], fail_s[j_f] = fail_s[j_f], fail_s[j_f - 1]
                        j_f -= 1
                for i_f in range(n_fail):
                    e = fail_e[i_f]
                    side = fail_s[i_f]
                    bound, sign = _side(lo_b, hi_b, e, side)
                    rlev = -1 if final else lev
                    f_top[0] = sign * (sa[e] - bound)
                    f_top[1] = sign * s1a[e]
                    f_top[2] = sign * s2a[e]
                    f_top[3] = sign * (sb[e] - bound)
                    f_top[4] = sign * s1b[e]
                    f_top[5] = sign * s2b[e]
                    t_hit = _refine(sm, asm, lam, ilam, alam, el_r[r], p1_r[r], p2_r[r],
                                    gr_r[r], z0, g0, g1, d_s, w0, w1, nm, e, sign, bound,
                                    tol[e], tau, zc, az2a, f_top, hstep, rlev, xtol, stack_t,
                                    stack_h, stack_l, stack_d, stack_z, stack_az2, stack_f, zs,
                                    rz, rt, rz2b, rgrow, counter, found_tau)
                    if t_hit >= 0.0 and (found_tau < 0.0 or t_hit < found_tau):
                        found_tau = t_hit
                        found_e = e
                        found_side = -1 if side == 0 else 1
                if found_tau >= 0.0:
                    hit_tau = found_tau
                    hit_e = found_e
                    hit_side = found_side
                    if level > 0:
                        level -= 1
                    break
                # accept the interval
                tau = length if final else tau + hstep
                for j in range(nm):
                    zc[j] = zb[j]
                for e in range(ne):
                    sa[e] = sb[e]
                    s1a[e] = s1b[e]
                    s2a[e] = s2b[e]
                _absz(z2b, nm, az2a)
                if failed:
                    if level > 1:
                        level -= 1
                elif not final and level < TOP_LEVEL:
                    level += 1
        istate[I_STEPS] += 1
        if hit_tau >= 0.0:
            tau_end = hit_tau
            t_next = t_c + tau_end
        else:
            tau_end = length
            t_next = t_b if length == t_b - t_c else t_c + length
        # ---- outputs in (t_c, t_next]
        j_end = i_out
        while j_end < nt and tt[j_end] <= t_next:
            j_end += 1
        if j_end > i_out:
            k0 = i_out
            tau_k = tt[k0] - t_c
            _direct(lam, ilam, z0, g0, g1, tau_k, nm, zs)
            _record(r, zs, g0, g1, w0, w1, tau_k, lam, nm, cm_r, sm_r, dy_r, ey_r, kk_r,
                    u0_r, d_s, vf_r, reg_idx, y_out, f_out, r_out, x_out, want_x, k0, ztmp, wv)
            if uniform_dt > 0.0 and not want_x:
                _record_uniform(r, zs, g0, g1, w0, w1, t_c, tt, k0 + 1, j_end, nm, soa,
                                dy_r, ey_r, kk_r, u0_r, d_s, reg_idx, y_out, f_out, r_out,
                                rec_w)
            else:
                for k in range(k0 + 1, j_end):
                    tau_n = tt[k] - t_c
                    if uniform_dt > 0.0:
                        for j in range(nm):
                            zs[j] = (es_r[r, j] * zs[j] + p1s_r[r, j] * (g0[j] + g1[j] * tau_k)
                                     + p2s_r[r, j] * g1[j])
                    else:
                        _direct(lam, ilam, z0, g0, g1, tau_n, nm, zs)
                    tau_k = tau_n
                    _record(r, zs, g0, g1, w0, w1, tau_k, lam, nm, cm_r, sm_r, dy_r, ey_r,
                            kk_r, u0_r, d_s, vf_r, reg_idx, y_out, f_out, r_out, x_out,
                            want_x, k, ztmp, wv)
            i_out = j_end
        # ---- advance (from the last Newton point where the switch was found)
        _state_at(lam, ilam, z0, g0, g1, tau_end, nm, rz, rt)
        for j in range(nm):
            z[j] = rz[0, j]
        big = 0.0
        finite = True
        _absz(z, nm, azs)
        for j in range(nm):
            a = azs[j]
            if not math.isfinite(a):
                finite = False
            big += a * vmax_r[r, j]
        if not finite or big > max_state:
            exceeded = not finite
            if finite:
                for i in range(n):
                    acc = 0.0
                    for j in range(nm):
                        acc += (vf_r[r, i, j] * z[j]).real
                    if not abs(acc) <= max_state:
                        exceeded = True
            if exceeded:
                return _save(istate, fstate, seg, i_out, nev, just, 0, level, t_next,
                             counter, DIVERGED)
        t_c = t_next
        if hit_tau >= 0.0:
            _to_x(vt_re[r], vt_im[r], z, nm, x)
            nev, code = _record_switch(ev_t, ev_e, ev_from, ev_to, nev, t_c, hit_e,
                                       reg_idx[hit_e] + hit_side, reg_idx, stride)
            just = hit_e
            if nev > max_events:
                return _save(istate, fstate, seg, i_out, nev, just, 0, level, t_c, counter,
                             MAX_EVENTS)
            if slot_of_code[code] < 0:
                return _save(istate, fstate, seg, i_out, nev, just, code, level, t_c, counter,
                             NEED_REGION)
            r = slot_of_code[code]
            nm = nm_r[r]
            _to_z(wt_re[r], wt_im[r], x, nm, z, zre_t, zim_t)
        elif t_c >= t_b:
            seg += 1
    if i_out == 0:
        lam = lam_r[r]
        ilam = ilam_r[r]
        for c in range(q):
            w1[c] = seg_w1[nseg - 1, c]
            w0[c] = seg_w0[nseg - 1, c]
        _record(r, z, g0, g1, w0, w1, 0.0, lam, nm, cm_r, sm_r, dy_r, ey_r, kk_r, u0_r, d_s,
                vf_r, reg_idx, y_out, f_out, r_out, x_out, want_x, 0, zs, wv)
        i_out = 1
    return _save(istate, fstate, seg, i_out, nev, just, 0, level, t_c if t_c < tf else tf,
                 counter, DONE)


@njit(cache=True)
def _record(r, zs, g0, g1, w0, w1, tau, lam, nm, cm_r, sm_r, dy_r, ey_r, kk_r, u0_r, d_s,
            vf_r, reg_idx, y_out, f_out, r_out, x_out, want_x, k, ztmp, wv):
    """Outputs, element forces and regions at sample k from the modal state zs at tau."""
    q = w0.shape[0]
    for c in range(q):
        wv[c] = w0[c] + w1[c] * tau
    ny = y_out.shape[1]
    for o in range(ny):
        acc = ey_r[r, o]
        for j in range(nm):
            acc += (cm_r[r, o, j] * zs[j]).real
        for c in range(q):
            acc += dy_r[r, o, c] * wv[c]
        y_out[k, o] = acc
    ne = reg_idx.shape[0]
    for e in range(ne):
        acc = 0.0
        for j in range(nm):
            acc += (sm_r[r, e, j] * zs[j]).real
        for c in range(q):
            acc += d_s[e, c] * wv[c]
        f_out[k, e] = kk_r[r, e] * acc + u0_r[r, e]
        r_out[k, e] = reg_idx[e]
    if want_x:
        n = x_out.shape[1]
        for i in range(n):
            acc = 0.0
            for j in range(nm):
                acc += (vf_r[r, i, j] * zs[j]).real
            x_out[k, i] = acc


# rows of the ``soa`` region array (slot, row, mode): sampling propagators and output rows as
# separate real and imaginary parts, so that the uniform-sampling loop vectorizes
SOA_ES, SOA_P1, SOA_P2 = 0, 2, 4  # re, im pairs
SOA_ROWS = 6  # then (re, im) of each output row, then of each element row


@njit(cache=True, fastmath={"reassoc", "contract"})
def _record_uniform(r, zs, g0, g1, w0, w1, t_c, tt, k_start, k_end, nm, soa, dy_r, ey_r,
                    kk_r, u0_r, d_s, reg_idx, y_out, f_out, r_out, work):
    """Outputs at the uniformly spaced samples k_start .. k_end - 1 of one step, from the modal
    state ``zs`` at sample k_start - 1: z_{k+1} = e^{lam dt} z_k + dt phi1 (g0 + g1 tau_k)
    + dt^2 phi2 g1 (tau_k from t_c), on real and imaginary parts held apart (vectorized;
    the sums over modes may be reassociated, identically at every call)."""
    q = w0.shape[0]
    ny = y_out.shape[1]
    ne = reg_idx.shape[0]
    s = soa[r]
    zr = work[0]
    zi = work[1]
    cr = work[2]  # constant forcing increment dt phi1 g0 + dt^2 phi2 g1
    ci = work[3]
    dr = work[4]  # ramp increment per unit tau: dt phi1 g1
    di = work[5]
    ramp = False
    for j in range(nm):
        zr[j] = zs[j].real
        zi[j] = zs[j].imag
        p1r = s[SOA_P1, j]
        p1i = s[SOA_P1 + 1, j]
        p2r = s[SOA_P2, j]
        p2i = s[SOA_P2 + 1, j]
        a0 = g0[j]
        a1 = g1[j]
        if a1 != 0.0:
            ramp = True
        cr[j] = p1r * a0.real - p1i * a0.imag + p2r * a1.real - p2i * a1.imag
        ci[j] = p1r * a0.imag + p1i * a0.real + p2r * a1.imag + p2i * a1.real
        dr[j] = p1r * a1.real - p1i * a1.imag
        di[j] = p1r * a1.imag + p1i * a1.real
    er = s[SOA_ES]
    ei = s[SOA_ES + 1]
    tau_k = tt[k_start - 1] - t_c
    for k in range(k_start, k_end):
        if ramp:
            for j in range(nm):
                a = er[j] * zr[j] - ei[j] * zi[j] + cr[j] + dr[j] * tau_k
                b = er[j] * zi[j] + ei[j] * zr[j] + ci[j] + di[j] * tau_k
                zr[j] = a
                zi[j] = b
        else:
            for j in range(nm):
                a = er[j] * zr[j] - ei[j] * zi[j] + cr[j]
                b = er[j] * zi[j] + ei[j] * zr[j] + ci[j]
                zr[j] = a
                zi[j] = b
        tau_k = tt[k] - t_c
        for o in range(ny):
            row_r = s[SOA_ROWS + 2 * o]
            row_i = s[SOA_ROWS + 2 * o + 1]
            acc = 0.0
            for j in range(nm):
                acc += row_r[j] * zr[j] - row_i[j] * zi[j]
            acc += ey_r[r, o]
            for c in range(q):
                acc += dy_r[r, o, c] * (w0[c] + w1[c] * tau_k)
            y_out[k, o] = acc
        for e in range(ne):
            row_r = s[SOA_ROWS + 2 * (ny + e)]
            row_i = s[SOA_ROWS + 2 * (ny + e) + 1]
            acc = 0.0
            for j in range(nm):
                acc += row_r[j] * zr[j] - row_i[j] * zi[j]
            for c in range(q):
                acc += d_s[e, c] * (w0[c] + w1[c] * tau_k)
            f_out[k, e] = kk_r[r, e] * acc + u0_r[r, e]
            r_out[k, e] = reg_idx[e]
    for j in range(nm):
        zs[j] = complex(zr[j], zi[j])
