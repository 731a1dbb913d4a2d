"""The example UAV: a stick model of a small control-augmented UAV.

The reference paper's vehicle (its Figs. 1-2) flies at 10-40 m/s at sea level; its finite-
element model is not public, so this one is built in the same spirit and tuned to its
published dynamics (Table 1): first symmetric wing bending near 3.8 Hz, the aileron rotation
mode at 0.06 Hz with the soft actuator (free play, k_theta = 0.001 N m/rad) and near 8 Hz
with the nominal one (k_theta = 30 N m/rad), 17 symmetric modes up to about 60 Hz with a
fictitious hinge inertia m_f = 100 kg m^2.

Layout (body axes: x aft, y right, z up; origin at the wing-root leading edge)::

        nose mass                     wing (EA at 35 % chord)             aileron, outer third
    x=-1.0 o------o-----o=====o----------o---------o--------o===o===o===o===o  y = 3.0 m
              fuselage beam   |  hinge line at 75 % chord  ^ actuator at y = 2.5 m
                              |
                       x = 2.0 m: vertical tail with the all-moving stabilizer on top (T-tail)

Every item is described once, for the right half; items in the symmetry plane (fuselage, its
masses, the vertical tail) carry full-aircraft properties, and :func:`half_model` halves them.

Where the numbers come from
---------------------------
Geometry follows the issue's starting point (6 m span, 0.6 m chord, aileron on the outer third
with 25 % chord). Section properties are those of a light composite wing of this size: the
flap-bending stiffness sets the first wing bending (cantilever estimate
:math:`f_1 = 0.56\\sqrt{EI/(m L^4)}` with the fuselage mass acting almost as a clamp), the
torsional stiffness a first wing torsion near 16 Hz. The aileron's hinge inertia sets the
soft-actuator rotation frequency, :math:`f = \\sqrt{k_\\theta / I_h} / 2\\pi` (0.001 N m/rad and
0.06 Hz give I_h ~ 0.007 kg m^2), and its CG lies aft of the hinge line (no mass balance), which
couples it to wing bending and makes the disconnected aileron flutter-prone. The stabilizer
sits on top of the fin (a T-tail, 0.6 m above the wing plane): with the tail in the wing's
plane the wake's convection lag over the 2 m tail arm makes the wing-to-tail generalized forces
oscillate in k, which a rational approximation with a few lags cannot follow (measured: 8 %
error with 8 Minimum-State lags against 1.5 % with the T-tail). The fin is stiff enough to
keep the T-tail modes above 13 Hz. Concentrated
masses (engine, avionics, payload, tail) bring the total mass to about 55 kg with the CG near
30 % of the wing chord.

The aileron is torsionally stiff compared with its actuator (a closed section: GJ = 3000 N m^2,
i.e. about 12000 N m/rad from the actuator to each end of the surface, against k_theta = 30):
the surface then turns nearly rigidly about its hinge, as in the paper, and 17 fictitious-
mass modes represent the actuator's local deformation to within 0.2 % in frequency below
40 Hz. With a torsionally soft surface (GJ = 100) the aileron's own twist needs about 35 modes
for the same accuracy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from aeroservo.ase.aircraft import Actuator, Aircraft, GafSettings, Sensor, TrimControl
from aeroservo.ase.loads import LoadStation
from aeroservo.errors import ModelError
from aeroservo.structure.model import (
    Beam,
    BeamSection,
    ConcentratedMass,
    Dof,
    Node,
    RigidLink,
    ScalarSpring,
    StructuralModel,
)

__all__ = ["UAVParameters", "build_uav"]

#: the actuator spring between the aileron and the wing
ACTUATOR_SPRING = "aileron_actuator"


@dataclass(frozen=True)
class UAVParameters:
    """All numbers of the example UAV (SI units)."""

    # --- wing (straight, rectangular, no dihedral) --------------------------------------
    semispan: float = 3.0  #: m
    chord: float = 0.6  #: m
    elastic_axis: float = 0.35  #: fraction of chord from the leading edge
    wing_mass_axis: float = 0.38  #: fraction of chord (section CG of the wing box + skins)
    wing_stations: int = 12  #: beam elements along the semi-span
    wing_EI_flap: float = 8.8e3  #: N m^2, out-of-plane bending
    wing_EI_chord: float = 6.0e4  #: N m^2, in-plane bending
    wing_GJ: float = 2.4e3  #: N m^2
    wing_EA: float = 1.0e7  #: N
    wing_mass: float = 2.4  #: kg/m
    wing_torsional_inertia: float = 0.055  #: kg m^2/m about the elastic axis

    # --- aileron: outer third of the semi-span, 25 % chord ------------------------------
    aileron_start: float = 2.0  #: m, inboard edge (y)
    aileron_chord_fraction: float = 0.25
    aileron_elements: int = 4
    aileron_mass: float = 0.9  #: kg/m
    aileron_cg_aft_of_hinge: float = 0.05  #: m (no mass balance)
    aileron_hinge_inertia: float = 0.0075  #: kg m^2/m about the hinge line
    aileron_GJ: float = 3.0e3  #: N m^2, torsion of the closed-section surface (see notes)
    aileron_EI: float = 50.0  #: N m^2, bending of the surface itself (it follows the wing)
    actuator_station: float = 2.5  #: m, spanwise position of the actuator
    k_nominal: float = 30.0  #: N m/rad, actuator rotational spring (nominal)
    k_soft: float = 0.001  #: N m/rad, actuator in its free-play zone
    fictitious_inertia: float = 100.0  #: kg m^2, m_f on the actuator's relative rotation

    # --- fuselage (in the symmetry plane; full-aircraft values) -------------------------
    fuselage_nose: float = -1.0  #: m (x)
    fuselage_tail: float = 2.2  #: m (x)
    fuselage_EI: float = 2.0e4  #: N m^2, both planes
    fuselage_GJ: float = 6.0e4  #: N m^2
    fuselage_EA: float = 1.0e8  #: N
    fuselage_mass: float = 3.0  #: kg/m
    fuselage_torsional_inertia: float = 0.05  #: kg m^2/m
    engine_mass: float = 9.0  #: kg at the nose
    avionics_mass: float = 11.0  #: kg (battery, avionics) near the wing
    payload_mass: float = 5.0  #: kg aft of the wing
    avionics_x: float = 0.05  #: m
    payload_x: float = 0.6  #: m

    # --- horizontal tail: all-moving stabilizer -----------------------------------------
    tail_x: float = 2.0  #: m, stabilizer pivot (at its quarter chord) and fin root
    stabilizer_semispan: float = 0.8  #: m
    stabilizer_chord: float = 0.35  #: m
    stabilizer_EI_flap: float = 6.0e2
    stabilizer_EI_chord: float = 6.0e3
    stabilizer_GJ: float = 1.6e2
    stabilizer_mass: float = 0.8  #: kg/m
    stabilizer_torsional_inertia: float = 0.008  #: kg m^2/m

    # --- vertical tail (in the symmetry plane) ------------------------------------------
    fin_height: float = 0.6  #: m
    fin_EI_lateral: float = 4.0e3
    fin_EI_chord: float = 2.0e4
    fin_GJ: float = 1.5e3
    fin_mass: float = 0.9  #: kg/m
    fin_torsional_inertia: float = 0.008

    def __post_init__(self) -> None:
        for name, value in self.__dict__.items():
            if not math.isfinite(value) or (value <= 0 and name not in ("fuselage_nose",
                                                                       "avionics_x")):
                raise ModelError(f"UAV parameter {name}: must be positive, got {value!r}")
        if not 0.0 < self.aileron_start < self.actuator_station < self.semispan:
            raise ModelError("UAV parameters: need 0 < aileron_start < actuator_station < "
                             "semispan")


def _stations(start: float, end: float, n: int) -> np.ndarray:
    return np.linspace(start, end, n + 1)


def build_uav(params: UAVParameters | None = None) -> Aircraft:
    """Build the example UAV from its parameters (defaults: the tuned vehicle) as an
    :class:`~aeroservo.ase.aircraft.Aircraft`: one mirrored actuator ``aileron`` (spring
    ``aileron_actuator``, free play 0.001 N m/rad, nominal 30 N m/rad, m_f = 100 kg m^2), the
    roll-rate sensor ``roll_rate``, the all-moving stabilizer as a kinematic trim control and
    the wing-root load station ``root``."""
    p = params or UAVParameters()
    nodes: list[Node] = []
    beams: list[Beam] = []
    masses: list[ConcentratedMass] = []
    links: list[RigidLink] = []

    x_ea = p.elastic_axis * p.chord
    x_hinge = (1.0 - p.aileron_chord_fraction) * p.chord

    # ---- fuselage: nodes along x at y = z = 0; the wing root, masses and tail on nodes --
    fus_x = sorted({p.fuselage_nose, -0.5, p.avionics_x, x_ea, p.payload_x, 1.0, 1.5,
                    p.tail_x, p.fuselage_tail})
    fus_ids = []
    for i, x in enumerate(fus_x):
        nodes.append(Node(101 + i, (x, 0.0, 0.0)))
        fus_ids.append(101 + i)
    node_at_x = dict(zip(fus_x, fus_ids, strict=True))
    fus_sec = BeamSection(p.fuselage_EA, p.fuselage_EI, p.fuselage_EI, p.fuselage_GJ,
                          p.fuselage_mass, p.fuselage_torsional_inertia)
    for i in range(len(fus_ids) - 1):
        beams.append(Beam(1001 + i, (fus_ids[i], fus_ids[i + 1]), fus_sec, (0.0, 0.0, 1.0),
                          name=f"fuselage {i + 1}"))
    masses += [
        ConcentratedMass(2001, node_at_x[p.fuselage_nose], p.engine_mass,
                         inertia=(0.02, 0.05, 0.05), name="engine"),
        ConcentratedMass(2002, node_at_x[p.avionics_x], p.avionics_mass,
                         inertia=(0.15, 0.1, 0.2), name="avionics and battery"),
        ConcentratedMass(2003, node_at_x[p.payload_x], p.payload_mass,
                         inertia=(0.05, 0.05, 0.05), name="payload"),
    ]
    root = node_at_x[x_ea]

    # ---- wing: elastic axis along y; nodes at every aileron station ---------------------
    ys = np.unique(np.concatenate([
        _stations(0.0, p.aileron_start, p.wing_stations - p.aileron_elements),
        _stations(p.aileron_start, p.semispan, p.aileron_elements),
        [p.actuator_station],
    ]))
    wing_ids = [root]
    for i, y in enumerate(ys[1:]):
        nodes.append(Node(201 + i, (x_ea, float(y), 0.0)))
        wing_ids.append(201 + i)
    e_w = (p.wing_mass_axis - p.elastic_axis) * p.chord
    wing_sec = BeamSection(p.wing_EA, p.wing_EI_chord, p.wing_EI_flap, p.wing_GJ, p.wing_mass,
                           p.wing_torsional_inertia, (e_w, 0.0, 0.0))
    for i in range(len(wing_ids) - 1):
        # orientation x (aft): plane 1 = chordwise (EI1 = in-plane), plane 2 = flap
        beams.append(Beam(1101 + i, (wing_ids[i], wing_ids[i + 1]), wing_sec, (1.0, 0.0, 0.0),
                          name=f"wing {i + 1}"))

    # ---- aileron: beam on the hinge line, hinged to the wing at every station -----------
    ail_ids = []
    for y in ys[ys >= p.aileron_start - 1e-12]:
        nid = 301 + len(ail_ids)
        nodes.append(Node(nid, (x_hinge, float(y), 0.0)))
        ail_ids.append(nid)
        wing_node = wing_ids[int(np.argmin(np.abs(ys - y)))]
        # the hinge: all DOFs follow the wing except the rotation about the hinge line (y)
        links.append(RigidLink(4001 + len(ail_ids) - 1, wing_node, (nid,), "12346",
                               name=f"aileron hinge {len(ail_ids)}"))
    ail_sec = BeamSection(1.0e6, p.aileron_EI, p.aileron_EI, p.aileron_GJ, p.aileron_mass,
                          p.aileron_hinge_inertia, (p.aileron_cg_aft_of_hinge, 0.0, 0.0))
    for i in range(len(ail_ids) - 1):
        beams.append(Beam(1201 + i, (ail_ids[i], ail_ids[i + 1]), ail_sec, (1.0, 0.0, 0.0),
                          name=f"aileron {i + 1}"))
    i_act = int(np.argmin(np.abs(ys - p.actuator_station)))
    wing_act = wing_ids[i_act]
    ail_act = ail_ids[int(np.argmin(np.abs(ys[ys >= p.aileron_start - 1e-12]
                                           - p.actuator_station)))]
    # relative rotation delta_s = ry(aileron) - ry(wing): trailing edge down is positive
    # (a positive ry rotates +x (aft) towards -z (down))
    spring = ScalarSpring(3001, Dof(ail_act, 5), p.k_nominal, Dof(wing_act, 5),
                          name=ACTUATOR_SPRING)

    # ---- vertical tail (in the plane) --------------------------------------------------
    tail = node_at_x[p.tail_x]
    fin_ids = [tail]
    for i, z in enumerate(_stations(0.0, p.fin_height, 3)[1:]):
        nodes.append(Node(501 + i, (p.tail_x, 0.0, float(z))))
        fin_ids.append(501 + i)
    # orientation x: plane 1 = fore-aft (EI1 = chordwise), plane 2 = lateral bending
    fin_sec = BeamSection(1.0e7, p.fin_EI_chord, p.fin_EI_lateral, p.fin_GJ, p.fin_mass,
                          p.fin_torsional_inertia)
    for i in range(len(fin_ids) - 1):
        beams.append(Beam(1401 + i, (fin_ids[i], fin_ids[i + 1]), fin_sec, (1.0, 0.0, 0.0),
                          name=f"fin {i + 1}"))

    # ---- horizontal tail: all-moving stabilizer on top of the fin (T-tail), rigidly
    # pivoted (its rotation is a kinematic control mode) ---------------------------------
    stab_root = fin_ids[-1]
    stab_ids = [stab_root]
    for i, y in enumerate(_stations(0.0, p.stabilizer_semispan, 4)[1:]):
        nodes.append(Node(401 + i, (p.tail_x, float(y), p.fin_height)))
        stab_ids.append(401 + i)
    stab_sec = BeamSection(1.0e7, p.stabilizer_EI_chord, p.stabilizer_EI_flap, p.stabilizer_GJ,
                           p.stabilizer_mass, p.stabilizer_torsional_inertia)
    for i in range(len(stab_ids) - 1):
        beams.append(Beam(1301 + i, (stab_ids[i], stab_ids[i + 1]), stab_sec, (1.0, 0.0, 0.0),
                          name=f"stabilizer {i + 1}"))

    definition = StructuralModel(
        nodes=tuple(nodes),
        beams=tuple(beams),
        masses=tuple(masses),
        springs=(spring,),
        rigid_links=tuple(links),
        name="uav",
    )
    from aeroservo.models.uav_aero import (
        AILERON,
        DENSITY,
        MACH,
        REDUCED_FREQUENCIES,
        STABILIZER,
        uav_aero_model,
        uav_splines,
    )

    roles = {"wing": tuple(wing_ids), "aileron": tuple(ail_ids),
             "stabilizer": tuple(stab_ids), "fin": tuple(fin_ids)}
    return Aircraft(
        name="uav",
        structure=definition,
        aero=uav_aero_model(p),
        splines=uav_splines(roles),
        actuators=(Actuator("aileron", ACTUATOR_SPRING, AILERON, k_nominal=p.k_nominal,
                            k_free_play=p.k_soft, fictitious_inertia=p.fictitious_inertia),),
        # the roll-rate sensor at the wing-root node of the fuselage, near the CG
        sensors=(Sensor("roll_rate", root, 4, "velocity"),),
        trim_controls=(TrimControl(STABILIZER, "symmetric"),),
        # the wing-root cut, just outboard of the fuselage node (loads root_*_right/_left)
        load_stations=(LoadStation("root", root, wing_ids[1]),),
        gaf=GafSettings(REDUCED_FREQUENCIES, mach=MACH, density=DENSITY, n_modes=17),
        description="example control-augmented UAV of the reference paper (6 m span)",
    )
