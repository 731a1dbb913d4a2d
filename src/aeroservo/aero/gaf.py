"""Generalized aerodynamic forces Q(ik) of a modal basis (Eq. 7 of the reference paper is their
rational approximation).

For a half model with symmetry s, boxes j (collocation points c, load points l, normals n,
areas A_j, half-model weights w_j: 1, or 1/2 for boxes in the plane y = 0),

.. math::

    Q(ik) = H_l^T \\,\\mathrm{diag}(w_j A_j)\\, Q_{jj}^{(s)}(k)\\,
            \\left[-\\left(S + i \\frac{k}{L} H_c\\right)\\right]

with :math:`H_c, H_l` the normal displacements at collocation and load points and :math:`S`
the streamwise slopes of the input shapes (from the splines, :mod:`aeroservo.aero.spline`),
:math:`Q_{jj}^{(s)}` the doublet-lattice pressure-coefficient matrix of the half model
(:mod:`aeroservo.aero.dlm`) and :math:`k = \\omega L / V` with the model's reference length L.
Q is the generalized force per unit dynamic pressure: the modal force is :math:`q\\, Q\\, \\xi`.

Inputs (columns) are the structural modes followed by *control modes*, rigid rotations of
control surfaces about their hinge lines (positive trailing edge down on the right half);
outputs (rows) are the modes followed by *hinge moments* (generalized forces of the rigid
surface rotations: aerodynamic hinge moment per unit dynamic pressure, positive in the
direction of positive deflection).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from aeroservo._blas import single_thread_blas
from aeroservo.aero.cache import AICCache, hash_arrays, resolve_cache
from aeroservo.aero.dlm import DoubletLattice
from aeroservo.aero.dlm_half import HalfModelAIC, freeze, full_span_qjj, half_model_qjj
from aeroservo.aero.dlm_kernel import Progress, implementation_tag, resolve_implementation
from aeroservo.aero.geometry import AeroModel, BoxGrid
from aeroservo.aero.spline import BeamSpline, SurfaceSpline, spline_matrices
from aeroservo.errors import ModelError
from aeroservo.structure.model import StructuralModel
from aeroservo.structure.modes import ModalBasis
from aeroservo.structure.symmetry import Symmetry

__all__ = ["DEFAULT_METHOD", "GAF", "cached_full_span_qjj", "cached_half_model_aic",
           "control_mode_motion", "generalized_aero_forces"]

#: PanelAero's quartic kernel (Rodden 1998): the parabolic one misses Theodorsen's plunge moment
#: by 7 % on the AR-20 strip check where the quartic one is within 3.4 % (tests/aero/test_dlm.py)
DEFAULT_METHOD = DoubletLattice("quartic")


@dataclass(frozen=True, eq=False)
class GAF:
    """Tabulated generalized aerodynamic forces.

    Attributes
    ----------
    k : reduced frequencies omega L / V (ascending, k[0] may be 0).
    Q : complex (n_k, n_rows, n_cols) per unit dynamic pressure.
    rows, cols : names of the outputs (modes, then hinge moments) and inputs (modes, then
        control modes).
    n_modes : number of structural modes (the leading rows and columns).
    reference_length : L (m); mach; symmetry of the half model.
    """

    k: np.ndarray
    Q: np.ndarray
    rows: tuple[str, ...]
    cols: tuple[str, ...]
    n_modes: int
    reference_length: float
    mach: float
    symmetry: str
    info: dict = field(default_factory=dict, compare=False)  # metadata: timing, cache hit

    def __post_init__(self) -> None:
        if self.Q.shape != (self.k.size, len(self.rows), len(self.cols)):
            raise ModelError(f"GAF: Q has shape {self.Q.shape}, expected "
                             f"({self.k.size}, {len(self.rows)}, {len(self.cols)})")
        if not np.all(np.isfinite(self.Q)):
            raise ModelError("GAF: non-finite values in Q")
        self.Q.setflags(write=False)
        self.k.setflags(write=False)

    @property
    def Qhh(self) -> np.ndarray:
        """Mode-to-mode block, (n_k, n_h, n_h)."""
        return self.Q[:, : self.n_modes, : self.n_modes]

    @property
    def Qhc(self) -> np.ndarray:
        """Modal forces due to control modes, (n_k, n_h, n_c)."""
        return self.Q[:, : self.n_modes, self.n_modes :]

    def row(self, name: str) -> int:
        try:
            return self.rows.index(name)
        except ValueError:
            raise ModelError(f"GAF: no output {name!r} (outputs: {self.rows})") from None

    def col(self, name: str) -> int:
        try:
            return self.cols.index(name)
        except ValueError:
            raise ModelError(f"GAF: no input {name!r} (inputs: {self.cols})") from None


def control_mode_motion(grid: BoxGrid, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Normal displacement at collocation points, slope and normal displacement at load
    points of every box for a unit rigid rotation (rad) of control surface ``name`` about its
    hinge line (zero on the other boxes)."""
    if name not in grid.controls:
        raise ModelError(f"unknown control surface {name!r} (known: {sorted(grid.controls)})")
    h0, axis = grid.hinges[name]
    idx = grid.controls[name]
    n = grid.normals[idx]
    hc = np.zeros(grid.n)
    sl = np.zeros(grid.n)
    hl = np.zeros(grid.n)
    hc[idx] = np.einsum("ij,ij->i", n, np.cross(axis, grid.collocation_points[idx] - h0))
    hl[idx] = np.einsum("ij,ij->i", n, np.cross(axis, grid.load_points[idx] - h0))
    sl[idx] = n @ np.cross(axis, [1.0, 0.0, 0.0])
    return hc, sl, hl


def cached_half_model_aic(
    grid: BoxGrid,
    mach: float,
    k: np.ndarray,
    reference_length: float,
    method: DoubletLattice,
    cache: AICCache | None,
    *,
    implementation: str | None = None,
    progress: Progress | None = None,
) -> tuple[HalfModelAIC, bool]:
    """:func:`~aeroservo.aero.dlm_half.half_model_qjj`, through the on-disk cache. Returns the
    AICs and whether they came from the cache. The key includes the DLM implementation and
    its version (``implementation``, default ``$AEROSERVO_DLM`` or ``"aeroservo"``);
    ``progress(done, total)`` follows the reduced frequencies of a computation (not called
    on a cache hit)."""
    implementation = resolve_implementation(implementation)
    key = hash_arrays(grid.corners, grid.side, float(mach), np.asarray(k, float),
                      float(reference_length), method, implementation_tag(implementation))
    array_fields = ("k", "symmetric", "antisymmetric", "box_weight", "side")
    if cache is not None:
        hit = cache.load(key, fields=(*array_fields, "reference_length", "mach"))
        if hit is not None:
            for f in ("symmetric", "antisymmetric"):  # private arrays: kept without a copy
                freeze(hit[f])
            return HalfModelAIC(
                **{f: hit[f] for f in array_fields},
                reference_length=float(hit["reference_length"]),
                mach=float(hit["mach"]),
                method=method,
            ), True
    aic = half_model_qjj(grid, mach, k, reference_length, method=method,
                         implementation=implementation, progress=progress)
    if cache is not None:
        cache.save(key, reference_length=np.array(aic.reference_length),
                   mach=np.array(aic.mach), **{f: getattr(aic, f) for f in array_fields})
    return aic, False


def cached_full_span_qjj(
    grid: BoxGrid,
    mach: float,
    k: np.ndarray,
    reference_length: float,
    method: DoubletLattice,
    cache: AICCache | None,
    *,
    implementation: str | None = None,
    progress: Progress | None = None,
) -> tuple[np.ndarray, bool]:
    """:func:`~aeroservo.aero.dlm_half.full_span_qjj` (an aero model used whole, no symmetry)
    through the on-disk cache, as :func:`cached_half_model_aic`; returns the AICs and whether
    they came from the cache. The key tells a whole model's AICs from a half model's."""
    implementation = resolve_implementation(implementation)
    key = hash_arrays("full span", grid.corners, grid.side, float(mach),
                      np.asarray(k, float), float(reference_length), method,
                      implementation_tag(implementation))
    if cache is not None:
        hit = cache.load(key)
        if hit is not None and "qjj" in hit:
            return hit["qjj"], True
    qjj = full_span_qjj(grid, mach, k, reference_length, method=method,
                        implementation=implementation, progress=progress)
    if cache is not None:
        cache.save(key, qjj=np.asarray(qjj))
    return qjj, False


def generalized_aero_forces(
    aero: AeroModel,
    splines: Sequence[BeamSpline | SurfaceSpline],
    model: StructuralModel,
    basis: ModalBasis,
    symmetry: Symmetry | Literal["full"],
    *,
    mach: float,
    k: Sequence[float],
    control_columns: Sequence[str] = (),
    hinge_moment_rows: Sequence[str] = (),
    method: DoubletLattice | None = None,
    cache: AICCache | str | None = "default",
    aic: HalfModelAIC | None = None,
    progress: Progress | None = None,
    load_rows: Sequence[tuple[str, np.ndarray]] = (),
) -> GAF:
    """Generalized aerodynamic forces of ``basis`` for one half model.

    Parameters
    ----------
    aero, splines : lifting surfaces (right half and plane) and their splines.
    model : the structural model the basis belongs to (node coordinates and order).
    basis : modal basis (g-set shapes) of ``model``.
    symmetry : ``"symmetric"`` or ``"antisymmetric"`` for a half model; ``"full"`` for an
        aero model given whole (``aero.half`` False), used as is.
    mach, k : Mach number (0 <= M < 1) and reduced frequencies omega L / V.
    control_columns : control surfaces whose rigid rotation adds an input column (e.g. the
        stabilizer, driven kinematically).
    hinge_moment_rows : control surfaces whose aerodynamic hinge moment adds an output row.
    cache : AIC cache (default: :func:`~aeroservo.aero.cache.default_cache`; None: off).
    method : the doublet-lattice variant (default :data:`DEFAULT_METHOD`).
    aic : precomputed half-model AICs (skips the cache and the DLM).
    progress : ``progress(done, total)`` over the reduced frequencies while the AICs are
        computed (not called when they come from the cache), e.g. for a progress bar.
    load_rows : ``(name, p)`` pairs of g-set vectors ``p`` (length n_g of ``model``) whose
        virtual work with the aerodynamic nodal forces adds an output row ``"load <name>"``
        after the hinge moments: :math:`p^T f_g` with the nodal forces
        :math:`f_g = q\\,H_l^T \\mathrm{diag}(w_j A_j)\\,\\Delta c_p` transferred from the boxes
        through the spline's transpose (e.g. ``p`` the resultant of the forces on the nodes
        outboard of a cut, :mod:`aeroservo.ase.loads`).
    """
    # one BLAS thread: threaded LAPACK changes the last bits of the AICs with the machine's
    # load, and they are cached on disk (same inputs, same bits, cold or warm)
    with single_thread_blas():
        return _generalized_aero_forces(
            aero, splines, model, basis, symmetry, mach=mach, k=k,
            control_columns=control_columns, hinge_moment_rows=hinge_moment_rows,
            method=method, cache=cache, aic=aic, progress=progress, load_rows=load_rows)


def _generalized_aero_forces(aero, splines, model, basis, symmetry, *, mach, k,
                             control_columns, hinge_moment_rows, method, cache, aic,
                             progress, load_rows=()) -> GAF:
    expected = ("symmetric", "antisymmetric") if aero.half else ("full",)
    if symmetry not in expected:
        raise ModelError(f"symmetry {symmetry!r}: expected one of {expected} for "
                         f"{'a half' if aero.half else 'a full-span'} aero model")
    if basis.node_ids != tuple(n.id for n in model.nodes):
        raise ModelError(f"modal basis {basis.name!r} does not belong to model {model.name!r} "
                         "(different nodes or node order)")
    t0 = time.perf_counter()
    method = DEFAULT_METHOD if method is None else method
    grid = aero.grid()
    k_arr = np.asarray(k, dtype=float)
    cache_obj = resolve_cache(cache)
    hit = False
    if symmetry == "full":
        qjj, hit = cached_full_span_qjj(grid, mach, k_arr, aero.reference_length, method,
                                        cache_obj, progress=progress)
        weight = np.ones(grid.n)
    else:
        if aic is None:
            aic, hit = cached_half_model_aic(grid, mach, k_arr, aero.reference_length, method,
                                             cache_obj, progress=progress)
        elif not np.array_equal(aic.k, k_arr) or aic.mach != mach:
            raise ModelError("GAF: the precomputed AICs are for other k or Mach values")
        qjj = aic.symmetric if symmetry == "symmetric" else aic.antisymmetric
        weight = aic.box_weight

    motion = spline_matrices(aero, splines, model)
    phi = basis.shapes
    hc = [motion.h_colloc @ phi]
    sl = [motion.slope @ phi]
    hl_out = [motion.h_load @ phi]
    for name in control_columns:
        c_hc, c_sl, _ = control_mode_motion(grid, name)
        hc.append(c_hc[:, None])
        sl.append(c_sl[:, None])
    for name in hinge_moment_rows:
        _, _, c_hl = control_mode_motion(grid, name)
        hl_out.append(c_hl[:, None])
    for name, vec in load_rows:
        vec = np.asarray(vec, dtype=float)
        if vec.shape != (model.n_dof,) or not np.all(np.isfinite(vec)):
            raise ModelError(f"GAF: load row {name!r}: expected {model.n_dof} finite values "
                             f"(one per g-set DOF of {model.name!r}), got shape {vec.shape}")
        hl_out.append((motion.h_load @ vec)[:, None])
    hc_in = np.hstack(hc)
    sl_in = np.hstack(sl)
    force = (np.hstack(hl_out) * (weight * grid.areas)[:, None]).T
    k_dim = k_arr / aero.reference_length
    q = np.empty((k_arr.size, force.shape[0], hc_in.shape[1]), dtype=complex)
    for i, kd in enumerate(k_dim):
        w = -(sl_in + 1j * kd * hc_in)
        q[i] = force @ (qjj[i] @ w)
    modes = tuple(f"mode {i + 1}" for i in range(basis.n_modes))
    return GAF(
        k=k_arr.copy(),
        Q=q,
        rows=modes + tuple(f"hinge moment {n}" for n in hinge_moment_rows)
        + tuple(f"load {n}" for n, _ in load_rows),
        cols=modes + tuple(f"control {n}" for n in control_columns),
        n_modes=basis.n_modes,
        reference_length=float(aero.reference_length),
        mach=float(mach),
        symmetry=symmetry,
        info={"seconds": time.perf_counter() - t0, "cache_hit": hit, "n_boxes": grid.n},
    )
