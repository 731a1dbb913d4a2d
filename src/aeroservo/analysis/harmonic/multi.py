"""Harmonic balance with several harmonics (:func:`multi_harmonic_balance`,
:class:`MultiHarmonicSolution`): the describing-function balance of
:mod:`~aeroservo.analysis.harmonic.solve` extended to the harmonics 1..K of the cycle, for
waveforms far from a sine (a flap bouncing across its free play).

Equations
---------
Element ``j`` sees :math:`s_j(\\theta) = b_j + \\operatorname{Re}\\sum_{k=1}^{K} S_{jk}
e^{ik\\theta}`, :math:`\\theta = \\omega t`, and returns :math:`u_j = f_j(s_j)`, whose mean
and harmonics :math:`U_{j0}, U_{jk}` are computed by the alternating frequency-time method
(Cameron & Griffin, J. Appl. Mech. 56, 1989): :math:`s_j` sampled at :math:`N` equally spaced
:math:`\\theta`, :math:`u_j = f_j(s_j)` there, :math:`U_{jk} = (2/N)\\sum u_j e^{-ik\\theta}`
(trapezoidal rule; its error decays as :math:`N^{-2}` across the kinks of :math:`f_j`:
:data:`SAMPLES` per harmonic make it about 1e-6 of the force). The plant closes the loop
harmonic by harmonic,

.. math::

    S_k = H(k\\omega)\\,U_k \\quad (k = 1 \\dots K), \\qquad b = H_0 U_0 + \\bar s ,

with, as for one harmonic, :math:`S = a_r Z`, :math:`Z_{r1} = 1` (the phase of the first
harmonic of the reference element fixed, the balance divided by :math:`a_r`): unknowns
:math:`\\omega`, :math:`a_r`, the other :math:`Z_{jk}` (real and imaginary parts) and
:math:`b`, :math:`(2K + 1)n` of them for as many equations. The Jacobian is analytic for
the sampled problem: :math:`\\partial u_j/\\partial s_j = f_j'(s_j)` (the region's slope) at
the samples, transformed like :math:`u_j`. Newton starts from a one-harmonic solution.

The stability criterion of :mod:`~aeroservo.analysis.harmonic.solve` carries over: with
:math:`i\\omega \\to \\lambda = \\sigma + i\\omega`, harmonic :math:`k` sees
:math:`H(k\\lambda)`, and :math:`\\partial R_k/\\partial\\sigma = -i\\,\\partial R_k/
\\partial\\omega` for every harmonic row (the mean rows depend on neither).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

from aeroservo.analysis.harmonic.plant import HarmonicPlant
from aeroservo.analysis.harmonic.solve import HarmonicSolution, _check_plant, damped_newton
from aeroservo.errors import ModelError

__all__ = ["SAMPLES", "MultiHarmonicSolution", "multi_harmonic_balance"]

log = logging.getLogger(__name__)

#: time samples per harmonic of the alternating frequency-time transform (at least 256)
SAMPLES = 256


@dataclass(frozen=True)
class MultiHarmonicSolution:
    """A limit cycle by harmonic balance with harmonics 1..K.

    Attributes
    ----------
    frequency_hz : fundamental frequency, Hz.
    harmonics : K.
    coefficients : complex (n, K), S_jk (units of s_j): s_j = b_j + Re sum S_jk e^{ik w t},
        the reference element's first harmonic real.
    offsets : b_j.
    elements : element labels.
    reference : index of the reference element.
    outputs : names of the recovered outputs; output_coefficients complex (m, K) and
        output_means (m,) likewise.
    residual, converged, iterations, jacobian, growth_rate : as
        :class:`~aeroservo.analysis.harmonic.HarmonicSolution`.
    samples : N of the transform.
    """

    frequency_hz: float
    harmonics: int
    coefficients: np.ndarray = field(repr=False)
    offsets: tuple[float, ...]
    elements: tuple[str, ...]
    reference: int
    outputs: tuple[str, ...]
    output_coefficients: np.ndarray = field(repr=False)
    output_means: tuple[float, ...]
    residual: float
    converged: bool
    iterations: int
    jacobian: np.ndarray = field(repr=False)
    growth_rate: float
    samples: int

    @property
    def omega(self) -> float:
        return 2.0 * math.pi * self.frequency_hz

    @property
    def amplitudes(self) -> tuple[float, ...]:
        """First-harmonic amplitudes |S_j1|."""
        return tuple(float(abs(c)) for c in self.coefficients[:, 0])

    @property
    def phases(self) -> tuple[float, ...]:
        """First-harmonic phases arg S_j1 (rad)."""
        return tuple(float(np.angle(c)) for c in self.coefficients[:, 0])

    @property
    def stable(self) -> bool:
        return bool(self.growth_rate < 0.0)

    def output(self, name: str) -> tuple[float, float, float]:
        """(first-harmonic amplitude, phase rad, mean) of the output ``name``."""
        if name not in self.outputs:
            raise ModelError(f"harmonic solution: no output named {name!r} (known: "
                             f"{list(self.outputs)})")
        i = self.outputs.index(name)
        c = self.output_coefficients[i, 0]
        return float(abs(c)), float(np.angle(c)), self.output_means[i]

    def waveform(self, element: int, theta: np.ndarray) -> np.ndarray:
        """s_j at the phases ``theta`` (rad)."""
        k = np.arange(1, self.harmonics + 1)
        th = np.asarray(theta, dtype=float)
        return self.offsets[element] + np.real(
            np.exp(1j * np.multiply.outer(th, k)) @ self.coefficients[element])


@dataclass(frozen=True)
class _Multi:
    n: int
    r: int
    kk: int
    samples: int

    @property
    def pairs(self) -> list[tuple[int, int]]:
        """(element, harmonic index) of the complex unknowns Z (all but (r, 0))."""
        return [(j, k) for k in range(self.kk) for j in range(self.n) if (j, k) != (self.r, 0)]

    def unpack(self, x: np.ndarray) -> tuple[float, float, np.ndarray, np.ndarray]:
        z = np.zeros((self.n, self.kk), dtype=complex)
        z[self.r, 0] = 1.0
        for i, (j, k) in enumerate(self.pairs):
            z[j, k] = x[2 + 2 * i] + 1j * x[3 + 2 * i]
        nb = 2 + 2 * len(self.pairs)
        return float(x[0]), float(x[1]), z, np.asarray(x[nb:nb + self.n], float)

    def pack(self, omega: float, a_ref: float, z: np.ndarray, b: np.ndarray) -> np.ndarray:
        x = [omega, a_ref]
        for j, k in self.pairs:
            x += [z[j, k].real, z[j, k].imag]
        return np.array([*x, *np.asarray(b, float)])


def _evaluate(plant: HarmonicPlant, lay: _Multi, x: np.ndarray, scale: float, h0: np.ndarray,
              s_bar: np.ndarray, dh_cache: dict | None = None, *, jacobian: bool = True
              ) -> tuple[np.ndarray, np.ndarray | None, dict]:
    n, kk, nt = lay.n, lay.kk, lay.samples
    omega, a_ref, z, b = lay.unpack(x)
    if not (omega > 0.0 and a_ref > 0.0):
        raise ModelError(f"harmonic balance: omega = {omega} rad/s, a = {a_ref} out of range")
    theta = 2.0 * math.pi * np.arange(nt) / nt
    ks = np.arange(1, kk + 1)
    e = np.exp(1j * np.outer(theta, ks))                  # (N, K)
    wave = np.real(e @ z.T)                               # (N, n): s - b over a_r
    s = b[None, :] + a_ref * wave
    u = np.empty_like(s)
    slope = np.empty_like(s)
    for j, el in enumerate(plant.elements):
        bps = np.asarray(el.breakpoints, float)
        reg = np.searchsorted(bps, s[:, j], side="right")
        sl = np.asarray(el.slopes, float)[reg]
        u[:, j] = sl * s[:, j] + np.asarray(el.values, float)[reg]
        slope[:, j] = sl
    fwd = 2.0 / nt * np.conj(e).T                         # (K, N): U_k = fwd @ u
    uk = fwd @ u                                          # (K, n)
    u0 = u.mean(axis=0)
    hs = [np.asarray(plant.harmonic((k + 1) * omega), dtype=complex) for k in range(kk)]
    rc = np.array([z[:, k] - hs[k] @ uk[k] / a_ref for k in range(kk)])     # (K, n)
    rm = (b - h0 @ u0 - s_bar) / scale
    res = np.concatenate([*(np.concatenate([r.real, r.imag]) for r in rc), rm])
    info = {"omega": omega, "a_ref": a_ref, "z": z, "b": b, "uk": uk, "u0": u0}
    if not jacobian:
        return res, None, info
    from aeroservo.analysis.harmonic.solve import harmonic_derivative

    dhs = [harmonic_derivative(plant, (k + 1) * omega) for k in range(kk)]
    cols = []

    def column(du_k: np.ndarray, du_0: np.ndarray, dz: np.ndarray | None = None,
               extra: np.ndarray | None = None) -> np.ndarray:
        # du_k (K, n): dU_k; du_0 (n,): dU_0; dz (K, n): d Z directly; extra (K, n) added
        blocks = []
        for k in range(kk):
            c = -hs[k] @ du_k[k] / a_ref
            if dz is not None:
                c = c + dz[k]
            if extra is not None:
                c = c + extra[k]
            blocks.append(np.concatenate([c.real, c.imag]))
        return np.concatenate([*blocks, -h0 @ du_0 / scale])

    # omega: only H(k omega) moves
    cols.append(np.concatenate([
        *(np.concatenate([(-(k + 1) * dhs[k] @ uk[k] / a_ref).real,
                          (-(k + 1) * dhs[k] @ uk[k] / a_ref).imag]) for k in range(kk)),
        np.zeros(n)]))
    # a_ref: ds = wave; and the 1/a_ref of the balance
    du = slope * wave
    cols.append(column(fwd @ du, du.mean(axis=0),
                       extra=np.array([hs[k] @ uk[k] / a_ref ** 2 for k in range(kk)])))
    # Z_jk: ds_j = a_ref Re(dZ e^{ik theta})
    for j, k in lay.pairs:
        for unit in (1.0, 1j):
            ds = np.zeros_like(s)
            ds[:, j] = a_ref * np.real(unit * e[:, k])
            du = slope * ds
            dz = np.zeros((kk, n), dtype=complex)
            dz[k, j] = unit
            cols.append(column(fwd @ du, du.mean(axis=0), dz=dz))
    # b_j
    for j in range(n):
        du = np.zeros_like(s)
        du[:, j] = slope[:, j]
        col = column(fwd @ du, du.mean(axis=0))
        col[2 * n * kk + j] += 1.0 / scale
        cols.append(col)
    return res, np.array(cols).T, info


def _growth(jac: np.ndarray, n: int, kk: int, a_ref: float) -> float:
    nc = 2 * n * kk
    d_omega = jac[:, 0]
    ds = np.zeros(jac.shape[0])
    for k in range(kk):
        re = d_omega[2 * n * k:2 * n * k + n]
        im = d_omega[2 * n * k + n:2 * n * (k + 1)]
        c = -1j * (re + 1j * im)
        ds[2 * n * k:2 * n * k + n] = c.real
        ds[2 * n * k + n:2 * n * (k + 1)] = c.imag
    ds[nc:] = 0.0
    js = jac.copy()
    js[:, 1] = ds
    try:
        dy = np.linalg.solve(js, -jac[:, 1])
    except np.linalg.LinAlgError:
        return math.nan
    return float(a_ref * dy[1])


def multi_harmonic_balance(plant: HarmonicPlant, start: HarmonicSolution, *, harmonics: int,
                           coefficients: np.ndarray | None = None,
                           offsets: np.ndarray | None = None,
                           samples: int | None = None, tol: float = 1e-10,
                           max_iter: int = 40, case: str = "") -> MultiHarmonicSolution:
    """The limit cycle with harmonics 1..``harmonics`` (module notes), by Newton's method
    from the one-harmonic solution ``start`` (:func:`~aeroservo.analysis.harmonic.
    harmonic_balance` on the same plant), the higher harmonics starting at 0.

    Parameters
    ----------
    plant : the linear part.
    start : a one-harmonic solution of ``plant``.
    harmonics : K >= 1.
    coefficients : initial S_jk, complex (n, K) (default: the start's first harmonics, the
        others 0), e.g. to seed an asymmetric cycle with a second harmonic; the reference's
        first harmonic is made real by a time shift.
    offsets : initial b_j (default the start's).
    samples : N of the transform (default max(256, :data:`SAMPLES` K), a power of two).
    tol, max_iter, case : as :func:`~aeroservo.analysis.harmonic.harmonic_balance`.
    """
    h0, s_bar, n = _check_plant(plant)
    where = f" ({case})" if case else ""
    kk = int(harmonics)
    if kk < 1 or kk > 64:
        raise ModelError(f"multi-harmonic balance{where}: harmonics must be 1..64, got "
                         f"{harmonics}")
    if len(start.elements) != n:
        raise ModelError(f"multi-harmonic balance{where}: the start has {len(start.elements)} "
                         f"elements, the plant {n}")
    nt = int(samples) if samples is not None else max(256, 2 ** math.ceil(
        math.log2(SAMPLES * kk)))
    if nt < 4 * kk:
        raise ModelError(f"multi-harmonic balance{where}: samples must be >= 4 x harmonics")
    lay = _Multi(n, start.reference, kk, nt)
    if coefficients is None:
        c0 = np.zeros((n, kk), dtype=complex)
        c0[:, 0] = np.array(start.amplitudes) * np.exp(1j * np.array(start.phases))
    else:
        c0 = np.asarray(coefficients, dtype=complex)
        if c0.shape != (n, kk) or not np.all(np.isfinite(c0)) or c0[lay.r, 0] == 0.0:
            raise ModelError(f"multi-harmonic balance{where}: coefficients must be finite, "
                             f"shape ({n}, {kk}), the reference's first harmonic not 0")
        # time shift: the reference's first harmonic real and positive
        shift = np.exp(-1j * np.angle(c0[lay.r, 0]) * np.arange(1, kk + 1))
        c0 = c0 * shift[None, :]
    b0 = np.array(start.offsets) if offsets is None else np.asarray(offsets, float)
    if b0.shape != (n,) or not np.all(np.isfinite(b0)):
        raise ModelError(f"multi-harmonic balance{where}: offsets must be {n} finite values")
    a_ref = float(abs(c0[lay.r, 0]))
    z = c0 / a_ref
    x = lay.pack(start.omega, a_ref, z, b0)
    scale = a_ref
    x, _, jac, info, norm, it = damped_newton(
        lambda xx, jacobian: _evaluate(plant, lay, xx, scale, h0, s_bar, jacobian=jacobian),
        x, tol=tol, max_iter=max_iter, what=f"multi-harmonic balance{where}")
    omega, a_r, z, b = info["omega"], info["a_ref"], info["z"], info["b"]
    coef = a_r * z
    outs = tuple(plant.outputs)
    if outs:
        g0, y_bar = plant.output_mean()
        oc = np.array([np.asarray(plant.output_harmonic((k + 1) * omega), complex)
                       .reshape(len(outs), n) @ info["uk"][k] for k in range(kk)]).T
        om = np.asarray(g0, float).reshape(len(outs), n) @ info["u0"] + np.asarray(y_bar,
                                                                                    float)
    else:
        oc, om = np.zeros((0, kk), complex), np.zeros(0)
    log.debug("multi-harmonic balance%s: %d harmonics, %d iterations", where, kk, it)
    return MultiHarmonicSolution(
        frequency_hz=omega / (2.0 * math.pi), harmonics=kk, coefficients=coef,
        offsets=tuple(float(v) for v in b), elements=start.elements, reference=lay.r,
        outputs=outs, output_coefficients=oc, output_means=tuple(float(v) for v in om),
        residual=norm, converged=True, iterations=it, jacobian=jac,
        growth_rate=_growth(jac, n, kk, a_r), samples=nt)
