r"""1-g level-flight trim of the example UAV with aileron free play (Sec. IV of the paper).

The paper trims the UAV at 25 m/s, sea level, with the stabilizer, the actuator at its
nominal stiffness and a fixed commanded symmetric aileron deflection of -0.5 deg; the elastic
aileron rotation came out at -0.5 deg, i.e. a total aileron position of -1.0 deg. Here the
same trim is the modal statics of :mod:`aeroservo.analysis.trim` on the data the plants use:
the fictitious-mass bases cleaned for the soft actuator (:meth:`UAV.fm_basis`) and their GAFs
at k = 0 (:func:`~aeroservo.models.uav_aero.uav_gafs`: modes, the stabilizer column of the
symmetric half, the aileron hinge-moment row).

Actuator. The bases carry the soft actuator spring (0.001 N m/rad: the paper's stand-in for
zero stiffness in the simulations); the trim removes it from :math:`K_{hh}` and applies the
whole actuator law, :math:`M = -k_\theta(\delta_a - \delta_{cmd})` connected (``gap=None``) or
Eq. (10) with free play, so that the connected trim has exactly the connected plants'
stiffness :math:`K_{hh} + (k_\theta - k_{soft})\phi_{sh}^T\phi_{sh}` and the free play is a
true zero stiffness (the aileron then floats where its aerodynamic and weight hinge moments
balance).

Two routes (they must agree, which checks the Eq. 9 assembly):

* ``"symmetric"``: the symmetric half model (rigid surge, plunge, pitch and the elastic
  modes), its actuator with input factor 1 (half-model matrices, the mirrored actuator
  acting alike);
* ``"asymmetric"``: the symmetric and antisymmetric modes together, right and left actuators
  with the rows of Eq. (9) and input factor 1/2, commanded alike up to the differential
  command below. The antisymmetric modes get no gravity load (the left half's weight does the
  opposite work of the right half's on them) and no aerodynamic coupling (none in Eq. 9);
  sway and roll angle have no static stiffness and are fixed at zero like surge and plunge;
  yaw is an unknown (the fin's weathercock stiffness). The actuators may have different
  free-play half-gaps; then the two ailerons sit at different positions and leave a rolling
  moment unless commanded apart: the right one is commanded
  :math:`\delta_{cmd} + \delta_{diff}`, the left one :math:`\delta_{cmd} - \delta_{diff}`,
  with the differential command :math:`\delta_{diff}` an unknown of the trim
  (``TrimResult.differential``) that the rolling-moment equation determines
  (:mod:`aeroservo.analysis.trim`); in a closed roll-rate loop it is what the PI integrator
  holds at zero roll rate. Each actuator has its own free-play regions; equal gaps give
  :math:`\delta_{diff} = 0` and the symmetric route's trim.

Gaps. ``gap_deg`` is one half-gap for both actuators or a pair (right, left); a zero gap is
the connected spring on that side (Eq. 10 with :math:`\delta_f = 0`). The symmetric route
needs equal gaps (its one actuator stands for both).
"""

from __future__ import annotations

import math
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
from aeroservo.models.uav_aero import AILERON, DENSITY, STABILIZER, uav_gafs
from aeroservo.structure.mass_properties import mass_properties

__all__ = ["PAPER_AILERON_COMMAND_DEG", "PAPER_GAP_DEG", "UAVStatics", "side_gaps_deg",
           "uav_statics", "uav_trim"]

#: the paper's commanded symmetric aileron deflection of the trim (Sec. IV), deg
PAPER_AILERON_COMMAND_DEG = -0.5
#: the paper's free-play half-gap (Sec. V), deg
PAPER_GAP_DEG = 0.5

Route = Literal["symmetric", "antisymmetric", "asymmetric"]
GapDeg = float | tuple[float | None, float | None] | None
SYMMETRIC_RIGID = ("tx", "tz", "ry")
ANTISYMMETRIC_RIGID = ("ty", "rx", "rz")


@dataclass(frozen=True, eq=False)
class UAVStatics:
    """The UAV's modal statics for one route and the rigid motions to fix."""

    statics: StaticModel
    route: str
    fixed: tuple[str, ...]
    n_symmetric: int  #: leading symmetric modes of the unknowns
    cg: tuple[float, float, float]  #: reference point of the rotations (m)


def _source(plants_or_uav, cache):
    """(uav, bases, gafs) from UAVPlants, a UAV or a built-in model name."""
    from aeroservo.models.uav import UAV
    from aeroservo.studies.flutter import UAVPlants

    if isinstance(plants_or_uav, str):
        from aeroservo.models.registry import get_model

        plants_or_uav = get_model(plants_or_uav)
    if isinstance(plants_or_uav, UAVPlants):
        gafs = plants_or_uav.gafs
        for s, g in gafs.items():
            if g.k[0] != 0.0:
                raise ModelError(f"UAV trim: the plants' {s} GAFs start at k = {g.k[0]:g}; the "
                                 "trim needs the steady data Q(0)")
        return plants_or_uav.uav, plants_or_uav.bases, gafs
    if isinstance(plants_or_uav, UAV):
        uav = plants_or_uav
        bases = {s: uav.fm_basis(s).modal_model(name=f"uav {s} FM cleaned")
                 for s in ("symmetric", "antisymmetric")}
        return uav, bases, uav_gafs(uav, k=(0.0,), cache=cache)
    raise ModelError(f"UAV trim: expected UAVPlants, a UAV or a model name, got "
                     f"{type(plants_or_uav).__name__}")


def _one_gap(label: str, value: object) -> float | None:
    if value is None:
        return None
    if (isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating)
            or not math.isfinite(value) or value < 0.0):
        raise ModelError(f"UAV trim: free-play half-gap{label} {value!r} deg: expected a "
                         "finite value >= 0, or None (no free play)")
    return float(value)


def side_gaps_deg(gap_deg: GapDeg) -> tuple[float | None, float | None]:
    """(right, left) free-play half-gaps (deg, None: no free play) from one value for both
    actuators or a (right, left) pair, each validated (finite, >= 0)."""
    if isinstance(gap_deg, tuple | list):
        if len(gap_deg) != 2:
            raise ModelError(f"UAV trim: free-play half-gaps {gap_deg!r}: expected one value "
                             "or a (right, left) pair")
        return _one_gap(" (right)", gap_deg[0]), _one_gap(" (left)", gap_deg[1])
    g = _one_gap("", gap_deg)
    return g, g


def _half(uav, basis, gaf, symmetry: str, cg: np.ndarray):
    """Statics pieces of one half model: K without the actuator spring, Q0, gravity, rigid
    directions, actuator row, hinge-moment row."""
    n = basis.n_modes
    if gaf.n_modes != n:
        raise ModelError(f"UAV trim: {symmetry} GAF has {gaf.n_modes} modes, the basis {n}")
    q0 = np.asarray(gaf.Q[0])
    if np.abs(q0.imag).max() > 1e-12 * max(np.abs(q0).max(), 1e-300):
        raise ModelError(f"UAV trim: {symmetry} Q(0) is not real")
    q0 = q0.real
    model = uav.half(symmetry, "soft")
    spring = basis.spring(uav.actuator)
    khh = np.array(basis.Khh) - spring.stiffness * np.outer(spring.row, spring.row)
    rigid = rigid_body_directions(
        basis, model, SYMMETRIC_RIGID if symmetry == "symmetric" else ANTISYMMETRIC_RIGID, cg)
    gravity = modal_gravity(basis, model)
    hinge = q0[gaf.row(f"hinge moment {AILERON}")]
    return khh, q0[:n], gravity, rigid, np.array(spring.row), hinge


def uav_statics(plants_or_uav, *, route: Route = "symmetric",
                aileron_command_deg: float = PAPER_AILERON_COMMAND_DEG,
                gap_deg: GapDeg = PAPER_GAP_DEG, cache="default") -> UAVStatics:
    """The modal statics of the UAV (see the module notes) for ``route``; ``gap_deg`` one
    half-gap (deg) for both actuators or a (right, left) pair."""
    if route not in ("symmetric", "asymmetric"):
        raise ModelError(f"UAV trim: route {route!r}: expected 'symmetric' or 'asymmetric'")
    if (isinstance(aileron_command_deg, bool)
            or not isinstance(aileron_command_deg, int | float | np.integer | np.floating)
            or not math.isfinite(aileron_command_deg)):
        raise ModelError(f"UAV trim: aileron command {aileron_command_deg!r} deg: expected a "
                         "finite number")
    gaps_deg = side_gaps_deg(gap_deg)
    if route == "symmetric" and gaps_deg[0] != gaps_deg[1]:
        raise ModelError(f"UAV trim: unequal right and left half-gaps {gaps_deg} deg need "
                         "route='asymmetric' (the symmetric half model has one actuator for "
                         "both)")
    uav, bases, gafs = _source(plants_or_uav, cache)
    mp = mass_properties(uav.half("symmetric", "soft"))
    cg = np.array([mp.cg[0], 0.0, mp.cg[2]])  # the pitch, roll, yaw axes cross the plane
    cmd = math.radians(float(aileron_command_deg))
    gaps = {side: None if g is None else math.radians(g)
            for side, g in zip(("right", "left"), gaps_deg, strict=True)}
    gap = gaps["right"]
    k_theta = uav.params.k_nominal
    L = float(gafs["symmetric"].reference_length)
    bs = bases["symmetric"]
    if gafs["symmetric"].cols[bs.n_modes:] != (f"control {STABILIZER}",):
        raise ModelError("UAV trim: the symmetric GAF needs the stabilizer column alone, got "
                         f"{gafs['symmetric'].cols[bs.n_modes:]}")
    ks, qs, gs, rs, phis, hs = _half(uav, bs, gafs["symmetric"], "symmetric", cg)
    if route == "symmetric":
        act = TrimActuator(uav.actuator, phis, k_theta, cmd, gap, 1.0, hs)
        st = StaticModel(Mhh=bs.Mhh, Khh=ks, Q0=qs, controls=(STABILIZER,), gravity=gs,
                         rigid=rs, actuators=(act,), reference_length=L,
                         name="uav symmetric half")
        return UAVStatics(st, route, ("tx", "tz"), bs.n_modes, tuple(cg))

    ba = bases["antisymmetric"]
    ka, qa, _, ra, phia, ha = _half(uav, ba, gafs["antisymmetric"], "antisymmetric", cg)
    ns, na = bs.n_modes, ba.n_modes
    n = ns + na
    mhh = np.zeros((n, n))
    mhh[:ns, :ns] = bs.Mhh
    mhh[ns:, ns:] = ba.Mhh
    khh = np.zeros((n, n))
    khh[:ns, :ns] = ks
    khh[ns:, ns:] = ka
    q0 = np.zeros((n, n + 1))  # columns: xi_s, xi_a, stabilizer
    q0[:ns, :ns] = qs[:, :ns]
    q0[:ns, n] = qs[:, ns]
    q0[ns:, ns:n] = qa  # no symmetric-antisymmetric coupling (Eq. 9)
    gravity = np.concatenate([gs, np.zeros(na)])
    rigid = {k: np.concatenate([v, np.zeros(na)]) for k, v in rs.items()}
    rigid.update({k: np.concatenate([np.zeros(ns), v]) for k, v in ra.items()})
    acts = []
    for side, sign in (("right", 1.0), ("left", -1.0)):
        row = np.concatenate([phis, sign * phia])  # Eq. (9)
        hinge = np.concatenate([hs[:ns], sign * ha[:na], hs[ns:]])
        acts.append(TrimActuator(side, row, k_theta, cmd, gaps[side], 0.5, hinge))
    st = StaticModel(Mhh=mhh, Khh=khh, Q0=q0, controls=(STABILIZER,), gravity=gravity,
                     rigid=rigid, actuators=tuple(acts), reference_length=L,
                     name="uav asymmetric", differential={"right": 1.0, "left": -1.0})
    return UAVStatics(st, route, ("tx", "tz", "ty", "rx"), ns, tuple(cg))


def uav_trim(plants_or_uav, speed: float = 25.0, density: float = DENSITY, *,
             aileron_command_deg: float = PAPER_AILERON_COMMAND_DEG,
             gap_deg: GapDeg = PAPER_GAP_DEG, route: Route = "symmetric",
             cache="default") -> TrimResult:
    """Steady 1-g level-flight trim of the UAV (Sec. IV of the reference paper).

    Parameters
    ----------
    plants_or_uav : :class:`~aeroservo.studies.flutter.UAVPlants` (their bases and GAFs at
        k = 0), a :class:`~aeroservo.models.uav.UAV` (bases built, GAFs computed at k = 0
        only) or a built-in model name.
    speed, density : flight condition (m/s, kg/m^3), default 25 m/s at sea level.
    aileron_command_deg : fixed commanded symmetric aileron deflection delta_cmd (deg,
        trailing edge down positive), default the paper's -0.5.
    gap_deg : free-play half-gap delta_f (deg), default the paper's 0.5; None: no free play
        (the connected linear actuator); or a (right, left) pair of them (unequal ones need
        the asymmetric route).
    route : "symmetric" (half model) or "asymmetric" (Eq. 9 assembly); they give the same
        trim. The asymmetric one also solves for the differential aileron command
        ``differential`` (rad; right delta_cmd + it, left delta_cmd - it) that balances the
        rolling moment (zero for equal gaps).
    cache : AIC cache of the GAF computation (UAV input only).

    Returns
    -------
    TrimResult
        ``alpha`` the pitch attitude (angle of attack, nose up), ``controls["stabilizer"]``
        (rad, trailing edge down positive), per actuator the region, delta_s, delta_t and the
        hinge moments; lift, weight and the pitching moment about the CG (half aircraft).
    """
    positive_number("UAV trim: speed (m/s)", speed)
    positive_number("UAV trim: density (kg/m^3)", density)
    us = uav_statics(plants_or_uav, route=route, aileron_command_deg=aileron_command_deg,
                     gap_deg=gap_deg, cache=cache)
    return trim(us.statics, velocity=speed, density=density, attitude="ry", lift="tz",
                fixed=us.fixed)
