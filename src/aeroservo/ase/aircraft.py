"""A generic aircraft: structure, lifting surfaces, splines, actuators, sensors and GAF settings.

An :class:`Aircraft` is the typed, frozen description every study works on. The structure is
given once, for the right half (nodes at y >= 0), with the items that lie in the plane of
symmetry carrying full-aircraft properties (:func:`~aeroservo.structure.symmetry.half_model`
halves them). Each :class:`Actuator` is a named scalar spring of the structure between a
control surface and its support (the actuator's relative rotation :math:`\\delta_a`), with a
nominal and a free-play stiffness and the fictitious inertia that the fictitious-mass method
puts on that relative rotation (Eq. 1 of the reference paper), so that one modal basis serves
every actuator stiffness (Eqs. 2-5).

An actuator is either *mirrored* (a right/left pair: the spring of the right half and its
mirror image, assembled into the asymmetric aircraft by Eq. 9) or a single surface in the
plane of symmetry (e.g. a rudder), which moves in one of the two half models only: the one
whose boundary condition leaves the spring's component free (a rotation about z, as a
rudder's, is antisymmetric; see :data:`~aeroservo.structure.symmetry.PARITY`).

Conventions: SI units, body axes x aft, y right, z up, DOF components 1-6 = tx, ty, tz, rx,
ry, rz; a positive surface rotation is trailing edge down on the right half.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Literal

from aeroservo._checks import MAX_MAGNITUDE, MAX_REDUCED_FREQUENCIES, integer, real_array
from aeroservo._plane import plane_tolerance
from aeroservo.aero.geometry import AeroModel
from aeroservo.aero.spline import BeamSpline, SurfaceSpline
from aeroservo.ase.loads import LoadStation, default_load_stations, outboard_nodes
from aeroservo.ase.plant import NodeOutput
from aeroservo.errors import ModelError
from aeroservo.structure.fictitious import FictitiousMassBasis
from aeroservo.structure.model import COMPONENT_NAMES, ScalarMass, StructuralModel
from aeroservo.structure.modes import ModalBasis, normal_modes
from aeroservo.structure.symmetry import PARITY, Symmetry, half_model, mirror

__all__ = [
    "SYMMETRIES",
    "Actuator",
    "Aircraft",
    "GafSettings",
    "RfaSettings",
    "Sensor",
    "Stiffness",
    "TrimControl",
]

SYMMETRIES: tuple[Symmetry, Symmetry] = ("symmetric", "antisymmetric")
_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*")
#: an actuator stiffness: N m/rad, or the actuator's own "nominal" / "free_play" value
Stiffness = float | Literal["nominal", "free_play", "soft"]


def _name(where: str, value: object) -> str:
    if not isinstance(value, str) or not _NAME.fullmatch(value):
        raise ModelError(f"{where}: name {value!r} must start with a letter and contain only "
                         "letters, digits and '_' (it becomes part of signal names)")
    return value


def _positive(where: str, value: object, *, allow_zero: bool = False) -> float:
    if isinstance(value, complex) or isinstance(value, str | bytes):
        raise ModelError(f"{where}: expected a real number, got {value!r}")
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError):
        raise ModelError(f"{where}: expected a finite number, got "
                         f"{type(value).__name__}") from None
    if not math.isfinite(v) or v < 0.0 or (v == 0.0 and not allow_zero):
        raise ModelError(f"{where}: must be a finite number {'>=' if allow_zero else '>'} 0, "
                         f"got {value!r}")
    if v > MAX_MAGNITUDE:
        raise ModelError(f"{where}: must be <= {MAX_MAGNITUDE:g} (SI units), got {v:g}")
    return v


@dataclass(frozen=True)
class Actuator:
    """An actuated control surface: the scalar spring that is its actuator.

    Attributes
    ----------
    name : actuator name; signal names derive from it (``M_<name>``, ``delta_a_<name>``,
        with ``_right`` / ``_left`` on the asymmetric aircraft for a mirrored pair).
    spring : name of the :class:`~aeroservo.structure.model.ScalarSpring` between the
        surface and its support (relative rotation delta_a = surface - support, rad).
    surface : the control surface (:class:`~aeroservo.aero.geometry.ControlSurface`) it
        drives; its aerodynamic hinge moment is an output row of the GAFs.
    k_nominal : actuator stiffness in normal operation (N m/rad).
    k_free_play : stiffness inside the free-play zone (N m/rad; small, > 0): the stiffness of
        the plant's modal basis (the actuator *disconnected*).
    fictitious_inertia : m_f on the relative rotation (kg m^2, Eq. 1).
    mirrored : True for a right/left pair; False for a single surface in the plane of
        symmetry (its spring's nodes lie in the plane).
    hinge_moment : name of the hinge-moment output (default: the surface name).
    """

    name: str
    spring: str
    surface: str
    k_nominal: float
    k_free_play: float
    fictitious_inertia: float
    mirrored: bool = True
    hinge_moment: str | None = None

    def __post_init__(self) -> None:
        where = f"actuator {self.name!r}"
        _name("actuator", self.name)
        for f in ("spring", "surface"):
            v = getattr(self, f)
            if not isinstance(v, str) or not v:
                raise ModelError(f"{where}: {f} must be a non-empty name, got {v!r}")
        object.__setattr__(self, "k_nominal", _positive(f"{where}: k_nominal",
                                                        self.k_nominal))
        object.__setattr__(self, "k_free_play", _positive(f"{where}: k_free_play",
                                                          self.k_free_play))
        object.__setattr__(self, "fictitious_inertia",
                           _positive(f"{where}: fictitious_inertia", self.fictitious_inertia))
        if not isinstance(self.mirrored, bool):
            raise ModelError(f"{where}: mirrored must be true or false, got {self.mirrored!r}")
        if self.hinge_moment is None:
            object.__setattr__(self, "hinge_moment", self.surface)

    def stiffness(self, value: Stiffness) -> float:
        """The stiffness meant by ``value`` (N m/rad): a number, ``"nominal"`` or
        ``"free_play"`` (alias ``"soft"``)."""
        if isinstance(value, str):
            if value == "nominal":
                return self.k_nominal
            if value in ("free_play", "soft"):
                return self.k_free_play
            raise ModelError(f"actuator {self.name!r}: stiffness {value!r}, expected a number, "
                             "'nominal' or 'free_play'")
        return _positive(f"actuator {self.name!r}: stiffness", value)

    def sides(self) -> tuple[str, ...]:
        """The signal suffixes of this actuator on the asymmetric aircraft."""
        return ("right", "left") if self.mirrored else ("",)

    def signal(self, prefix: str, side: str = "") -> str:
        """A signal name of this actuator, e.g. ``signal("M", "right")`` -> ``M_<name>_right``."""
        return f"{prefix}_{self.name}" + (f"_{side}" if side else "")


@dataclass(frozen=True)
class Sensor:
    """A named structural output: ``kind`` of ``component`` (1-6 = tx ... rz) at ``node``
    (e.g. the roll rate: component 4, velocity, at a centre-line node). A sensor on a
    right-half node also has a ``<name>_left`` image on the asymmetric aircraft."""

    name: str
    node: int
    component: int
    kind: Literal["displacement", "velocity", "acceleration"] = "displacement"

    def __post_init__(self) -> None:
        _name("sensor", self.name)
        if self.component not in (1, 2, 3, 4, 5, 6):
            raise ModelError(f"sensor {self.name!r}: component must be 1-6 (tx ... rz), got "
                             f"{self.component!r}")
        if self.kind not in ("displacement", "velocity", "acceleration"):
            raise ModelError(f"sensor {self.name!r}: kind must be displacement, velocity or "
                             f"acceleration, got {self.kind!r}")

    def node_output(self) -> NodeOutput:
        return NodeOutput(int(self.node), int(self.component), self.kind, name=self.name)


@dataclass(frozen=True)
class TrimControl:
    """A control surface driven kinematically (a control mode: the GAFs get its column), e.g.
    an all-moving stabilizer; ``symmetry`` is the half model whose motion it belongs to."""

    surface: str
    symmetry: Symmetry = "symmetric"

    def __post_init__(self) -> None:
        if self.symmetry not in SYMMETRIES:
            raise ModelError(f"trim control {self.surface!r}: symmetry must be 'symmetric' or "
                             f"'antisymmetric', got {self.symmetry!r}")


#: most modes per half model
MAX_MODES = 1_000


@dataclass(frozen=True)
class GafSettings:
    """Settings of the generalized aerodynamic forces and the flight condition defaults.

    Attributes
    ----------
    reduced_frequencies : k = omega L / V of the tabulated GAFs (ascending, from 0).
    mach : Mach number of the doublet-lattice AICs (0 <= M < 1).
    reference_length : L of k (m); default: the aero model's (half its reference chord).
    density : default air density (kg/m^3).
    n_modes : modes per half model, rigid-body modes included.
    damping : modal structural damping ratio.
    """

    reduced_frequencies: tuple[float, ...]
    mach: float = 0.0
    reference_length: float | None = None
    density: float = 1.225
    n_modes: int = 17
    damping: float = 0.0

    def __post_init__(self) -> None:
        k_in = real_array("gaf: reduced_frequencies", self.reduced_frequencies, (None,),
                          finite=False)
        if k_in.size > MAX_REDUCED_FREQUENCIES:
            raise ModelError(f"gaf: reduced_frequencies: {k_in.size} values; the limit is "
                             f"{MAX_REDUCED_FREQUENCIES}")
        k = tuple(float(v) for v in k_in)
        if len(k) < 3 or any(not math.isfinite(v) for v in k) or k[0] < 0.0 or any(
                b <= a for a, b in zip(k, k[1:], strict=False)):  # noqa: RUF007
            raise ModelError("gaf: reduced_frequencies must be at least 3 finite, increasing "
                             f"values from 0 or more, got {list(self.reduced_frequencies)}")
        object.__setattr__(self, "reduced_frequencies", k)
        m = float(self.mach)
        if not (math.isfinite(m) and 0.0 <= m < 1.0):
            raise ModelError(f"gaf: mach must be in [0, 1), got {self.mach!r}")
        object.__setattr__(self, "mach", m)
        if self.reference_length is not None:
            object.__setattr__(self, "reference_length",
                               _positive("gaf: reference_length", self.reference_length))
        object.__setattr__(self, "density", _positive("gaf: density", self.density))
        if isinstance(self.n_modes, bool) or not isinstance(self.n_modes, int) or \
                self.n_modes < 1:
            raise ModelError(f"gaf: n_modes must be a positive integer, got {self.n_modes!r}")
        integer("gaf: n_modes", self.n_modes, minimum=1, maximum=MAX_MODES)
        object.__setattr__(self, "damping", _positive("gaf: damping", self.damping,
                                                      allow_zero=True))

    @property
    def k_max(self) -> float:
        return self.reduced_frequencies[-1]


@dataclass(frozen=True)
class RfaSettings:
    """Rational approximations of the aircraft's GAFs (Eq. 7): Roger's method with
    ``flutter_lags`` optimized lags for the flutter study, ``roger_lags`` for the plain Roger
    plant, the Minimum-State method with ``minimum_state_lags`` lag states for simulation
    plants; data weighted relative to their magnitude with a floor of ``weight_floor`` times
    each term's largest magnitude (0: unit weights)."""

    flutter_lags: int = 6
    roger_lags: int = 4
    minimum_state_lags: int = 8
    weight_floor: float = 0.2

    def __post_init__(self) -> None:
        for f in ("flutter_lags", "roger_lags", "minimum_state_lags"):
            v = getattr(self, f)
            if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= 40:
                raise ModelError(f"rfa: {f} must be an integer in 1..40, got {v!r}")
        object.__setattr__(self, "weight_floor", _positive("rfa: weight_floor",
                                                           self.weight_floor, allow_zero=True))


def _dof_side(model: StructuralModel, node: int, tol: float) -> str:
    y = model.node(node).xyz[1]
    if abs(y) <= tol:
        return "plane"
    return "right" if y > 0 else "left"


@dataclass(frozen=True, eq=False)
class Aircraft:
    """A symmetric flexible aircraft with actuated control surfaces.

    Attributes
    ----------
    name : model name.
    structure : right half plus plane-of-symmetry items (full properties in the plane); the
        actuator springs at any stiffness (the builders set them).
    aero : lifting surfaces (right half and plane) with their control surfaces.
    splines : box-to-structure splines.
    actuators : the actuated surfaces.
    sensors : named structural outputs.
    trim_controls : kinematically driven surfaces (control columns of the GAFs).
    gaf : GAF settings and flight-condition defaults.
    rfa : rational-approximation settings.
    description : one line for listings.
    load_stations : structural cuts whose loads (shear, bending, torsion) the plants output
        (:mod:`aeroservo.ase.loads`); None (default): the documented rule of
        :func:`~aeroservo.ase.loads.default_load_stations` (the root of every component
        attached to the plane of symmetry); ``()``: none.
    """

    name: str
    structure: StructuralModel
    aero: AeroModel
    splines: tuple[BeamSpline | SurfaceSpline, ...]
    actuators: tuple[Actuator, ...]
    sensors: tuple[Sensor, ...] = ()
    trim_controls: tuple[TrimControl, ...] = ()
    gaf: GafSettings = field(default_factory=lambda: GafSettings((0.0, 0.1, 0.5, 1.0)))
    rfa: RfaSettings = field(default_factory=RfaSettings)
    description: str = ""
    load_stations: tuple[LoadStation, ...] | None = None

    def __post_init__(self) -> None:
        for f in ("splines", "actuators", "sensors", "trim_controls"):
            object.__setattr__(self, f, tuple(getattr(self, f)))
        if self.load_stations is not None:
            object.__setattr__(self, "load_stations", tuple(self.load_stations))
        where = f"aircraft {self.name!r}"
        s = self.structure
        springs = {sp.name for sp in s.springs if sp.name}
        surfaces = {c.name for c in self.aero.controls}
        seen: set[str] = set()
        used_springs: set[str] = set()
        tol = plane_tolerance(s.coordinates)
        for a in self.actuators:
            if a.name in seen:
                raise ModelError(f"{where}: duplicate actuator name {a.name!r}")
            seen.add(a.name)
            if a.spring not in springs:
                raise ModelError(f"{where}: actuator {a.name!r} names spring {a.spring!r}, "
                                 f"which the structure does not have (springs: "
                                 f"{sorted(springs)})")
            if a.spring in used_springs:
                raise ModelError(f"{where}: actuator {a.name!r}: spring {a.spring!r} is "
                                 "already another actuator's")
            used_springs.add(a.spring)
            if a.surface not in surfaces:
                raise ModelError(f"{where}: actuator {a.name!r} names control surface "
                                 f"{a.surface!r}, which the aero model does not have "
                                 f"(surfaces: {sorted(surfaces)})")
            sp = s.spring(a.spring)
            dofs = [d for d in (sp.dof1, sp.dof2) if d is not None]
            sides = {_dof_side(s, d.node, tol) for d in dofs}
            if a.mirrored and sides != {"right"}:
                raise ModelError(f"{where}: actuator {a.name!r} is mirrored (a right/left "
                                 f"pair) but its spring {a.spring!r} has nodes at "
                                 f"{sorted(sides)}: a mirrored actuator's spring must lie in "
                                 "the right half (y > 0); set mirrored = false for a surface "
                                 "in the plane of symmetry")
            if not a.mirrored:
                if sides != {"plane"}:
                    raise ModelError(f"{where}: actuator {a.name!r} is a single surface in "
                                     f"the plane of symmetry (mirrored = false) but its "
                                     f"spring {a.spring!r} has nodes at {sorted(sides)}")
                comps = {d.component for d in dofs}
                if len(comps) != 1:
                    raise ModelError(f"{where}: actuator {a.name!r}: spring {a.spring!r} "
                                     f"joins different components {sorted(comps)}")
        node_ids = {n.id for n in s.nodes}
        names: set[str] = set()
        for x in self.sensors:
            if x.node not in node_ids:
                raise ModelError(f"{where}: sensor {x.name!r} is on node {x.node}, which the "
                                 "structure does not have")
            if x.name in names:
                raise ModelError(f"{where}: duplicate sensor name {x.name!r}")
            names.add(x.name)
        for t in self.trim_controls:
            if t.surface not in surfaces:
                raise ModelError(f"{where}: trim control {t.surface!r} is not a control "
                                 f"surface of the aero model (surfaces: {sorted(surfaces)})")
            if t.surface in {a.surface for a in self.actuators}:
                raise ModelError(f"{where}: surface {t.surface!r} is both an actuator's and a "
                                 "kinematic trim control")
        if len({t.surface for t in self.trim_controls}) != len(self.trim_controls):
            raise ModelError(f"{where}: duplicate trim control")
        station_names: set[str] = set()
        for st in self.load_stations or ():
            if not isinstance(st, LoadStation):
                raise ModelError(f"{where}: load_stations must be LoadStation objects, got "
                                 f"{type(st).__name__}")
            if st.name in station_names:
                raise ModelError(f"{where}: duplicate load station name {st.name!r}")
            station_names.add(st.name)
            outboard_nodes(s, st)

    # ---- loads -------------------------------------------------------------------------
    def stations(self) -> tuple[LoadStation, ...]:
        """The load stations: the declared ones, or by the default rule
        (:func:`~aeroservo.ase.loads.default_load_stations`) when none are declared."""
        if self.load_stations is not None:
            return self.load_stations
        return default_load_stations(self.structure, self.splines)

    # ---- actuators ---------------------------------------------------------------------
    def actuator(self, name: str) -> Actuator:
        """The actuator called ``name``."""
        for a in self.actuators:
            if a.name == name:
                return a
        raise ModelError(f"aircraft {self.name!r}: no actuator {name!r} (actuators: "
                         f"{[a.name for a in self.actuators]})")

    def sensor(self, name: str) -> Sensor:
        """The sensor called ``name``."""
        for x in self.sensors:
            if x.name == name:
                return x
        raise ModelError(f"aircraft {self.name!r}: no sensor {name!r} (sensors: "
                         f"{[x.name for x in self.sensors]})")

    def actuator_symmetries(self, a: Actuator) -> tuple[Symmetry, ...]:
        """The half models the actuator moves in: both for a mirrored pair, one for a surface
        in the plane (the one that leaves its spring's component free)."""
        if a.mirrored:
            return SYMMETRIES
        comp = self.structure.spring(a.spring).dof1.component
        return ("symmetric",) if PARITY[comp] > 0 else ("antisymmetric",)

    def actuators_in(self, symmetry: Symmetry) -> tuple[Actuator, ...]:
        """The actuators that move in the ``symmetry`` half model."""
        return tuple(a for a in self.actuators if symmetry in self.actuator_symmetries(a))

    @staticmethod
    def half_factor(a: Actuator) -> float:
        """Factor of a stiffness in the half model: 1/2 for a spring in the plane (half_model
        halves plane items), 1 for a mirrored pair."""
        return 1.0 if a.mirrored else 0.5

    def trim_columns(self, symmetry: Symmetry) -> tuple[str, ...]:
        """Kinematic control columns of the ``symmetry`` half model."""
        return tuple(t.surface for t in self.trim_controls if t.symmetry == symmetry)

    def hinge_moment_rows(self, symmetry: Symmetry) -> tuple[str, ...]:
        """Hinge-moment output rows of the ``symmetry`` half model (surface names)."""
        return tuple(a.surface for a in self.actuators_in(symmetry))

    @property
    def plane_nodes(self) -> tuple[int, ...]:
        """Structural nodes in the plane of symmetry (no mirror image)."""
        s = self.structure
        tol = plane_tolerance(s.coordinates)
        return tuple(n.id for n in s.nodes if abs(n.xyz[1]) <= tol)

    @property
    def reference_length(self) -> float:
        """L of the reduced frequency (m)."""
        return float(self.gaf.reference_length or self.aero.reference_length)

    # ---- structure ---------------------------------------------------------------------
    def with_stiffness(self, stiffness: Stiffness | Mapping[str, Stiffness] = "free_play"
                       ) -> StructuralModel:
        """Right-half definition with actuator stiffnesses set: one value for all actuators,
        or a mapping actuator name -> value (others at their free-play stiffness); values in
        N m/rad or ``"nominal"`` / ``"free_play"``."""
        if isinstance(stiffness, Mapping):
            unknown = sorted(set(stiffness) - {a.name for a in self.actuators})
            if unknown:
                raise ModelError(f"aircraft {self.name!r}: stiffness for unknown actuator(s) "
                                 f"{unknown}")
            values = {a.name: stiffness.get(a.name, "free_play") for a in self.actuators}
        else:
            values = {a.name: stiffness for a in self.actuators}
        model = self.structure
        for a in self.actuators:
            model = model.with_spring_stiffness(a.spring, a.stiffness(values[a.name]))
        return model

    def half(self, symmetry: Symmetry,
             stiffness: Stiffness | Mapping[str, Stiffness] = "free_play") -> StructuralModel:
        """Half model with the symmetric or antisymmetric boundary condition."""
        return half_model(self.with_stiffness(stiffness), symmetry)

    def full(self, stiffness: Stiffness | Mapping[str, Stiffness] = "free_play"
             ) -> StructuralModel:
        """The full-span free aircraft."""
        return mirror(self.with_stiffness(stiffness))

    def fictitious_masses(self, symmetry: Symmetry | None = None) -> tuple[ScalarMass, ...]:
        """The fictitious inertias m_f on the actuators' relative rotations (Eq. 1), of every
        actuator, or of those moving in ``symmetry``."""
        used = {m.eid for m in self.structure.scalar_masses}
        base = max([5000, *used]) + 1
        out = []
        for i, a in enumerate(self.actuators):
            if symmetry is not None and symmetry not in self.actuator_symmetries(a):
                continue
            s = self.structure.spring(a.spring)
            out.append(ScalarMass(base + i, s.dof1, a.fictitious_inertia, s.dof2,
                                  name=f"{a.name}_fictitious_inertia"))
        return tuple(out)

    def fm_basis(self, symmetry: Symmetry, n_modes: int | None = None) -> FictitiousMassBasis:
        """Fictitious-mass basis of a half model: every actuator at its free-play stiffness,
        with every actuator's fictitious mass at once (Eq. 1). A half model without an
        actuator (e.g. a wing without control surfaces) has no fictitious mass: its basis is
        the plain normal modes, wrapped so that Eqs. (2)-(5) apply unchanged."""
        model = self.half(symmetry, "free_play")
        n = self.gaf.n_modes if n_modes is None else n_modes
        masses = list(self.fictitious_masses(symmetry))
        if not masses:
            return FictitiousMassBasis.without_fictitious_masses(
                normal_modes(model, n, name=f"{self.name} {symmetry}"))
        return FictitiousMassBasis.build(model, n, masses)

    def plant_basis(self, symmetry: Symmetry, n_modes: int | None = None) -> ModalBasis:
        """The plant basis of a half model: the FM basis cleaned for the free-play
        stiffnesses (Eqs. 2-5)."""
        return self.fm_basis(symmetry, n_modes).modal_model(
            name=f"{self.name} {symmetry} FM cleaned")

    def direct_modes(self, symmetry: Symmetry,
                     stiffness: Stiffness | Mapping[str, Stiffness] = "free_play",
                     n_modes: int | None = None) -> ModalBasis:
        """Normal modes of a half model computed directly (no fictitious mass)."""
        n = self.gaf.n_modes if n_modes is None else n_modes
        return normal_modes(self.half(symmetry, stiffness), n)

    def replace(self, **changes: object) -> Aircraft:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)  # type: ignore[arg-type]


def node_outputs(aircraft: Aircraft, sensors: Sequence[str] | None = None
                 ) -> tuple[NodeOutput, ...]:
    """The plant outputs of the aircraft's sensors (all, or those named)."""
    chosen = aircraft.sensors if sensors is None else [aircraft.sensor(s) for s in sensors]
    return tuple(x.node_output() for x in chosen)


def sensor_accelerations(aircraft: Aircraft, components: Sequence[int] = (3,)
                         ) -> tuple[NodeOutput, ...]:
    """Accelerations (m/s^2, rad/s^2 for rotations) of ``components`` (1-6 = tx ... rz;
    default tz) at the node of every sensor, named ``acc_<component>_<sensor>`` (e.g.
    ``acc_tz_roll_rate``: the vertical acceleration where the roll-rate sensor sits); a
    sensor that is already that acceleration gives none. On the asymmetric aircraft a
    right-half node also gives ``..._left``."""
    out = []
    for c in components:
        if c not in (1, 2, 3, 4, 5, 6):
            raise ModelError(f"acceleration component {c!r}: expected 1-6 (tx ... rz)")
        for x in aircraft.sensors:
            if x.kind == "acceleration" and x.component == c:
                continue
            out.append(NodeOutput(int(x.node), int(c), "acceleration",
                                  name=f"acc_{COMPONENT_NAMES[c - 1]}_{x.name}"))
    return tuple(out)
