"""Tracking the roots of a family of linear systems through a speed sweep: the eigen-solver
of a state-matrix family (:func:`eigen_solver`), the minimum-distance assignment with adaptive
speed insertion (:func:`track_roots`) and its state-matrix shorthand (:func:`root_locus`).
Method in :mod:`aeroservo.analysis.flutter`."""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linear_sum_assignment

from aeroservo.analysis.flutter.locus import ComplexArray, EigenSolver, RootLocus, check_speeds
from aeroservo.errors import ModelError, SolverError

# records keep the name of the module before the split (a package now)
logger = logging.getLogger(__package__)


#: Two candidate roots closer than this (relative to the largest root modulus) are treated as
#: one: swapping them cannot matter, so it is no reason to refine the speed step.
_SAME_ROOT_RTOL = 1e-6
#: Relative size (to the first speed step) of the probe step that starts the predictor.
_PROBE_STEP = 1e-4
#: Hard limit on the speeds inserted by the adaptive refinement, per requested speed.
_MAX_INSERTED_PER_SPEED = 64


def eigen_solver(system_at: Callable[[float], ArrayLike]) -> EigenSolver:
    """Wrap a state-matrix family :math:`A(V)` into an eigen-solver ``eig_at(V)``.

    ``eig_at(V)`` returns the eigenvalues of :math:`A(V)` (1/s) and unit eigenvectors
    (columns), from LAPACK's ``geev`` (``scipy.linalg.eig``); for a real matrix the real
    eigenvalues have an exactly zero imaginary part.

    Raises
    ------
    ModelError
        When ``system_at(V)`` is not a finite square 2-D array.
    """
    if not callable(system_at):
        raise ModelError(
            f"system_at: expected a callable V -> state matrix, got {type(system_at).__name__}"
        )

    def eig_at(speed: float) -> tuple[ComplexArray, ComplexArray]:
        a = np.asarray(system_at(float(speed)))
        if a.ndim != 2 or a.shape[0] != a.shape[1] or a.shape[0] == 0:
            raise ModelError(
                f"system_at({speed!r}): expected a non-empty square state matrix, got shape "
                f"{a.shape}"
            )
        if not np.all(np.isfinite(a)):
            raise ModelError(f"system_at({speed!r}): state matrix contains NaN or inf")
        dtype = np.complex128 if np.iscomplexobj(a) else np.float64
        w, v = scipy.linalg.eig(a.astype(dtype, copy=False), check_finite=False)
        norms = np.linalg.norm(v, axis=0)
        v = v / np.where(norms > 0.0, norms, 1.0)
        return w.astype(np.complex128), v.astype(np.complex128)

    return eig_at


def _call_solver(eig_at: EigenSolver, speed: float, n_expected: int | None) -> tuple:
    w, v = eig_at(speed)
    w = np.asarray(w, dtype=np.complex128).reshape(-1)
    if n_expected is not None and w.size != n_expected:
        raise ModelError(
            f"eig_at({speed!r}): returned {w.size} roots, expected {n_expected} (the number "
            "at the first speed); a tracked family needs a constant number of roots"
        )
    if not np.all(np.isfinite(w)):
        raise SolverError(f"eig_at({speed!r}): roots contain NaN or inf")
    if v is not None:
        v = np.asarray(v, dtype=np.complex128)
        if v.ndim != 2 or v.shape[1] != w.size:
            raise ModelError(
                f"eig_at({speed!r}): vectors must have shape (n_x, {w.size}), got {v.shape}"
            )
    return w, v


def _match(
    pred: ComplexArray,
    w: ComplexArray,
    v_prev: ComplexArray | None,
    v: ComplexArray | None,
    vector_weight: float,
    ambiguity: float,
) -> tuple[NDArray[np.intp], bool]:
    """Assign the new roots ``w`` to the branches (predicted at ``pred``).

    Returns the permutation ``perm`` (``w[perm[i]]`` continues branch ``i``) and whether the
    assignment is ambiguous: some branch's match is not clearly nearer than its second-nearest
    candidate (distance ratio above ``ambiguity``), the two candidates being distinct roots.
    """
    dist = np.abs(pred[:, None] - w[None, :])
    cost = dist
    if vector_weight > 0.0 and v_prev is not None and v is not None:
        sim = np.abs(v_prev.conj().T @ v)
        scale = np.maximum(np.abs(pred)[:, None], np.abs(w)[None, :])
        cost = dist + vector_weight * scale * (1.0 - np.clip(sim, 0.0, 1.0))
    rows, perm = linear_sum_assignment(cost)
    perm = perm[np.argsort(rows)]
    n = w.size
    if n < 2:
        return perm, False
    scale = float(max(np.abs(w).max(), np.abs(pred).max(), np.finfo(float).tiny))
    same = _SAME_ROOT_RTOL * scale
    chosen = cost[np.arange(n), perm]
    masked = cost.copy()
    masked[np.arange(n), perm] = np.inf
    second = masked.min(axis=1)
    j2 = masked.argmin(axis=1)
    distinct = np.abs(w[perm] - w[j2]) > same
    ambiguous = (chosen > ambiguity * second) & distinct & (chosen > same)
    return perm, bool(np.any(ambiguous))


def _margin(pred: ComplexArray, w: ComplexArray, perm: NDArray[np.intp]) -> float:
    """Largest ratio, over the branches, of the chosen distance to the distance of the next
    nearest distinct root (0: every match is unmistakable)."""
    dist = np.abs(pred[:, None] - w[None, :])
    n = w.size
    scale = float(max(np.abs(w).max(), np.abs(pred).max(), np.finfo(float).tiny))
    same = _SAME_ROOT_RTOL * scale
    chosen = dist[np.arange(n), perm]
    other = dist.copy()
    other[np.abs(w[None, :] - w[perm][:, None]) <= same] = np.inf
    second = other.min(axis=1)
    ratio = np.where(chosen > same, chosen / np.maximum(second, np.finfo(float).tiny), 0.0)
    return float(ratio.max()) if n else 0.0


def track_roots(
    eig_at: EigenSolver,
    speeds: ArrayLike,
    *,
    track: bool = True,
    vector_weight: float = 0.0,
    ambiguity: float = 0.5,
    max_refinements: int = 6,
    store_vectors: bool = False,
    reference_length: float | None = None,
    check_ratio: float | None = 0.05,
) -> RootLocus:
    """Roots of an eigen-solver family over airspeed, tracked continuously.

    At each new speed :math:`V_{n+1}` the roots :math:`\\lambda_j(V_{n+1})` are assigned to
    the branches by minimizing the total distance to the branches' predictions
    :math:`\\hat\\lambda_i = \\lambda_i(V_n) + (\\lambda_i(V_n) - \\lambda_i(V_{n-1}))
    (V_{n+1} - V_n)/(V_n - V_{n-1})` (at the second speed, the slope comes from a probe
    solution at :math:`V_0 + 10^{-4}(V_1 - V_0)`),

    .. math::

        \\min_\\sigma \\sum_i c_{i\\sigma(i)}, \\qquad
        c_{ij} = |\\hat\\lambda_i - \\lambda_j| + w\\,\\max(|\\hat\\lambda_i|, |\\lambda_j|)
                 \\,(1 - |v_i^H v_j|),

    (Hungarian algorithm [2]_; the eigenvector term only with ``vector_weight`` w > 0). A
    match is *ambiguous* when some branch's cost exceeds ``ambiguity`` times its cost to the
    second-best distinct candidate, or when two half steps (through the mid speed, each with
    its own prediction) assign the roots differently from the full step; the step is then
    halved (the mid speed is inserted), at most ``max_refinements`` times below each
    requested step. A match still ambiguous at the smallest step (a branch point where two
    real roots meet, say) is accepted as it is.

    Parameters
    ----------
    eig_at : EigenSolver
        ``eig_at(V) -> (roots, vectors)``, a constant number of roots at every speed.
    speeds : array_like, shape (n,)
        Airspeeds, m/s, > 0 and strictly increasing.
    track : bool
        If False, no matching and no refinement: the roots of each speed are sorted by
        imaginary then real part (for comparison; sorting swaps branches that cross).
    vector_weight : float
        Weight w >= 0 of the eigenvector dissimilarity in the matching cost (default 0).
    ambiguity : float
        Ratio in (0, 1) above which a match counts as ambiguous (default 0.5).
    max_refinements : int
        Largest number of halvings of a requested speed step (default 6, i.e. steps down to
        1/64 of it).
    store_vectors : bool
        Keep the eigenvectors in :attr:`RootLocus.vectors`.
    reference_length : float or None
        Reference length L (m) to store in the locus.
    check_ratio : float or None
        Each step is verified by step doubling (two half steps must give the same
        assignment) unless every branch's match is at least ``1 / check_ratio`` times nearer
        than any other root (default 0.05: 20 times); None verifies every step.

    Returns
    -------
    RootLocus
        With ``solver=eig_at``.

    Raises
    ------
    ModelError
        Bad speeds or options; a solver whose number of roots changes with speed.
    """
    v_req = check_speeds(speeds)
    if not callable(eig_at):
        raise ModelError(f"eig_at: expected a callable, got {type(eig_at).__name__}")
    vector_weight = float(vector_weight)
    if not (math.isfinite(vector_weight) and vector_weight >= 0.0):
        raise ModelError(f"vector_weight: expected a finite value >= 0, got {vector_weight}")
    ambiguity = float(ambiguity)
    if not 0.0 < ambiguity < 1.0:
        raise ModelError(f"ambiguity: expected a value in (0, 1), got {ambiguity}")
    if (
        isinstance(max_refinements, bool)
        or not isinstance(max_refinements, (int, np.integer))
        or max_refinements < 0
    ):
        raise ModelError(f"max_refinements: expected an integer >= 0, got {max_refinements!r}")
    max_refinements = int(max_refinements)
    need_vectors = store_vectors or vector_weight > 0.0

    w0, x0 = _call_solver(eig_at, float(v_req[0]), None)
    n = w0.size
    if n == 0:
        raise ModelError(f"eig_at({v_req[0]!r}): returned no roots")
    if need_vectors and x0 is None:
        raise ModelError("eig_at: returns no eigenvectors, needed for store_vectors/vector_weight")

    if not track:
        roots, vecs = [], []
        for i, speed in enumerate(v_req):
            w, x = (w0, x0) if i == 0 else _call_solver(eig_at, float(speed), n)
            order = np.lexsort((w.real, w.imag))
            roots.append(w[order])
            if store_vectors:
                vecs.append(x[:, order])
        return RootLocus(
            speeds=v_req,
            roots=np.array(roots),
            inserted=np.zeros(v_req.size, dtype=bool),
            vectors=np.array(vecs) if store_vectors else None,
            reference_length=reference_length,
            solver=eig_at,
        )

    acc_v: list[float] = [float(v_req[0])]
    acc_w: list[ComplexArray] = [w0]
    acc_x: list[ComplexArray | None] = [x0 if need_vectors else None]
    acc_ins: list[bool] = [False]
    slope0: ComplexArray | None = None
    if v_req.size > 1:
        # a probe just after the first speed gives the first step a predictor too
        dv = _PROBE_STEP * float(v_req[1] - v_req[0])
        wp, xp = _call_solver(eig_at, float(v_req[0]) + dv, n)
        perm, _ = _match(w0, wp, acc_x[0], xp if need_vectors else None, vector_weight, ambiguity)
        slope0 = (wp[perm] - w0) / dv
    cache: dict[float, tuple] = {}

    def solve(speed: float) -> tuple:
        if speed not in cache:
            cache[speed] = _call_solver(eig_at, speed, n)
        return cache[speed]

    def predict(speed: float) -> ComplexArray:
        if len(acc_v) >= 2:
            ratio = (speed - acc_v[-1]) / (acc_v[-1] - acc_v[-2])
            return acc_w[-1] + (acc_w[-1] - acc_w[-2]) * ratio
        return acc_w[-1] + slope0 * (speed - acc_v[-1])

    def xs(x: ComplexArray | None) -> ComplexArray | None:
        return x if need_vectors else None

    n_forced = 0
    for target in v_req[1:]:
        target = float(target)
        h_min = (target - acc_v[-1]) / 2.0**max_refinements
        pending = [target]
        inserted_here = 0
        while pending:
            vt = pending[-1]
            w, x = solve(vt)
            perm, ambiguous = _match(predict(vt), w, acc_x[-1], xs(x), vector_weight, ambiguity)
            step = vt - acc_v[-1]
            can_refine = step > 1.5 * h_min and inserted_here < _MAX_INSERTED_PER_SPEED
            vm = acc_v[-1] + 0.5 * step
            if not ambiguous and can_refine and (
                    check_ratio is None or _margin(predict(vt), w, perm) > check_ratio):
                # step-doubling check: two half steps must give the same assignment (skipped
                # where every match is at least 1/check_ratio times nearer than any other)
                wm, xm = solve(vm)
                perm_m, amb_m = _match(predict(vm), wm, acc_x[-1], xs(xm), vector_weight, ambiguity)
                wm = wm[perm_m]
                pred2 = wm + (wm - acc_w[-1]) * ((vt - vm) / (vm - acc_v[-1]))
                xm_sorted = xm[:, perm_m] if need_vectors else None
                perm2, amb2 = _match(pred2, w, xm_sorted, xs(x), vector_weight, ambiguity)
                same = _SAME_ROOT_RTOL * float(max(np.abs(w).max(), np.finfo(float).tiny))
                consistent = bool(np.all(np.abs(w[perm2] - w[perm]) <= same))
                ambiguous = amb_m or amb2 or not consistent
            if ambiguous and can_refine:
                pending.append(vm)
                inserted_here += 1
                continue
            if ambiguous:
                n_forced += 1
            pending.pop()
            acc_v.append(vt)
            acc_w.append(w[perm])
            acc_x.append(x[:, perm] if need_vectors else None)
            acc_ins.append(vt != target)
        cache.clear()
    if n_forced:
        logger.debug(
            "track_roots: %d matches stayed ambiguous at the smallest step (branch points or "
            "near-coincident roots)",
            n_forced,
        )
    return RootLocus(
        speeds=np.array(acc_v),
        roots=np.array(acc_w),
        inserted=np.array(acc_ins),
        vectors=np.array(acc_x) if store_vectors else None,
        reference_length=reference_length,
        solver=eig_at,
    )


def root_locus(
    system_at: Callable[[float], ArrayLike],
    speeds: Sequence[float] | ArrayLike,
    *,
    track: bool = True,
    vector_weight: float = 0.0,
    ambiguity: float = 0.5,
    max_refinements: int = 6,
    store_vectors: bool = False,
    reference_length: float | None = None,
) -> RootLocus:
    """Root locus of a state-matrix family :math:`\\dot x = A(V)\\,x` over airspeed.

    The eigenvalues of :math:`A(V)` (1/s) are computed at each speed and tracked
    continuously by :func:`track_roots` (minimum-distance assignment to the extrapolated
    branches, adaptive insertion of speeds where a match is ambiguous), not by sorting.

    Parameters
    ----------
    system_at : callable
        ``system_at(V) -> A``, the square state matrix at airspeed V (m/s), e.g. Eq. (6) of the
        reference paper.
    speeds : array_like
        Airspeeds, m/s, > 0 and strictly increasing.
    track, vector_weight, ambiguity, max_refinements, store_vectors, reference_length
        See :func:`track_roots`.

    Returns
    -------
    RootLocus
        Tracked roots; its ``solver`` re-solves :math:`A(V)` (used by :func:`flutter_points`).

    Examples
    --------
    >>> import numpy as np
    >>> from aeroservo.analysis import flutter_points, root_locus
    >>> A = lambda V: np.array([[V - 1.0, -2.0], [2.0, -1.0]])  # tr = V - 2, det = 5 - V
    >>> locus = root_locus(A, np.linspace(0.5, 3.0, 11))
    >>> [round(p.speed, 9) for p in flutter_points(locus)]
    [2.0]
    """
    return track_roots(
        eigen_solver(system_at),
        speeds,
        track=track,
        vector_weight=vector_weight,
        ambiguity=ambiguity,
        max_refinements=max_refinements,
        store_vectors=store_vectors,
        reference_length=reference_length,
    )
