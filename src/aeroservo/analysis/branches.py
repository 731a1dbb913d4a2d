"""Classification of root-locus branches: which roots are structural.

A state-space aeroelastic plant's root locus holds the structural roots (one complex pair per
elastic mode) and the aerodynamic lag roots of the rational approximation (real, or complex
with large damping). Figures and reports show the structural ones: the branches that start,
at the lowest speed, near an elastic mode's natural frequency.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from aeroservo.analysis.flutter import RootLocus

__all__ = ["STRUCTURAL_BAND_HZ", "structural_branches"]

#: frequencies (Hz) of the elastic modes considered by default: above the rigid-body and
#: free-surface roots, below the high modes whose aerodynamics are extrapolated at low speed
STRUCTURAL_BAND_HZ = (0.3, 30.0)


def structural_branches(locus: RootLocus, mode_hz: Sequence[float], tol: float = 0.25, *,
                        band_hz: tuple[float, float] = STRUCTURAL_BAND_HZ) -> list[int]:
    """Branches of ``locus`` (indices into its roots' columns, one per conjugate pair) whose
    frequency at the lowest speed lies within the relative tolerance ``tol`` of a natural
    frequency ``mode_hz`` (Hz) inside ``band_hz``: the structural roots, without the
    aerodynamic lag roots."""
    f0 = locus.roots[0].imag / (2 * np.pi)
    lo, hi = band_hz
    modes = np.asarray([f for f in mode_hz if lo <= f <= hi], dtype=float)
    keep = []
    for j in locus.upper_branches():
        if f0[j] > 0.0 and modes.size and np.min(np.abs(modes - f0[j]) / modes) < tol:
            keep.append(j)
    return keep
