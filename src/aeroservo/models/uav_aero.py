"""Aerodynamic panels and splines of the example UAV (right half and symmetry plane).

Surfaces (box chords from the doublet-lattice rule dx <= 0.08 V / f_max at 40 m/s and 60 Hz,
see :func:`uav_aero_model`; the wing has 30 spanwise strips):

* wing: rectangular, chord 0.6 m, in two macro-panels split at the aileron's inboard edge
  (y = 2 m), 12 chordwise boxes (0.05 m) so that the aileron hinge at 75 % chord is a box
  edge (boxes 9/12); the aileron occupies the three aft rows of the outboard panel;
* horizontal tail (all-moving stabilizer): chord 0.35 m, semi-span 0.8 m, rotating about its
  quarter-chord pivot at x = 2 m; 7 chordwise boxes (0.05 m);
* vertical tail: in the plane y = 0, root chord 0.4 m, tip chord 0.3 m, height 0.6 m; 8
  chordwise boxes (0.05 m at the root).

Each surface follows its beam by a beam spline (rigid chords): wing boxes the wing's elastic
axis, aileron boxes the aileron hinge-line nodes (so the aileron's rotation relative to the
wing enters through the modes), stabilizer and fin boxes their beams.
"""

from __future__ import annotations

from aeroservo.aero.geometry import AeroModel, ControlSurface, MacroPanel
from aeroservo.aero.spline import BeamSpline

__all__ = [
    "AILERON",
    "CHORD_BOXES",
    "DENSITY",
    "MACH",
    "REDUCED_FREQUENCIES",
    "STABILIZER",
    "uav_aero_model",
    "uav_splines",
]

AILERON = "aileron"
STABILIZER = "stabilizer"


#: chordwise boxes per surface, from the doublet-lattice rule (see :func:`uav_aero_model`)
CHORD_BOXES = {"wing": 12, "horizontal tail": 7, "vertical tail": 8}


def uav_aero_model(p, chord_boxes=None) -> AeroModel:
    """Panels of the UAV described by :class:`~aeroservo.models.uav.UAVParameters` ``p``.

    Box chords follow the doublet-lattice rule of the MSC Nastran Aeroelastic Analysis User's
    Guide, dx <= 0.08 V / f_max (at least about 12.5 boxes per wavelength), at the GAFs' upper
    end, 40 m/s and 60 Hz (k = 2.83 of the tabulated k <= 3): dx <= 0.08 * 40 / 60 = 0.053 m.
    Hence :data:`CHORD_BOXES`: wing 0.6 m / 12 = 0.05 m (the aileron hinge at 75 % chord on
    the 9/12 box edge), horizontal tail 0.35 m / 7 = 0.05 m, fin 0.4 m / 8 = 0.05 m at the
    root (0.0375 m at the tip). The spanwise strips are 0.1 m on every surface (wing 20 + 10,
    tail 8, fin 6), so the box aspect ratios are 2 to 2.7. The former 8 / 4 / 4 boxes (0.075,
    0.0875, 0.1 m) met the rule only to 43 / 37 / 32 Hz. Against a 16 / 9 / 10 mesh the GAFs
    (Frobenius norm per k, both half models) differ by at most 4 % (at k = 3; 0.7 % at
    k = 0), those of the former mesh by 16 % (1.9 % at k = 0); the rational fits follow the
    finer data better (Minimum-State with 8 lag states: 1.45 % symmetric, 1.06 %
    antisymmetric, against 2.12 % and 1.79 % on the former mesh). Not converged: the damping
    of the slow antisymmetric free-aileron root with the actuator disconnected (k = 0.22,
    about 1 Hz at 8 m/s; p-k iteration on the tabulated GAFs): stable on the 8 / 4 / 4 mesh,
    unstable below about 19 m/s on this one and below about 28 m/s on the 16 / 9 / 10 one.

    ``chord_boxes`` overrides entries of :data:`CHORD_BOXES` (keys ``"wing"``,
    ``"horizontal tail"``, ``"vertical tail"``), e.g. for mesh-convergence studies; the wing's
    count must put the aileron hinge on a box edge."""
    from aeroservo.errors import ModelError

    boxes = {**CHORD_BOXES, **(chord_boxes or {})}
    unknown = set(boxes) - set(CHORD_BOXES)
    if unknown:
        raise ModelError(f"chord_boxes: unknown surface(s) {sorted(unknown)}, expected "
                         f"{sorted(CHORD_BOXES)}")
    n_wing = boxes["wing"]
    hinge = (1.0 - p.aileron_chord_fraction) * n_wing
    if abs(hinge - round(hinge)) > 1e-9:
        raise ModelError(f"chord_boxes: {n_wing} wing boxes put the aileron hinge at "
                         f"{1.0 - p.aileron_chord_fraction:g} chord inside a box")
    c = p.chord
    n_in = 20
    n_out = 10
    stab_le = p.tail_x - 0.25 * p.stabilizer_chord
    fin_root_chord, fin_tip_chord = 0.4, 0.3
    panels = (
        MacroPanel("wing inboard", (0.0, 0.0, 0.0), c, (0.0, p.aileron_start, 0.0), c,
                   span_divisions=n_in, chord_divisions=n_wing),
        MacroPanel("wing outboard", (0.0, p.aileron_start, 0.0), c, (0.0, p.semispan, 0.0), c,
                   span_divisions=n_out, chord_divisions=n_wing),
        MacroPanel("horizontal tail", (stab_le, 0.0, p.fin_height), p.stabilizer_chord,
                   (stab_le, p.stabilizer_semispan, p.fin_height), p.stabilizer_chord,
                   span_divisions=8, chord_divisions=boxes["horizontal tail"]),
        MacroPanel("vertical tail", (p.tail_x - 0.25 * fin_root_chord, 0.0, 0.0),
                   fin_root_chord, (p.tail_x - 0.25 * fin_tip_chord, 0.0, p.fin_height),
                   fin_tip_chord, span_divisions=6, chord_divisions=boxes["vertical tail"]),
    )
    controls = (
        ControlSurface(AILERON, "wing outboard", chord_start=1.0 - p.aileron_chord_fraction),
        ControlSurface(STABILIZER, "horizontal tail", chord_start=0.0, hinge=0.25),
    )
    return AeroModel(
        panels=panels,
        controls=controls,
        reference_chord=c,
        reference_area=2 * p.semispan * c,
        reference_span=2 * p.semispan,
        name="uav",
    )


def uav_splines(nodes) -> tuple[BeamSpline, ...]:
    """Beam splines of the UAV's surfaces onto its structural nodes (``nodes``: the node ids
    of the ``"wing"``, ``"aileron"``, ``"stabilizer"`` and ``"fin"`` beams, in order)."""
    return (
        BeamSpline("wing", ("wing inboard", "wing outboard"), nodes["wing"],
                   exclude_controls=(AILERON,)),
        BeamSpline("aileron", ("wing outboard",), nodes["aileron"], control=AILERON),
        BeamSpline("stabilizer", ("horizontal tail",), nodes["stabilizer"]),
        BeamSpline("fin", ("vertical tail",), nodes["fin"]),
    )


#: reduced frequencies (k = omega b / V, b = 0.3 m) of the UAV's GAFs: 0 to 3, which covers
#: 60 Hz at 40 m/s (k = 2.83), dense at low k where the lag terms vary fastest
REDUCED_FREQUENCIES = (0.0, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.75, 1.0, 1.25, 1.5,
                       2.0, 2.5, 3.0)
#: incompressible aerodynamics, as in the paper (sea level, 10-40 m/s: M < 0.12)
MACH = 0.0
#: sea-level air density (kg/m^3)
DENSITY = 1.225
