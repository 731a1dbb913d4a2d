"""The p-k eigenproblem at one airspeed and its per-mode iteration: the interpolation of the
tabulated Q(ik) in k (:class:`_Aero`, cubic or linear), the eigenproblem at a given reduced
frequency (:class:`_Problem`), the fixed-point/secant iteration of one mode (:func:`_iterate`)
and all modes at one speed, including modes on the real axis and the rule that no two modes
own one root (:func:`_step`, :func:`_resolve_shared_roots`). Equations in
:mod:`aeroservo.analysis.pk`."""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
from scipy.interpolate import CubicSpline, make_interp_spline
from scipy.optimize import linear_sum_assignment

from aeroservo.analysis.pk.options import PK, BoolArray, ComplexArray, FloatArray, IntArray

# records keep the name of the module before the split (a package now)
logger = logging.getLogger(__package__)


#: Below this fraction of the largest tabulated k, Q_I(k)/k is replaced by its limit Q_I'(0).
_K_SMALL_REL = 1e-7
#: Roots with |Im s| below this fraction of the largest |s| count as real.
_REAL_RTOL = 1e-12
#: Two modes' converged roots are the same root when they differ by less than this fraction
#: of the largest root modulus at the speed ...
_SAME_ROOT_RTOL = 1e-6
#: ... and their modal vectors are parallel (modal assurance criterion above this).
_SAME_VECTOR_MAC = 0.999


def mac(a: ComplexArray, b: ComplexArray) -> float:
    """Modal assurance criterion :math:`|a^H b|^2 / (|a|^2 |b|^2)` of two complex vectors
    (1 for parallel vectors, 0 for orthogonal ones; Allemang & Brown 1982)."""
    den = float(np.vdot(a, a).real * np.vdot(b, b).real)
    return float(abs(np.vdot(a, b)) ** 2 / den) if den > 0.0 else 0.0


class _Aero:
    """Interpolation of tabulated Q(ik) in k, real and imaginary parts: cubic splines
    (``"cubic"``, not-a-knot) or piecewise linear (``"linear"``); both extrapolate their end
    pieces outside the table."""

    def __init__(self, k: FloatArray, Q: ComplexArray, interpolation: str = "cubic") -> None:
        self.k_min = float(k[0])
        self.k_max = float(k[-1])
        if interpolation == "linear":
            self.re = make_interp_spline(k, Q.real, k=1, axis=0)
            self.im = make_interp_spline(k, Q.imag, k=1, axis=0)
        else:
            self.re = CubicSpline(k, Q.real, axis=0)
            self.im = CubicSpline(k, Q.imag, axis=0)
        self.im0 = self.im(0.0)
        self.dim0 = self.im(0.0, 1)
        self.k_small = _K_SMALL_REL * self.k_max

    def outside(self, k: float) -> bool:
        slack = 1e-12 * self.k_max
        return k < self.k_min - slack or k > self.k_max + slack

    def complex(self, k: float) -> ComplexArray:
        return self.re(k) + 1j * self.im(k)

    def split(self, k: float) -> tuple[FloatArray, FloatArray]:
        """(Q_R(k), Q_I(k)/k), with the limit Q_I'(0) for k -> 0."""
        qi_over_k = self.dim0 if k < self.k_small else (self.im(k) - self.im0) / k
        return self.re(k), qi_over_k


@dataclass
class _Problem:
    """The p-k eigenproblem at one airspeed."""

    m_inv: FloatArray
    b: FloatArray
    k_mat: FloatArray
    aero: _Aero
    form: str
    speed: float
    q: float
    length: float
    n_solves: int = 0
    #: the solutions by (k, vectors): the iterations of the modes at one speed ask for the
    #: same k again (about a quarter of the solves of the demo's p-k check); the solver is
    #: deterministic, so a repeated k gets the same (read-only) arrays
    _solved: dict = field(default_factory=dict, repr=False)

    def solve(self, k: float, vectors: bool = True) -> tuple[ComplexArray, ComplexArray | None]:
        """Roots s (1/s) and unit modal vectors (n, 2n) of the eigenproblem at reduced
        frequency k; ``vectors=False``: the roots only (LAPACK without eigenvectors, about
        half the cost) and None. The arrays are read-only (they are kept for a repeated k);
        ``n_solves`` counts the eigenproblems solved."""
        key = (float(k), bool(vectors))
        hit = self._solved.get(key)
        if hit is None:
            hit = self._solve(float(k), bool(vectors))
            for a in hit:
                if a is not None:
                    a.setflags(write=False)
            self._solved[key] = hit
        return hit

    def _solve(self, k: float, vectors: bool) -> tuple[ComplexArray, ComplexArray | None]:
        self.n_solves += 1
        n = self.k_mat.shape[0]
        if self.form == "british" or k == 0.0:
            qr, qi_k = self.aero.split(k)
            if self.form == "hassig":  # k = 0: the real steady problem
                qi_k = np.zeros_like(qr)
            k_eff = self.k_mat - self.q * qr
            b_eff = self.b - self.q * self.length / self.speed * qi_k
        else:
            k_eff = self.k_mat - self.q * self.aero.complex(k)
            b_eff = self.b
        a = np.zeros((2 * n, 2 * n), dtype=np.result_type(k_eff, b_eff))
        a[:n, n:] = np.eye(n)
        a[n:, :n] = -self.m_inv @ k_eff
        a[n:, n:] = -self.m_inv @ b_eff
        if not vectors:
            return scipy.linalg.eigvals(a, check_finite=False).astype(np.complex128), None
        w, v = scipy.linalg.eig(a, check_finite=False)
        xi = v[:n]
        norms = np.linalg.norm(xi, axis=0)
        xi = xi / np.where(norms > 0.0, norms, 1.0)
        return w.astype(np.complex128), xi.astype(np.complex128)

    def reduced(self, s: complex) -> float:
        return s.imag * self.length / self.speed


@dataclass
class _ModeSolution:
    root: complex
    vector: ComplexArray
    k: float
    converged: bool
    collapsed: bool
    iterations: int


def _iterate(prob: _Problem, s_guess: complex, k0: float, opts: PK) -> _ModeSolution:
    """Iterate one mode's root to k = Im(s) L / V (fixed point with secant acceleration).

    The iterations need the roots only; the modal vector comes from one more solve, with
    eigenvectors, at the last k solved (the root returned is that solve's, chosen as in the
    iteration)."""
    k = max(float(k0), 0.0)
    s_ref = s_guess
    k_prev = h_prev = None
    atol = 1e-13 * max(prob.aero.k_max, 1.0)

    def pick(w: ComplexArray, near: complex) -> tuple[int, float]:
        scale = float(np.abs(w).max())
        upper = np.flatnonzero(w.imag >= -_REAL_RTOL * scale)
        return int(upper[np.argmin(np.abs(w[upper] - near))]), scale

    def with_vector(k_solved: float, near: complex) -> tuple[complex, ComplexArray]:
        w, x = prob.solve(k_solved)
        j, _ = pick(w, near)
        return complex(w[j]), x[:, j]

    k_solved, near = k, s_ref
    for it in range(1, opts.max_iterations + 1):
        w, _ = prob.solve(k, vectors=False)
        k_solved, near = k, s_ref
        j, scale = pick(w, near)
        root = complex(w[j])
        is_real = abs(root.imag) <= _REAL_RTOL * scale
        g = 0.0 if is_real else max(prob.reduced(root), 0.0)
        h = g - k
        if abs(h) <= opts.rtol * max(k, g) + atol:
            return _ModeSolution(*with_vector(k, near), k, True, is_real and k == 0.0, it)
        s_ref = root
        if g == 0.0:
            k_next = 0.0
        elif k_prev is not None and h != h_prev:
            k_next = k - h * (k - k_prev) / (h - h_prev)
            if not (0.0 < k_next < 2.0 * max(k, g) + atol):
                k_next = g
        else:
            k_next = g
        k_prev, h_prev = k, h
        k = k_next
    return _ModeSolution(*with_vector(k_solved, near), k, False, False, opts.max_iterations)


@dataclass
class _Step:
    cols: ComplexArray  # (2n,)
    vecs: ComplexArray  # (n, 2n)
    real: BoolArray  # (n,)
    k: FloatArray
    converged: BoolArray
    iterations: IntArray
    #: (n,) index of the mode whose root a mode could not be separated from, else -1
    shared_with: IntArray


def _step(
    prob: _Problem,
    pred: ComplexArray,
    was_real: BoolArray,
    opts: PK,
    ref: ComplexArray | None = None,
    omega: FloatArray | None = None,
) -> _Step:
    """All modes at one speed, from predicted roots ``pred`` (2n,) and last real flags.

    ``ref`` (n, n): each mode's reference modal vector (column j: mode j's vector at the
    previous speed, or its structural mode shape), used to decide which mode owns a root
    that several converged on; ``omega`` (n,): the structural frequencies, rad/s, one of the
    restarts of a mode that lost a shared root (:func:`_resolve_shared_roots`)."""
    n = was_real.size
    cols = np.zeros(2 * n, dtype=np.complex128)
    vecs = np.zeros((n, 2 * n), dtype=np.complex128)
    real = was_real.copy()
    kk = np.zeros(n)
    conv = np.ones(n, dtype=bool)
    iters = np.zeros(n, dtype=np.int64)
    seeds: dict[int, complex] = {}

    def oscillate(j: int, s0: complex) -> None:
        guess = complex(s0.real, abs(s0.imag))
        sol = _iterate(prob, guess, prob.reduced(guess), opts)
        iters[j] += sol.iterations
        if sol.collapsed:
            real[j] = True
            seeds[j] = sol.root
            return
        real[j] = False
        cols[2 * j], cols[2 * j + 1] = sol.root, np.conj(sol.root)
        vecs[:, 2 * j], vecs[:, 2 * j + 1] = sol.vector, np.conj(sol.vector)
        kk[j] = sol.k
        conv[j] = sol.converged

    for j in range(n):
        if not was_real[j]:
            oscillate(j, pred[2 * j])

    if np.any(real):
        w0, x0 = prob.solve(0.0)
        scale = float(np.abs(w0).max())
        is_real = np.abs(w0.imag) <= _REAL_RTOL * scale
        modes = [j for j in range(n) if real[j]]
        rows = []
        for j in modes:
            if j in seeds:  # just collapsed onto the real axis at this speed
                rows += [seeds[j], seeds[j]]
            else:
                rows += [pred[2 * j], pred[2 * j + 1]]
        target = np.array(rows)
        cand = np.flatnonzero(is_real)
        if cand.size < target.size:  # some real pairs recombined: allow complex candidates
            cand = np.arange(w0.size)
        cost = np.abs(target[:, None] - w0[cand][None, :])
        r_idx, c_idx = linear_sum_assignment(cost)
        assigned = np.full(target.size, -1)
        assigned[r_idx] = cand[c_idx]
        for i, j in enumerate(modes):
            a, b = assigned[2 * i], assigned[2 * i + 1]
            iters[j] += 1
            if is_real[a] and is_real[b]:
                cols[2 * j], cols[2 * j + 1] = w0[a], w0[b]
                vecs[:, 2 * j], vecs[:, 2 * j + 1] = x0[:, a], x0[:, b]
                kk[j] = 0.0
                real[j] = True
                conv[j] = True
                continue
            # the pair left the real axis: back to an oscillatory root
            start = w0[a] if not is_real[a] else w0[b]
            oscillate(j, complex(start))
            if real[j]:  # collapsed again: keep the nearest real roots, flag it
                logger.debug(
                    "p-k: mode %d at V = %g m/s alternates between real and complex roots",
                    j + 1,
                    prob.speed,
                )
                pool = np.flatnonzero(is_real) if np.count_nonzero(is_real) >= 2 else None
                pool = np.arange(w0.size) if pool is None else pool
                lo, hi = pool[np.argsort(np.abs(w0[pool] - seeds[j]))[:2]]
                cols[2 * j], cols[2 * j + 1] = w0[lo], w0[hi]
                vecs[:, 2 * j], vecs[:, 2 * j + 1] = x0[:, lo], x0[:, hi]
                kk[j] = 0.0
                conv[j] = False

    st = _Step(cols, vecs, real, kk, conv, iters, np.full(n, -1, dtype=np.int64))
    _resolve_shared_roots(prob, st, pred, opts, ref, omega)
    return st


def _same_root(st: _Step, i: int, j: int, scale: float) -> bool:
    """Whether oscillatory modes i and j converged on one root (root and vector)."""
    return (abs(st.cols[2 * i] - st.cols[2 * j]) <= _SAME_ROOT_RTOL * scale
            and mac(st.vecs[:, 2 * i], st.vecs[:, 2 * j]) >= _SAME_VECTOR_MAC)


def _resolve_shared_roots(
    prob: _Problem,
    st: _Step,
    pred: ComplexArray,
    opts: PK,
    ref: ComplexArray | None,
    omega: FloatArray | None,
) -> None:
    """No two modes own one root.

    Where several oscillatory modes converged on the same root (same root and parallel modal
    vectors), the root goes to the mode whose reference vector (``ref``) it matches best
    (largest modal assurance criterion; without references, the mode whose prediction is
    nearest). Each other mode is restarted: from every root of the eigenproblem at its
    predicted reduced frequency and at its structural frequency (``omega``), best-matching
    vector first, until an iteration converges on a root no other mode owns. A mode for which
    none does keeps the shared root with ``converged`` False and ``shared_with`` naming the
    owner (the sweep warns)."""
    n = st.real.size
    osc = [j for j in range(n) if not st.real[j]]
    if len(osc) < 2:
        return
    scale = float(max(np.abs(st.cols).max(), np.finfo(float).tiny))
    done: set[int] = set()
    for j in osc:
        if j in done:
            continue
        group = [i for i in osc if i not in done and (i == j or _same_root(st, i, j, scale))]
        done.update(group)
        if len(group) < 2:
            continue
        root = st.cols[2 * j]

        def affinity(i: int, root: complex = root) -> tuple[float, float]:
            m = mac(ref[:, i], st.vecs[:, 2 * i]) if ref is not None else 0.0
            return (m, -abs(complex(pred[2 * i]) - root))

        owner = max(group, key=affinity)
        for i in sorted(group, key=affinity, reverse=True):
            if i == owner:
                continue
            if not _restart(prob, st, i, pred, opts, ref, omega, scale):
                st.converged[i] = False
                st.shared_with[i] = owner
                logger.debug("p-k: mode %d at V = %g m/s shares the root of mode %d",
                             i + 1, prob.speed, owner + 1)


def _restart(
    prob: _Problem,
    st: _Step,
    j: int,
    pred: ComplexArray,
    opts: PK,
    ref: ComplexArray | None,
    omega: FloatArray | None,
    scale: float,
) -> bool:
    """Restart mode j's iteration from the roots of the eigenproblem at its predicted and its
    structural reduced frequency; keep the first converged root that no other mode owns."""
    n = st.real.size
    guess = complex(pred[2 * j])
    k_starts = [max(prob.reduced(complex(guess.real, abs(guess.imag))), 0.0)]
    if omega is not None and omega[j] > 0.0:
        k_starts.append(float(omega[j]) * prob.length / prob.speed)
    cands: list[tuple[float, float, complex]] = []
    for k0 in k_starts:
        w, x = prob.solve(k0)
        st.iterations[j] += 1
        big = float(np.abs(w).max())
        for c in np.flatnonzero(w.imag > _REAL_RTOL * big):
            m = mac(ref[:, j], x[:, c]) if ref is not None else 0.0
            cands.append((m, -abs(complex(w[c]) - guess), complex(w[c])))
    cands.sort(key=lambda c: (c[0], c[1]), reverse=True)
    others = [i for i in range(n) if i != j and not st.real[i]]
    tried: list[complex] = []
    for _, _, s0 in cands:
        if any(abs(s0 - t) <= _SAME_ROOT_RTOL * scale for t in tried):
            continue
        tried.append(s0)
        sol = _iterate(prob, s0, prob.reduced(s0), opts)
        st.iterations[j] += sol.iterations
        if not sol.converged or sol.collapsed:
            continue
        taken = any(abs(sol.root - st.cols[2 * i]) <= _SAME_ROOT_RTOL * scale
                    and mac(sol.vector, st.vecs[:, 2 * i]) >= _SAME_VECTOR_MAC
                    for i in others)
        if taken:
            continue
        st.cols[2 * j], st.cols[2 * j + 1] = sol.root, np.conj(sol.root)
        st.vecs[:, 2 * j], st.vecs[:, 2 * j + 1] = sol.vector, np.conj(sol.vector)
        st.k[j] = sol.k
        st.converged[j] = True
        return True
    return False
