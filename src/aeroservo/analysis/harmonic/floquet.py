"""Floquet stability of a multi-harmonic limit cycle of a state-space plant closed by
piecewise-linear elements (:func:`cycle_monodromy`, :func:`hill_exponents`,
:class:`FloquetStability`).

Linearisation
-------------
On the cycle the controlling signals :math:`s_j(\\theta)` (:math:`\\theta = \\omega t`) of a
:class:`~aeroservo.analysis.harmonic.MultiHarmonicSolution` cross the elements' breakpoints
at the switching phases :math:`\\theta_1 < \\dots < \\theta_m`; between two of them every
element is in one region :math:`r` with slope :math:`K_r`, and the closed plant is linear,

.. math::

    \\dot x = A_r x + c_r, \\qquad A_r = A + B_e (I - K D_{se})^{-1} K C_s,

(the plant of :class:`~aeroservo.analysis.harmonic.StateSpaceHarmonicPlant`, :math:`K` the
diagonal of the elements' slopes). The laws are continuous, so the vector field is
continuous across a switching surface and the saltation matrix is the identity (Leine & Nijmeijer,
*Dynamics and Bifurcations of Non-Smooth Mechanical Systems*, 2004, Sec. 3.5): the
variational equation is :math:`\\delta\\dot x = J(t)\\,\\delta x` with the piecewise-constant
:math:`J(t) = A_{r(t)}`.

Monodromy
---------
:math:`\\Phi = \\prod_i e^{A_{r_i}(\\theta_{i+1} - \\theta_i)/\\omega}` (later intervals on the
left) over one period; its eigenvalues are the Floquet multipliers :math:`\\mu`. An autonomous
cycle has the trivial multiplier 1 (a time shift); the cycle is stable if all the others are
inside the unit circle. The switching phases are those of the harmonic-balance waveform, so
the distance of the trivial multiplier from 1 measures the balance's truncation error.

Hill's method
-------------
:math:`J(t) = \\sum_p J_p e^{ip\\omega t}` has the exact coefficients
:math:`J_p = \\sum_i A_{r_i} \\frac{1}{2\\pi}\\int_{\\theta_i}^{\\theta_{i+1}}
e^{-ip\\theta}d\\theta` (:math:`J` is piecewise constant). With
:math:`\\delta x = e^{\\lambda t}\\sum_{m=-N}^{N} q_m e^{im\\omega t}`, the truncated Hill
matrix has the blocks :math:`\\mathcal H_{ml} = J_{m-l} - i m\\omega\\,\\delta_{ml} I`; its
eigenvalues approximate the Floquet exponents :math:`\\lambda` (modulo :math:`i\\omega`).
Of its :math:`(2N+1)n` eigenvalues the :math:`n` whose eigenvectors carry the largest
weight :math:`|q_0|^2/\\sum_m |q_m|^2` in the central block are kept (Lazarus & Thomas, C. R.
Mecanique 338, 2010). :math:`J` jumps at the switching phases, so :math:`J_p \\sim 1/p`
and the exponents converge slowly in :math:`N`; the monodromy matrix has no truncation
beyond the waveform's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
import scipy.optimize

from aeroservo.analysis.harmonic.multi import MultiHarmonicSolution
from aeroservo.analysis.harmonic.statespace import StateSpaceHarmonicPlant
from aeroservo.errors import ModelError

__all__ = ["FloquetStability", "cycle_monodromy", "cycle_state", "hill_exponents",
           "switching_phases"]

#: samples per period used to bracket the waveform's breakpoint crossings
_BRACKET = 4096


@dataclass(frozen=True)
class FloquetStability:
    """Floquet multipliers of a limit cycle.

    Attributes
    ----------
    multipliers : complex (n,), the eigenvalues of the monodromy matrix (for Hill's method
        :math:`e^{\\lambda T}`), largest modulus first.
    exponents : complex (n,), :math:`\\lambda`, 1/s (Hill's, or :math:`\\ln\\mu / T`).
    trivial : index of the trivial multiplier (the one closest to 1).
    period : T, s.
    method : ``"monodromy"`` or ``"hill"``.
    """

    multipliers: np.ndarray = field(repr=False)
    exponents: np.ndarray = field(repr=False)
    trivial: int
    period: float
    method: str

    @property
    def trivial_multiplier(self) -> complex:
        return complex(self.multipliers[self.trivial])

    @property
    def trivial_exponent(self) -> complex:
        return complex(self.exponents[self.trivial])

    @property
    def critical(self) -> complex:
        """The largest multiplier other than the trivial one."""
        others = np.delete(self.multipliers, self.trivial)
        return complex(others[np.argmax(np.abs(others))])

    @property
    def stable(self) -> bool:
        """All multipliers but the trivial one inside the unit circle."""
        return bool(abs(self.critical) < 1.0)


def _region_matrices(plant: StateSpaceHarmonicPlant, slopes: np.ndarray) -> np.ndarray:
    k = np.diag(slopes)
    n = len(slopes)
    g = np.linalg.solve(np.eye(n) - k @ plant._dse, k)
    return plant.plant.A + plant._be @ g @ plant._cs


def switching_phases(solution: MultiHarmonicSolution, plant: StateSpaceHarmonicPlant
                     ) -> tuple[np.ndarray, np.ndarray]:
    """The phases (rad, in [0, 2 pi)) where the cycle's controlling signals cross their
    elements' breakpoints, sorted, and the slopes (n_intervals, n) of the elements in each
    interval between consecutive phases (interval i from phase i to phase i+1, the last one
    wrapping to the first plus 2 pi). Crossings are bracketed on :data:`_BRACKET` samples
    and refined by Brent's method on the trigonometric polynomial."""
    theta = 2.0 * math.pi * np.arange(_BRACKET + 1) / _BRACKET
    cuts = []
    for j, el in enumerate(plant.elements):
        s = solution.waveform(j, theta)
        for b in el.breakpoints:
            f = s - float(b)
            for i in np.nonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0.0)[0]:
                cuts.append(scipy.optimize.brentq(
                    lambda t, j=j, b=b: float(solution.waveform(j, np.array([t]))[0]) - b,
                    theta[i], theta[i + 1], xtol=1e-14, rtol=1e-15))
            cuts += [float(theta[i]) for i in np.nonzero(f[:-1] == 0.0)[0]]
    phases = np.unique(np.mod(np.array(cuts, float), 2.0 * math.pi))
    if phases.size == 0:
        phases = np.array([0.0])
    ends = np.append(phases[1:], phases[0] + 2.0 * math.pi)
    mids = 0.5 * (phases + ends)
    slopes = np.empty((mids.size, len(plant.elements)))
    for j, el in enumerate(plant.elements):
        s = solution.waveform(j, mids)
        reg = np.searchsorted(np.asarray(el.breakpoints, float), s, side="right")
        slopes[:, j] = np.asarray(el.slopes, float)[reg]
    return phases, slopes


def _check(solution: MultiHarmonicSolution, plant: StateSpaceHarmonicPlant) -> None:
    if not isinstance(plant, StateSpaceHarmonicPlant):
        raise ModelError(f"Floquet stability: the plant must be a StateSpaceHarmonicPlant "
                         f"(the exact states), got {type(plant).__name__}")
    if tuple(e.label for e in plant.elements) != tuple(solution.elements):
        raise ModelError(f"Floquet stability: the solution's elements {solution.elements} "
                         f"are not the plant's")


def _sorted(mult: np.ndarray, expo: np.ndarray, period: float, method: str
            ) -> FloquetStability:
    order = np.argsort(-np.abs(mult), kind="stable")
    mult, expo = mult[order], expo[order]
    return FloquetStability(multipliers=mult, exponents=expo,
                            trivial=int(np.argmin(np.abs(mult - 1.0))), period=period,
                            method=method)


def cycle_state(solution: MultiHarmonicSolution, plant: StateSpaceHarmonicPlant,
                phase: float = 0.0) -> np.ndarray:
    """The plant state on the multi-harmonic cycle at phase ``phase`` (rad):
    :math:`x = -A^{-1}B_e U_0 + \\operatorname{Re}\\sum_{k=1}^{K} (ik\\omega I - A)^{-1}
    B_e U_k e^{ik\\,\\mathrm{phase}}`, the element forces' mean :math:`U_0` and harmonics
    :math:`U_k` from the waveform sampled at ``solution.samples`` phases (all states, the
    lag states included), e.g. to start a time simulation on the cycle."""
    _check(solution, plant)
    nt, kk = solution.samples, solution.harmonics
    theta = 2.0 * math.pi * np.arange(nt) / nt
    u = np.empty((nt, len(plant.elements)))
    for j, el in enumerate(plant.elements):
        u[:, j] = el.force(solution.waveform(j, theta))
    e = np.exp(-1j * np.outer(np.arange(1, kk + 1), theta))           # (K, N)
    uk = 2.0 / nt * (e @ u)                                            # (K, n)
    x = -(plant._static() @ u.mean(axis=0))
    for k in range(kk):
        xk = plant._resolvent_b((k + 1) * solution.omega) @ uk[k]
        x = x + np.real(xk * np.exp(1j * (k + 1) * float(phase)))
    return x


def cycle_monodromy(solution: MultiHarmonicSolution, plant: StateSpaceHarmonicPlant
                    ) -> FloquetStability:
    """Floquet multipliers of the cycle ``solution`` of ``plant`` from the monodromy matrix
    of the piecewise-linear flow between the waveform's switching phases (module notes).

    Parameters
    ----------
    solution : a multi-harmonic solution of ``plant``.
    plant : the state-space plant it was solved on (all states, lag states included).
    """
    _check(solution, plant)
    phases, slopes = switching_phases(solution, plant)
    omega = solution.omega
    ends = np.append(phases[1:], phases[0] + 2.0 * math.pi)
    phi = np.eye(plant.plant.n_states)
    for a, b, k in zip(phases, ends, slopes, strict=True):
        phi = scipy.linalg.expm(_region_matrices(plant, k) * ((b - a) / omega)) @ phi
    mult = np.linalg.eigvals(phi)
    period = 2.0 * math.pi / omega
    with np.errstate(divide="ignore"):
        expo = np.log(mult.astype(complex)) / period
    return _sorted(mult, expo, period, "monodromy")


def hill_exponents(solution: MultiHarmonicSolution, plant: StateSpaceHarmonicPlant, *,
                   harmonics: int) -> FloquetStability:
    """Floquet exponents of the cycle ``solution`` of ``plant`` by Hill's method truncated
    at harmonics -``harmonics``..``harmonics``, with the exact Fourier coefficients of the
    piecewise-constant linearisation and the central-block eigenvector selection (module
    notes).

    Parameters
    ----------
    solution, plant : as :func:`cycle_monodromy`.
    harmonics : N >= 1 of the truncation (the matrix has (2N + 1) n_states rows).
    """
    _check(solution, plant)
    nh = int(harmonics)
    if nh < 1 or nh > 400:
        raise ModelError(f"hill_exponents: harmonics must be 1..400, got {harmonics}")
    phases, slopes = switching_phases(solution, plant)
    omega = solution.omega
    ends = np.append(phases[1:], phases[0] + 2.0 * math.pi)
    ns = plant.plant.n_states
    p = np.arange(-2 * nh, 2 * nh + 1)
    jp = np.zeros((p.size, ns, ns), dtype=complex)
    for a, b, k in zip(phases, ends, slopes, strict=True):
        w = np.empty(p.size, dtype=complex)
        nz = p != 0
        w[nz] = (np.exp(-1j * p[nz] * b) - np.exp(-1j * p[nz] * a)) / (-1j * p[nz])
        w[~nz] = b - a
        jp += (w / (2.0 * math.pi))[:, None, None] * _region_matrices(plant, k)[None]
    m = np.arange(-nh, nh + 1)
    size = m.size * ns
    hill = np.empty((size, size), dtype=complex)
    for i, mi in enumerate(m):
        for ll, ml in enumerate(m):
            hill[i * ns:(i + 1) * ns, ll * ns:(ll + 1) * ns] = jp[mi - ml + 2 * nh]
        hill[i * ns:(i + 1) * ns, i * ns:(i + 1) * ns] -= 1j * mi * omega * np.eye(ns)
    lam, vec = np.linalg.eig(hill)
    power = np.sum(np.abs(vec.reshape(m.size, ns, -1)) ** 2, axis=1)      # (2N+1, size)
    centre = (m @ power) / np.sum(power, axis=0)
    keep = np.argsort(np.abs(centre), kind="stable")[:ns]
    expo = lam[keep]
    period = 2.0 * math.pi / omega
    return _sorted(np.exp(expo * period), expo, period, "hill")
