"""Harmonic balance of a :class:`~aeroservo.analysis.harmonic.HarmonicPlant` closed by its
elements: :func:`harmonic_balance` (Newton with the analytic Jacobian) and its result
:class:`HarmonicSolution`.

Equations
---------
Element ``j`` sees :math:`s_j = b_j + \\operatorname{Re}(S_j e^{i\\omega t})` and returns
(first harmonic and mean, :mod:`aeroservo.nonlinear.describing`)
:math:`U_{1,j} = N_j(a_j, b_j) S_j`, :math:`U_{0,j} = F_{0,j}(a_j, b_j)`,
:math:`a_j = |S_j|`. The plant closes the loop (:class:`HarmonicPlant`):

.. math::

    S = H(\\omega)\\,(N \\circ S), \\qquad b = H_0 F_0(a, b) + \\bar s .

The cycle is invariant under a time shift, so the phase of one *reference* element ``r``
is fixed: :math:`S = a_r z` with :math:`z_r = 1`; the unknowns are

.. math::

    x = (\\omega,\\; a_r,\\; \\operatorname{Re} z_j, \\operatorname{Im} z_j\\ (j \\ne r),
         \\; b_1 \\dots b_n),

:math:`3n` real unknowns for the :math:`3n` real equations

.. math::

    R_c = z - H(\\omega)(N \\circ z) = 0 \\;(2n), \\qquad
    R_m = [b - H_0 F_0 - \\bar s]/s_\\mathrm{ref} = 0 \\;(n),

(:math:`R_c` is the balance divided by :math:`a_r > 0`, so the trivial solution
:math:`a = 0` is not a root; :math:`s_\\mathrm{ref}` is the initial :math:`a_r`, a fixed
scale). The amplitude and phase of element ``j`` are :math:`a_r|z_j|` and
:math:`\\arg z_j`. Cartesian :math:`z_j` keep the equations smooth where an element's
amplitude vanishes: its phase is then undefined (reported 0, flagged in
:attr:`HarmonicSolution.stuck`). The Jacobian is analytic: the describing functions'
derivatives in :math:`a, b` and :math:`dH/d\\omega` (the plant's
``harmonic_derivative`` if it has one, otherwise central differences of :meth:`harmonic`
with Richardson extrapolation, relative error about :math:`10^{-10}`).

Stability
---------
Replace :math:`i\\omega` by :math:`\\lambda = \\sigma + i\\omega` in :math:`R_c` (the
quasi-linear system with the gains :math:`N_j` frozen has the eigenvalue :math:`\\lambda`;
on the cycle :math:`\\sigma = 0`). Hold the reference amplitude :math:`a_r` as a parameter
and solve for :math:`(\\sigma, \\omega, z, b)`: by the implicit-function theorem,

.. math::

    \\frac{d\\sigma}{d\\ln a_r} = -a_r\\,\\bigl[J_\\sigma^{-1}\\,\\partial R/\\partial a_r
    \\bigr]_\\sigma ,

with :math:`J_\\sigma` the Jacobian with the :math:`a_r` column replaced by
:math:`\\partial R/\\partial\\sigma`; since :math:`H` is analytic in :math:`\\lambda`,
:math:`\\partial R_c/\\partial\\sigma = -i\\,\\partial R_c/\\partial\\omega` (Cauchy-Riemann),
so only the harmonic-balance Jacobian is needed. A cycle is stable when a larger amplitude
damps the critical eigenvalue, :math:`d\\sigma/d\\ln a_r < 0`, and unstable when it
destabilises it. For one element this is Loeb's criterion (Loeb 1956; Gelb & Vander Velde
1968, sec. 2.7; Atherton, *Nonlinear Control Engineering*, 1975, ch. 6); for several it is
its generalisation along the branch of quasi-linear solutions with the other amplitudes,
phases and offsets free (the quasi-static amplitude dynamics of the Krylov-Bogoliubov
averaging, one amplitude perturbed at a time). It is a first-harmonic criterion: the time
simulation is the final word (tests confirm it there).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from aeroservo.analysis.harmonic.plant import HarmonicPlant
from aeroservo.errors import ModelError
from aeroservo.nonlinear.describing import describing_function

__all__ = ["HarmonicSolution", "harmonic_balance", "harmonic_derivative"]

log = logging.getLogger(__name__)

#: relative amplitude below which an element counts as stuck (phase undefined)
STUCK = 1e-9


def harmonic_derivative(plant: HarmonicPlant, omega: float, *, outputs: bool = False
                        ) -> np.ndarray:
    """dH/domega of ``plant`` (or dG/domega with ``outputs``): the plant's own
    ``harmonic_derivative`` / ``output_harmonic_derivative`` if it has one, otherwise central
    differences with one Richardson step, :math:`(4D(h/2) - D(h))/3`, :math:`h = 10^{-4}
    \\omega` (truncation error :math:`O(h^4)`)."""
    name = "output_harmonic_derivative" if outputs else "harmonic_derivative"
    own = getattr(plant, name, None)
    if callable(own):
        return np.asarray(own(omega), dtype=complex)
    f = plant.output_harmonic if outputs else plant.harmonic
    h = 1e-4 * omega

    def central(step: float) -> np.ndarray:
        return (np.asarray(f(omega + step)) - np.asarray(f(omega - step))) / (2.0 * step)

    return (4.0 * central(0.5 * h) - central(h)) / 3.0


@dataclass(frozen=True)
class HarmonicSolution:
    """A first-harmonic limit cycle of a plant closed by its elements.

    Signals: element ``j``'s controlling signal is
    :math:`s_j = b_j + a_j\\cos(\\omega t + \\phi_j)`; an output :math:`y = \\bar y +
    A_y\\cos(\\omega t + \\phi_y)`, phases relative to the reference element
    (:math:`\\phi_r = 0`).

    Attributes
    ----------
    frequency_hz : cycle frequency, Hz.
    amplitudes, phases, offsets : a_j (units of s_j), phi_j (rad), b_j, per element.
    elements : the elements' labels (``"output -> input"``), in the plant's order.
    reference : index of the element whose phase is fixed at 0.
    stuck : elements with a vanishing amplitude (a_j < 1e-9 max a): phase undefined, set 0.
    gains : the describing-function gains N_j (force per unit s).
    forces_mean, forces_first : U_0 (real) and U_1 (complex) of the element forces.
    outputs : names of the recovered outputs; output_amplitudes, output_phases,
        output_means their A_y, phi_y, y_bar.
    residual : max norm of the scaled residual (:mod:`~aeroservo.analysis.harmonic.solve`).
    converged : Newton met the tolerance.
    iterations : Newton iterations taken.
    unknowns : names of the unknowns (columns of ``jacobian``).
    jacobian : dR/dx at the solution, (3n, 3n).
    mean_scale : s_ref, the scale dividing the mean equations (their rows of ``jacobian``).
    growth_rate : d sigma / d ln a_r (1/s): < 0 stable, > 0 unstable (module notes).
    """

    frequency_hz: float
    amplitudes: tuple[float, ...]
    phases: tuple[float, ...]
    offsets: tuple[float, ...]
    elements: tuple[str, ...]
    reference: int
    stuck: tuple[bool, ...]
    gains: tuple[float, ...]
    forces_mean: tuple[float, ...]
    forces_first: tuple[complex, ...]
    outputs: tuple[str, ...]
    output_amplitudes: tuple[float, ...]
    output_phases: tuple[float, ...]
    output_means: tuple[float, ...]
    residual: float
    converged: bool
    iterations: int
    unknowns: tuple[str, ...]
    jacobian: np.ndarray = field(repr=False)
    mean_scale: float = 1.0
    growth_rate: float = math.nan

    @property
    def omega(self) -> float:
        """Angular frequency, rad/s."""
        return 2.0 * math.pi * self.frequency_hz

    @property
    def stable(self) -> bool:
        """The cycle is stable by the describing-function criterion (growth_rate < 0)."""
        return bool(self.growth_rate < 0.0)

    def output(self, name: str) -> tuple[float, float, float]:
        """(amplitude, phase rad, mean) of the recovered output ``name``."""
        if name not in self.outputs:
            raise ModelError(f"harmonic solution: no output named {name!r} (known: "
                             f"{list(self.outputs)})")
        i = self.outputs.index(name)
        return self.output_amplitudes[i], self.output_phases[i], self.output_means[i]

    def element(self, name: str) -> tuple[float, float, float]:
        """(amplitude, phase rad, offset) of the element labelled ``name`` (or named by its
        output signal)."""
        for i, lab in enumerate(self.elements):
            if name in (lab, lab.split(" -> ")[0]):
                return self.amplitudes[i], self.phases[i], self.offsets[i]
        raise ModelError(f"harmonic solution: no element {name!r} (known: "
                         f"{list(self.elements)})")


# --------------------------------------------------------------------------------------------
# the system of equations


@dataclass(frozen=True)
class _Layout:
    """Positions of the unknowns in x for n elements and reference r."""

    n: int
    r: int

    @property
    def others(self) -> list[int]:
        return [j for j in range(self.n) if j != self.r]

    @property
    def size(self) -> int:
        return 3 * self.n

    def names(self, labels: Sequence[str]) -> tuple[str, ...]:
        out = ["omega", f"a[{labels[self.r]}]"]
        for j in self.others:
            out += [f"re z[{labels[j]}]", f"im z[{labels[j]}]"]
        return (*out, *(f"b[{labels[j]}]" for j in range(self.n)))

    def unpack(self, x: np.ndarray) -> tuple[float, float, np.ndarray, np.ndarray]:
        z = np.ones(self.n, dtype=complex)
        for k, j in enumerate(self.others):
            z[j] = x[2 + 2 * k] + 1j * x[3 + 2 * k]
        return float(x[0]), float(x[1]), z, np.asarray(x[2 + 2 * (self.n - 1):], float)

    def pack(self, omega: float, a_ref: float, z: np.ndarray, b: np.ndarray) -> np.ndarray:
        x = [omega, a_ref]
        for j in self.others:
            x += [z[j].real, z[j].imag]
        return np.array([*x, *np.asarray(b, float)])


def _evaluate(plant: HarmonicPlant, lay: _Layout, x: np.ndarray, scale: float,
              h0: np.ndarray, s_bar: np.ndarray, *, jacobian: bool = True,
              inverse: float = 0.0) -> tuple[np.ndarray, np.ndarray | None, dict]:
    """Residual R(x) (3n), its Jacobian (3n, 3n) and the intermediate quantities.

    ``inverse`` > 0 selects the inverse form of the balance,
    :math:`R_c = [H^{-1} z - N \\circ z]/\\mathrm{inverse}` (``inverse`` a stiffness
    scale): the same roots where H is invertible, better conditioned near a pole of H
    (elements carrying almost no force)."""
    n = lay.n
    omega, a_ref, z, b = lay.unpack(x)
    if not (omega > 0.0 and a_ref > 0.0):
        raise ModelError(f"harmonic balance: omega = {omega} rad/s, a = {a_ref} out of range")
    mag = np.abs(z)
    a = a_ref * mag
    dfs = [describing_function(e, a[j], b[j]) for j, e in enumerate(plant.elements)]
    gain = np.array([float(d.gain) for d in dfs])
    f0 = np.array([float(d.mean) for d in dfs])
    hw = np.asarray(plant.harmonic(omega), dtype=complex)
    v = gain * z
    if inverse > 0.0:
        try:
            hinv = np.linalg.inv(hw)
        except np.linalg.LinAlgError:
            raise ModelError(f"harmonic balance: H({omega} rad/s) is singular") from None
        rc = (hinv @ z - v) / inverse
    else:
        rc = z - hw @ v
    rm = (b - h0 @ f0 - s_bar) / scale
    res = np.concatenate([rc.real, rc.imag, rm])
    info = {"omega": omega, "a_ref": a_ref, "z": z, "b": b, "a": a, "gain": gain, "f0": f0,
            "H": hw}
    if not jacobian:
        return res, None, info
    g_a = np.array([float(d.gain_da) for d in dfs])
    g_b = np.array([float(d.gain_db) for d in dfs])
    f0_a = np.array([float(d.mean_da) for d in dfs])
    f0_b = np.array([float(d.mean_db) for d in dfs])
    dh = harmonic_derivative(plant, omega)
    if inverse > 0.0:
        # R_c = (H^-1 z - N z) / c: the map "apply H" becomes "-1/c", e_j becomes H^-1 e_j / c
        def apply(u: np.ndarray) -> np.ndarray:
            return u / inverse

        def unit_col(j: int, unit: complex) -> np.ndarray:
            return hinv[:, j] * unit / inverse

        d_omega = -(hinv @ dh @ hinv @ z) / inverse
    else:
        def apply(u: np.ndarray) -> np.ndarray:
            return hw @ u

        def unit_col(j: int, unit: complex) -> np.ndarray:
            e = np.zeros(n, dtype=complex)
            e[j] = unit
            return e

        d_omega = -dh @ v
    cols_c: list[np.ndarray] = []
    cols_m: list[np.ndarray] = []
    # omega
    cols_c.append(d_omega)
    cols_m.append(np.zeros(n))
    # a_ref: a_j = a_ref |z_j|
    cols_c.append(-apply(g_a * mag * z))
    cols_m.append(-h0 @ (f0_a * mag) / scale)
    # z_j = x + i y (j != r): d(N_j z_j) = N_j dz_j + z_j g_a a_ref d|z_j|
    safe = np.where(mag > 0.0, mag, 1.0)
    for j in lay.others:
        for unit, comp in ((1.0, z[j].real), (1j, z[j].imag)):
            dmag = comp / safe[j] if mag[j] > 0.0 else 0.0
            dv = np.zeros(n, dtype=complex)
            dv[j] = gain[j] * unit + z[j] * g_a[j] * a_ref * dmag
            cols_c.append(unit_col(j, unit) - apply(dv))
            cols_m.append(-h0[:, j] * f0_a[j] * a_ref * dmag / scale)
    # b_j
    for j in range(n):
        dv = np.zeros(n, dtype=complex)
        dv[j] = g_b[j] * z[j]
        cols_c.append(-apply(dv))
        dm = -h0[:, j] * f0_b[j]
        dm[j] += 1.0
        cols_m.append(dm / scale)
    cc = np.array(cols_c).T
    jac = np.vstack([cc.real, cc.imag, np.array(cols_m).T])
    info["dH"] = dh
    return res, jac, info


def _growth_rate(jac: np.ndarray, n: int, a_ref: float) -> float:
    """d sigma / d ln a_r from the Jacobian (module notes)."""
    d_omega = jac[:, 0]
    dc = d_omega[:n] + 1j * d_omega[n:2 * n]
    d_sigma = -1j * dc
    js = jac.copy()
    js[:, 1] = np.concatenate([d_sigma.real, d_sigma.imag, np.zeros(n)])
    try:
        dy = np.linalg.solve(js, -jac[:, 1])
    except np.linalg.LinAlgError:
        return math.nan
    return float(a_ref * dy[1])


def _check_plant(plant: HarmonicPlant) -> tuple[np.ndarray, np.ndarray, int]:
    els = tuple(plant.elements)
    n = len(els)
    if n == 0:
        raise ModelError("harmonic balance: the plant has no elements")
    h0, s_bar = plant.mean()
    h0 = np.asarray(h0, dtype=float).reshape(n, n)
    s_bar = np.asarray(s_bar, dtype=float).reshape(n)
    if not (np.all(np.isfinite(h0)) and np.all(np.isfinite(s_bar))):
        raise ModelError("harmonic balance: the plant's static gain or mean is not finite")
    return h0, s_bar, n


def harmonic_balance(plant: HarmonicPlant, *, frequency_hz: float,
                     amplitudes: Sequence[float], phases: Sequence[float] | None = None,
                     offsets: Sequence[float] | None = None, reference: int | None = None,
                     tol: float = 1e-11, max_iter: int = 60, case: str = ""
                     ) -> HarmonicSolution:
    """The limit cycle of ``plant`` closed by its elements nearest the given guess, by Newton's
    method on the harmonic-balance equations (module notes) with the analytic Jacobian and a
    backtracking line search.

    Parameters
    ----------
    plant : the linear part (:class:`~aeroservo.analysis.harmonic.HarmonicPlant`).
    frequency_hz : initial frequency, Hz (> 0).
    amplitudes : initial amplitudes a_j of the elements' controlling signals (>= 0, the
        reference's > 0).
    phases : initial phases phi_j, rad (default 0).
    offsets : initial mean offsets b_j (default: the plant's s_bar).
    reference : element whose phase is fixed (default the largest initial amplitude).
    tol : convergence tolerance on the scaled residual's max norm.
    max_iter : Newton iterations.
    case : a name for the messages (e.g. ``"conner1997 at 8.0 m/s"``).

    Raises
    ------
    ModelError
        bad guesses, or no convergence (naming ``case``, the last iterate and residual).
    """
    h0, s_bar, n = _check_plant(plant)
    labels = tuple(e.label for e in plant.elements)
    where = f" ({case})" if case else ""
    f = float(frequency_hz)
    if not (math.isfinite(f) and f > 0.0):
        raise ModelError(f"harmonic balance{where}: frequency_hz must be finite and > 0, "
                         f"got {frequency_hz}")
    amp = np.asarray(amplitudes, dtype=float).reshape(-1)
    ph = np.zeros(n) if phases is None else np.asarray(phases, dtype=float).reshape(-1)
    off = s_bar.copy() if offsets is None else np.asarray(offsets, dtype=float).reshape(-1)
    for what, arr in (("amplitudes", amp), ("phases", ph), ("offsets", off)):
        if arr.shape != (n,) or not np.all(np.isfinite(arr)):
            raise ModelError(f"harmonic balance{where}: {what} must be {n} finite values "
                             f"(one per element: {list(labels)}), got {arr.tolist()}")
    if np.any(amp < 0.0):
        raise ModelError(f"harmonic balance{where}: amplitudes must be >= 0, got "
                         f"{amp.tolist()}")
    r = int(np.argmax(amp)) if reference is None else int(reference)
    if not 0 <= r < n or amp[r] <= 0.0:
        raise ModelError(f"harmonic balance{where}: the reference element {r} needs an "
                         f"initial amplitude > 0, got {amp.tolist()}")
    lay = _Layout(n, r)
    z0 = amp * np.exp(1j * (ph - ph[r])) / amp[r]
    x = lay.pack(2.0 * math.pi * f, float(amp[r]), z0, off)
    scale = float(amp[r])
    return _newton(plant, lay, x, scale, h0, s_bar, labels, tol, max_iter, where)


def damped_newton(evaluate: Callable[[np.ndarray, bool], tuple], x: np.ndarray, *,
                  tol: float, max_iter: int, what: str,
                  describe: Callable[[np.ndarray], str] | None = None) -> tuple:
    """Newton's method on a residual whose first two unknowns (omega and a reference
    amplitude) stay positive, with step halving until the max-norm of the residual falls,
    as the one- and multi-harmonic balances use it.

    ``evaluate(x, jacobian)`` returns ``(residual, jacobian or None, info)`` and raises
    ModelError where the residual is not defined (a trial point there counts as worse).
    Returns ``(x, residual, jacobian, info, norm, iterations)`` at convergence (max-norm
    <= ``tol``); raises ModelError, ``what`` first and ``describe(x)`` after, for a singular
    Jacobian or no convergence within ``max_iter`` iterations."""
    res, jac, info = evaluate(x, True)
    norm = float(np.max(np.abs(res)))
    it = 0
    while norm > tol and it < max_iter:
        it += 1
        try:
            step = np.linalg.solve(jac, -res)
        except np.linalg.LinAlgError:
            detail = f" ({describe(x)})" if describe is not None else ""
            raise ModelError(f"{what}: singular Jacobian at iteration {it}{detail}") from None
        t = 1.0
        # keep omega and the reference amplitude positive
        for k in (0, 1):
            if x[k] + t * step[k] <= 0.0:
                t = min(t, 0.5 * x[k] / abs(step[k]))
        while True:
            xt = x + t * step
            try:
                nt = float(np.max(np.abs(evaluate(xt, False)[0])))
            except ModelError:
                nt = math.inf
            if nt < norm or t < 1e-6:
                break
            t *= 0.5
        if not math.isfinite(nt):
            break
        x = xt
        res, jac, info = evaluate(x, True)
        norm = float(np.max(np.abs(res)))
    if not norm <= tol:
        detail = f"; {describe(x)}" if describe is not None else ""
        raise ModelError(f"{what}: no convergence after {it} Newton iterations (residual "
                         f"{norm:.3g} > {tol:.1g}{detail})")
    return x, res, jac, info, norm, it


def _newton(plant: HarmonicPlant, lay: _Layout, x: np.ndarray, scale: float,
            h0: np.ndarray, s_bar: np.ndarray, labels: tuple[str, ...], tol: float,
            max_iter: int, where: str) -> HarmonicSolution:
    x, _, jac, info, norm, it = damped_newton(
        lambda xx, jacobian: _evaluate(plant, lay, xx, scale, h0, s_bar, jacobian=jacobian),
        x, tol=tol, max_iter=max_iter, what=f"harmonic balance{where}",
        describe=lambda xx: _describe(lay, xx))
    log.debug("harmonic balance%s: %d iterations, residual %.2e", where, it, norm)
    return _solution(plant, lay, x, jac, info, norm, it, labels, scale)


def _describe(lay: _Layout, x: np.ndarray) -> str:
    omega, a_ref, z, b = lay.unpack(x)
    return (f"last iterate {omega / (2 * math.pi):.5g} Hz, amplitudes "
            f"{[float(f'{v:.4g}') for v in a_ref * np.abs(z)]}, offsets "
            f"{[float(f'{v:.4g}') for v in b]}")


def _solution(plant: HarmonicPlant, lay: _Layout, x: np.ndarray, jac: np.ndarray, info: dict,
              norm: float, it: int, labels: tuple[str, ...], scale: float
              ) -> HarmonicSolution:
    omega, a_ref, z, b = info["omega"], info["a_ref"], info["z"], info["b"]
    a = info["a"]
    stuck = a <= STUCK * float(np.max(a))
    phases = np.where(stuck, 0.0, np.angle(z))
    u1 = info["gain"] * a_ref * z
    u0 = info["f0"]
    outs = tuple(plant.outputs)
    if outs:
        g = np.asarray(plant.output_harmonic(omega), dtype=complex).reshape(len(outs), lay.n)
        g0, y_bar = plant.output_mean()
        y1 = g @ u1
        y0 = np.asarray(g0, float).reshape(len(outs), lay.n) @ u0 + np.asarray(y_bar, float)
        o_amp, o_ph, o_mean = np.abs(y1), np.angle(y1), y0
    else:
        o_amp = o_ph = o_mean = np.zeros(0)
    return HarmonicSolution(
        frequency_hz=omega / (2.0 * math.pi),
        amplitudes=tuple(float(v) for v in a),
        phases=tuple(float(v) for v in phases),
        offsets=tuple(float(v) for v in b),
        elements=labels, reference=lay.r, stuck=tuple(bool(s) for s in stuck),
        gains=tuple(float(v) for v in info["gain"]),
        forces_mean=tuple(float(v) for v in u0),
        forces_first=tuple(complex(v) for v in u1),
        outputs=outs, output_amplitudes=tuple(float(v) for v in o_amp),
        output_phases=tuple(float(v) for v in o_ph),
        output_means=tuple(float(v) for v in o_mean),
        residual=norm, converged=True, iterations=it,
        unknowns=lay.names(labels), jacobian=jac, mean_scale=scale,
        growth_rate=_growth_rate(jac, lay.n, a_ref))
