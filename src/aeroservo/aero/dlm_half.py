"""Doublet-lattice pressure matrices of a half model with the symmetric and antisymmetric
images of its mirror half (:func:`half_model_qjj`, :class:`HalfModelAIC`) and of a grid used
as given (:func:`full_span_qjj`), by either implementation (:mod:`aeroservo.aero.dlm`, whose
docstring gives the method and the switch)."""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aeroservo.aero import dlm_kernel
from aeroservo.aero.dlm import (
    ComplexArray,
    DoubletLattice,
    FloatArray,
    _check_length,
    _check_mach,
    _k_list,
    reduced_to_dimensional,
)
from aeroservo.aero.dlm_kernel import Progress, neg_inverse, resolve_implementation
from aeroservo.aero.geometry import BoxGrid
from aeroservo.errors import ModelError

__all__ = ["HalfModelAIC", "freeze", "full_span_qjj", "half_model_qjj"]

#: the records keep the logger of :mod:`aeroservo.aero.dlm`
_LOG = logging.getLogger("aeroservo.aero.dlm")


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, copy=True)
    a.setflags(write=False)
    return a


def _read_only(a: np.ndarray) -> bool:
    """True if no array in ``a``'s chain of bases (``a`` itself, the array it views, ...)
    is writeable, i.e. ``a``'s data cannot be changed through any of them."""
    while isinstance(a, np.ndarray):
        if a.flags.writeable:
            return False
        a = a.base
    return True


def freeze(a: np.ndarray) -> np.ndarray:
    """Make ``a`` and every array it views read-only (in place; returns ``a``): for arrays
    private to the caller, which :class:`HalfModelAIC` then keeps without a copy."""
    b = a
    while isinstance(b, np.ndarray):
        b.setflags(write=False)
        b = b.base
    return a


@dataclass(frozen=True, eq=False)
class HalfModelAIC:
    """Symmetric and antisymmetric pressure AICs of a half model at a list of frequencies.

    Attributes
    ----------
    k : ndarray, shape (n_k,)
        Reduced frequencies :math:`k = \\omega L / V`, strictly increasing.
    reference_length : float
        L, m.
    mach : float
        Mach number.
    symmetric, antisymmetric : ndarray of complex, shape (n_k, n, n)
        :math:`Q_{jj}` of the half model for symmetric and antisymmetric motion, indexed like
        the boxes of the half-model grid: ``dcp = Q[i] @ (w/V)`` at ``k[i]`` (conventions in
        the module docstring). In the symmetric case the rows and columns of the boxes in the
        plane y = 0 are zero (they carry no load and see no normalwash).
    box_weight : ndarray, shape (n,)
        Weight :math:`\\mu_j` of each box in half-model generalized forces,
        :math:`Q_{hh}[i, l] = \\sum_j \\mu_j S_j\\, (N_j \\cdot \\phi_i(x_j))\\,
        \\Delta c_{p,j}^{(l)}`: 1 for boxes of the right half, 1/2 for boxes in the plane
        y = 0 (the half model carries half of a plane surface's load); x_j is the load point.
    side : ndarray of int, shape (n,)
        The half-model grid's ``side`` flags (+1 or 0).
    method : DoubletLattice
        The method used.
    """

    k: FloatArray
    reference_length: float
    mach: float
    symmetric: ComplexArray
    antisymmetric: ComplexArray
    box_weight: FloatArray
    side: NDArray[np.int_]
    method: DoubletLattice = DoubletLattice()  # noqa: RUF009 (a frozen dataclass)

    def __post_init__(self) -> None:
        k = np.asarray(self.k, dtype=np.float64)
        n = np.asarray(self.box_weight).shape[0]
        for name in ("symmetric", "antisymmetric"):
            q = np.asarray(getattr(self, name))
            if q.shape != (k.size, n, n):
                raise ModelError(
                    f"HalfModelAIC.{name}: expected shape {(k.size, n, n)}, got {q.shape}"
                )
            # a private read-only complex128 copy, unless ``q`` already is one (read-only
            # through every array it views, e.g. just computed or loaded from the cache):
            # the matrices reach 1 GB on a fine mesh, and each copy costs seconds
            if not (q.dtype == np.complex128 and _read_only(q)):
                q = np.array(q, dtype=np.complex128, copy=True)
                q.setflags(write=False)
            object.__setattr__(self, name, q)
        object.__setattr__(self, "k", _frozen(k))
        object.__setattr__(self, "box_weight", _frozen(np.asarray(self.box_weight, float)))
        object.__setattr__(self, "side", _frozen(np.asarray(self.side)))

    @property
    def k_dimensional(self) -> FloatArray:
        """PanelAero's frequencies :math:`\\omega / V = k / L`, 1/m."""
        return np.asarray(reduced_to_dimensional(self.k, self.reference_length))

    def qjj(self, symmetry: Literal["symmetric", "antisymmetric"]) -> ComplexArray:
        """``symmetric`` or ``antisymmetric`` by name."""
        if symmetry == "symmetric":
            return self.symmetric
        if symmetry == "antisymmetric":
            return self.antisymmetric
        raise ModelError(
            f"symmetry: expected 'symmetric' or 'antisymmetric', got {symmetry!r}"
        )


def _reduce(
    a: np.ndarray, i_r: np.ndarray, i_p: np.ndarray, i_l: np.ndarray, n: int
) -> tuple[ComplexArray, ComplexArray]:
    """Symmetric and antisymmetric half-model Qjj (n x n) from the full-span A."""
    a_rr = a[np.ix_(i_r, i_r)]
    a_rl = a[np.ix_(i_r, i_l)]
    q_sym = np.zeros((n, n), dtype=np.complex128)
    q_sym[np.ix_(i_r, i_r)] = neg_inverse(a_rr + a_rl, "symmetric Qjj")
    red = np.block([
        [a_rr - a_rl, a[np.ix_(i_r, i_p)]],
        [a[np.ix_(i_p, i_r)] - a[np.ix_(i_p, i_l)], a[np.ix_(i_p, i_p)]],
    ])
    idx = np.concatenate([i_r, i_p])
    q_anti = np.zeros((n, n), dtype=np.complex128)
    q_anti[np.ix_(idx, idx)] = neg_inverse(red, "antisymmetric Qjj")
    return q_sym, q_anti


def half_model_qjj(
    grid: BoxGrid,
    mach: float,
    k_reduced: Sequence[float] | ArrayLike,
    reference_length: float,
    *,
    method: DoubletLattice = DoubletLattice(),  # noqa: B008 (a frozen dataclass)
    implementation: str | None = None,
    progress: Progress | None = None,
) -> HalfModelAIC:
    """Symmetric and antisymmetric :math:`Q_{jj}` of a half model, one full-span AIC per k.

    For each k the influence matrix A (:meth:`DoubletLattice.aic`) of ``grid.full_span()`` is
    computed once (its steady part once per call) and reduced for both symmetry cases. With
    R the boxes of the right half (side +1), P those in the plane y = 0 (side 0) and L the
    mirror images of R (same order; mirrored corners run left to right, so a mirrored normal
    is :math:`(N_x, -N_y, N_z)`), a motion symmetric (s = +1) or antisymmetric (s = -1) about
    y = 0 has :math:`w_L = s\\, w_R` and :math:`\\Delta c_{p,L} = s\\, \\Delta c_{p,R}`; plane
    boxes (normal along ±y, mapped to its opposite by the mirror) have
    :math:`w_P = \\Delta c_{p,P} = 0` when s = +1. Then, with ``w/V = -A dcp``,

    .. math::

        Q_{sym} = -(A_{RR} + A_{RL})^{-1} \\text{ on R (zero on P)}, \\qquad
        Q_{anti} = -\\begin{bmatrix} A_{RR} - A_{RL} & A_{RP} \\\\
                                     A_{PR} - A_{PL} & A_{PP} \\end{bmatrix}^{-1}
        \\text{ on (R, P)}.

    Parameters
    ----------
    grid : BoxGrid
        Half model: boxes of the right half (side +1) and of the plane y = 0 (side 0) only.
    mach : float
        Mach number, 0 <= M < 1.
    k_reduced : sequence of float
        Reduced frequencies :math:`k = \\omega L / V`, finite, >= 0, strictly increasing.
    reference_length : float
        L of the reduced frequency, m.
    method : DoubletLattice
        The doublet-lattice variant.
    implementation : {"aeroservo", "panelaero"}, optional
        Default: ``$AEROSERVO_DLM``, else ``"aeroservo"`` (module docstring). The aeroservo
        kernel computes the n x (2n - n_P) pairs the reduction needs, all k in one pass.
    progress : callable(done, total), optional
        Called with (0, n_k) first and (i, n_k) when the AICs of the i-th k are complete.

    Returns
    -------
    HalfModelAIC

    Raises
    ------
    ModelError
        Left-half boxes in ``grid``, bad Mach number, bad k list or reference length.
    SolverError
        Non-finite PanelAero results or a singular reduced AIC.
    """
    if not isinstance(grid, BoxGrid):
        raise ModelError(f"grid: expected a BoxGrid, got {type(grid).__name__}")
    if not isinstance(method, DoubletLattice):
        raise ModelError(f"method: expected a DoubletLattice, got {type(method).__name__}")
    side = np.asarray(grid.side)
    left = np.flatnonzero(side == -1)
    if left.size:
        raise ModelError(
            f"half_model_qjj: grid has {left.size} boxes of the left half (side -1, first: box "
            f"{int(left[0])}); pass the half model (right half and plane y = 0 boxes), the "
            "mirror image is added here"
        )
    odd = np.flatnonzero((side != 1) & (side != 0))
    if odd.size:
        raise ModelError(f"grid.side[{int(odd[0])}] = {side[odd[0]]}: expected +1 or 0")
    m = _check_mach(mach)
    k = _k_list(k_reduced)
    length = _check_length("reference_length", reference_length)
    k_dim = np.asarray(reduced_to_dimensional(k, length))

    n = grid.n
    full = grid.full_span()
    i_r = np.flatnonzero(side == 1)
    i_p = np.flatnonzero(side == 0)
    i_l = n + np.arange(i_r.size)
    method._check(full, m, float(k_dim[-1]))
    if resolve_implementation(implementation) == "aeroservo":
        q_sym, q_anti = dlm_kernel.half_model_qjj(grid, m, k_dim, method.method,
                                                  progress=progress)
        _LOG.debug("half-model AICs (aeroservo kernel): %d boxes (%d full span), M = %g, "
                   "%d k", n, full.n, m, k.size)
        weight = np.where(side == 1, 1.0, 0.5)
        return HalfModelAIC(k, length, m, freeze(q_sym), freeze(q_anti), weight, side.copy(),
                            method)
    steady = method._steady(full, m)

    q_sym = np.zeros((k.size, n, n), dtype=np.complex128)
    q_anti = np.zeros((k.size, n, n), dtype=np.complex128)
    if progress is not None:
        progress(0, k.size)
    for i, kd in enumerate(k_dim):
        a = steady.astype(np.complex128)
        if kd > 0.0:
            a += method._oscillatory(full, m, float(kd))
        q_sym[i], q_anti[i] = _reduce(a, i_r, i_p, i_l, n)
        _LOG.debug("half-model AIC: %d boxes (%d full span), M = %g, k = %g",
                   n, full.n, m, k[i])
        if progress is not None:
            progress(i + 1, k.size)
    weight = np.where(side == 1, 1.0, 0.5)
    return HalfModelAIC(k, length, m, freeze(q_sym), freeze(q_anti), weight, side.copy(),
                        method)


def full_span_qjj(
    grid_full: BoxGrid,
    mach: float,
    k_reduced: Sequence[float] | ArrayLike,
    reference_length: float,
    *,
    method: DoubletLattice = DoubletLattice(),  # noqa: B008 (a frozen dataclass)
    implementation: str | None = None,
    progress: Progress | None = None,
) -> ComplexArray:
    """:math:`Q_{jj} = -A^{-1}` of a grid used as given (no symmetry), at reduced frequencies.

    Parameters
    ----------
    grid_full : BoxGrid
        All boxes (e.g. ``half_grid.full_span()``).
    mach : float
        Mach number, 0 <= M < 1.
    k_reduced : sequence of float
        Reduced frequencies :math:`k = \\omega L / V`, finite, >= 0, strictly increasing.
    reference_length : float
        L, m.
    method : DoubletLattice
        The doublet-lattice variant.
    implementation : {"aeroservo", "panelaero"}, optional
        Default: ``$AEROSERVO_DLM``, else ``"aeroservo"`` (module docstring).
    progress : callable(done, total), optional
        As in :func:`half_model_qjj`.

    Returns
    -------
    ndarray of complex, shape (n_k, n, n)
    """
    if not isinstance(grid_full, BoxGrid):
        raise ModelError(f"grid_full: expected a BoxGrid, got {type(grid_full).__name__}")
    if not isinstance(method, DoubletLattice):
        raise ModelError(f"method: expected a DoubletLattice, got {type(method).__name__}")
    m = _check_mach(mach)
    k = _k_list(k_reduced)
    k_dim = np.asarray(reduced_to_dimensional(k, reference_length))
    method._check(grid_full, m, float(k_dim[-1]))
    if progress is not None:
        progress(0, k.size)
    if resolve_implementation(implementation) == "aeroservo":
        out = dlm_kernel.aic(grid_full, m, k_dim, method.method)
        for i in range(k.size):
            out[i] = neg_inverse(out[i], "Qjj")
            if progress is not None:
                progress(i + 1, k.size)
        return out
    steady = method._steady(grid_full, m)
    out = np.zeros((k.size, grid_full.n, grid_full.n), dtype=np.complex128)
    for i, kd in enumerate(k_dim):
        a = steady.astype(np.complex128)
        if kd > 0.0:
            a += method._oscillatory(grid_full, m, float(kd))
        out[i] = neg_inverse(a, "Qjj")
        if progress is not None:
            progress(i + 1, k.size)
    return out
