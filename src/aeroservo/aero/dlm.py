"""Doublet-lattice aerodynamic influence coefficients: a wrapper around DLR's PanelAero.

The doublet-lattice method (DLM; Albano & Rodden 1969 [1]_, Rodden et al. 1971/1998 [2]_ [3]_)
gives, for a lattice of boxes (:class:`~aeroservo.aero.geometry.BoxGrid`) oscillating
harmonically (time dependence :math:`e^{i\\omega t}`) in a subsonic stream, the matrix
:math:`Q_{jj}` relating the normalwash at the boxes' collocation points to their pressure jumps,

.. math::

    \\Delta c_{p,j} = \\sum_i Q_{jj}[j, i]\\, \\frac{w_i}{V}, \\qquad Q_{jj} = -A^{-1},

with the conventions

* ``w_i`` is the normalwash at the 3/4-chord mid-span point (``BoxGrid.collocation_points``)
  of box i, positive along the box normal :math:`N_i` (``BoxGrid.normals``, up for a wing);
* :math:`\\Delta c_p` is the pressure-jump coefficient, positive along N; the force on box j is
  :math:`F_j = q\\, S_j\\, \\Delta c_{p,j}\\, N_j` (``S_j`` = ``BoxGrid.areas``, q the dynamic
  pressure), acting at the 1/4-chord mid-span load point (``BoxGrid.load_points``);
* for a surface displacement z(x) e^{iωt} along N the normalwash is
  :math:`w/V = -(\\partial z/\\partial x + i \\bar k z)` with the *dimensional* frequency
  :math:`\\bar k = \\omega / V` (1/m): plunge h (up) gives :math:`w/V = -i\\bar k h`, a pitch
  :math:`\\alpha` (nose up) about :math:`x_0` gives :math:`w/V = \\alpha(1 + i\\bar k(x - x_0))`.

``A`` is the sum of PanelAero's steady vortex-lattice matrix (``VLM.calc_Ajj``, horseshoe
vortices on the 1/4-chord lines) and the oscillatory doublet-lattice increment
(``DLM.calc_Ajj``, which excludes the steady kernel).

Implementations
---------------
The functions that compute A take ``implementation="aeroservo"`` (the default) or
``"panelaero"``; left at None, the environment variable ``AEROSERVO_DLM`` decides
(:func:`aeroservo.aero.dlm_kernel.resolve_implementation`). ``"panelaero"`` calls PanelAero
as described here; ``"aeroservo"`` evaluates the same formulation with the compiled kernel of
:mod:`aeroservo.aero.dlm_kernel` (all k of one Mach number in one pass, half models
directly; equal to PanelAero to round-off, about 1e-14 relative).

Reduced frequency
-----------------
The project's reduced frequency is :math:`k = \\omega L / V` with L the model's reference
length; PanelAero's is :math:`\\bar k = \\omega / V`. :func:`reduced_to_dimensional` is the
single place where one is converted to the other; :meth:`DoubletLattice.aic` and
:meth:`DoubletLattice.qjj` take :math:`\\bar k`, :func:`half_model_qjj` and
:func:`full_span_qjj` take k and L.

Symmetric half models
---------------------
:func:`half_model_qjj` computes the AIC of the full span once per (Mach, k) and reduces it to
the symmetric and the antisymmetric AICs of the half model (see its docstring). PanelAero's own
``xz_symmetry`` options are not used (they are wrong for k > 0 and for dihedral, and there is
no antisymmetric one; ``docs/dev/panelaero.md``).

PanelAero hygiene
-----------------
PanelAero is imported lazily and its import-time ``np.seterr(all='ignore')`` is undone; every
call runs under ``np.errstate(all='ignore')`` (singular intermediates are expected), on fresh
float64 copies of the grid arrays (``VLM.calc_Ajj`` scales x coordinates in place), and with a
``logging.NullHandler`` on the root logger if it has none (PanelAero's module-level
``logging.debug`` calls would otherwise install a stderr handler through ``basicConfig``).
Every result is checked finite.

References
----------
.. [1] E. Albano and W. P. Rodden, "A doublet-lattice method for calculating lift distributions
   on oscillating surfaces in subsonic flows", AIAA Journal 7(2), 1969.
.. [2] W. P. Rodden, J. P. Giesing and T. P. Kalman, "New developments and applications of the
   subsonic doublet-lattice method for nonplanar configurations", AGARD-CP-80-71, 1971.
.. [3] W. P. Rodden, P. F. Taylor and S. C. McIntosh, "Further refinement of the subsonic
   doublet-lattice method", Journal of Aircraft 35(5), 1998.
.. [4] A. Voß, PanelAero (DLR), https://github.com/DLR-AE/PanelAero, version 2025.8.
"""

from __future__ import annotations

import logging
import math
import threading
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from types import ModuleType
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aeroservo.aero import dlm_kernel
from aeroservo.aero.dlm_kernel import neg_inverse, resolve_implementation
from aeroservo.aero.geometry import BoxGrid
from aeroservo.errors import ModelError, SolverError

__all__ = ["DoubletLattice", "reduced_to_dimensional"]

_LOG = logging.getLogger(__name__)

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]

#: PanelAero's VLM zeroes the whole receiving row when a collocation point lies within this
#: distance (m, in the y-z plane) of a trailing-vortex line (``epsilon`` in VLM.py).
_PANELAERO_EPSILON = 10e-6


# --------------------------------------------------------------------------------------------
# PanelAero access
# --------------------------------------------------------------------------------------------


def _panelaero() -> tuple[ModuleType, ModuleType]:
    """Import and return ``(panelaero.VLM, panelaero.DLM)`` leaving numpy's error state as
    it was (``panelaero.DLM`` calls ``np.seterr(all='ignore')`` when first imported)."""
    saved = np.geterr()
    try:
        from panelaero import DLM, VLM
    finally:
        np.seterr(**saved)
    return VLM, DLM


class _RootLoggerGuard:
    """Keeps a ``NullHandler`` on the root logger while PanelAero runs, if it has no handler.

    PanelAero logs through the module-level ``logging.debug/warning/error`` functions, which
    call ``logging.basicConfig()`` (a stderr handler on the root logger) when the root logger
    has no handler. Reference-counted so that concurrent calls are safe.
    """

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._users = 0
        self._handler: logging.Handler | None = None

    @contextmanager
    def __call__(self) -> Iterator[None]:
        root = logging.getLogger()
        with self._lock:
            self._users += 1
            if self._users == 1 and not root.handlers:
                self._handler = logging.NullHandler()
                root.addHandler(self._handler)
        try:
            yield
        finally:
            with self._lock:
                self._users -= 1
                if self._users == 0 and self._handler is not None:
                    root.removeHandler(self._handler)
                    self._handler = None


_root_logger_guard = _RootLoggerGuard()


@contextmanager
def _calling_panelaero() -> Iterator[None]:
    """Context of every call into PanelAero: numpy errors ignored, root logger guarded."""
    with _root_logger_guard(), np.errstate(all="ignore"):
        yield


def _aerogrid(grid: BoxGrid) -> dict:
    """A fresh PanelAero ``aerogrid`` of ``grid`` (new float64 arrays, safe to modify)."""
    ag = grid.panelaero_grid()
    out: dict = {"n": int(ag["n"])}
    for key, value in ag.items():
        if key != "n":
            out[key] = np.array(value, dtype=np.float64, copy=True, order="C")
    return out


def _check_finite(name: str, a: np.ndarray) -> np.ndarray:
    if not np.all(np.isfinite(a)):
        bad = np.argwhere(~np.isfinite(a))[0]
        raise SolverError(
            f"{name}: PanelAero returned a non-finite entry at {tuple(int(i) for i in bad)} "
            "(degenerate or coincident boxes?)"
        )
    return a


def _check_trailing_legs(grid: BoxGrid) -> None:
    """Refuse collocation points lying on a trailing-vortex line of another box.

    PanelAero's ``VLM.calc_induced_velocities`` handles such a point by zeroing the *whole*
    receiving row of the trailing-leg matrices (``np.where(...)[0]`` row indices), which
    silently drops all trailing vortices for that box. This happens when surfaces at the same
    height have box edges at the spanwise station of another box's mid-span.
    """
    ag = grid.panelaero_grid()
    pr = ag["offset_j"][:, 1:]
    for end in ("offset_P1", "offset_P3"):
        pe = ag[end][:, 1:]
        d = np.hypot(pr[:, None, 0] - pe[None, :, 0], pr[:, None, 1] - pe[None, :, 1])
        hit = np.argwhere(d < _PANELAERO_EPSILON)
        if hit.size:
            i, j = (int(v) for v in hit[0])
            raise ModelError(
                f"box {i}: its collocation point {tuple(ag['offset_j'][i])} lies on the "
                f"trailing-vortex line of box {j} (an edge at the same y, z); PanelAero cannot "
                "evaluate this case correctly. Shift one surface's spanwise divisions or height"
            )


# --------------------------------------------------------------------------------------------
# Argument checks and the reduced-frequency conversion
# --------------------------------------------------------------------------------------------


def _check_mach(mach: object) -> float:
    if isinstance(mach, bool) or not isinstance(mach, (int, float, np.integer, np.floating)):
        raise ModelError(f"Mach number: expected a real number, got {mach!r}")
    m = float(mach)
    if not (math.isfinite(m) and 0.0 <= m < 1.0):
        raise ModelError(
            f"Mach number {m:g}: the doublet-lattice method is subsonic (0 <= M < 1)"
        )
    return m


def _check_dimensional_k(k: object) -> float:
    if isinstance(k, bool) or not isinstance(k, (int, float, np.integer, np.floating)):
        raise ModelError(f"k: expected a real frequency omega/V (1/m), got {k!r}")
    kk = float(k)
    if not (math.isfinite(kk) and kk >= 0.0):
        raise ModelError(f"k = {kk:g}: the frequency omega/V must be finite and >= 0 (1/m)")
    return kk


def _check_length(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ModelError(f"{name}: expected a positive length (m), got {value!r}")
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise ModelError(f"{name} = {v:g}: expected a positive, finite length (m)")
    return v


def _reduced_array(k_reduced: ArrayLike, name: str = "k_reduced") -> FloatArray:
    if np.iscomplexobj(k_reduced):
        raise ModelError(f"{name}: reduced frequencies must be real, got {k_reduced!r}")
    try:
        k = np.array(k_reduced, dtype=np.float64, copy=True)
    except (TypeError, ValueError) as exc:
        raise ModelError(f"{name}: expected real reduced frequencies, got {k_reduced!r}") from exc
    ok = np.isfinite(k) & (k >= 0.0)
    if not np.all(ok):
        if k.ndim == 0:
            where, value = name, float(k)
        else:
            idx = tuple(int(i) for i in np.argwhere(~ok)[0])
            where, value = f"{name}[{', '.join(map(str, idx))}]", float(k[idx])
        raise ModelError(f"{where} = {value:g}: a reduced frequency must be finite and >= 0")
    return k


def _k_list(k_reduced: Sequence[float] | ArrayLike) -> FloatArray:
    """A strictly increasing, non-empty 1-D list of finite reduced frequencies >= 0."""
    k = _reduced_array(k_reduced)
    if k.ndim != 1 or k.size == 0:
        raise ModelError(f"k_reduced: expected a non-empty 1-D list, got shape {k.shape}")
    for i in range(1, k.size):
        if k[i] == k[i - 1]:
            raise ModelError(
                f"k_reduced[{i}] = {k[i]:g} duplicates k_reduced[{i - 1}]; "
                "list each reduced frequency once"
            )
        if k[i] < k[i - 1]:
            raise ModelError(
                f"k_reduced[{i}] = {k[i]:g} is smaller than k_reduced[{i - 1}] = {k[i - 1]:g}; "
                "the reduced frequencies must increase strictly"
            )
    return k


def reduced_to_dimensional(
    k_reduced: float | ArrayLike, reference_length: float
) -> float | FloatArray:
    """PanelAero's dimensional frequency :math:`\\bar k = \\omega / V = k / L` (1/m).

    The one place where the project's reduced frequency :math:`k = \\omega L / V` (DESIGN.md)
    is converted to the frequency parameter of PanelAero's ``DLM.calc_Ajj``.

    Parameters
    ----------
    k_reduced : float or array_like
        Reduced frequency k = ωL/V, finite, >= 0.
    reference_length : float
        L, m (> 0); the semi-chord by default in :class:`~aeroservo.aero.geometry.AeroModel`.

    Returns
    -------
    float or ndarray
        :math:`k / L` in 1/m, a float for a scalar ``k_reduced``.

    Raises
    ------
    ModelError
        For a negative, NaN, infinite or complex k, or a non-positive L.
    """
    length = _check_length("reference_length", reference_length)
    k = _reduced_array(k_reduced)
    out = k / length
    return float(out) if out.ndim == 0 else out


# --------------------------------------------------------------------------------------------
# The method
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class DoubletLattice:
    """The subsonic doublet-lattice method of PanelAero (strategy object).

    Parameters
    ----------
    method : {"parabolic", "quartic"}
        Approximation of the kernel's spanwise variation over a box: ``"parabolic"`` (Rodden
        et al. 1971, Laschka's integral approximation; Nastran's classic DLM) or
        ``"quartic"`` (Rodden et al. 1998, Desmarais' approximation; about 1.8 times the cost).
    """

    method: Literal["parabolic", "quartic"] = "parabolic"

    def __post_init__(self) -> None:
        if self.method not in ("parabolic", "quartic"):
            raise ModelError(
                f"DoubletLattice.method: expected 'parabolic' or 'quartic', got {self.method!r}"
            )

    # the two parts of A, on a PanelAero aerogrid of `grid` -----------------------------------
    def _steady(self, grid: BoxGrid, mach: float) -> FloatArray:
        vlm, _ = _panelaero()
        with _calling_panelaero():
            a, _ = vlm.calc_Ajj(aerogrid=_aerogrid(grid), Ma=mach)
        return _check_finite("VLM.calc_Ajj", np.asarray(a, dtype=np.float64))

    def _oscillatory(self, grid: BoxGrid, mach: float, k: float) -> ComplexArray:
        _, dlm = _panelaero()
        with _calling_panelaero():
            a = dlm.calc_Ajj(aerogrid=_aerogrid(grid), Ma=mach, k=k, method=self.method)
        return _check_finite("DLM.calc_Ajj", np.asarray(a, dtype=np.complex128))

    def _check(self, grid: BoxGrid, mach: float, k: float) -> tuple[float, float]:
        if not isinstance(grid, BoxGrid):
            raise ModelError(f"grid: expected a BoxGrid, got {type(grid).__name__}")
        if grid.n == 0:
            raise ModelError("grid: has no boxes")
        m = _check_mach(mach)
        kk = _check_dimensional_k(k)
        _check_trailing_legs(grid)
        return m, kk

    def aic(self, grid: BoxGrid, mach: float, k: float, *,
            implementation: str | None = None) -> ComplexArray:
        """Normalwash influence matrix A of the boxes of ``grid`` (:math:`Q_{jj} = -A^{-1}`).

        .. math::

            A = A_{VLM}(M) + \\Delta A_{DLM}(M, \\bar k), \\qquad \\Delta A_{DLM}(M, 0) = 0,

        i.e. ``w/V = -A @ dcp`` with the conventions of the module docstring.

        Parameters
        ----------
        grid : BoxGrid
            The boxes, used as given (no symmetry).
        mach : float
            Mach number, 0 <= M < 1.
        k : float
            **PanelAero's dimensional frequency** :math:`\\bar k = \\omega / V` in 1/m (not the
            reduced frequency; see :func:`reduced_to_dimensional`), >= 0.
        implementation : {"aeroservo", "panelaero"}, optional
            Default: ``$AEROSERVO_DLM``, else ``"aeroservo"`` (module docstring).

        Returns
        -------
        ndarray of complex, shape (n, n)
            Row: receiving box (its collocation point), column: sending box.

        Raises
        ------
        ModelError
            Bad Mach number or frequency; a collocation point on another box's trailing line.
        SolverError
            If PanelAero returns non-finite values.
        """
        m, kk = self._check(grid, mach, k)
        if resolve_implementation(implementation) == "aeroservo":
            return dlm_kernel.aic(grid, m, [kk], self.method)[0]
        a = self._steady(grid, m).astype(np.complex128)
        if kk > 0.0:
            a = a + self._oscillatory(grid, m, kk)
        return a

    def qjj(self, grid: BoxGrid, mach: float, k: float, *,
            implementation: str | None = None) -> ComplexArray:
        """Pressure-jump AIC :math:`Q_{jj} = -A^{-1}` of ``grid`` (``dcp = Qjj @ (w/V)``).

        Parameters are those of :meth:`aic` (``k`` is ω/V in 1/m).

        Returns
        -------
        ndarray of complex, shape (n, n)
        """
        return neg_inverse(self.aic(grid, mach, k, implementation=implementation), "Qjj")


# --------------------------------------------------------------------------------------------
# Symmetric half models
# --------------------------------------------------------------------------------------------
