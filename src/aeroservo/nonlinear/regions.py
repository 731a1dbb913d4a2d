"""Propagation in one region combination (every element in one region: a linear,
time-invariant closed loop): the exact modal solution with its phi functions
(:class:`_ModalRegion`) or the dense augmented matrix exponential where the eigenvectors are
ill-conditioned (:class:`_DenseRegion`), and the signals' derivative bounds that certify switch
detection. The mathematics is in :mod:`aeroservo.nonlinear.simulate`."""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg

_OMEGA_H = 0.5  # |Im lambda| h of the detection grid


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
