"""Unsteady aerodynamics: lifting-surface geometry, the doublet-lattice method, splines and
generalized aerodynamic forces, and Theodorsen's exact section aerodynamics with strip theory.

- :class:`MacroPanel` (CAERO1-like), :class:`ControlSurface` (AESURF-like) and
  :class:`AeroModel` (the panels of the right half), boxed into a :class:`BoxGrid`
  (:mod:`aeroservo.aero.geometry`);
- :class:`BeamSpline` (SPLINE2-like) and :class:`SurfaceSpline` (infinite plate): structural
  displacements to box motions (:mod:`aeroservo.aero.spline`);
- :class:`DoubletLattice` -- the doublet-lattice method (DLR's PanelAero, imported only when
  influence coefficients are first computed; :mod:`aeroservo.aero.dlm`);
- :func:`generalized_aero_forces` -> :class:`GAF`, Q(ik) of a modal basis with its control
  modes and hinge moments (:mod:`aeroservo.aero.gaf`); :class:`AICCache`, the on-disk cache of
  influence coefficients (:mod:`aeroservo.aero.cache`);
- :class:`TheodorsenSection`, :func:`theodorsen_function`, :func:`section_matrix` -- the exact
  typical section; :class:`StripSet`, :func:`strip_matrices` and
  :func:`strip_generalized_aero_forces` -- strip theory (:mod:`aeroservo.aero.theodorsen`,
  :mod:`aeroservo.aero.strip_gaf`).
"""

from aeroservo.aero.cache import AICCache, default_cache
from aeroservo.aero.dlm import DoubletLattice
from aeroservo.aero.gaf import GAF, generalized_aero_forces
from aeroservo.aero.geometry import AeroModel, BoxGrid, ControlSurface, MacroPanel
from aeroservo.aero.spline import BeamSpline, SurfaceSpline
from aeroservo.aero.strip_gaf import beam_strips, strip_generalized_aero_forces
from aeroservo.aero.theodorsen import (
    FlapCoefficients,
    StripSet,
    TheodorsenSection,
    flap_coefficients,
    section_matrix,
    strip_matrices,
    theodorsen_function,
)

__all__ = [
    "GAF",
    "AICCache",
    "AeroModel",
    "BeamSpline",
    "BoxGrid",
    "ControlSurface",
    "DoubletLattice",
    "FlapCoefficients",
    "MacroPanel",
    "StripSet",
    "SurfaceSpline",
    "TheodorsenSection",
    "beam_strips",
    "default_cache",
    "flap_coefficients",
    "generalized_aero_forces",
    "section_matrix",
    "strip_generalized_aero_forces",
    "strip_matrices",
    "theodorsen_function",
]
