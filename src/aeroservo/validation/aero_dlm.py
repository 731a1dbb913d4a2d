"""Validation of the doublet-lattice wrapper (:mod:`aeroservo.aero.dlm`).

Two checks, whose builders the test suite (``tests/aero/test_dlm.py``) reuses:

* steady lift-curve slopes of flat rectangular wings of aspect ratio 2, 4 and 6 at M = 0
  (half model, symmetric reduction, k = 0, i.e. the vortex-lattice part of the AIC), against
  the reference values 2.48, 3.62 and 4.23 per rad, tolerance 2 %;
* the mid-span section of an aspect-ratio-20 rectangular wing oscillating in plunge and in
  pitch about its quarter chord at M = 0, against Theodorsen's exact 2-D lift and quarter-chord
  moment (:mod:`aeroservo.aero.theodorsen`) for 0.05 <= k <= 1 (k = ωb/V): magnitude within
  5 %, phase within 3 deg.

:func:`dlm_validation_results` returns the quantities of case ``"aero"``; it does not register
the case.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from aeroservo.aero.dlm import DoubletLattice
from aeroservo.aero.dlm_half import full_span_qjj, half_model_qjj
from aeroservo.aero.geometry import AeroModel, BoxGrid, MacroPanel
from aeroservo.aero.theodorsen import section_matrix
from aeroservo.errors import ModelError
from aeroservo.validation.core import ValidationResult, upper_bound

__all__ = [
    "CLA_REFERENCE",
    "STRIP_CASE",
    "StripCase",
    "StripComparison",
    "dlm_validation_results",
    "lift_curve_slope",
    "rectangular_wing",
    "rigid_section_normalwash",
    "root_clustered",
    "strip_comparison",
]

_PARABOLIC = DoubletLattice("parabolic")
_QUARTIC = DoubletLattice("quartic")

#: Reference steady lift-curve slopes (1/rad) of flat rectangular wings by aspect ratio.
CLA_REFERENCE: dict[int, float] = {2: 2.48, 4: 3.62, 6: 4.23}
#: Boxes per half wing used for the lift-curve slopes: (spanwise, chordwise).
CLA_BOXES: tuple[int, int] = (30, 4)


def root_clustered(n: int) -> tuple[float, ...]:
    """Spanwise fractions :math:`s_i = 1 - \\cos(\\pi i / 2n)`, i = 0..n: fine at the root
    (the mid-span of the full wing), coarse at the tip."""
    if n < 1:
        raise ModelError(f"root_clustered: n must be >= 1, got {n}")
    s = 1.0 - np.cos(0.5 * np.pi * np.arange(n + 1) / n)
    s[0], s[-1] = 0.0, 1.0
    return tuple(float(v) for v in s)


def rectangular_wing(
    aspect_ratio: float,
    n_span: int | Sequence[float],
    n_chord: int | Sequence[float],
    *,
    chord: float = 1.0,
) -> AeroModel:
    """Right half of a flat, unswept rectangular wing in the plane z = 0.

    Leading edge on the y axis, chord ``chord`` along +x, semi-span ``aspect_ratio * chord / 2``.

    Parameters
    ----------
    aspect_ratio : float
        Full-span aspect ratio :math:`b^2/S = b/c`.
    n_span, n_chord : int or sequence of float
        Number of equal divisions of the *half* span and of the chord, or their fractions.
    chord : float
        Chord, m.

    Returns
    -------
    AeroModel
        Reference chord ``chord``, area and span of the *full* wing, reference length the
        semi-chord.
    """
    ar = float(aspect_ratio)
    if not (np.isfinite(ar) and ar > 0.0):
        raise ModelError(f"rectangular_wing: aspect_ratio must be positive, got {aspect_ratio}")
    sd = n_span if isinstance(n_span, int) else tuple(n_span)
    cd = n_chord if isinstance(n_chord, int) else tuple(n_chord)
    panel = MacroPanel("wing", (0.0, 0.0, 0.0), chord, (0.0, 0.5 * ar * chord, 0.0), chord,
                       span_divisions=sd, chord_divisions=cd)
    return AeroModel((panel,), reference_chord=chord, reference_area=ar * chord**2,
                     reference_span=ar * chord, name=f"rectangular wing AR {ar:g}")


def _lift_coefficient(grid: BoxGrid, dcp: np.ndarray, weight: np.ndarray) -> complex:
    """:math:`C_L = \\sum_j w_j S_j \\Delta c_{p,j} N_{z,j} / \\sum_j w_j S_j`."""
    s = grid.areas * weight
    return complex(np.sum(s * dcp * grid.normals[:, 2]) / np.sum(s))


def lift_curve_slope(
    aspect_ratio: float,
    n_span: int = CLA_BOXES[0],
    n_chord: int = CLA_BOXES[1],
    *,
    mach: float = 0.0,
    full_span: bool = False,
    method: DoubletLattice = _PARABOLIC,
) -> float:
    """Steady lift-curve slope :math:`C_{L\\alpha}` (1/rad) of a flat rectangular wing.

    With ``w/V = alpha = 1`` on every box, :math:`C_L = \\sum S_j \\Delta c_{p,j} / S`, from the
    symmetric half-model AIC at k = 0 (:func:`~aeroservo.aero.dlm_half.half_model_qjj`), or, if
    ``full_span``, from the AIC of the full span (:func:`~aeroservo.aero.dlm_half.full_span_qjj`).

    Parameters
    ----------
    aspect_ratio : float
        Full-span aspect ratio.
    n_span, n_chord : int
        Boxes per half span and per chord.
    mach : float
        Mach number.
    full_span : bool
        Use the full-span AIC instead of the symmetric reduction.
    method : DoubletLattice
        The method (the result at k = 0 is the vortex-lattice one whatever the variant).
    """
    model = rectangular_wing(aspect_ratio, n_span, n_chord)
    grid = model.grid()
    length = float(model.reference_length)
    if full_span:
        full = grid.full_span()
        q = full_span_qjj(full, mach, [0.0], length, method=method)[0]
        dcp = q @ np.ones(full.n)
        return _lift_coefficient(full, dcp, np.ones(full.n)).real
    aic = half_model_qjj(grid, mach, [0.0], length, method=method)
    dcp = aic.symmetric[0] @ np.ones(grid.n)
    return _lift_coefficient(grid, dcp, aic.box_weight).real


def rigid_section_normalwash(
    grid: BoxGrid, k_dimensional: float, *, plunge: float = 0.0, pitch: float = 0.0,
    axis_x: float = 0.0,
) -> NDArray[np.complex128]:
    """Normalwash :math:`w/V` at the collocation points of a flat wing in z = 0 moving
    rigidly in plunge and pitch, harmonically :math:`e^{i\\omega t}`.

    With Theodorsen's degrees of freedom (:mod:`aeroservo.aero.theodorsen`), ``plunge`` h
    positive down and ``pitch`` alpha positive nose up about :math:`x = x_0`, the upward
    displacement is :math:`z = -h - (x - x_0)\\alpha` and the rule
    :math:`w/V = -(\\partial z/\\partial x + i \\bar k z)` (:mod:`aeroservo.aero.dlm`) gives

    .. math:: w/V = i\\bar k h + \\alpha\\,(1 + i\\bar k (x - x_0)).

    Parameters
    ----------
    grid : BoxGrid
        Boxes of a surface in a plane z = const with upward normals.
    k_dimensional : float
        :math:`\\bar k = \\omega / V`, 1/m.
    plunge : float
        h, m, positive down.
    pitch : float
        alpha, rad, positive nose up.
    axis_x : float
        :math:`x_0`, m.
    """
    x = grid.collocation_points[:, 0]
    kd = float(k_dimensional)
    return 1j * kd * plunge + pitch * (1.0 + 1j * kd * (x - axis_x))




@dataclass(frozen=True)
class StripCase:
    """The oscillating-wing discretization: aspect ratio, boxes per half span (root
    clustered, :func:`root_clustered`), boxes per chord, method, reduced frequencies k = ωb/V."""

    aspect_ratio: float = 20.0
    n_span: int = 12
    n_chord: int = 16
    method: DoubletLattice = _QUARTIC
    k: tuple[float, ...] = (0.05, 0.1, 0.25, 0.5, 1.0)
    mach: float = 0.0


#: The case of the validation and of the tests.
STRIP_CASE = StripCase()


@dataclass(frozen=True, eq=False)
class StripComparison:
    """Mid-span section loads of the DLM beside Theodorsen's.

    ``dlm`` and ``theodorsen`` have shape (n_k, 2, 2): ``[i, load, motion]`` with load 0 the
    force P = -L (N/m per q and unit motion, positive down) and load 1 the moment about the
    quarter chord M (nose up), motion 0 a unit plunge h (m, down) and motion 1 a unit pitch
    (rad, nose up) about the quarter chord, i.e. the Theodorsen matrix
    ``section_matrix(k, b=c/2, a=-1/2)``.
    """

    case: StripCase
    k: NDArray[np.float64]
    dlm: NDArray[np.complex128]
    theodorsen: NDArray[np.complex128]
    strip_y: float
    strip_width: float
    n_boxes: int

    @property
    def magnitude_error(self) -> NDArray[np.float64]:
        """:math:`\\big||Q_{DLM}| / |Q_T| - 1\\big|`, shape (n_k, 2, 2)."""
        return np.abs(np.abs(self.dlm) / np.abs(self.theodorsen) - 1.0)

    @property
    def phase_error_deg(self) -> NDArray[np.float64]:
        """:math:`|\\arg(Q_{DLM} / Q_T)|` in degrees, shape (n_k, 2, 2)."""
        return np.abs(np.degrees(np.angle(self.dlm / self.theodorsen)))


def strip_comparison(case: StripCase = STRIP_CASE) -> StripComparison:
    """Loads on the mid-span strip of an oscillating rectangular wing versus Theodorsen.

    The half model (:func:`rectangular_wing`, chord 1 m, b = 0.5 m) is solved with the
    symmetric reduction (:func:`~aeroservo.aero.dlm_half.half_model_qjj`, reference length b) for
    the normalwash of :func:`rigid_section_normalwash`. The strip next to y = 0 (the full
    wing's mid-span) gives, per unit span and unit dynamic pressure,

    .. math::

        P = -\\frac{1}{\\Delta y}\\sum_{strip} S_j \\Delta c_{p,j}, \\qquad
        M = -\\frac{1}{\\Delta y}\\sum_{strip} (x_{l,j} - x_{c/4})\\, S_j \\Delta c_{p,j},

    with :math:`x_l` the load points (1/4 chord of each box).
    """
    chord = 1.0
    b = 0.5 * chord
    x_axis = 0.25 * chord
    model = rectangular_wing(case.aspect_ratio, root_clustered(case.n_span), case.n_chord,
                             chord=chord)
    grid = model.grid()
    aic = half_model_qjj(grid, case.mach, case.k, b, method=case.method)
    lp = grid.load_points
    strip = np.isclose(lp[:, 1], lp[:, 1].min())
    corners = grid.corners[strip]
    width = float(corners[0, 3, 1] - corners[0, 0, 1])
    arm = lp[strip, 0] - x_axis
    dlm = np.zeros((len(case.k), 2, 2), dtype=np.complex128)
    for i, kd in enumerate(aic.k_dimensional):
        for motion, kw in enumerate(({"plunge": 1.0}, {"pitch": 1.0})):
            w = rigid_section_normalwash(grid, kd, axis_x=x_axis, **kw)
            fz = (aic.symmetric[i] @ w)[strip] * grid.areas[strip]
            dlm[i, 0, motion] = -np.sum(fz) / width
            dlm[i, 1, motion] = -np.sum(arm * fz) / width
    theo = np.asarray(section_matrix(np.asarray(case.k), b=b, a=-0.5))
    return StripComparison(case, np.asarray(case.k, float), dlm, theo,
                           float(lp[strip, 1][0]), width, grid.n)


def dlm_validation_results() -> list[ValidationResult]:
    """Validated quantities of the doublet-lattice wrapper (case ``"aero"``).

    ``cla_ar2``, ``cla_ar4``, ``cla_ar6``: steady lift-curve slopes (1/rad), tolerance 2 %;
    ``strip_lift_error_max``, ``strip_moment_error_max``: the largest relative magnitude
    errors of the mid-span force and quarter-chord moment against Theodorsen over plunge and
    pitch and 0.05 <= k <= 1 (bound 0.05); ``strip_lift_phase_error_max``,
    ``strip_moment_phase_error_max``: the largest phase errors (deg, bound 3).
    """
    out = []
    ns, nc = CLA_BOXES
    for ar, ref in CLA_REFERENCE.items():
        out.append(ValidationResult(
            "aero", f"cla_ar{ar}", lift_curve_slope(ar, ns, nc), ref, 0.02, "1/rad",
            note=f"flat rectangular wing, M 0, half model {nc}x{ns} boxes (VLM part of the DLM)",
        ))
    cmp = strip_comparison()
    c = cmp.case
    note = (f"AR {c.aspect_ratio:g} wing, {c.n_chord}x{c.n_span} boxes per half (root "
            f"clustered), {c.method.method} DLM, mid-span strip vs Theodorsen, plunge and "
            f"pitch about c/4, k = {', '.join(f'{k:g}' for k in c.k)}")
    mag = cmp.magnitude_error
    ph = cmp.phase_error_deg
    out += [
        upper_bound("aero", "strip_lift_error_max", mag[:, 0].max(), 0.05, "relative", note),
        upper_bound("aero", "strip_moment_error_max", mag[:, 1].max(), 0.05, "relative", note),
        upper_bound("aero", "strip_lift_phase_error_max", ph[:, 0].max(), 3.0, "deg", note),
        upper_bound("aero", "strip_moment_phase_error_max", ph[:, 1].max(), 3.0, "deg", note),
    ]
    return out
