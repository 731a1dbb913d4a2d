"""Aerodynamic panels and splines of the example UAV (right half and symmetry plane).

Surfaces (box chords chosen by a mesh-convergence study, see :func:`uav_aero_model`; the
wing has 30 spanwise strips):

* wing: rectangular, chord 0.6 m, in two macro-panels split at the aileron's inboard edge
  (y = 2 m), 36 chordwise boxes (1/60 m = 0.0167 m) so that the aileron hinge at 75 % chord
  is a box edge (boxes 27/36); the aileron occupies the nine aft rows of the outboard panel;
* horizontal tail (all-moving stabilizer): chord 0.35 m, semi-span 0.8 m, rotating about its
  quarter-chord pivot at x = 2 m; 21 chordwise boxes (0.0167 m);
* vertical tail: in the plane y = 0, root chord 0.4 m, tip chord 0.3 m, height 0.6 m; 24
  chordwise boxes (0.0167 m at the root, 0.0125 m at the tip).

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


#: chordwise boxes per surface, chosen by the mesh-convergence study (see :func:`uav_aero_model`)
CHORD_BOXES = {"wing": 36, "horizontal tail": 21, "vertical tail": 24}


def uav_aero_model(p, chord_boxes=None) -> AeroModel:
    """Panels of the UAV described by :class:`~aeroservo.models.uav.UAVParameters` ``p``.

    Box chords (:data:`CHORD_BOXES`): wing 0.6 m / 36 = 0.0167 m, the aileron hinge at 75 %
    chord on the 27/36 box edge; horizontal tail 0.35 m / 21 = 0.0167 m; fin 0.4 m / 24 =
    0.0167 m at the root (0.0125 m at the tip): 1392 boxes on the half model. The spanwise
    strips are 0.1 m on every surface (wing 20 + 10, tail 8, fin 6), so the boxes' aspect
    ratio is 6 (8 at the fin tip).

    The doublet-lattice rule of the MSC Nastran Aeroelastic Analysis User's Guide, dx <= 0.08 V
    / f_max (at least about 12.5 boxes per wavelength), asks at the GAFs' upper end, 40 m/s and
    60 Hz (k = 2.83 of the tabulated k <= 3), for dx <= 0.053 m; these boxes meet it to 192 Hz
    at 40 m/s (48 Hz at 10 m/s). The rule is not what sets them: the damping of the slow
    antisymmetric free-aileron root with the actuator disconnected (k about 0.22; a
    free-aileron / roll mode, 0.55 Hz at 5 m/s) converges far more slowly than the GAFs. The
    mesh-convergence study (:mod:`aeroservo.studies.mesh`, ``benchmarks/uav_mesh.py``;
    chordwise counts 8 / 5 / 5 to 48 / 28 / 32, spanwise ones as here) follows that root by p-k
    on the tabulated GAFs and extrapolates its crossing speed (the speed above which it is
    stable) to zero box size: 38.9-39.4 m/s. The mesh is the coarsest of the study whose p-k
    crossing lies within 10 % of the extrapolated value and whose stability at the scenarios'
    25 m/s agrees with the converged mesh's (unstable): 35.7 m/s, 8-9 % low, growth rate +0.29
    1/s at 25 m/s (extrapolated +0.60-0.67: the growth rate converges more slowly than the
    crossing). The next coarser one, 24 / 14 / 16, crosses at 32.9 m/s (15-17 % low), the
    former 12 / 7 / 8 (0.05 m boxes, the rule's size) at 19.2 m/s, stable at 25 m/s. The GAFs
    (antisymmetric, largest Frobenius-norm difference over k from the 48 / 28 / 32 mesh) differ
    by 0.6 % (12 / 7 / 8: 9.7 %). Refining the spanwise strips matters less: doubling them on
    the 12 / 7 / 8 mesh moves the crossing from 19.2 to 21.4 m/s, doubling both directions of
    it gives 33.1 m/s against 32.9 for the chordwise counts alone, so the strips stay at 0.1 m.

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
