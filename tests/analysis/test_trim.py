"""Modal trim with actuator free play (issue 7 item 1): the UAV in 1-g level flight at 25 m/s
and closed-form checks of the piecewise-linear equilibrium."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from aeroservo.aero.cache import AICCache
from aeroservo.aero.gaf import (
    DEFAULT_METHOD,
    cached_half_model_aic,
    control_mode_motion,
    generalized_aero_forces,
)
from aeroservo.aero.spline import spline_matrices
from aeroservo.analysis.trim import (
    STANDARD_GRAVITY,
    StaticModel,
    TrimActuator,
    modal_gravity,
    rigid_body_directions,
    trim,
)
from aeroservo.errors import ModelError, SolverError
from aeroservo.models.uav import build_uav
from aeroservo.models.uav_aero import AILERON, MACH, STABILIZER
from aeroservo.studies.trim import uav_statics, uav_trim
from aeroservo.structure.assembly import assemble
from aeroservo.structure.mass_properties import mass_properties

V = 25.0
RHO = 1.225
Q = 0.5 * RHO * V**2


@pytest.fixture(scope="module")
def uav():
    return build_uav()


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return AICCache(tmp_path_factory.mktemp("trim_aic"))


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
    model = uav.half("symmetric", "soft")
    basis = uav.fm_basis("symmetric").modal_model()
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
        assert us.statics.differential == {"right": 1.0, "left": -1.0}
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
    model = uav.half("antisymmetric", "soft")
    basis = uav.fm_basis("antisymmetric").modal_model()
    grid = uav.aero.grid()
    motion = spline_matrices(uav.aero, uav.splines, model)
    aic, _ = cached_half_model_aic(grid, MACH, np.array([0.0]), uav.aero.reference_length,
                                   DEFAULT_METHOD, cache)
    _, c_sl, _ = control_mode_motion(grid, AILERON)
    w = -(motion.slope @ (basis.shapes @ xi_a) + c_sl * aileron)
    dcp = np.real(aic.antisymmetric[0] @ w)
    force = (Q * dcp * grid.areas * aic.box_weight)[:, None] * grid.normals
    mp = mass_properties(uav.half("symmetric", "soft"))
    arm = grid.load_points - np.array([mp.cg[0], 0.0, mp.cg[2]])
    return float(np.cross(arm, force).sum(axis=0)[0])


def test_unequal_gaps_trim_with_a_differential_command(uav, cache, unequal):
    """Right 0.5 deg, left 0.3 deg: lift = weight, zero pitching and rolling moments from the
    box loads (computed without the GAFs), each aileron in a region consistent with its own
    gap, and a non-zero differential command of the sign that balances the roll."""
    res = unequal
    n_s = uav.fm_basis("symmetric").modal_model().n_modes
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
    right, left = res.actuator("right"), res.actuator("left")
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


def test_unequal_gaps_hinge_moments_balance(uav, unequal):
    p = uav.params
    weight_moment = (p.aileron_mass * (p.semispan - p.aileron_start)
                     * p.aileron_cg_aft_of_hinge * STANDARD_GRAVITY)
    for act in unequal.actuators:
        assert abs(act.moment + act.aero_hinge_moment + weight_moment) < 1e-9 * weight_moment


def test_zero_gap_on_one_side_is_the_connected_spring(uav, cache):
    zero = uav_trim(uav, V, RHO, gap_deg=(0.5, 0.0), route="asymmetric", cache=cache)
    lin = uav_trim(uav, V, RHO, gap_deg=(0.5, None), route="asymmetric", cache=cache)
    np.testing.assert_allclose(zero.xi, lin.xi, rtol=0, atol=1e-12 * np.abs(lin.xi).max())
    assert zero.differential == pytest.approx(lin.differential, rel=1e-10)
    assert lin.actuator("left").region == "linear"
    # mirrored gaps: the mirrored differential command
    mirror = uav_trim(uav, V, RHO, gap_deg=(0.0, 0.5), route="asymmetric", cache=cache)
    assert mirror.differential == pytest.approx(-zero.differential, rel=1e-9)


def test_unequal_gaps_need_the_asymmetric_route(uav):
    with pytest.raises(ModelError, match="asymmetric"):
        uav_statics(uav, gap_deg=(0.5, 0.3))
    with pytest.raises(ModelError, match="left"):
        uav_statics(uav, route="asymmetric", gap_deg=(0.5, -0.3))
    with pytest.raises(ModelError, match="pair"):
        uav_statics(uav, route="asymmetric", gap_deg=(0.5, 0.3, 0.1))


def test_fm_basis_is_normalized_with_the_physical_mass(uav):
    """The cleaned basis' Mhh is that of the physical mass alone (Eq. 2), so the gravity load
    of the physical mass is the right one; the fictitious inertia carries no weight."""
    model = uav.half("symmetric", "soft")
    basis = uav.fm_basis("symmetric").modal_model()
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
    act = s.actuators[0]
    for side in ("right", "left"):
        x = a.actuator(side)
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
def test_aileron_hinge_moments_balance(uav, trims, gap, route):
    """Each aileron's hinge equilibrium: actuator + aerodynamic hinge moment + the moment of
    the aileron's weight about its hinge (CG 5 cm aft of the hinge line, trailing edge down)
    sum to zero -- the reported hinge moments are the physical ones."""
    p = uav.params
    weight_moment = (p.aileron_mass * (p.semispan - p.aileron_start)
                     * p.aileron_cg_aft_of_hinge * STANDARD_GRAVITY)
    for act in trims[gap, route].actuators:
        assert abs(act.moment + act.aero_hinge_moment + weight_moment) < 1e-9 * weight_moment


def test_trim_from_plants_uses_their_data(uav, cache, trims):
    from aeroservo.models.uav_aero import uav_gafs
    from aeroservo.studies.flutter import UAVPlants

    bases = {s: uav.fm_basis(s).modal_model() for s in ("symmetric", "antisymmetric")}
    gafs = uav_gafs(uav, k=(0.0, 0.1), cache=cache)
    plants = UAVPlants(uav=uav, bases=bases, gafs=gafs, rfas={}, k_max=0.1)
    res = uav_trim(plants, V, gap_deg=0.5)
    ref = trims[0.5, "symmetric"]
    np.testing.assert_allclose(res.xi, ref.xi, rtol=0, atol=1e-12 * np.abs(ref.xi).max())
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
    model = uav.half("symmetric", "soft")
    k = uav.params.k_nominal
    nom = uav.fm_basis("symmetric").modal_model({uav.actuator: k})
    gaf = generalized_aero_forces(uav.aero, uav.splines, model, nom, "symmetric", mach=MACH,
                                  k=(0.0,), control_columns=(STABILIZER,), cache=cache)
    mp = mass_properties(model)
    cg = (mp.cg[0], 0.0, mp.cg[2])
    row = nom.spring(uav.actuator).row
    cmd = math.radians(-0.5)
    st = StaticModel(Mhh=nom.Mhh, Khh=nom.Khh, Q0=gaf.Q[0].real[: nom.n_modes],
                     controls=(STABILIZER,),
                     gravity=modal_gravity(nom, model) + k * cmd * row,
                     rigid=rigid_body_directions(nom, model, ("tx", "tz", "ry"), cg),
                     name="nominal basis")
    ref = trim(st, velocity=V, density=RHO)
    soft = uav.fm_basis("symmetric").modal_model()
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
    with pytest.raises(ModelError, match="aileron command"):
        uav_statics(uav, aileron_command_deg=float("inf"))
    with pytest.raises(ModelError, match="route"):
        uav_statics(uav, route="left")
    with pytest.raises(ModelError, match="unknown model"):
        uav_trim("no-such-model")
    with pytest.raises(ModelError, match="expected UAVPlants"):
        uav_trim(3.0)
    st = uav_statics(uav).statics
    with pytest.raises(ModelError, match="velocity"):
        trim(st, velocity=float("nan"), density=RHO)
    with pytest.raises(ModelError, match="density"):
        trim(st, velocity=V, density=-1.0)
    with pytest.raises(ModelError, match="attitude"):
        trim(st, velocity=V, density=RHO, fixed=("tx", "tz", "ry"))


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
