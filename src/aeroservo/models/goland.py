"""The Goland wing: a uniform, unswept cantilever wing, the classical flutter benchmark.

Structure
---------
A beam along +y from the wall (y = 0, clamped) to the tip (y = semispan) on the elastic axis,
at ``x = elastic_axis * chord`` aft of the leading edge (x aft, z up; the leading edge at
x = 0). Only the bending-torsion DOFs of Goland's model are kept: the in-plane translation
(tx), the axial one (ty) and the in-plane rotation (rz) are constrained at every node, leaving
the flapwise displacement tz, the bending slope rx and the twist ry. The section's mass axis is
``(center_of_gravity - elastic_axis) * chord`` aft of the elastic axis, and its torsional
inertia is given about the elastic axis (:class:`~aeroservo.structure.model.BeamSection`), so
that bending and torsion are inertially coupled exactly as in Goland (1945).

Aerodynamics
------------
* Theodorsen strip theory (:mod:`aeroservo.aero.strip_gaf`), strips at the Gauss points of the
  beam elements: Goland's own aerodynamic model (two-dimensional, no tip loss).
* Doublet-lattice panels (:class:`~aeroservo.aero.geometry.MacroPanel`) of the flat-plate wing,
  following the elastic axis by a beam spline with rigid chords
  (:class:`~aeroservo.aero.spline.BeamSpline`). With ``image=True`` (default) the wing is the
  right half of a symmetric model and the wall at y = 0 is a reflection plane (the image wing,
  symmetric half-model aerodynamics); with ``image=False`` the cantilever is alone in the
  stream (a full-span model of one panel, no reflection). SHARPy's Goland UVLM flutter
  regression test (``TestGolandFlutter``), the source of the 3-D reference (166 m/s at
  rho = 1.02 kg/m^3, "at current discretisation"), models both halves of the wing clamped at
  the centre line (``n_surfaces=2``) and keeps one mode of each degenerate symmetric /
  antisymmetric pair (``remove_sym_modes``): for the symmetric modes this is the
  reflection-plane model. (For this wing the two choices differ by less than 0.1 % in flutter
  speed: the image changes the loads mainly near the root, where the modes are small.)

Data
----
The numbers (SI) are those of ``validation/goland/reference.toml``, as used by many public codes
(SHARPy's Goland template, AeroBeams.jl, Aeroelasticity.jl): semispan 6.096 m, chord 1.8288 m,
elastic axis at 33 % and centre of gravity at 43 % of the chord, EI = 9.77e6 N m^2,
GJ = 0.987e6 N m^2, 35.71 kg/m, 8.64 kg m^2/m about the elastic axis (Goland 1945, converted
from his imperial units).

References
----------
.. [1] M. Goland, "The flutter of a uniform cantilever wing", Journal of Applied Mechanics
   12(4), 1945, pp. A197-A208.
.. [2] D. H. Hodges and G. A. Pierce, *Introduction to Structural Dynamics and Aeroelasticity*,
   2nd ed., Cambridge University Press, 2011.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Literal

import numpy as np

from aeroservo._data import data_path as _data_path
from aeroservo.aero.cache import AICCache
from aeroservo.aero.gaf import GAF, generalized_aero_forces
from aeroservo.aero.geometry import AeroModel, MacroPanel
from aeroservo.aero.spline import BeamSpline
from aeroservo.aero.strip_gaf import beam_strips, strip_generalized_aero_forces
from aeroservo.aero.theodorsen import StripSet
from aeroservo.errors import ModelError
from aeroservo.io.toml import read_parameters
from aeroservo.structure.model import Beam, BeamSection, Constraint, Node, StructuralModel
from aeroservo.structure.modes import ModalBasis, normal_modes

__all__ = ["GolandParameters", "GolandWing", "build_goland"]

WING_PANEL = "wing"

_NAMES = ("semispan", "chord", "elastic_axis", "center_of_gravity", "EI", "GJ",
          "mass_per_length", "pitch_inertia_about_ea")
#: ``[parameters]`` of the packaged ``goland/reference.toml`` (:mod:`aeroservo.validation.data`),
#: the defaults of :class:`GolandParameters`
_DEFAULTS = read_parameters(_data_path("goland", "reference.toml"), _NAMES, "Goland parameters")


@dataclass(frozen=True)
class GolandParameters:
    """Geometry, stiffness and inertia of the Goland wing (SI units; Goland 1945).

    Defaults are the values of ``[parameters]`` of the packaged ``goland/reference.toml``
    (:mod:`aeroservo.validation.data`).

    Parameters
    ----------
    semispan : float
        Length of the cantilever, m.
    chord : float
        Chord, m (flat plate).
    elastic_axis, center_of_gravity : float
        Positions aft of the leading edge as fractions of the chord.
    EI, GJ : float
        Bending and torsional stiffness, N m^2.
    mass_per_length : float
        kg/m.
    pitch_inertia_about_ea : float
        Mass moment of inertia per length about the elastic axis, kg m^2/m.
    """

    semispan: float = _DEFAULTS["semispan"]
    chord: float = _DEFAULTS["chord"]
    elastic_axis: float = _DEFAULTS["elastic_axis"]
    center_of_gravity: float = _DEFAULTS["center_of_gravity"]
    EI: float = _DEFAULTS["EI"]
    GJ: float = _DEFAULTS["GJ"]
    mass_per_length: float = _DEFAULTS["mass_per_length"]
    pitch_inertia_about_ea: float = _DEFAULTS["pitch_inertia_about_ea"]

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, int | float | np.integer | np.floating):
                raise ModelError(f"GolandParameters.{f.name}: expected a number, got {v!r}")
            v = float(v)
            if not math.isfinite(v):
                raise ModelError(f"GolandParameters.{f.name}: must be finite, got {v}")
            object.__setattr__(self, f.name, v)
        for name in ("semispan", "chord", "EI", "GJ", "mass_per_length",
                     "pitch_inertia_about_ea"):
            if getattr(self, name) <= 0.0:
                raise ModelError(f"GolandParameters.{name}: must be positive, got "
                                 f"{getattr(self, name)}")
        for name in ("elastic_axis", "center_of_gravity"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ModelError(f"GolandParameters.{name}: chord fraction must be in [0, 1], "
                                 f"got {getattr(self, name)}")

    @classmethod
    def from_toml(cls, path: str | Path) -> GolandParameters:
        """Read the ``[parameters]`` table of a ``reference.toml`` (all fields required)."""
        names = [f.name for f in fields(cls)]
        return cls(**read_parameters(path, names, "Goland parameters"))

    @property
    def semi_chord(self) -> float:
        """b = chord / 2, m."""
        return 0.5 * self.chord

    @property
    def a(self) -> float:
        """Theodorsen's elastic-axis position aft of mid-chord, semi-chords (-0.34)."""
        return 2.0 * self.elastic_axis - 1.0

    @property
    def x_elastic_axis(self) -> float:
        """x of the elastic axis (leading edge at x = 0), m."""
        return self.elastic_axis * self.chord

    @property
    def cg_offset(self) -> float:
        """Centre of gravity aft of the elastic axis, m."""
        return (self.center_of_gravity - self.elastic_axis) * self.chord


@dataclass(frozen=True, eq=False)
class GolandWing:
    """The Goland wing's structural model and its aerodynamic models.

    Attributes
    ----------
    params : GolandParameters
    model : StructuralModel
        Clamped beam on the elastic axis (bending-torsion DOFs only; module docstring).
    wing_nodes : tuple of int
        Nodes of the elastic axis from root to tip.
    """

    params: GolandParameters
    model: StructuralModel
    wing_nodes: tuple[int, ...]

    @property
    def n_elements(self) -> int:
        return len(self.wing_nodes) - 1

    @property
    def reference_length(self) -> float:
        """L of k = omega L / V: the semi-chord, m."""
        return self.params.semi_chord

    def modes(self, n_modes: int = 6) -> ModalBasis:
        """The lowest ``n_modes`` normal modes (mass-normalized)."""
        return normal_modes(self.model, n_modes, name=f"goland {n_modes} modes")

    # -- strip theory -------------------------------------------------------------------------
    def strips(self, per_element: int = 2) -> StripSet:
        """Theodorsen strips at the Gauss points of every element (:func:`beam_strips`)."""
        return beam_strips(self.model, self.wing_nodes, semi_chord=self.params.semi_chord,
                           elastic_axis=self.params.a, per_element=per_element)

    def strip_gaf(self, basis: ModalBasis, k: Sequence[float], *,
                  per_element: int = 2) -> GAF:
        """Strip-theory GAFs of ``basis`` at reduced frequencies ``k`` (L = semi-chord)."""
        return strip_generalized_aero_forces(self.strips(per_element), self.model, basis,
                                             self.wing_nodes, k=k,
                                             reference_length=self.reference_length)

    # -- doublet lattice ------------------------------------------------------------------------
    def aero_model(self, *, span_divisions: int = 16, chord_divisions: int = 8,
                   image: bool = True) -> AeroModel:
        """Doublet-lattice panels of the flat-plate wing, leading edge at x = 0.

        ``image=True``: right half of a symmetric model (reflection plane at the wall, use
        symmetry ``"symmetric"``); ``image=False``: the cantilever alone (``"full"``).
        """
        p = self.params
        panel = MacroPanel(WING_PANEL, (0.0, 0.0, 0.0), p.chord, (0.0, p.semispan, 0.0), p.chord,
                           span_divisions=span_divisions, chord_divisions=chord_divisions)
        return AeroModel(
            panels=(panel,),
            reference_chord=p.chord,
            reference_area=(2.0 if image else 1.0) * p.semispan * p.chord,
            reference_span=(2.0 if image else 1.0) * p.semispan,
            reference_length=p.semi_chord,
            name="goland" if image else "goland (no image)",
            half=image,
        )

    def splines(self) -> tuple[BeamSpline, ...]:
        """The wing boxes follow the elastic axis with rigid chords."""
        return (BeamSpline("wing", (WING_PANEL,), self.wing_nodes),)

    def dlm_gaf(
        self,
        basis: ModalBasis,
        k: Sequence[float],
        *,
        image: bool = True,
        span_divisions: int = 16,
        chord_divisions: int = 8,
        mach: float = 0.0,
        cache: AICCache | str | None = "default",
    ) -> GAF:
        """Doublet-lattice GAFs of ``basis`` (:func:`~aeroservo.aero.gaf.generalized_aero_forces`)
        with the reflection plane (``image=True``, symmetric half model) or without it."""
        aero = self.aero_model(span_divisions=span_divisions, chord_divisions=chord_divisions,
                               image=image)
        symmetry: Literal["symmetric", "full"] = "symmetric" if image else "full"
        return generalized_aero_forces(aero, self.splines(), self.model, basis, symmetry,
                                       mach=mach, k=k, cache=cache)


def build_goland(params: GolandParameters | None = None, *, n_elements: int = 24) -> GolandWing:
    """Build the Goland wing (Goland 1945) as a clamped beam of ``n_elements`` elements.

    Parameters
    ----------
    params : GolandParameters or None
        Default: :class:`GolandParameters` (the numbers of ``validation/goland``).
    n_elements : int
        Number of beam elements (>= 1; 20 or more for converged torsion modes).

    Returns
    -------
    GolandWing
    """
    p = GolandParameters() if params is None else params
    if not isinstance(p, GolandParameters):
        raise ModelError(f"params: expected GolandParameters, got {type(p).__name__}")
    if isinstance(n_elements, bool) or not isinstance(n_elements, int | np.integer) \
            or n_elements < 1:
        raise ModelError(f"n_elements: expected an integer >= 1, got {n_elements!r}")
    n = int(n_elements)
    section = BeamSection(
        EA=1e3 * p.EI,  # axial, in-plane: constrained below, any positive value
        EI1=1e3 * p.EI,
        EI2=p.EI,  # plane 2 = local x-z with the orientation vector along +x: flapwise
        GJ=p.GJ,
        mass_per_length=p.mass_per_length,
        torsional_inertia=p.pitch_inertia_about_ea,
        mass_offset=(p.cg_offset, 0.0, 0.0),
    )
    x_ea = p.x_elastic_axis
    ids = tuple(range(1, n + 2))
    nodes = tuple(Node(i, (x_ea, p.semispan * (i - 1) / n, 0.0)) for i in ids)
    beams = tuple(Beam(100 + i, (i, i + 1), section, (1.0, 0.0, 0.0)) for i in ids[:-1])
    constraints = (
        Constraint((ids[0],), "123456", name="wall"),
        Constraint(ids[1:], "126", name="bending-torsion only"),
    )
    model = StructuralModel(nodes, beams, constraints=constraints, name="goland")
    return GolandWing(params=p, model=model, wing_nodes=ids)
