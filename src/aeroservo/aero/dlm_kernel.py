"""aeroservo's compiled doublet-lattice AICs: PanelAero's formulation, one pass over the geometry.

:mod:`aeroservo.aero.dlm` computes the normalwash influence matrix
:math:`A = A_{VLM}(M) + \\Delta A_{DLM}(M, \\bar k)` of a box grid either with PanelAero
(``implementation="panelaero"``: ``VLM.calc_Ajj`` + ``DLM.calc_Ajj``, numpy over all box pairs
at once, per k) or with the compiled kernel of this module (``implementation="aeroservo"``, the
default). The kernel (:mod:`aeroservo.aero._dlm_numba`) evaluates the same formulation: the
parabolic (Rodden et al. 1971, Laschka's integral approximation) and quartic (Rodden et al.
1998, Desmarais' approximation) kernels at the same 3 or 5 points of each sending box's
doublet line, the same planar and non-planar regions and singular limits, and the same
horseshoe vortex lattice for the steady part. The two agree to round-off (relative Frobenius
differences of 1e-15 to 1e-13 per k; ``tests/aero/test_dlm_kernel.py`` asserts 1e-10 on
swept, tapered, dihedral and T-tail geometries, M 0 to 0.9, k 0 to 3).

What the kernel does differently (speed only):

* **all frequencies of one Mach number in one pass**: the frequency-independent part of each
  box pair (local coordinates, quadrature weights, r1, R, u1, the exponentials of the integral
  approximation, K10, K20, direction cosines) is computed once; per frequency only the
  11/12-term sums and two sine/cosine pairs per quadrature point remain;
* **half models directly**: the symmetric and antisymmetric matrices of a half model need the
  rows of the half-model boxes only (R right half, P plane y = 0) against all columns of the
  mirrored full span, i.e. half of the pairs (n x 2n of the 2n x 2n full-span matrix, when
  there are no plane boxes), reduced on the fly to :math:`A_{\\cdot R} \\pm A_{\\cdot L}`;
* **parallel and deterministic**: one receiving box per thread task, with a fixed summation
  order inside it, so the results are bit-identical for any number of numba threads
  (``numba.set_num_threads``; ``NUMBA_NUM_THREADS``);
* the non-planar kernel (K2) is skipped where its contribution is zero (coplanar pairs).

Runtime switch
--------------
:func:`resolve_implementation`: the ``implementation`` keyword of the functions of
:mod:`aeroservo.aero.dlm` (``"aeroservo"`` or ``"panelaero"``), else the environment variable
``AEROSERVO_DLM``, else ``"aeroservo"``. :func:`implementation_tag` names the implementation
and its version (``"aeroservo-dlm-<KERNEL_VERSION>"``, ``"panelaero-<version>"``) for the AIC
cache key (:func:`aeroservo.aero.gaf.cached_half_model_aic`).

Memory
------
For a half model of n boxes at n_k frequencies the matrices themselves take
:math:`2 n_k n^2 \\cdot 16` bytes (both symmetries, complex128; complex64 would not keep the
1e-10 agreement): 16 GB for 5,000 boxes at 20 k.

* :func:`half_model_qjj` (what :func:`aeroservo.aero.dlm_half.half_model_qjj` and the AIC cache use)
  holds all of them: the kernel writes the normalwash matrices into the result arrays and they
  are inverted there (from n = 1,000 in place: LAPACK getrf/getri on the transposed view, no
  n x n copy except the symmetric block when there are plane boxes). Peak: the results plus, in
  :class:`~aeroservo.aero.dlm_half.HalfModelAIC`, its own copies of them.
* :func:`iter_half_model_qjj` streams them, k by k: it holds the normalwash matrices of
  ``k_chunk`` frequencies (as many as fit ``max_bytes``, default 2 GiB: 2 at n = 5,000) and
  inverts them in place. Measured: a 5,000-box half model at 20 k streams in 1.8 GB peak RSS
  (but repeats the frequency-independent kernel work once per chunk).
* per thread the kernel holds one receiving row of all frequencies
  (:math:`2 n_k \\cdot 2n \\cdot 8` bytes, 3.2 MB at n = 5,000, 20 k).

Inversions
----------
The inversions run on one BLAS thread (the same bits always): below 1,000 rows the LU
factorization and solve of the PanelAero path, from there on LAPACK getrf + getri in place
(no copy, a quarter fewer operations). For large models they cost more than the kernel
(n = 2,000: 1.6 s per complex matrix, two per k; the real matrices of k = 0 a quarter of
that). :func:`half_model_qjj` shares them between processes, each on one BLAS thread, with the
same bits (:mod:`aeroservo.aero._invert_parallel`; measured on the quiet 2-core machine: four
1,392-row inversions 3.28 s in one process, 3.30 and 3.42 s in each of two at once; an earlier
measurement, two 2,000-row inversions at once 2.2 times slower each, was on a loaded machine).
OpenBLAS' own threads are not used (one BLAS thread: the same bits every time).

Compilation
-----------
The kernel is compiled by numba on first use and cached on disk (``cache=True``, in
``__pycache__`` next to :mod:`aeroservo.aero._dlm_numba`): measured 18 s for the first
compilation on the 2-core machine, 0.3-0.8 s to load it from the cache in a new process.
:func:`warm_up` triggers either explicitly.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Iterator

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aeroservo.aero.geometry import BoxGrid
from aeroservo.errors import ModelError, SolverError

__all__ = [
    "DEFAULT_IMPLEMENTATION",
    "ENV_VAR",
    "IMPLEMENTATIONS",
    "KERNEL_VERSION",
    "aic",
    "half_model_normalwash",
    "half_model_qjj",
    "implementation_tag",
    "iter_half_model_qjj",
    "resolve_implementation",
    "warm_up",
]

ComplexArray = NDArray[np.complex128]
#: progress callback: (reduced frequencies done, total)
Progress = Callable[[int, int], None]

#: the implementations of the doublet-lattice AICs
IMPLEMENTATIONS: tuple[str, ...] = ("aeroservo", "panelaero")
#: the one used when neither the keyword nor the environment variable says otherwise
DEFAULT_IMPLEMENTATION = "aeroservo"
#: environment variable of the runtime switch
ENV_VAR = "AEROSERVO_DLM"
#: bump when the kernel's results change (part of the AIC cache key)
KERNEL_VERSION = "1"

#: default memory budget of the normalwash matrices held by :func:`iter_half_model_qjj`
DEFAULT_MAX_BYTES = 2 * 1024**3
#: bound of the phases k x, k1 u1 (rad) of the kernel's own sine and cosine
_MAX_PHASE = 1e6
#: matrices from this size on are inverted in place (:func:`_neg_inv`)
_IN_PLACE_MIN = 1000

_METHODS = ("parabolic", "quartic")


# --------------------------------------------------------------------------------------------
# the switch
# --------------------------------------------------------------------------------------------


def resolve_implementation(implementation: str | None = None) -> str:
    """The implementation to use: ``implementation`` if given, else ``$AEROSERVO_DLM``, else
    :data:`DEFAULT_IMPLEMENTATION`.

    Raises
    ------
    ModelError
        For a name other than ``"aeroservo"`` or ``"panelaero"``.
    """
    where = "implementation"
    if implementation is None:
        implementation = os.environ.get(ENV_VAR, "").strip() or DEFAULT_IMPLEMENTATION
        where = f"${ENV_VAR}"
    if implementation not in IMPLEMENTATIONS:
        raise ModelError(
            f"{where} = {implementation!r}: expected one of {', '.join(IMPLEMENTATIONS)}"
        )
    return implementation


def _panelaero_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("panelaero")
    except PackageNotFoundError:  # pragma: no cover - a dependency
        return "unknown"


def implementation_tag(implementation: str | None = None) -> str:
    """Name and version of the (resolved) implementation, e.g. ``"aeroservo-dlm-1"`` or
    ``"panelaero-2025.8"``: part of the AIC cache key."""
    impl = resolve_implementation(implementation)
    if impl == "aeroservo":
        return f"aeroservo-dlm-{KERNEL_VERSION}"
    return f"panelaero-{_panelaero_version()}"


# --------------------------------------------------------------------------------------------
# geometry and the kernel call
# --------------------------------------------------------------------------------------------


def _kernels():
    from aeroservo.aero import _dlm_numba

    return _dlm_numba


def _method_flag(method: str) -> bool:
    if method not in _METHODS:
        raise ModelError(f"method: expected 'parabolic' or 'quartic', got {method!r}")
    return method == "quartic"


def _box_arrays(grid: BoxGrid) -> tuple[np.ndarray, ...]:
    """PanelAero's aerogrid arrays of ``grid`` and each box's doublet-line semi-width,
    dihedral sine, cosine and angle, and sweep tangent (as ``DLM.calc_Ajj`` derives them)."""
    ag = grid.panelaero_grid()
    pm = np.ascontiguousarray(ag["offset_P1"], dtype=np.float64)
    pp = np.ascontiguousarray(ag["offset_P3"], dtype=np.float64)
    d = pp - pm
    with np.errstate(all="ignore"):
        e = np.abs(0.5 * np.sqrt(d[:, 2] ** 2 + d[:, 1] ** 2))
        sin_g = d[:, 2] / (2.0 * e)
        cos_g = d[:, 1] / (2.0 * e)
        tan_l = d[:, 0] / (2.0 * e)
        gamma = np.arcsin(sin_g)
    arrays = (ag["offset_j"], pm, pp, ag["offset_l"], ag["N"], ag["A"], ag["l"],
              e, sin_g, cos_g, tan_l, gamma)
    return tuple(np.ascontiguousarray(a, dtype=np.float64) for a in arrays)


def _frequencies(k_dimensional: ArrayLike) -> np.ndarray:
    k = np.array(k_dimensional, dtype=np.float64, ndmin=1)
    if k.ndim != 1 or not np.all(np.isfinite(k)) or np.any(k < 0.0):
        raise ModelError(f"k_dimensional: expected finite frequencies omega/V >= 0, got {k}")
    return k


def _run(grid: BoxGrid, mach: float, k: np.ndarray, method: str, col_a: np.ndarray,
         col_b: np.ndarray, out_plus: np.ndarray, out_minus: np.ndarray) -> None:
    quartic = _method_flag(method)
    mach = float(mach)
    if not (math.isfinite(mach) and 0.0 <= mach < 1.0):
        raise ModelError(f"Mach number {mach:g}: the doublet-lattice method is subsonic "
                         "(0 <= M < 1)")
    kpos = np.flatnonzero(k > 0.0).astype(np.int64)
    ks = np.ascontiguousarray(k[kpos])
    boxes = _box_arrays(grid)
    if ks.size:
        # the kernel's sine and cosine reduce their arguments exactly below about 1.6e6; the
        # phases are at most omega/V (|x| + r1 |u1|) <= k 4 D / beta^2 (D: the grid's extent)
        points = np.concatenate([boxes[0], boxes[1], boxes[2]])
        extent = float(np.linalg.norm(np.ptp(points, axis=0)))
        bound = float(ks.max()) * 4.0 * extent / (1.0 - mach * mach)
        if not bound < _MAX_PHASE:
            raise ModelError(
                f"omega/V = {ks.max():g} 1/m over a grid of extent {extent:g} m at M = "
                f"{mach:g}: phases up to {bound:.3g} rad exceed the compiled kernel's range "
                f"({_MAX_PHASE:g}); use implementation='panelaero'")
    _kernels().aic_rows(*boxes, mach, ks, kpos, int(k.size), quartic,
                        np.ascontiguousarray(col_a, dtype=np.int64),
                        np.ascontiguousarray(col_b, dtype=np.int64), out_plus, out_minus)


def _check_finite(name: str, a: np.ndarray) -> None:
    if not np.all(np.isfinite(a)):
        bad = np.argwhere(~np.isfinite(a))[0]
        raise SolverError(
            f"{name}: non-finite influence coefficient at {tuple(int(i) for i in bad)} "
            "(degenerate or coincident boxes, or a collocation point on a doublet line?)"
        )


_NO_MINUS = np.zeros((0, 0, 0), dtype=np.complex128)


def aic(grid: BoxGrid, mach: float, k_dimensional: ArrayLike,
        method: str = "quartic") -> ComplexArray:
    """Normalwash influence matrices :math:`A = A_{VLM} + \\Delta A_{DLM}` of ``grid`` as
    given (no symmetry), the equivalent of PanelAero's ``VLM.calc_Ajj(...)[0] +
    DLM.calc_Ajj(...)`` (the increment is zero at k = 0), for all frequencies at once.

    Parameters
    ----------
    grid : BoxGrid
    mach : float
        0 <= M < 1.
    k_dimensional : array_like
        Frequencies :math:`\\bar k = \\omega / V` (1/m), >= 0, any order.
    method : {"parabolic", "quartic"}

    Returns
    -------
    ndarray of complex, shape (n_k, n, n)
        ``[i, receiving box, sending box]``.
    """
    k = _frequencies(k_dimensional)
    n = grid.n
    out = np.empty((k.size, n, n), dtype=np.complex128)
    idx = np.arange(n)
    _run(grid, mach, k, method, idx, np.full(n, -1), out, _NO_MINUS)
    _check_finite("AIC", out)
    return out


def _mirror_columns(grid: BoxGrid) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(i_r, i_p, col_b): right-half and plane boxes of the half model ``grid`` and, per box,
    the column of its mirror image in ``grid.full_span()`` (-1 for plane boxes)."""
    side = np.asarray(grid.side)
    if np.any((side != 1) & (side != 0)):
        raise ModelError("half model: expected boxes of the right half (side +1) and of the "
                         "plane y = 0 (side 0) only")
    i_r = np.flatnonzero(side == 1)
    i_p = np.flatnonzero(side == 0)
    col_b = np.full(grid.n, -1, dtype=np.int64)
    col_b[i_r] = grid.n + np.arange(i_r.size)
    return i_r, i_p, col_b


def half_model_normalwash(grid: BoxGrid, mach: float, k_dimensional: ArrayLike,
                          method: str = "quartic", *, out: tuple[np.ndarray, np.ndarray] |
                          None = None) -> tuple[ComplexArray, ComplexArray]:
    """The mirror sums and differences of the full-span normalwash matrix of a half model.

    With F = ``grid.full_span()`` (boxes 0..n-1 those of ``grid``, then the mirror images L of
    the right-half boxes R), A its influence matrix and m(j) the mirror of box j:

    .. math::

        S[:, i, j] = A_{ij} + A_{i\\,m(j)}, \\qquad D[:, i, j] = A_{ij} - A_{i\\,m(j)}
        \\qquad (i, j < n;\\ S_{ij} = D_{ij} = A_{ij} \\text{ for plane boxes } j),

    so that :math:`A_{RR} + A_{RL}` = ``S[:, R][:, :, R]`` and the antisymmetric matrix of
    :func:`aeroservo.aero.dlm_half.half_model_qjj` is ``D`` (rows and columns R and P). Computes
    only the n x (2n - n_P) pairs needed.

    Parameters
    ----------
    grid : BoxGrid
        Half model (right half and plane boxes).
    mach, k_dimensional, method
        As in :func:`aic`.
    out : (S, D), optional
        Complex arrays of shape (n_k, n, n) to write into.

    Returns
    -------
    (S, D) : ndarrays of complex, shape (n_k, n, n)
    """
    k = _frequencies(k_dimensional)
    n = grid.n
    _, _, col_b = _mirror_columns(grid)
    if out is None:
        s = np.empty((k.size, n, n), dtype=np.complex128)
        d = np.empty((k.size, n, n), dtype=np.complex128)
    else:
        s, d = out
        for a in (s, d):
            if a.shape != (k.size, n, n) or a.dtype != np.complex128 or \
                    not a.flags.c_contiguous:
                raise ModelError(f"out: expected C-contiguous complex128 arrays of shape "
                                 f"{(k.size, n, n)}")
    _run(grid.full_span(), mach, k, method, np.arange(n), col_b, s, d)
    _check_finite("symmetric AIC", s)
    _check_finite("antisymmetric AIC", d)
    return s, d


def neg_inverse(a: np.ndarray, name: str) -> np.ndarray:
    """:math:`-A^{-1}` by an LU factorization (raises SolverError if A is singular): the
    inverse of both implementations (PanelAero's influence matrices and ours), so that they
    differ only by the kernels' round-off."""
    import warnings

    import scipy.linalg

    n = a.shape[0]
    if n == 0:
        return np.zeros((0, 0), dtype=np.complex128)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", scipy.linalg.LinAlgWarning)
            lu = scipy.linalg.lu_factor(a, check_finite=False)
        if np.any(np.diag(lu[0]) == 0.0):
            raise np.linalg.LinAlgError("exactly singular")
        q = scipy.linalg.lu_solve(lu, -np.eye(n, dtype=a.dtype), check_finite=False)
    except (np.linalg.LinAlgError, scipy.linalg.LinAlgWarning, ValueError) as exc:
        raise SolverError(f"{name}: the influence matrix is singular ({exc})") from exc
    q = np.asarray(q, dtype=np.complex128)
    _check_finite(name, q)
    return q


def _neg_inv(a: np.ndarray, name: str) -> np.ndarray:
    """:math:`-a^{-1}` of a C-contiguous complex (n, n) array.

    Below :data:`_IN_PLACE_MIN` rows by the LU factorization and solve of
    :func:`neg_inverse`, the PanelAero path's arithmetic (the validation
    cases then differ from PanelAero only by the kernels' round-off); from there on in the
    array's memory, LU and LAPACK's getri with the optimal workspace on the Fortran view
    :math:`a^T` (no n x n copy, a quarter fewer operations; real arithmetic for a real matrix,
    k = 0).
    """
    import scipy.linalg

    if a.shape[0] < _IN_PLACE_MIN:
        return neg_inverse(a, name)
    try:
        if not np.any(a.imag):  # k = 0: a real matrix, a quarter of the work
            r = np.ascontiguousarray(a.real)
            r = scipy.linalg.inv(r.T, overwrite_a=True, check_finite=False).T
            a[...] = r
            q = a
        else:
            q = scipy.linalg.inv(a.T, overwrite_a=True, check_finite=False).T
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise SolverError(f"{name}: the influence matrix is singular ({exc})") from exc
    np.negative(q, out=q)
    _check_finite(name, q)
    return q


def _into(target: np.ndarray, q: np.ndarray) -> None:
    if not (q.ctypes.data == target.ctypes.data and q.strides == target.strides):
        target[...] = q


def _invert_pair(s: np.ndarray, d: np.ndarray, i_r: np.ndarray, i_p: np.ndarray) -> None:
    """In place: S -> Q_sym (zero on plane rows/columns), D -> Q_anti, for one k."""
    n = s.shape[0]
    if i_r.size == n:  # no plane boxes: R is every box, in order
        _into(s, _neg_inv(s, "symmetric Qjj"))
    else:
        q = _neg_inv(s[np.ix_(i_r, i_r)], "symmetric Qjj")
        s[...] = 0.0
        s[np.ix_(i_r, i_r)] = q
        del q
    idx = np.concatenate([i_r, i_p])
    if np.array_equal(idx, np.arange(n)):
        _into(d, _neg_inv(d, "antisymmetric Qjj"))
    else:
        d[np.ix_(idx, idx)] = _neg_inv(d[np.ix_(idx, idx)], "antisymmetric Qjj")


def half_model_qjj(grid: BoxGrid, mach: float, k_dimensional: ArrayLike,
                   method: str = "quartic", *, progress: Progress | None = None,
                   workers: int | None = None) -> tuple[ComplexArray, ComplexArray]:
    """Symmetric and antisymmetric :math:`Q_{jj}` of a half model at all frequencies.

    The reduction of :func:`aeroservo.aero.dlm_half.half_model_qjj` (which calls this for
    ``implementation="aeroservo"``): :math:`Q_{sym} = -(A_{RR} + A_{RL})^{-1}` on R (zero on
    P), :math:`Q_{anti} = -[[A_{RR} - A_{RL}, A_{RP}], [A_{PR} - A_{PL}, A_{PP}]]^{-1}`.
    The normalwash matrices of all frequencies come from one pass of the kernel
    (:func:`half_model_normalwash`), written into the result arrays and inverted in place.

    Parameters
    ----------
    grid, mach, k_dimensional, method
        As in :func:`half_model_normalwash`.
    progress : callable(done, total), optional
        Called with (0, n_k) before the kernel pass and (i, n_k) when i frequencies'
        matrices are complete.
    workers : int, optional
        Processes that share the inversions (this one included; the same bits for any
        number): default ``$AEROSERVO_AIC_WORKERS``, else the usable CPUs from 600 boxes on
        (:func:`aeroservo.aero._invert_parallel.inversion_processes`).

    Returns
    -------
    (q_sym, q_anti) : ndarrays of complex, shape (n_k, n, n)
    """
    from aeroservo.aero._invert_parallel import inversion_processes, shared_pair

    k = _frequencies(k_dimensional)
    i_r, i_p, _ = _mirror_columns(grid)
    processes = inversion_processes(k.size, grid.n, workers)
    if progress is not None:
        progress(0, k.size)
    if processes == 1:
        s, d = half_model_normalwash(grid, mach, k, method)
        _invert_all(s, d, i_r, i_p, progress)
        return s, d
    # the helpers start first, so that their start overlaps the kernel pass
    with shared_pair(k.size, grid.n, processes, i_r, i_p, _invert_pair) as (s, d, invert):
        half_model_normalwash(grid, mach, k, method, out=(s, d))
        invert(progress)
    return s, d


def _invert_all(s: np.ndarray, d: np.ndarray, i_r: np.ndarray, i_p: np.ndarray,
                progress: Progress | None) -> None:
    """:func:`_invert_pair` for every k, on one BLAS thread (bit-reproducible)."""
    from aeroservo._blas import single_thread_blas

    n_k = s.shape[0]
    with single_thread_blas():
        for i in range(n_k):
            _invert_pair(s[i], d[i], i_r, i_p)
            if progress is not None:
                progress(i + 1, n_k)


def iter_half_model_qjj(grid: BoxGrid, mach: float, k_dimensional: ArrayLike,
                        method: str = "quartic", *, max_bytes: int = DEFAULT_MAX_BYTES,
                        k_chunk: int | None = None, progress: Progress | None = None,
                        ) -> Iterator[tuple[int, ComplexArray, ComplexArray]]:
    """Stream the symmetric and antisymmetric :math:`Q_{jj}` of a half model, k by k.

    The frequencies are processed in chunks of ``k_chunk`` (default: as many as fit
    ``max_bytes`` with their two n x n complex normalwash matrices each, at least one): one
    kernel pass per chunk, then one inversion pair per k. Memory: the chunk's matrices plus
    the temporaries of one inversion (about 3 n x n complex).

    Yields
    ------
    (i, q_sym, q_anti)
        Index into ``k_dimensional`` and the two (n, n) matrices of that frequency (views
        into the chunk's buffer, valid until the next chunk: copy to keep them).
    """
    from aeroservo._blas import single_thread_blas

    k = _frequencies(k_dimensional)
    n = grid.n
    i_r, i_p, _ = _mirror_columns(grid)
    per_k = 2 * n * n * 16
    if k_chunk is None:
        k_chunk = max(1, int(max_bytes // max(per_k, 1)))
    k_chunk = max(1, min(int(k_chunk), k.size))
    if progress is not None:
        progress(0, k.size)
    buf_s = np.empty((k_chunk, n, n), dtype=np.complex128)
    buf_d = np.empty((k_chunk, n, n), dtype=np.complex128)
    for start in range(0, k.size, k_chunk):
        kc = k[start:start + k_chunk]
        s, d = buf_s[:kc.size], buf_d[:kc.size]
        half_model_normalwash(grid, mach, kc, method, out=(s, d))
        for j in range(kc.size):
            with single_thread_blas():
                _invert_pair(s[j], d[j], i_r, i_p)
            if progress is not None:
                progress(start + j + 1, k.size)
            yield start + j, s[j], d[j]


def warm_up() -> float:
    """Compile (or load from numba's cache) the kernel; returns the seconds it took."""
    from aeroservo.aero.geometry import AeroModel, MacroPanel

    t0 = time.perf_counter()
    wing = MacroPanel("w", (0.0, 0.0, 0.0), 1.0, (0.0, 1.0, 0.0), 1.0, 2, 1)
    half_model_normalwash(AeroModel((wing,)).grid(), 0.5, [0.0, 1.0], "quartic")
    return time.perf_counter() - t0
