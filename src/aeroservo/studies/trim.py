r"""1-g level-flight trim of an :class:`~aeroservo.ase.aircraft.Aircraft` with actuator free
play (Sec. IV of the reference paper).

The paper trims its UAV at 25 m/s, sea level, with the stabilizer, the actuator at its
nominal stiffness and a fixed commanded symmetric aileron deflection of -0.5 deg; the elastic
aileron rotation came out at -0.5 deg, i.e. a total aileron position of -1.0 deg. Here the
trim of any aircraft is the modal statics of :mod:`aeroservo.analysis.trim` on the data the
plants use: the fictitious-mass bases cleaned for every actuator's free-play stiffness
(:meth:`Aircraft.plant_basis`, Eqs. 1-5) and their GAFs at k = 0
(:func:`~aeroservo.ase.plants.aircraft_gafs`: modes, the half model's kinematic trim
controls, the hinge-moment rows of its actuators). The unknowns are the rigid pitch attitude
(the angle of attack), the elastic modes and the deflections of the trim controls (default:
the aircraft's symmetric ones, e.g. an all-moving stabilizer); every actuator holds a fixed
command (``commands``) through its own law, with or without free play (``free_play``).

Actuators. The bases carry every actuator spring at its free-play stiffness (the paper's
stand-in for zero stiffness in the simulations); the trim removes those springs from
:math:`K_{hh}` and applies each whole actuator law, :math:`M = -k_\theta(\delta_a -
\delta_{cmd})` connected (no free play) or Eq. (10) with free play, so that the connected
trim has exactly the connected plants' stiffness :math:`K_{hh} + (k_\theta -
k_{soft})\phi_{sh}^T\phi_{sh}` and the free play is a true zero stiffness (the surface then
floats where its aerodynamic and weight hinge moments balance). Moments are physical (N m):
a mirrored actuator's is that of one side; a surface in the plane of symmetry has half its
spring in a half model (input factor 1/2) and twice the half model's aerodynamic hinge
moment (:mod:`aeroservo.ase.asymmetric`).

Two routes (they must agree, which checks the Eq. 9 assembly):

* ``"symmetric"``: the symmetric half model (rigid surge, plunge, pitch and the elastic
  modes) and the actuators that move in it, a mirrored pair as one actuator with input
  factor 1 (half-model matrices, the mirrored actuator acting alike); it needs equal right
  and left gaps and commands of every mirrored actuator, and leaves out the surfaces of the
  plane that move only antisymmetrically (e.g. a rudder: unloaded at zero command);
* ``"asymmetric"``: the symmetric and antisymmetric modes together, each mirrored actuator
  as right and left actuators with the rows of Eq. (9) and input factor 1/2, each side with
  its own gap and command. The antisymmetric modes get no gravity load (the left half's
  weight does the opposite work of the right half's on them) and no aerodynamic coupling
  (none in Eq. 9); sway and roll angle have no static stiffness and are fixed at zero like
  surge and plunge; yaw is an unknown (the fin's weathercock stiffness). Sides with
  different free-play gaps sit at different positions and leave a rolling moment unless
  commanded apart: the roll-trim actuator (``roll_actuator``: by default the first
  mirrored actuator whose sides differ) has its right side commanded :math:`\delta_{cmd,r} +
  \delta_{diff}` and its left side :math:`\delta_{cmd,l} - \delta_{diff}`, with the
  differential command :math:`\delta_{diff}` an unknown of the trim
  (``TrimResult.differential``) that the rolling-moment equation determines
  (:mod:`aeroservo.analysis.trim`); in a closed roll-rate loop it is what the PI integrator
  holds at zero roll rate. Equal sides give :math:`\delta_{diff} = 0` and the symmetric
  route's trim. When the roll-trim actuator is the one whose sides differ, the balanced
  trim brings its two surfaces to the same position and the antisymmetric modes stay at
  rest. Another roll-trim actuator balances the rolling moment with an antisymmetric
  deformation, whose side force and yawing moment (fin) then need sideslip *and* bank
  angle, i.e. the gravity side force of a roll attitude, which these statics do not model
  (roll angle fixed at zero): such a trim is consistent only to the size of that lateral
  coupling and may be rejected as inconsistent.

Names. The trim's actuators (:class:`~aeroservo.analysis.trim.ActuatorTrim`) are named by
the aircraft's actuator names: ``<name>`` on the symmetric route and for a surface in the
plane, ``<name>_right`` / ``<name>_left`` for the sides of a mirrored pair on the asymmetric
route. Angles are in radians throughout (degrees only in user interfaces).

Gaps and commands. ``free_play`` maps an actuator name to its free-play half-gap
:math:`\delta_f` (rad, >= 0; 0 is Eq. 10 with a zero gap, i.e. the connected spring with the
region bookkeeping) or, for a mirrored actuator, a (right, left) pair of them; ``None`` or an
absent actuator is the connected linear actuator. ``commands`` maps an actuator name to its
commanded output :math:`\delta_{cmd}` (rad, Eq. 8) or a (right, left) pair; absent ones are
commanded 0.

Preloads. ``preload`` maps an actuator name to a constant hinge moment :math:`P` (N m, or a
(right, left) pair) on its surface, in the sign convention of the plants' hinge-moment inputs
``M_<name>_right`` / ``M_<name>_left`` (positive in the sense of positive :math:`\delta_a`;
the actuator's own moment is :math:`-k_\theta(\delta_a - \delta_{cmd})`, so a positive
preload raises the trimmed :math:`\delta_s` of a connected actuator by :math:`P/k_\theta`
where the surface stays put): a preload spring or a bias moment, present in every region of
the law (Eq. 10 with preload P, :class:`~aeroservo.nonlinear.FreePlay`), connected or with
free play. It is part of the trimmed equilibrium: it moves the trimmed spring deformation
:math:`\delta_t` (with free play, it may hold the surface against one side of its gap, or
float it inside), and the deviation law of the simulations (Eq. 11,
:meth:`~aeroservo.nonlinear.FreePlay.trimmed`) is the total law about that state. Absent: 0
(the exact construction without preload).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from aeroservo._checks import positive_number
from aeroservo.analysis.trim import (
    StaticModel,
    TrimActuator,
    TrimResult,
    modal_gravity,
    rigid_body_directions,
    trim,
)
from aeroservo.errors import ModelError
from aeroservo.structure.mass_properties import mass_properties

__all__ = ["PAPER_AILERON_COMMAND", "PAPER_AILERON_COMMAND_DEG", "PAPER_GAP", "PAPER_GAP_DEG",
           "AircraftStatics", "aircraft_statics", "trim_aircraft"]

#: the paper's commanded symmetric aileron deflection of the UAV's trim (Sec. IV), deg
PAPER_AILERON_COMMAND_DEG = -0.5
#: the paper's free-play half-gap (Sec. V), deg
PAPER_GAP_DEG = 0.5
#: the same in rad (the API's unit)
PAPER_AILERON_COMMAND = math.radians(PAPER_AILERON_COMMAND_DEG)
PAPER_GAP = math.radians(PAPER_GAP_DEG)

Route = Literal["symmetric", "asymmetric"]
#: one value for an actuator (both sides of a mirrored pair) or a (right, left) pair
SideValue = float | None | tuple[float | None, float | None]
SYMMETRIC_RIGID = ("tx", "tz", "ry")
ANTISYMMETRIC_RIGID = ("ty", "rx", "rz")
SYMMETRIC_FIXED = ("tx", "tz")
ASYMMETRIC_FIXED = ("tx", "tz", "ty", "rx")


@dataclass(frozen=True, eq=False)
class AircraftStatics:
    """An aircraft's modal statics for one route and the rigid motions to fix.

    Attributes
    ----------
    statics : the modal statics (T1) of :mod:`aeroservo.analysis.trim`.
    route : ``"symmetric"`` or ``"asymmetric"``.
    fixed : rigid motions whose amplitudes the trim sets to zero.
    n_symmetric : leading symmetric modes of the unknowns.
    cg : reference point of the rotations (m), the CG in the plane of symmetry.
    roll_actuator : the actuator whose differential command balances the rolling moment
        (asymmetric route), or None.
    """

    statics: StaticModel
    route: str
    fixed: tuple[str, ...]
    n_symmetric: int
    cg: tuple[float, float, float]
    roll_actuator: str | None = None


def _resolve(plants_or_aircraft):
    """(aircraft, plants or None) from AircraftPlants, an Aircraft or a built-in model name."""
    from aeroservo.ase.aircraft import Aircraft
    from aeroservo.ase.plants import AircraftPlants

    if isinstance(plants_or_aircraft, str):
        from aeroservo.models.registry import get_model

        plants_or_aircraft = get_model(plants_or_aircraft)
    if isinstance(plants_or_aircraft, AircraftPlants):
        return plants_or_aircraft.aircraft, plants_or_aircraft
    if isinstance(plants_or_aircraft, Aircraft):
        return plants_or_aircraft, None
    raise ModelError(f"trim: expected AircraftPlants, an Aircraft or a model name, got "
                     f"{type(plants_or_aircraft).__name__}")


def _data(aircraft, plants, cache, symmetries: Sequence[str]):
    """(bases, gafs) of the half models: the plants', or built (GAFs at k = 0 only)."""
    from aeroservo.ase.plants import aircraft_gafs

    if plants is not None:
        for s in symmetries:
            g = plants.gafs[s]
            if g.k[0] != 0.0:
                raise ModelError(f"trim of aircraft {aircraft.name!r}: the plants' {s} GAFs "
                                 f"start at k = {g.k[0]:g}; the trim needs the steady data "
                                 "Q(0)")
        return plants.bases, plants.gafs
    bases = {s: aircraft.plant_basis(s) for s in symmetries}
    return bases, aircraft_gafs(aircraft, bases=bases, k=(0.0,), cache=cache,
                                symmetries=symmetries)


def _number(where: str, value: object, *, gap: bool, unit: str = "rad") -> float | None:
    """A validated gap (finite >= 0 or None) or command / preload (finite) in ``unit``."""
    if value is None and gap:
        return None
    if (isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating)
            or not math.isfinite(value) or (gap and value < 0.0)):
        expected = ("a finite value >= 0 rad, or None (no free play)" if gap
                    else f"a finite number ({unit})")
        raise ModelError(f"{where} {value!r}: expected {expected}")
    return float(value)


def _per_side(aircraft, what: str, values: Mapping[str, SideValue] | None, *, gap: bool,
              label: str | None = None, unit: str = "rad") -> dict[str, tuple]:
    """Per actuator, its (right, left) values (mirrored) or (value,) (plane), validated."""
    values = {} if values is None else values
    if not isinstance(values, Mapping):
        raise ModelError(f"trim of aircraft {aircraft.name!r}: {what} must be a mapping of "
                         f"actuator names, got {type(values).__name__}")
    names = [a.name for a in aircraft.actuators]
    unknown = sorted(set(values) - set(names))
    if unknown:
        raise ModelError(f"trim of aircraft {aircraft.name!r}: {what} for unknown actuator(s) "
                         f"{unknown} (actuators: {names})")
    label = label or ("free-play half-gap" if gap else "command")
    default = None if gap else 0.0
    out: dict[str, tuple] = {}
    for a in aircraft.actuators:
        v = values.get(a.name, default)
        where = f"trim of aircraft {aircraft.name!r}: actuator {a.name!r}: {label}"
        if isinstance(v, tuple | list):
            if not a.mirrored:
                raise ModelError(f"{where} {v!r}: a surface in the plane of symmetry takes one "
                                 "value, not a (right, left) pair")
            if len(v) != 2:
                raise ModelError(f"{where} {v!r}: expected one value or a (right, left) pair")
            out[a.name] = (_number(f"{where} (right)", v[0], gap=gap, unit=unit),
                           _number(f"{where} (left)", v[1], gap=gap, unit=unit))
        else:
            x = _number(where, v, gap=gap, unit=unit)
            out[a.name] = (x, x) if a.mirrored else (x,)
    return out


def _chosen_controls(aircraft, trim_controls: Sequence[str] | None) -> list:
    """The TrimControls that are trim unknowns (default: the symmetric ones)."""
    if trim_controls is None:
        return [t for t in aircraft.trim_controls if t.symmetry == "symmetric"]
    if isinstance(trim_controls, str):
        trim_controls = (trim_controls,)
    by_name = {t.surface: t for t in aircraft.trim_controls}
    out = []
    for name in trim_controls:
        if name not in by_name:
            raise ModelError(f"trim of aircraft {aircraft.name!r}: trim control {name!r} is not "
                             f"one of the aircraft's (trim controls: {list(by_name)})")
        if by_name[name] in out:
            raise ModelError(f"trim of aircraft {aircraft.name!r}: trim control {name!r} "
                             "given twice")
        out.append(by_name[name])
    return out


def _route(aircraft, route: str | None, gaps: dict, cmds: dict, controls: list,
           loads: dict) -> str:
    """The route: given, or the symmetric one unless the inputs are asymmetric."""
    why = []
    for a in aircraft.actuators:
        if a.mirrored:
            if gaps[a.name][0] != gaps[a.name][1]:
                why.append(f"unequal right and left half-gaps of {a.name!r}")
            if cmds[a.name][0] != cmds[a.name][1]:
                why.append(f"unequal right and left commands of {a.name!r}")
            if loads[a.name][0] != loads[a.name][1]:
                why.append(f"unequal right and left preloads of {a.name!r}")
        elif "symmetric" not in aircraft.actuator_symmetries(a) and cmds[a.name][0] != 0.0:
            why.append(f"a command of the antisymmetric surface {a.name!r}")
        elif "symmetric" not in aircraft.actuator_symmetries(a) and loads[a.name][0] != 0.0:
            why.append(f"a preload of the antisymmetric surface {a.name!r}")
    why += [f"the antisymmetric trim control {t.surface!r}" for t in controls
            if t.symmetry == "antisymmetric"]
    if route is None:
        return "asymmetric" if why else "symmetric"
    if route not in ("symmetric", "asymmetric"):
        raise ModelError(f"trim: route {route!r}: expected 'symmetric', 'asymmetric' or None "
                         "(chosen from the inputs)")
    if route == "symmetric" and why:
        raise ModelError(f"trim of aircraft {aircraft.name!r}: {'; '.join(why)} need "
                         "route='asymmetric' (the symmetric half model has one actuator for "
                         "both sides of a pair and no antisymmetric motion)")
    return route


def _roll_actuator(aircraft, roll_actuator, gaps: dict, cmds: dict, loads: dict
                   ) -> str | None:
    """The actuator of the differential command (asymmetric route), or None."""
    if roll_actuator is False:
        return None
    if isinstance(roll_actuator, str):
        a = aircraft.actuator(roll_actuator)
        if not a.mirrored:
            raise ModelError(f"trim of aircraft {aircraft.name!r}: roll actuator "
                             f"{roll_actuator!r} is a surface in the plane of symmetry; the "
                             "differential command needs a mirrored (right/left) pair")
        return a.name
    if roll_actuator is not None:
        raise ModelError(f"trim: roll_actuator {roll_actuator!r}: expected an actuator name, "
                         "None (default) or False (no differential command)")
    # the first mirrored actuator with unequal sides, else with free play, else any
    mirrored = [a for a in aircraft.actuators if a.mirrored]
    unequal = [a for a in mirrored if gaps[a.name][0] != gaps[a.name][1]
               or cmds[a.name][0] != cmds[a.name][1] or loads[a.name][0] != loads[a.name][1]]
    with_gap = [a for a in mirrored if any(g is not None for g in gaps[a.name])]
    chosen = unequal or with_gap or mirrored
    return chosen[0].name if chosen else None


def _half(aircraft, basis, gaf, symmetry: str, cg: np.ndarray, controls: Sequence[str]):
    """Statics pieces of one half model: K without the actuator springs, Q0 over (modes,
    ``controls``), gravity, rigid directions, and per actuator moving in it its modal row and
    the hinge-moment row of its surface over (modes, ``controls``)."""
    n = basis.n_modes
    where = f"trim of aircraft {aircraft.name!r}"
    if gaf.n_modes != n:
        raise ModelError(f"{where}: {symmetry} GAF has {gaf.n_modes} modes, the basis {n}")
    q0 = np.asarray(gaf.Q[0])
    if np.abs(q0.imag).max() > 1e-12 * max(np.abs(q0).max(), 1e-300):
        raise ModelError(f"{where}: {symmetry} Q(0) is not real")
    q0 = q0.real
    cols = list(range(n)) + [gaf.col(f"control {c}") for c in controls]
    model = aircraft.half(symmetry, "free_play")
    khh = np.array(basis.Khh)
    rows, hinges = {}, {}
    for a in aircraft.actuators_in(symmetry):
        spring = basis.spring(a.spring)
        khh = khh - spring.stiffness * np.outer(spring.row, spring.row)
        rows[a.name] = np.array(spring.row)
        hinges[a.name] = q0[gaf.row(f"hinge moment {a.surface}")][cols]
    rigid = rigid_body_directions(
        basis, model, SYMMETRIC_RIGID if symmetry == "symmetric" else ANTISYMMETRIC_RIGID, cg)
    gravity = modal_gravity(basis, model)
    # C order, as a slice of Q(0) would be (the products' round-off depends on the layout)
    return khh, np.ascontiguousarray(q0[:n][:, cols]), gravity, rigid, rows, hinges


def aircraft_statics(plants_or_aircraft, *, trim_controls: Sequence[str] | None = None,
                     commands: Mapping[str, SideValue] | None = None,
                     free_play: Mapping[str, SideValue] | None = None,
                     route: Route | None = None, roll_actuator: str | bool | None = None,
                     cache="default", preload: Mapping[str, SideValue] | None = None
                     ) -> AircraftStatics:
    """The modal statics of an aircraft's 1-g level-flight trim (see the module notes).

    Parameters
    ----------
    plants_or_aircraft : :class:`~aeroservo.ase.plants.AircraftPlants` (their bases
        and GAFs, which must start at k = 0), an :class:`~aeroservo.ase.aircraft.Aircraft`
        (bases built, GAFs computed at k = 0 only) or a built-in model name.
    trim_controls : surfaces of the aircraft's kinematic trim controls that are trim unknowns
        (default: its symmetric ones); the others are held at zero. Antisymmetric ones need
        the asymmetric route.
    commands : actuator name -> commanded output delta_cmd (rad, Eq. 8), or (right, left)
        for a mirrored actuator; absent: 0.
    free_play : actuator name -> free-play half-gap delta_f (rad, >= 0; Eq. 10), or (right,
        left) for a mirrored actuator; absent or None: no free play (connected linear law).
    route : ``"symmetric"`` (half model), ``"asymmetric"`` (Eq. 9 assembly) or None: the
        symmetric one unless a mirrored actuator's sides differ, a plane surface moving
        antisymmetrically is commanded or an antisymmetric trim control is chosen.
    roll_actuator : the mirrored actuator whose differential command is a trim unknown of
        the asymmetric route (the roll trim, module notes; checked but unused on the
        symmetric route); None: the first mirrored actuator whose right and left gaps or
        commands differ, else the first with free play, else the first mirrored one; False:
        no differential command.
    cache : AIC cache of the GAF computation (Aircraft input only).
    preload : actuator name -> constant hinge moment P on its surface (N m, the sign of the
        plants' ``M_<name>_<side>`` inputs; module notes), or (right, left) for a mirrored
        actuator; absent: 0. Unequal sides need the asymmetric route.

    Returns
    -------
    AircraftStatics
    """
    return _statics(plants_or_aircraft, trim_controls, commands, free_play, route,
                    roll_actuator, cache, preload=preload)[0]


def _pitch_actuator(aircraft, name, route: str, roll: str | None) -> str | None:
    """The actuator whose symmetric command is a trim unknown (symmetric route), or None."""
    if name is None:
        return None
    a = aircraft.actuator(name)
    if "symmetric" not in aircraft.actuator_symmetries(a):
        raise ModelError(f"trim: pitch_actuator {name!r} does not move in the symmetric half "
                         "model")
    if route != "symmetric":
        raise ModelError(f"trim: pitch_actuator {name!r} applies to the symmetric route (the "
                         "asymmetric route's command unknown is the roll actuator's "
                         f"differential{'' if roll is None else f', {roll!r}'})")
    return a.name


def _statics(plants_or_aircraft, trim_controls, commands, free_play, route, roll_actuator,
             cache, pitch_actuator=None, preload=None) -> tuple[AircraftStatics, float]:
    """The statics and the default density (the plants', else the aircraft's)."""
    aircraft, plants = _resolve(plants_or_aircraft)
    density = float(aircraft.gaf.density if plants is None else plants.density)
    gaps = _per_side(aircraft, "free_play", free_play, gap=True)
    cmds = _per_side(aircraft, "commands", commands, gap=False)
    loads = _per_side(aircraft, "preload", preload, gap=False, label="preload", unit="N m")
    chosen = _chosen_controls(aircraft, trim_controls)
    route = _route(aircraft, route, gaps, cmds, chosen, loads)
    roll = _roll_actuator(aircraft, roll_actuator, gaps, cmds, loads)  # validated either way
    if route == "symmetric":
        roll = None
    pitch = _pitch_actuator(aircraft, pitch_actuator, route, roll)
    symmetries = ("symmetric",) if route == "symmetric" else ("symmetric", "antisymmetric")
    bases, gafs = _data(aircraft, plants, cache, symmetries)
    mp = mass_properties(aircraft.half("symmetric", "free_play"))
    cg = np.array([mp.cg[0], 0.0, mp.cg[2]])  # the pitch, roll, yaw axes cross the plane
    controls = tuple(t.surface for t in chosen)
    sym_controls = [t.surface for t in chosen if t.symmetry == "symmetric"]
    anti_controls = [t.surface for t in chosen if t.symmetry == "antisymmetric"]
    if not sym_controls and pitch is None:
        candidates = [a.name for a in aircraft.actuators_in("symmetric")]
        raise ModelError(f"trim: aircraft {aircraft.name!r} has no symmetric kinematic trim "
                         "control to balance the pitching moment: name the actuator whose "
                         "command trims it (pitch_actuator, aeroservo trim --pitch-actuator, "
                         f"case files [trim] pitch_actuator), one of {candidates}")
    L = float(gafs["symmetric"].reference_length)
    bs = bases["symmetric"]
    ks, qs, gs, rs, phis, hs = _half(aircraft, bs, gafs["symmetric"], "symmetric", cg,
                                     sym_controls)
    if route == "symmetric":
        acts = []
        for a in aircraft.actuators_in("symmetric"):
            h = hs[a.name] if a.mirrored else 2.0 * hs[a.name]  # plane: twice the half's
            acts.append(TrimActuator(a.name, phis[a.name], a.k_nominal, cmds[a.name][0],
                                     gaps[a.name][0], aircraft.half_factor(a), h,
                                     preload=loads[a.name][0]))
        st = StaticModel(Mhh=bs.Mhh, Khh=ks, Q0=qs, controls=controls, gravity=gs,
                         rigid=rs, actuators=tuple(acts), reference_length=L,
                         name=f"{aircraft.name} symmetric half",
                         differential=None if pitch is None else {pitch: 1.0})
        return AircraftStatics(st, route, SYMMETRIC_FIXED, bs.n_modes, tuple(cg)), density

    ba = bases["antisymmetric"]
    ka, qa, _, ra, phia, ha = _half(aircraft, ba, gafs["antisymmetric"], "antisymmetric", cg,
                                    anti_controls)
    ns, na = bs.n_modes, ba.n_modes
    n = ns + na
    mhh = np.zeros((n, n))
    mhh[:ns, :ns] = bs.Mhh
    mhh[ns:, ns:] = ba.Mhh
    khh = np.zeros((n, n))
    khh[:ns, :ns] = ks
    khh[ns:, ns:] = ka
    # columns: xi_s, xi_a, the trim controls (in the order given); each control's column in
    # its own half's rows, no symmetric-antisymmetric coupling (Eq. 9)
    col = {c: (True, ns + i) for i, c in enumerate(sym_controls)}
    col.update({c: (False, na + i) for i, c in enumerate(anti_controls)})
    q0 = np.zeros((n, n + len(controls)))
    q0[:ns, :ns] = qs[:, :ns]
    q0[ns:, ns:n] = qa[:, :na]
    for j, c in enumerate(controls):
        symmetric, i = col[c]
        if symmetric:
            q0[:ns, n + j] = qs[:, i]
        else:
            q0[ns:, n + j] = qa[:, i]
    gravity = np.concatenate([gs, np.zeros(na)])
    rigid = {k: np.concatenate([v, np.zeros(na)]) for k, v in rs.items()}
    rigid.update({k: np.concatenate([np.zeros(ns), v]) for k, v in ra.items()})

    def hinge_row(h_s, h_a, sign):
        """Hinge row over (xi_s, xi_a, controls) from the half models' rows (None: the
        surface does not move in that half); ``sign`` on the antisymmetric part."""
        ctrl = []
        for c in controls:
            symmetric, i = col[c]
            if symmetric:
                ctrl.append(0.0 if h_s is None else h_s[i])
            else:
                ctrl.append(0.0 if h_a is None else sign * h_a[i])
        return np.concatenate([np.zeros(ns) if h_s is None else h_s[:ns],
                               np.zeros(na) if h_a is None else sign * h_a[:na],
                               np.array(ctrl)])

    acts = []
    for a in aircraft.actuators:
        if a.mirrored:
            for side, sign in (("right", 1.0), ("left", -1.0)):
                i = 0 if side == "right" else 1
                row = np.concatenate([phis[a.name], sign * phia[a.name]])  # Eq. (9)
                acts.append(TrimActuator(f"{a.name}_{side}", row, a.k_nominal, cmds[a.name][i],
                                         gaps[a.name][i], 0.5,
                                         hinge_row(hs[a.name], ha[a.name], sign),
                                         preload=loads[a.name][i]))
        else:
            # a surface in the plane: its half model's row, half its spring (input factor
            # 1/2 on the physical moment), twice the half model's hinge moment
            if a.name in phis:
                row = np.concatenate([phis[a.name], np.zeros(na)])
                h = hinge_row(hs[a.name], None, 1.0)
            else:
                row = np.concatenate([np.zeros(ns), phia[a.name]])
                h = hinge_row(None, ha[a.name], 1.0)
            acts.append(TrimActuator(a.name, row, a.k_nominal, cmds[a.name][0],
                                     gaps[a.name][0], 0.5, 2.0 * h, preload=loads[a.name][0]))
    diff = None if roll is None else {f"{roll}_right": 1.0, f"{roll}_left": -1.0}
    st = StaticModel(Mhh=mhh, Khh=khh, Q0=q0, controls=controls, gravity=gravity,
                     rigid=rigid, actuators=tuple(acts), reference_length=L,
                     name=f"{aircraft.name} asymmetric", differential=diff)
    return AircraftStatics(st, route, ASYMMETRIC_FIXED, ns, tuple(cg), roll), density


def trim_aircraft(plants_or_aircraft, speed: float, density: float | None = None, *,
                  trim_controls: Sequence[str] | None = None,
                  commands: Mapping[str, SideValue] | None = None,
                  free_play: Mapping[str, SideValue] | None = None,
                  route: Route | None = None, roll_actuator: str | bool | None = None,
                  pitch_actuator: str | None = None, cache="default",
                  preload: Mapping[str, SideValue] | None = None) -> TrimResult:
    """Steady 1-g level-flight trim of an aircraft with actuator free play (Sec. IV of the
    reference paper; the modal statics (T1) of :mod:`aeroservo.analysis.trim` with Eq. 10).

    Parameters
    ----------
    plants_or_aircraft : :class:`~aeroservo.ase.plants.AircraftPlants` (their bases
        and GAFs at k = 0), an :class:`~aeroservo.ase.aircraft.Aircraft` (bases built, GAFs
        computed at k = 0 only) or a built-in model name.
    speed : true air speed (m/s).
    density : air density (kg/m^3); default the plants' density, or the aircraft's
        ``gaf.density``.
    trim_controls, commands, free_play, route, roll_actuator, cache : see
        :func:`aircraft_statics` (angles in rad; e.g. the paper's UAV trim is
        ``commands={"aileron": PAPER_AILERON_COMMAND}, free_play={"aileron": PAPER_GAP}``).
    pitch_actuator : an actuator (e.g. an elevator) whose symmetric command is a trim
        unknown on the symmetric route, for an aircraft trimmed in pitch by an actuated
        surface instead of a kinematic trim control; the result's ``differential`` is then
        that command (rad) and the actuator's ``command`` includes it.
    preload : actuator name -> constant hinge moment P (N m) on its surface, or (right,
        left) (module notes: the sign of the plants' hinge-moment inputs); part of the
        equilibrium, so it moves each actuator's delta_s; absent: 0.

    Returns
    -------
    TrimResult
        ``alpha`` the pitch attitude (angle of attack, nose up), ``controls[<surface>]`` the
        trim controls (rad, trailing edge down positive), per actuator (named ``<name>``, or
        ``<name>_right`` / ``<name>_left`` on the asymmetric route) the region, command,
        delta_s, delta_t and the hinge moments; lift, weight and the pitching moment about
        the CG (half aircraft); on the asymmetric route the differential command of the
        roll-trim actuator (rad; right command + it, left command - it) and the rolling
        moment.

    Raises
    ------
    ModelError
        invalid inputs (unknown actuators or trim controls, negative gaps, asymmetric
        inputs on the symmetric route, GAFs without k = 0).
    SolverError
        no or several consistent equilibria (:func:`aeroservo.analysis.trim.trim`).
    """
    positive_number("trim: speed (m/s)", speed)
    if density is not None:
        positive_number("trim: density (kg/m^3)", density)
    st, default_density = _statics(plants_or_aircraft, trim_controls, commands, free_play,
                                   route, roll_actuator, cache, pitch_actuator, preload)
    return trim(st.statics, velocity=speed,
                density=default_density if density is None else density, attitude="ry",
                lift="tz", fixed=st.fixed)
