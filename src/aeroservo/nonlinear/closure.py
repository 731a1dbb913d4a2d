"""Region algebra of :func:`aeroservo.nonlinear.simulate`: the plant closed by its elements,
region by region (A_r = A + B E K c, B_r = B P + B E K d, b_r = B E u_0, the output rows), and
the eigen-decomposition of each distinct A_r (diagonal balancing, block by block), cached."""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from aeroservo.ase.statespace import StateSpaceModel
from aeroservo.errors import ModelError
from aeroservo.nonlinear.regions import _DenseRegion, _ModalRegion, _Region

# the name of the module these records came from before the split (unchanged for handlers)
logger = logging.getLogger("aeroservo.nonlinear.simulate")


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
