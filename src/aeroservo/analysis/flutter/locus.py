"""Root loci over airspeed: the tracked roots (:class:`RootLocus`), their V-g / V-f data
(:class:`VGData`, :func:`vg_data`) and the check of a speed sweep (:func:`check_speeds`).
Conventions in :mod:`aeroservo.analysis.flutter`."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aeroservo._checks import positive_number as _positive
from aeroservo.errors import ModelError

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]
BoolArray = NDArray[np.bool_]

#: ``eig_at(V) -> (roots, vectors)``: roots (n_roots,) complex in 1/s; vectors
#: (n_x, n_roots) with unit columns, or None.
EigenSolver = Callable[[float], tuple[ComplexArray, ComplexArray | None]]


def check_speeds(speeds: ArrayLike, name: str = "speeds") -> FloatArray:
    """Return ``speeds`` as a float array; raise ModelError unless it is a non-empty 1-D array
    of finite, strictly positive, strictly increasing airspeeds (m/s)."""
    try:
        v = np.array(speeds, dtype=np.float64, copy=True).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise ModelError(
            f"{name}: expected a 1-D array of airspeeds in m/s, got {speeds!r}"
        ) from exc
    if np.ndim(speeds) > 1:
        raise ModelError(f"{name}: expected a 1-D array, got shape {np.shape(speeds)}")
    if v.size == 0:
        raise ModelError(f"{name}: expected at least one airspeed, got none")
    bad = np.flatnonzero(~np.isfinite(v))
    if bad.size:
        raise ModelError(f"{name}[{bad[0]}]: expected a finite airspeed, got {v[bad[0]]}")
    bad = np.flatnonzero(v <= 0.0)
    if bad.size:
        raise ModelError(f"{name}[{bad[0]}]: airspeed must be > 0 m/s, got {v[bad[0]]}")
    bad = np.flatnonzero(np.diff(v) <= 0.0)
    if bad.size:
        i = int(bad[0])
        raise ModelError(
            f"{name}: must be strictly increasing, {name}[{i}] = {v[i]} >= "
            f"{name}[{i + 1}] = {v[i + 1]}"
        )
    return v


@dataclass(frozen=True, eq=False)
class RootLocus:
    """Roots of a family of linear systems over airspeed, tracked branch by branch.

    Parameters
    ----------
    speeds : ndarray, shape (n_v,)
        Airspeeds, m/s, strictly increasing (the requested ones plus any inserted by the
        adaptive refinement, see ``inserted``).
    roots : ndarray of complex, shape (n_v, n_roots)
        Roots :math:`\\lambda` in 1/s; column ``j`` is one branch followed continuously.
    inserted : ndarray of bool, shape (n_v,)
        True for speeds that the tracking inserted (not requested by the caller).
    vectors : ndarray of complex, shape (n_v, n_x, n_roots), or None
        Unit eigenvectors of each root, when stored.
    reference_length : float or None
        Reference length L, m, of the reduced frequency :math:`k = \\omega L/V` (informative;
        used by :func:`flutter_points` to report k).
    solver : EigenSolver or None
        The family's eigen-solver ``eig_at(V)``; :func:`flutter_points` uses it to refine the
        crossings. Not part of equality or repr.

    Notes
    -----
    :math:`\\mathrm{Re}\\,\\lambda` (1/s) is the growth rate (positive = unstable);
    :attr:`damping_ratio` :math:`\\zeta = -\\mathrm{Re}\\,\\lambda/|\\lambda|` and
    :attr:`g` :math:`= 2\\zeta` are positive for stable roots.
    """

    speeds: FloatArray
    roots: ComplexArray
    inserted: BoolArray
    vectors: ComplexArray | None = None
    reference_length: float | None = None
    solver: EigenSolver | None = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        speeds = check_speeds(self.speeds, "RootLocus.speeds")
        roots = np.array(self.roots, dtype=np.complex128, copy=True)
        if roots.ndim != 2 or roots.shape[0] != speeds.size:
            raise ModelError(
                f"RootLocus.roots: expected shape ({speeds.size}, n_roots), got {roots.shape}"
            )
        if not np.all(np.isfinite(roots)):
            raise ModelError("RootLocus.roots: contains NaN or inf")
        inserted = np.array(self.inserted, dtype=bool, copy=True).reshape(-1)
        if inserted.shape != speeds.shape:
            raise ModelError(
                f"RootLocus.inserted: expected shape {speeds.shape}, got {inserted.shape}"
            )
        for arr in (speeds, roots, inserted):
            arr.setflags(write=False)
        object.__setattr__(self, "speeds", speeds)
        object.__setattr__(self, "roots", roots)
        object.__setattr__(self, "inserted", inserted)
        if self.vectors is not None:
            vec = np.array(self.vectors, dtype=np.complex128, copy=True)
            if vec.ndim != 3 or vec.shape[0] != speeds.size or vec.shape[2] != roots.shape[1]:
                raise ModelError(
                    f"RootLocus.vectors: expected shape ({speeds.size}, n_x, {roots.shape[1]}), "
                    f"got {vec.shape}"
                )
            vec.setflags(write=False)
            object.__setattr__(self, "vectors", vec)
        if self.reference_length is not None:
            object.__setattr__(
                self,
                "reference_length",
                _positive("RootLocus.reference_length", self.reference_length),
            )

    @property
    def n_speeds(self) -> int:
        """Number of airspeeds."""
        return int(self.speeds.size)

    @property
    def n_roots(self) -> int:
        """Number of tracked branches."""
        return int(self.roots.shape[1])

    @property
    def real_part(self) -> FloatArray:
        """:math:`\\mathrm{Re}\\,\\lambda`, 1/s (positive = unstable), shape (n_v, n_roots)."""
        return self.roots.real.copy()

    @property
    def frequency_rad_s(self) -> FloatArray:
        """:math:`|\\mathrm{Im}\\,\\lambda|`, rad/s, shape (n_v, n_roots)."""
        return np.abs(self.roots.imag)

    @property
    def frequency_hz(self) -> FloatArray:
        """:math:`|\\mathrm{Im}\\,\\lambda| / 2\\pi`, Hz, shape (n_v, n_roots)."""
        return np.abs(self.roots.imag) / (2.0 * math.pi)

    @property
    def damping_ratio(self) -> FloatArray:
        """:math:`\\zeta = -\\mathrm{Re}\\,\\lambda / |\\lambda|` (positive = stable; 0 for a
        root at the origin), shape (n_v, n_roots)."""
        mod = np.abs(self.roots)
        return np.where(mod > 0.0, -self.roots.real / np.where(mod > 0.0, mod, 1.0), 0.0)

    @property
    def g(self) -> FloatArray:
        """:math:`g = 2\\zeta` (positive = stable), shape (n_v, n_roots)."""
        return 2.0 * self.damping_ratio

    @property
    def reduced_frequency(self) -> FloatArray | None:
        """:math:`k = |\\mathrm{Im}\\,\\lambda|\\,L/V` (None without ``reference_length``)."""
        if self.reference_length is None:
            return None
        return self.frequency_rad_s * self.reference_length / self.speeds[:, None]

    def upper_branches(self, imag_tol: float = 1e-9) -> tuple[int, ...]:
        """Branches to show once per conjugate pair: those that have a sample with
        :math:`\\mathrm{Im}\\,\\lambda > 0` and those that are real throughout.

        ``imag_tol`` is relative to the largest root modulus of the locus.
        """
        scale = float(np.abs(self.roots).max()) if self.roots.size else 0.0
        tol = imag_tol * max(scale, np.finfo(float).tiny)
        im = self.roots.imag
        keep = (im.max(axis=0) > tol) | (np.abs(im).max(axis=0) <= tol)
        return tuple(int(j) for j in np.flatnonzero(keep))


@dataclass(frozen=True, eq=False)
class VGData:
    """V-g and V-f data of selected branches of a :class:`RootLocus`.

    All 2-D arrays have shape (n_v, n_branches); column ``i`` belongs to branch
    ``branches[i]``.

    Attributes
    ----------
    speeds : ndarray, (n_v,)
        Airspeeds, m/s.
    branches : tuple of int
        Branch (column) indices of the locus.
    frequency_hz, frequency_rad_s : ndarray
        :math:`|\\mathrm{Im}\\,\\lambda|/2\\pi` (Hz) and :math:`|\\mathrm{Im}\\,\\lambda|` (rad/s).
    real_part : ndarray
        :math:`\\mathrm{Re}\\,\\lambda`, 1/s, positive = unstable.
    damping_ratio : ndarray
        :math:`\\zeta = -\\mathrm{Re}\\,\\lambda/|\\lambda|`, positive = stable.
    g : ndarray
        :math:`g = 2\\zeta`, positive = stable.
    """

    speeds: FloatArray
    branches: tuple[int, ...]
    frequency_hz: FloatArray
    frequency_rad_s: FloatArray
    real_part: FloatArray
    damping_ratio: FloatArray
    g: FloatArray


def vg_data(locus: RootLocus, branches: Sequence[int] | None = None) -> VGData:
    """V-g / V-f data (frequency, real part, damping ratio, g = 2 zeta) of a root locus.

    Parameters
    ----------
    locus : RootLocus
    branches : sequence of int or None
        Branch indices; default :meth:`RootLocus.upper_branches` (one per conjugate pair, plus
        the real branches).

    Returns
    -------
    VGData
    """
    if not isinstance(locus, RootLocus):
        raise ModelError(f"locus: expected a RootLocus, got {type(locus).__name__}")
    sel = locus.upper_branches() if branches is None else tuple(int(b) for b in branches)
    for b in sel:
        if not 0 <= b < locus.n_roots:
            raise ModelError(f"branches: index {b} out of range [0, {locus.n_roots})")
    idx = list(sel)
    return VGData(
        speeds=locus.speeds.copy(),
        branches=sel,
        frequency_hz=locus.frequency_hz[:, idx],
        frequency_rad_s=locus.frequency_rad_s[:, idx],
        real_part=locus.real_part[:, idx],
        damping_ratio=locus.damping_ratio[:, idx],
        g=locus.g[:, idx],
    )
