"""Modal trim with actuator free play : the UAV in 1-g level flight at 25 m/s,
a small synthetic aircraft with two actuators of different gaps, and closed-form checks of
the piecewise-linear equilibrium."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from aeroservo.aero.gaf import (
    DEFAULT_METHOD,
    cached_half_model_aic,
    control_mode_motion,
    generalized_aero_forces,
)
from aeroservo.aero.geometry import AeroModel, ControlSurface, MacroPanel
from aeroservo.aero.spline import BeamSpline, spline_matrices
from aeroservo.analysis.trim import (
    STANDARD_GRAVITY,
    StaticModel,
    TrimActuator,
    modal_gravity,
    rigid_body_directions,
    trim,
)
from aeroservo.ase.aircraft import Actuator, Aircraft, GafSettings, TrimControl
from aeroservo.ase.plants import AircraftPlants, aircraft_gafs
from aeroservo.errors import ModelError, SolverError
from aeroservo.models.uav import UAVParameters, build_uav
from aeroservo.models.uav_aero import AILERON, MACH, STABILIZER
from aeroservo.structure.assembly import assemble
from aeroservo.structure.mass_properties import mass_properties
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
from aeroservo.studies.trim import (
    PAPER_AILERON_COMMAND,
    aircraft_statics,
    trim_aircraft,
)

V = 25.0
RHO = 1.225
Q = 0.5 * RHO * V**2
#: the UAV's aileron: weight moment about the hinge (CG 5 cm aft of the hinge line, N m)
P = UAVParameters()
AILERON_WEIGHT_MOMENT = (P.aileron_mass * (P.semispan - P.aileron_start)
                         * P.aileron_cg_aft_of_hinge * STANDARD_GRAVITY)


def _rad(gap_deg):
    """Half-gap(s) in deg (None: no free play; or a (right, left) pair) to rad."""
    if isinstance(gap_deg, tuple):
        return tuple(None if g is None else math.radians(g) for g in gap_deg)
    return None if gap_deg is None else math.radians(gap_deg)


def uav_trim(source, speed=V, density=RHO, *, gap_deg=0.5, route=None, cache="default",
             command=PAPER_AILERON_COMMAND):
    """The paper's UAV trim (aileron command -0.5 deg) with the aileron half-gap(s) in deg."""
    return trim_aircraft(source, speed, density, commands={"aileron": command},
                         free_play={"aileron": _rad(gap_deg)}, route=route, cache=cache)


def uav_statics(source, *, gap_deg=0.5, route=None, cache="default",
                command=PAPER_AILERON_COMMAND):
    return aircraft_statics(source, commands={"aileron": command},
                            free_play={"aileron": _rad(gap_deg)}, route=route, cache=cache)


@pytest.fixture(scope="module")
def uav():
    return build_uav()


@pytest.fixture(scope="module")
def cache(aic_cache):
    return aic_cache  # the session's shared AIC cache (the steady AICs are computed once)


@pytest.fixture(scope="module")
def trims(uav, cache):
    """Trims at 25 m/s by gap (deg; None: no free play) and route."""
    out = {}
    for gap in (None, 0.0, 0.05, 0.5, 5.0):
        for route in ("symmetric", "asymmetric"):
            out[gap, route] = uav_trim(uav, V, RHO, gap_deg=gap, route=route, cache=cache)
    return out


def _box_loads(uav, cache, res):
    """Lift (N) and pitching moment about the CG (N m, nose up) of the half aircraft from the
    doublet-lattice box pressures at k = 0 of the trimmed shape, without the GAFs."""
    model = uav.half("symmetric", "free_play")
    basis = uav.plant_basis("symmetric")
    grid = uav.aero.grid()
    motion = spline_matrices(uav.aero, uav.splines, model)
    aic, _ = cached_half_model_aic(grid, MACH, np.array([0.0]), uav.aero.reference_length,
                                   DEFAULT_METHOD, cache)
    _, c_sl, _ = control_mode_motion(grid, STABILIZER)
    u_g = basis.shapes @ res.xi[: basis.n_modes]
    w = -(motion.slope @ u_g + c_sl * res.controls[STABILIZER])  # steady downwash w/V
    dcp = np.real(aic.symmetric[0] @ w)
    force = (Q * dcp * grid.areas * aic.box_weight)[:, None] * grid.normals
    mp = mass_properties(model)
    arm = grid.load_points - np.array([mp.cg[0], 0.0, mp.cg[2]])
    moment = np.cross(arm, force).sum(axis=0)
    return float(force[:, 2].sum()), float(moment[1]), mp.mass * STANDARD_GRAVITY


@pytest.mark.parametrize("gap", [None, 0.5, 5.0])
def test_lift_equals_weight_and_no_pitching_moment(uav, cache, trims, gap):
    res = trims[gap, "symmetric"]
    lift, moment, weight = _box_loads(uav, cache, res)
    assert weight == pytest.approx(0.5 * 52.62 * STANDARD_GRAVITY, rel=1e-12)
    assert abs(lift / weight - 1.0) < 1e-8
    assert abs(moment) / (weight * uav.aero.reference_length) < 1e-8
    # the reported figures agree with the box loads
    assert res.weight == pytest.approx(weight, rel=1e-10)
    assert res.lift == pytest.approx(lift, rel=1e-9)
    assert abs(res.load_factor - 1.0) < 1e-10
    assert abs(res.pitching_moment_residual) < 1e-10
    assert res.residual < 1e-9


UNEQUAL = (0.5, 0.3)  # deg, right and left half-gaps


@pytest.fixture(scope="module")
def unequal(uav, cache):
    return uav_trim(uav, V, RHO, gap_deg=UNEQUAL, route="asymmetric", cache=cache)


def test_equal_gaps_differential_unknown_changes_nothing(uav, cache):
    """The asymmetric route with the differential command unknown gives the trim of the
    route without it (the model before per-side gaps) to 1e-12, with delta_diff = 0."""
    for gap in (None, 0.5, 5.0):
        us = uav_statics(uav, route="asymmetric", gap_deg=gap, cache=cache)
        assert us.statics.differential == {"aileron_right": 1.0, "aileron_left": -1.0}
        assert us.roll_actuator == "aileron"
        new = trim(us.statics, velocity=V, density=RHO, fixed=us.fixed)
        old = trim(dataclasses.replace(us.statics, differential=None), velocity=V,
                   density=RHO, fixed=us.fixed)
        assert old.differential is None
        assert abs(new.differential) < 1e-12
        scale = np.abs(old.xi).max()
        np.testing.assert_allclose(new.xi, old.xi, rtol=0, atol=1e-12 * scale)
        assert new.controls[STABILIZER] == pytest.approx(old.controls[STABILIZER], rel=1e-12)
        for x, y in zip(new.actuators, old.actuators, strict=True):
            assert x.region == y.region
            assert x.delta_s == pytest.approx(y.delta_s, rel=1e-12, abs=1e-15)
            assert x.command == pytest.approx(y.command, rel=1e-12)


def _roll_box_moment(uav, cache, res, xi_a, aileron: float = 0.0) -> float:
    """Rolling moment about the x axis through the CG (N m) of the antisymmetric half-model
    box loads at k = 0 for antisymmetric modal displacements ``xi_a`` plus an antisymmetric
    aileron rotation ``aileron`` (rad), without the GAFs."""
    model = uav.half("antisymmetric", "free_play")
    basis = uav.plant_basis("antisymmetric")
    grid = uav.aero.grid()
    motion = spline_matrices(uav.aero, uav.splines, model)
    aic, _ = cached_half_model_aic(grid, MACH, np.array([0.0]), uav.aero.reference_length,
                                   DEFAULT_METHOD, cache)
    _, c_sl, _ = control_mode_motion(grid, AILERON)
    w = -(motion.slope @ (basis.shapes @ xi_a) + c_sl * aileron)
    dcp = np.real(aic.antisymmetric[0] @ w)
    force = (Q * dcp * grid.areas * aic.box_weight)[:, None] * grid.normals
    mp = mass_properties(uav.half("symmetric", "free_play"))
    arm = grid.load_points - np.array([mp.cg[0], 0.0, mp.cg[2]])
    return float(np.cross(arm, force).sum(axis=0)[0])


def test_unequal_gaps_trim_with_a_differential_command(uav, cache, unequal):
    """Right 0.5 deg, left 0.3 deg: lift = weight, zero pitching and rolling moments from the
    box loads (computed without the GAFs), each aileron in a region consistent with its own
    gap, and a non-zero differential command of the sign that balances the roll."""
    res = unequal
    n_s = uav.plant_basis("symmetric").n_modes
    lift, moment, weight = _box_loads(uav, cache, res)
    assert abs(lift / weight - 1.0) < 1e-8
    assert abs(moment) / (weight * uav.aero.reference_length) < 1e-8
    roll = _roll_box_moment(uav, cache, res, res.xi[n_s:])
    # scale: the rolling moment of a 0.1 deg antisymmetric aileron rotation alone
    per_tenth = _roll_box_moment(uav, cache, res, 0.0 * res.xi[n_s:], math.radians(0.1))
    assert abs(per_tenth) > 1e-3 * weight * uav.aero.reference_length
    assert abs(roll) < 1e-8 * abs(per_tenth)
    assert abs(roll) < 1e-8 * weight * uav.aero.reference_length
    assert abs(res.rolling_moment) < 1e-10 * weight * uav.aero.reference_length
    assert res.residual < 1e-9
    right, left = res.actuator("aileron_right"), res.actuator("aileron_left")
    d = res.differential
    assert abs(d) > math.radians(0.01)
    cmd = math.radians(-0.5)
    assert right.command == pytest.approx(cmd + d, rel=1e-12)
    assert left.command == pytest.approx(cmd - d, rel=1e-12)
    for act, gap in zip((right, left), UNEQUAL, strict=True):
        g = math.radians(gap)
        assert act.gap == pytest.approx(g)
        assert act.delta_t == pytest.approx(act.command + act.delta_s, abs=1e-15)
        assert act.region in ("above", "below")
        sign = 1.0 if act.region == "above" else -1.0
        assert sign * act.delta_s > g
        assert act.moment == pytest.approx(-30.0 * (act.delta_s - sign * g), rel=1e-12)
    # roll balanced: both ailerons at the same position (antisymmetric modes at rest) ...
    assert right.delta_t == pytest.approx(left.delta_t, rel=1e-9)
    assert np.abs(res.xi[n_s:]).max() < 1e-9 * np.abs(res.xi).max()
    # ... which with equal commands the larger gap would not allow: the larger-gap (right)
    # actuator is commanded back against its spring deformation by half the gap difference
    assert right.region == left.region
    assert math.copysign(1.0, d) == -math.copysign(1.0, right.delta_s)
    assert d == pytest.approx(-sign * math.radians(UNEQUAL[0] - UNEQUAL[1]) / 2, rel=1e-6)
    # the symmetric trim is close to that of equal gaps
    equal = uav_trim(uav, V, RHO, gap_deg=0.5, cache=cache)
    assert res.alpha == pytest.approx(equal.alpha, rel=1e-2)
    doc = res.as_dict()
    assert doc["differential_deg"] == pytest.approx(math.degrees(d))


def test_unequal_gaps_hinge_moments_balance(unequal):
    weight_moment = AILERON_WEIGHT_MOMENT
    for act in unequal.actuators:
        assert abs(act.moment + act.aero_hinge_moment + weight_moment) < 1e-9 * weight_moment


def test_zero_gap_on_one_side_is_the_connected_spring(uav, cache):
    zero = uav_trim(uav, V, RHO, gap_deg=(0.5, 0.0), route="asymmetric", cache=cache)
    lin = uav_trim(uav, V, RHO, gap_deg=(0.5, None), route="asymmetric", cache=cache)
    np.testing.assert_allclose(zero.xi, lin.xi, rtol=0, atol=1e-12 * np.abs(lin.xi).max())
    assert zero.differential == pytest.approx(lin.differential, rel=1e-10)
    assert lin.actuator("aileron_left").region == "linear"
    # mirrored gaps: the mirrored differential command
    mirror = uav_trim(uav, V, RHO, gap_deg=(0.0, 0.5), route="asymmetric", cache=cache)
    assert mirror.differential == pytest.approx(-zero.differential, rel=1e-9)


def test_unequal_gaps_need_the_asymmetric_route(uav, cache, unequal):
    with pytest.raises(ModelError, match="asymmetric"):
        uav_statics(uav, gap_deg=(0.5, 0.3), route="symmetric")
    with pytest.raises(ModelError, match="asymmetric"):
        aircraft_statics(uav, commands={"aileron": (0.0, 0.01)}, route="symmetric")
    with pytest.raises(ModelError, match="left"):
        uav_statics(uav, route="asymmetric", gap_deg=(0.5, -0.3))
    with pytest.raises(ModelError, match="pair"):
        uav_statics(uav, route="asymmetric", gap_deg=(0.5, 0.3, 0.1))
    # the default route: the asymmetric one for unequal sides, the same trim
    auto = uav_trim(uav, gap_deg=UNEQUAL, cache=cache)
    np.testing.assert_array_equal(auto.xi, unequal.xi)
    assert auto.differential == unequal.differential
    assert uav_statics(uav, gap_deg=0.5, cache=cache).route == "symmetric"
    # a roll actuator named for the symmetric route is checked, and unused there
    st = aircraft_statics(uav, free_play={"aileron": math.radians(0.5)},
                          roll_actuator="aileron", cache=cache)
    assert st.route == "symmetric" and st.statics.differential is None
    assert st.roll_actuator is None


def test_fm_basis_is_normalized_with_the_physical_mass(uav):
    """The cleaned basis' Mhh is that of the physical mass alone (Eq. 2), so the gravity load
    of the physical mass is the right one; the fictitious inertia carries no weight."""
    model = uav.half("symmetric", "free_play")
    basis = uav.plant_basis("symmetric")
    _, mgg = assemble(model)
    np.testing.assert_allclose(basis.shapes.T @ (mgg @ basis.shapes), basis.Mhh, atol=1e-9)
    t = rigid_body_directions(basis, model, ("tz",), (0.0, 0.0, 0.0))["tz"]
    f_g = modal_gravity(basis, model)
    assert -(t @ f_g) == pytest.approx(mass_properties(model).mass * STANDARD_GRAVITY,
                                       rel=1e-10)
    with pytest.raises(ModelError, match="rx"):
        rigid_body_directions(basis, model, ("rx",), (0.0, 0.0, 0.0))


@pytest.mark.parametrize("gap", [None, 0.0, 0.5, 5.0])
def test_symmetric_and_asymmetric_routes_agree(trims, gap):
    s, a = trims[gap, "symmetric"], trims[gap, "asymmetric"]
    n_s = s.xi.size
    scale = np.abs(s.xi).max()
    np.testing.assert_allclose(a.xi[:n_s], s.xi, rtol=0, atol=1e-6 * scale)
    assert np.abs(a.xi[n_s:]).max() < 1e-12 * scale  # antisymmetric modes not excited
    assert a.alpha == pytest.approx(s.alpha, rel=1e-6)
    assert a.controls[STABILIZER] == pytest.approx(s.controls[STABILIZER], rel=1e-6)
    act = s.actuator("aileron")
    for side in ("right", "left"):
        x = a.actuator(f"aileron_{side}")
        assert x.region == act.region
        assert x.delta_s == pytest.approx(act.delta_s, rel=1e-6)
        assert x.moment == pytest.approx(act.moment, rel=1e-6, abs=1e-12)
        assert x.aero_hinge_moment == pytest.approx(act.aero_hinge_moment, rel=1e-6)
    assert a.lift == pytest.approx(s.lift, rel=1e-9)
    # equal actuators: no differential command, no rolling moment
    assert abs(a.differential) < 1e-12
    assert abs(a.rolling_moment) < 1e-10 * a.weight * a.reference_length


@pytest.mark.parametrize("gap", [0.05, 0.5, 5.0])
def test_free_play_region_consistent_with_hinge_moment(trims, gap):
    act = trims[gap, "symmetric"].actuators[0]
    d = math.radians(gap)
    assert act.gap == pytest.approx(d)
    assert act.delta_t == pytest.approx(act.command + act.delta_s, abs=1e-15)
    if act.region == "above":
        assert act.delta_s > d and act.moment < 0.0
        assert act.moment == pytest.approx(-30.0 * (act.delta_s - d), rel=1e-12)
    elif act.region == "below":
        assert act.delta_s < -d and act.moment > 0.0
        assert act.moment == pytest.approx(-30.0 * (act.delta_s + d), rel=1e-12)
    else:
        assert act.region == "inside"
        assert abs(act.delta_s) <= d and act.moment == 0.0


@pytest.mark.parametrize("gap", [None, 0.5, 5.0])
@pytest.mark.parametrize("route", ["symmetric", "asymmetric"])
def test_aileron_hinge_moments_balance(trims, gap, route):
    """Each aileron's hinge equilibrium: actuator + aerodynamic hinge moment + the moment of
    the aileron's weight about its hinge (CG 5 cm aft of the hinge line, trailing edge down)
    sum to zero -- the reported hinge moments are the physical ones."""
    weight_moment = AILERON_WEIGHT_MOMENT
    for act in trims[gap, route].actuators:
        assert abs(act.moment + act.aero_hinge_moment + weight_moment) < 1e-9 * weight_moment


def test_trim_from_plants_uses_their_data(uav, cache, trims):
    bases = {s: uav.plant_basis(s) for s in ("symmetric", "antisymmetric")}
    gafs = aircraft_gafs(uav, bases=bases, k=(0.0, 0.1), cache=cache)
    plants = AircraftPlants(aircraft=uav, bases=bases, gafs=gafs, rfas={}, k_max=0.1,
                            density=RHO)
    res = uav_trim(plants, V, None, gap_deg=0.5)  # density: the plants'
    ref = trims[0.5, "symmetric"]
    assert res.density == RHO
    np.testing.assert_allclose(res.xi, ref.xi, rtol=0, atol=1e-12 * np.abs(ref.xi).max())
    thin = uav_trim(dataclasses.replace(plants, density=0.9), V, None, gap_deg=0.5)
    assert thin.density == 0.9 and thin.q == pytest.approx(0.5 * 0.9 * V**2, rel=1e-15)
    late = {s: dataclasses.replace(g, k=g.k[1:], Q=g.Q[1:]) for s, g in gafs.items()}
    with pytest.raises(ModelError, match="steady data"):
        uav_trim(dataclasses.replace(plants, gafs=late), V)


def test_gap_cases_inside_and_outside(trims):
    lin = trims[None, "symmetric"].actuators[0]
    # a gap much smaller than the linear trim's elastic rotation: the actuator stays loaded
    small = trims[0.05, "symmetric"].actuators[0]
    assert abs(lin.delta_s) > math.radians(0.05) * 5
    assert small.region in ("above", "below") and small.moment != 0.0
    assert np.sign(small.moment) == np.sign(lin.moment)
    # a wide gap: the aileron floats inside it, where its aerodynamic hinge moment balances
    # the weight of the aileron (CG aft of the hinge): the actuator carries nothing
    wide = trims[5.0, "symmetric"].actuators[0]
    assert wide.region == "inside" and wide.moment == 0.0
    assert wide.aero_hinge_moment != pytest.approx(lin.aero_hinge_moment, rel=0.1)


def test_no_free_play_is_the_connected_linear_trim(uav, cache, trims):
    """gap None = Eq. (10) with zero gap, and = the trim in the modal coordinates of the
    nominal-stiffness FM-cleaned basis (its own GAFs), where the actuator spring is part of
    K_hh and the command is the preload k_theta delta_cmd phi_sh^T."""
    lin, zero = trims[None, "symmetric"], trims[0.0, "symmetric"]
    np.testing.assert_allclose(zero.xi, lin.xi, rtol=0, atol=1e-12 * np.abs(lin.xi).max())
    model = uav.half("symmetric", "free_play")
    actuator = uav.actuator("aileron")
    k = actuator.k_nominal
    nom = uav.fm_basis("symmetric").modal_model({actuator.spring: k})
    gaf = generalized_aero_forces(uav.aero, uav.splines, model, nom, "symmetric", mach=MACH,
                                  k=(0.0,), control_columns=(STABILIZER,), cache=cache)
    mp = mass_properties(model)
    cg = (mp.cg[0], 0.0, mp.cg[2])
    row = nom.spring(actuator.spring).row
    cmd = math.radians(-0.5)
    st = StaticModel(Mhh=nom.Mhh, Khh=nom.Khh, Q0=gaf.Q[0].real[: nom.n_modes],
                     controls=(STABILIZER,),
                     gravity=modal_gravity(nom, model) + k * cmd * row,
                     rigid=rigid_body_directions(nom, model, ("tx", "tz", "ry"), cg),
                     name="nominal basis")
    ref = trim(st, velocity=V, density=RHO)
    soft = uav.plant_basis("symmetric")
    u_lin = soft.shapes @ lin.xi
    u_ref = nom.shapes @ ref.xi
    np.testing.assert_allclose(u_lin, u_ref, rtol=0, atol=1e-8 * np.abs(u_ref).max())
    assert lin.alpha == pytest.approx(ref.alpha, rel=1e-8)
    assert lin.controls[STABILIZER] == pytest.approx(ref.controls[STABILIZER], rel=1e-8)
    assert lin.actuators[0].delta_t == pytest.approx(row @ ref.xi, rel=1e-7)


def test_uav_trim_plausible(trims):
    res = trims[0.5, "symmetric"]
    # 52.6 kg, 3.6 m^2, q = 383 Pa: C_L = 0.37, a few degrees for an aspect-ratio-10 wing
    assert 1.0 < res.alpha_deg < 8.0
    assert abs(math.degrees(res.controls[STABILIZER])) < 10.0
    assert res.rigid["tx"] == 0.0 or abs(res.rigid["tx"]) < 1e-12
    assert abs(res.rigid["tz"]) < 1e-12
    # a free aileron's aerodynamic hinge moment at positive alpha is trailing edge up
    assert trims[5.0, "symmetric"].actuators[0].aero_hinge_moment < 0.0
    doc = res.as_dict()
    assert doc["alpha_deg"] == pytest.approx(res.alpha_deg)
    assert doc["actuators"][0]["region"] == res.actuators[0].region


def test_uav_bad_input(uav):
    with pytest.raises(ModelError, match="half-gap"):
        uav_statics(uav, gap_deg=-0.1)
    with pytest.raises(ModelError, match="'aileron': command"):
        uav_statics(uav, command=float("inf"))
    with pytest.raises(ModelError, match="route"):
        uav_statics(uav, route="left")
    with pytest.raises(ModelError, match="unknown actuator"):
        aircraft_statics(uav, free_play={"rudder": 0.01})
    with pytest.raises(ModelError, match="unknown actuator"):
        aircraft_statics(uav, commands={"aileron_actuator": 0.01})
    with pytest.raises(ModelError, match="trim control 'elevator'"):
        aircraft_statics(uav, trim_controls=("elevator",))
    with pytest.raises(ModelError, match="roll_actuator"):
        aircraft_statics(uav, route="asymmetric", roll_actuator=3)
    with pytest.raises(ModelError, match="no actuator 'rudder'"):
        aircraft_statics(uav, roll_actuator="rudder")
    with pytest.raises(ModelError, match="expected AircraftPlants"):
        uav_trim(3.0)
    with pytest.raises(ModelError, match="speed"):
        uav_trim(uav, 0.0)
    with pytest.raises(ModelError, match="density"):
        uav_trim(uav, V, -1.0)
    st = uav_statics(uav).statics
    with pytest.raises(ModelError, match="velocity"):
        trim(st, velocity=float("nan"), density=RHO)
    with pytest.raises(ModelError, match="density"):
        trim(st, velocity=V, density=-1.0)
    with pytest.raises(ModelError, match="attitude"):
        trim(st, velocity=V, density=RHO, fixed=("tx", "tz", "ry"))


def test_uav_by_model_name():
    with pytest.raises(ModelError, match="unknown model"):
        uav_trim("no-such-model")


# values of the UAV trim computed by the UAV-specific code the generic trim replaced (on the
# 12 / 7 / 8-box mesh, ``uav_trim`` at 25 m/s, 1.225 kg/m^3, aileron command -0.5 deg): alpha,
# stabilizer (rad), and per actuator the region, delta_s, delta_t (rad), actuator and
# aerodynamic hinge moments (N m)
PINNED = {
    "gap 0.5 deg": dict(
        gap_deg=0.5, alpha=0.06581060506749374, stabilizer=-0.05134152507390373,
        differential=None,
        actuators={"aileron": ("above", 0.015297628800813349, 0.006570982540841701,
                               -0.197129476225251, -0.2441697737691852)}),
    "gaps 0.5 / 0.3 deg": dict(
        gap_deg=(0.5, 0.3), alpha=0.06597551858529113, stabilizer=-0.05127289800639036,
        differential=-0.0017453292519943253,
        actuators={"aileron_right": ("above", 0.015579138058171802, 0.005107162546205829,
                                     -0.2055747539460046, -0.23572449604844484),
                   "aileron_left": ("above", 0.012088479554183152, 0.005107162546205829,
                                    -0.2055747539460049, -0.23572449604844484)}),
}


@pytest.mark.parametrize("case", sorted(PINNED))
def test_uav_trim_pinned(uav_coarse, cache, case):
    """The generic trim reproduces the UAV trim of the UAV-specific code (1e-9 relative; the
    same operations: bit-identical on the machine it was measured on), on the mesh it was
    measured on (the coarser 12 / 7 / 8 mesh of ``uav_coarse``)."""
    pin = PINNED[case]
    res = uav_trim(uav_coarse, gap_deg=pin["gap_deg"], cache=cache)
    assert res.alpha == pytest.approx(pin["alpha"], rel=1e-9)
    assert res.controls[STABILIZER] == pytest.approx(pin["stabilizer"], rel=1e-9)
    if pin["differential"] is None:
        assert res.differential is None
    else:
        assert res.differential == pytest.approx(pin["differential"], rel=1e-9)
    assert [a.name for a in res.actuators] == list(pin["actuators"])
    for name, (region, delta_s, delta_t, moment, aero) in pin["actuators"].items():
        act = res.actuator(name)
        assert act.region == region
        assert act.delta_s == pytest.approx(delta_s, rel=1e-9)
        assert act.delta_t == pytest.approx(delta_t, rel=1e-9)
        assert act.moment == pytest.approx(moment, rel=1e-9)
        assert act.aero_hinge_moment == pytest.approx(aero, rel=1e-9)


# --- a small aircraft with two actuators ----------------------------------------------------
#: weight moment of each synthetic aileron about its hinge (0.6 kg/m over 0.5 m, CG 4 cm aft)
SMALL_WEIGHT_MOMENT = 0.6 * 0.5 * 0.04 * STANDARD_GRAVITY
SMALL_K = {"inner": 30.0, "outer": 20.0, "rudder": 10.0}
SMALL_COMMANDS = {"inner": math.radians(-0.5), "outer": math.radians(0.3)}


def _two_aileron_aircraft() -> Aircraft:
    """A small flexible aircraft (4 m span, 0.4 m chord): fuselage beam with masses, a wing
    with an inner and an outer aileron (hinge at 75 % chord, CG aft of it), each its own
    mirrored actuator (30 and 20 N m/rad), an all-moving stabilizer (kinematic trim control)
    and a fin (the yaw stiffness of the asymmetric trim) with a rudder, a surface in the
    plane with its actuator (10 N m/rad, antisymmetric); a coarse box mesh."""
    chord, x_ea, x_hinge, tail_x = 0.4, 0.12, 0.3, 1.4
    nodes = [Node(1, (-0.6, 0.0, 0.0)), Node(2, (x_ea, 0.0, 0.0)), Node(3, (tail_x, 0.0, 0.0)),
             Node(41, (tail_x, 0.5, 0.0)), Node(51, (tail_x, 0.0, 0.3))]
    nodes += [Node(10 + i, (x_ea, 0.5 * i, 0.0)) for i in range(1, 5)]
    nodes += [Node(21, (x_hinge, 1.0, 0.0)), Node(22, (x_hinge, 1.5, 0.0)),
              Node(31, (x_hinge, 1.5, 0.0)), Node(32, (x_hinge, 2.0, 0.0))]
    rudder_x = tail_x - 0.25 * 0.25 + 0.75 * 0.25  # hinge at 75 % of the fin chord
    nodes += [Node(61, (rudder_x, 0.0, 0.0)), Node(62, (rudder_x, 0.0, 0.3))]
    fus = BeamSection(1e8, 2e4, 2e4, 6e4, 2.0, 0.02)
    wing = BeamSection(1e7, 6e4, 8e3, 2.4e3, 1.5, 0.03, (0.02, 0.0, 0.0))
    ail = BeamSection(1e6, 50.0, 50.0, 3e3, 0.6, 0.004, (0.04, 0.0, 0.0))
    tail = BeamSection(1e7, 6e3, 6e2, 1.6e2, 0.5, 0.005)
    x, z = (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)
    beams = [Beam(101, (1, 2), fus, z), Beam(102, (2, 3), fus, z),
             Beam(111, (2, 11), wing, x), Beam(112, (11, 12), wing, x),
             Beam(113, (12, 13), wing, x), Beam(114, (13, 14), wing, x),
             Beam(121, (21, 22), ail, x), Beam(131, (31, 32), ail, x),
             Beam(141, (3, 41), tail, x), Beam(151, (3, 51), tail, x),
             Beam(161, (61, 62), ail, x)]
    masses = [ConcentratedMass(201, 1, 6.0, inertia=((0.02, 0, 0), (0, 0.05, 0), (0, 0, 0.05))),
              ConcentratedMass(202, 2, 8.0, inertia=((0.1, 0, 0), (0, 0.1, 0), (0, 0, 0.1))),
              ConcentratedMass(203, 3, 1.0)]
    links = [RigidLink(301, 12, (21,), "12346"), RigidLink(302, 13, (22, 31), "12346"),
             RigidLink(303, 14, (32,), "12346"), RigidLink(304, 3, (61,), "12345"),
             RigidLink(305, 51, (62,), "12345")]
    springs = (ScalarSpring(401, Dof(21, 5), 30.0, Dof(12, 5), name="inner_actuator"),
               ScalarSpring(402, Dof(32, 5), 20.0, Dof(14, 5), name="outer_actuator"),
               ScalarSpring(403, Dof(61, 6), 10.0, Dof(3, 6), name="rudder_actuator"))
    structure = StructuralModel(nodes=tuple(nodes), beams=tuple(beams), masses=tuple(masses),
                                springs=springs, rigid_links=tuple(links), name="two ailerons")
    tail_le = tail_x - 0.25 * 0.25
    aero = AeroModel(
        panels=(MacroPanel("wing inboard", (0, 0, 0), chord, (0, 1.0, 0), chord, 4, 4),
                MacroPanel("wing mid", (0, 1.0, 0), chord, (0, 1.5, 0), chord, 2, 4),
                MacroPanel("wing outer", (0, 1.5, 0), chord, (0, 2.0, 0), chord, 2, 4),
                MacroPanel("tail", (tail_le, 0, 0), 0.25, (tail_le, 0.5, 0), 0.25, 2, 3),
                MacroPanel("fin", (tail_le, 0, 0), 0.25, (tail_le, 0, 0.3), 0.25, 2, 3)),
        controls=(ControlSurface("inner_aileron", "wing mid", chord_start=0.75),
                  ControlSurface("outer_aileron", "wing outer", chord_start=0.75),
                  ControlSurface("stabilizer", "tail", chord_start=0.0, hinge=0.25),
                  ControlSurface("rudder", "fin", chord_start=0.75)),
        reference_chord=chord, reference_area=4 * chord, reference_span=4.0,
        name="two ailerons")
    splines = (BeamSpline("wing", ("wing inboard", "wing mid", "wing outer"),
                          (2, 11, 12, 13, 14), exclude_controls=("inner_aileron",
                                                                 "outer_aileron")),
               BeamSpline("inner", ("wing mid",), (21, 22), control="inner_aileron"),
               BeamSpline("outer", ("wing outer",), (31, 32), control="outer_aileron"),
               BeamSpline("tail", ("tail",), (3, 41)),
               BeamSpline("fin", ("fin",), (3, 51), exclude_controls=("rudder",)),
               BeamSpline("rudder", ("fin",), (61, 62), control="rudder"))
    return Aircraft(
        name="two_ailerons", structure=structure, aero=aero, splines=splines,
        actuators=(Actuator("inner", "inner_actuator", "inner_aileron", SMALL_K["inner"],
                            0.001, 100.0),
                   Actuator("outer", "outer_actuator", "outer_aileron", SMALL_K["outer"],
                            0.001, 100.0),
                   Actuator("rudder", "rudder_actuator", "rudder", SMALL_K["rudder"], 0.001,
                            100.0, mirrored=False)),
        trim_controls=(TrimControl("stabilizer"),),
        gaf=GafSettings((0.0, 0.1, 0.5), n_modes=16))


@pytest.fixture(scope="module")
def small(cache):
    """The two-actuator aircraft's plants data (bases, GAFs at k = 0)."""
    ac = _two_aileron_aircraft()
    bases = {s: ac.plant_basis(s) for s in ("symmetric", "antisymmetric")}
    gafs = aircraft_gafs(ac, bases=bases, k=(0.0,), cache=cache)
    return AircraftPlants(aircraft=ac, bases=bases, gafs=gafs, rfas={}, k_max=0.0)


def _check_actuator(act, k: float, gap: float, command: float) -> None:
    """Region, moment law, positions and the hinge equilibrium of one actuator side."""
    assert act.gap == gap and act.command == pytest.approx(command, rel=1e-12, abs=1e-15)
    assert act.delta_t == pytest.approx(act.command + act.delta_s, abs=1e-15)
    if act.region == "inside":
        assert abs(act.delta_s) <= gap and act.moment == 0.0
    else:
        sign = 1.0 if act.region == "above" else -1.0
        assert sign * act.delta_s > gap
        assert act.moment == pytest.approx(-k * (act.delta_s - sign * gap), rel=1e-12)
    # actuator + aerodynamic + weight hinge moments balance (the physical moments)
    balance = act.moment + act.aero_hinge_moment + SMALL_WEIGHT_MOMENT
    assert abs(balance) < 1e-9 * SMALL_WEIGHT_MOMENT


def test_two_actuators_with_their_own_gaps(small):
    """A small gap on the inner actuator (loaded: above it), a wide one on the outer (the
    outer aileron floats), each with its own command and stiffness; both routes agree."""
    gaps = {"inner": math.radians(0.2), "outer": math.radians(3.0)}
    res = trim_aircraft(small, V, RHO, commands=SMALL_COMMANDS, free_play=gaps)
    assert [a.name for a in res.actuators] == ["inner", "outer"]
    assert res.controls.keys() == {"stabilizer"} and res.differential is None
    assert abs(res.load_factor - 1.0) < 1e-10
    assert abs(res.pitching_moment_residual) < 1e-10 and res.residual < 1e-9
    assert 1.0 < res.alpha_deg < 10.0
    inner, outer = res.actuator("inner"), res.actuator("outer")
    assert inner.region == "above" and outer.region == "inside"
    for act in (inner, outer):
        _check_actuator(act, SMALL_K[act.name], gaps[act.name], SMALL_COMMANDS[act.name])
    # the free outer aileron carries no actuator moment: its aerodynamic hinge moment
    # balances its weight
    assert outer.aero_hinge_moment == pytest.approx(-SMALL_WEIGHT_MOMENT, rel=1e-9)
    # without the free play of the outer actuator the trim differs, the inner one in its
    # own region still
    lin = trim_aircraft(small, V, RHO, commands=SMALL_COMMANDS, free_play={"inner": gaps[
        "inner"]})
    assert lin.actuator("outer").region == "linear" and lin.actuator("outer").moment != 0.0
    assert lin.actuator("inner").region == "above"
    assert abs(lin.alpha - res.alpha) > 1e-4 * abs(res.alpha)
    # the asymmetric route: right and left sides each with the gap and command given
    asym = trim_aircraft(small, V, RHO, commands=SMALL_COMMANDS, free_play=gaps,
                         route="asymmetric")
    n_s = res.xi.size
    scale = np.abs(res.xi).max()
    np.testing.assert_allclose(asym.xi[:n_s], res.xi, rtol=0, atol=1e-6 * scale)
    assert np.abs(asym.xi[n_s:]).max() < 1e-12 * scale
    assert asym.alpha == pytest.approx(res.alpha, rel=1e-6)
    assert asym.controls["stabilizer"] == pytest.approx(res.controls["stabilizer"], rel=1e-6)
    assert abs(asym.differential) < 1e-12  # default roll trim: the first with free play
    assert abs(asym.rolling_moment) < 1e-10 * asym.weight * asym.reference_length
    assert [a.name for a in asym.actuators] == ["inner_right", "inner_left", "outer_right",
                                                "outer_left", "rudder"]
    rudder = asym.actuator("rudder")  # in the plane, antisymmetric: unloaded
    assert rudder.region == "linear" and rudder.command == 0.0
    assert abs(rudder.delta_s) < 1e-12 and abs(rudder.moment) < 1e-10 * SMALL_WEIGHT_MOMENT
    for name in ("inner", "outer"):
        for side in ("right", "left"):
            x = asym.actuator(f"{name}_{side}")
            assert x.region == res.actuator(name).region
            assert x.delta_s == pytest.approx(res.actuator(name).delta_s, rel=1e-6)
            _check_actuator(x, SMALL_K[name], gaps[name], SMALL_COMMANDS[name])


def test_two_actuators_unequal_sides_roll_actuator(small):
    """Outer actuator with right and left gaps 0.1 / 0.05 deg, inner 0.2 deg: the default
    roll trim is the outer actuator (the one whose sides differ); its differential command
    brings both outer ailerons to one position (antisymmetric modes at rest, no rolling
    moment) with the other actuator commanded alike on both sides."""
    gaps = {"inner": math.radians(0.2), "outer": (math.radians(0.1), math.radians(0.05))}
    res = trim_aircraft(small, V, RHO, commands=SMALL_COMMANDS, free_play=gaps)
    st = aircraft_statics(small, commands=SMALL_COMMANDS, free_play=gaps)
    assert st.route == "asymmetric" and st.roll_actuator == "outer"
    assert st.statics.differential == {"outer_right": 1.0, "outer_left": -1.0}
    assert [a.name for a in res.actuators] == ["inner_right", "inner_left", "outer_right",
                                               "outer_left", "rudder"]
    assert abs(res.load_factor - 1.0) < 1e-10 and res.residual < 1e-9
    assert abs(res.rolling_moment) < 1e-10 * res.weight * res.reference_length
    n_s = small.bases["symmetric"].n_modes
    assert np.abs(res.xi[n_s:]).max() < 1e-9 * np.abs(res.xi).max()
    d = res.differential
    ir, il = res.actuator("inner_right"), res.actuator("inner_left")
    o_r, o_l = res.actuator("outer_right"), res.actuator("outer_left")
    assert ir.command == il.command == SMALL_COMMANDS["inner"]
    assert o_r.command == pytest.approx(SMALL_COMMANDS["outer"] + d, rel=1e-12)
    assert o_l.command == pytest.approx(SMALL_COMMANDS["outer"] - d, rel=1e-12)
    assert o_r.delta_t == pytest.approx(o_l.delta_t, rel=1e-9)
    assert ir.delta_t == pytest.approx(il.delta_t, rel=1e-9)
    assert o_r.region == o_l.region == "above"
    assert d == pytest.approx(-math.radians(0.1 - 0.05) / 2, rel=1e-6)
    for act, name, gap in ((ir, "inner", gaps["inner"]), (il, "inner", gaps["inner"]),
                           (o_r, "outer", gaps["outer"][0]), (o_l, "outer", gaps["outer"][1])):
        _check_actuator(act, SMALL_K[name], gap, act.command)
    # the symmetric trim is that of the mean gap to first order
    mean = trim_aircraft(small, V, RHO, commands=SMALL_COMMANDS,
                         free_play={"inner": gaps["inner"], "outer": math.radians(0.075)})
    assert res.alpha == pytest.approx(mean.alpha, rel=1e-6)
    # no differential command: the rolling moment of the unequal sides has no balance
    with pytest.raises(SolverError, match="no consistent equilibrium"):
        trim_aircraft(small, V, RHO, commands=SMALL_COMMANDS, free_play=gaps, roll_actuator=False)
    # unequal sides need the asymmetric route; a plane-surface pair is refused
    with pytest.raises(ModelError, match="unequal right and left half-gaps of 'outer'"):
        aircraft_statics(small, free_play=gaps, route="symmetric")
    with pytest.raises(ModelError, match="trim control"):
        aircraft_statics(small, trim_controls=("inner_aileron",))
    # the same with the roll actuator named
    named = trim_aircraft(small, V, RHO, commands=SMALL_COMMANDS, free_play=gaps,
                          roll_actuator="outer")
    np.testing.assert_array_equal(named.xi, res.xi)


def test_small_aircraft_statics_match_the_plants(small):
    """The statics' connected stiffness is the connected plants' (Eq. 10 with no gap):
    K_hh without the free-play springs plus f k_nominal phi^T phi for every actuator equals
    K_hh + (h k_nominal - k_free_play,half) phi^T phi of the plants (h: 1 for a mirrored
    pair, 1/2 for a surface in the plane), on both routes; a plane surface's aerodynamic
    hinge moment is twice its half model's."""
    ac = small.aircraft
    for route in ("symmetric", "asymmetric"):
        st = aircraft_statics(small, route=route).statics
        k_statics = np.array(st.Khh)
        for act in st.actuators:
            assert act.stiffness == SMALL_K[act.name.split("_")[0]]
            k_statics += act.input_factor * act.stiffness * np.outer(act.row, act.row)
        blocks = []
        for sym in ("symmetric",) if route == "symmetric" else ("symmetric", "antisymmetric"):
            basis = small.bases[sym]
            k = np.array(basis.Khh)
            for a in ac.actuators_in(sym):
                sp = basis.spring(a.spring)
                dk = ac.half_factor(a) * a.k_nominal - sp.stiffness
                k += dk * np.outer(sp.row, sp.row)
            blocks.append(k)
        k_plants = np.zeros_like(k_statics)
        n0 = 0
        for k in blocks:
            k_plants[n0:n0 + k.shape[0], n0:n0 + k.shape[0]] = k
            n0 += k.shape[0]
        scale = np.abs(k_plants).max()
        np.testing.assert_allclose(k_statics, k_plants, rtol=0, atol=1e-12 * scale)
    st = aircraft_statics(small, route="asymmetric").statics
    rudder = next(a for a in st.actuators if a.name == "rudder")
    gaf = small.gafs["antisymmetric"]
    n_s = small.bases["symmetric"].n_modes
    h = gaf.Q[0].real[gaf.row("hinge moment rudder")]
    np.testing.assert_array_equal(rudder.hinge_row[n_s:n_s + gaf.n_modes], 2.0 * h[:gaf.n_modes])
    assert rudder.input_factor == 0.5 and not np.any(rudder.row[:n_s])
    # a rudder command is antisymmetric: the asymmetric route; one value, no pair
    assert aircraft_statics(small, commands={"rudder": 0.01}).route == "asymmetric"
    with pytest.raises(ModelError, match="plane of symmetry"):
        aircraft_statics(small, free_play={"rudder": (0.01, 0.01)})
    with pytest.raises(ModelError, match="plane of symmetry"):
        aircraft_statics(small, route="asymmetric", roll_actuator="rudder")


# --- closed-form piecewise-linear equilibria ----------------------------------------------
def _section(kappa: float, load: float, *, k: float = 3.0, gap: float | None = 1.0,
             command: float = 0.0) -> StaticModel:
    """Three 'modes': plunge (fixed), pitch (aerodynamic stiffness only, unloaded) and a
    surface rotation x with aerodynamic stiffness -q kappa, a load and the actuator. At
    q = 1 Pa: (k_r - kappa) x = load + k_r (command + c_r)."""
    q0 = np.zeros((3, 3))
    q0[1, 1] = -1.0
    q0[2, 2] = kappa
    act = TrimActuator("a", np.array([0.0, 0.0, 1.0]), k, command, gap)
    return StaticModel(Mhh=np.eye(3), Khh=np.zeros((3, 3)), Q0=q0, controls=(),
                       gravity=np.array([0.0, 0.0, load]),
                       rigid={"tz": np.array([1.0, 0.0, 0.0]), "ry": np.array([0.0, 1.0, 0.0])},
                       actuators=(act,), name="section")


def _solve(st):
    return trim(st, velocity=1.0, density=2.0, fixed=("tz",))


def test_closed_form_inside_and_outside():
    inside = _solve(_section(-1.0, 0.5)).actuators[0]
    assert inside.region == "inside" and inside.delta_s == pytest.approx(0.5, rel=1e-14)
    assert inside.moment == 0.0
    above = _solve(_section(-1.0, 5.0)).actuators[0]
    assert above.region == "above" and above.delta_s == pytest.approx(2.0, rel=1e-14)
    assert above.moment == pytest.approx(-3.0, rel=1e-13)
    below = _solve(_section(-1.0, -5.0, command=0.25)).actuators[0]
    # 4 x = -5 + 3 (0.25 - 1): x = -1.8125, s = -2.0625
    assert below.region == "below" and below.delta_t == pytest.approx(-1.8125, rel=1e-14)
    assert below.delta_s == pytest.approx(-2.0625, rel=1e-14)
    assert below.moment == pytest.approx(-3.0 * (-2.0625 + 1.0), rel=1e-13)
    linear = _solve(_section(-1.0, 5.0, gap=None)).actuators[0]
    assert linear.region == "linear" and linear.delta_s == pytest.approx(1.25, rel=1e-14)


def test_closed_form_several_or_no_equilibria():
    # aerodynamic overbalance (kappa > 0) weaker than the spring: three equilibria
    with pytest.raises(SolverError, match="3 distinct consistent equilibria"):
        _solve(_section(1.0, 0.5))
    # overbalance equal to the spring: the outer regions are singular, the inside one out
    # of range -> none
    with pytest.raises(SolverError, match="no consistent equilibrium"):
        _solve(_section(3.0, 10.0))


def test_trim_actuator_bad_input():
    with pytest.raises(ModelError, match="gap"):
        TrimActuator("a", np.ones(3), 30.0, 0.0, -0.01)
    with pytest.raises(ModelError, match="stiffness"):
        TrimActuator("a", np.ones(3), 0.0)
    with pytest.raises(ModelError, match="command"):
        TrimActuator("a", np.ones(3), 30.0, float("nan"))
    with pytest.raises(ModelError, match="row has 2 entries"):
        StaticModel(Mhh=np.eye(3), Khh=np.zeros((3, 3)), Q0=np.zeros((3, 3)), controls=(),
                    gravity=np.zeros(3), rigid={"tz": np.array([1.0, 0, 0])},
                    actuators=(TrimActuator("a", np.ones(2), 1.0),))
