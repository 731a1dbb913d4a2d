"""Load stations and the two load methods (aeroservo.ase.loads): closed-form cantilever checks,
convergence with modes, the concentrated-load weakness of the mode-displacement method, the
fit of the aerodynamic load rows on the plant's lag states, the UAV's wing-root loads and the
right/left mirror of the asymmetric aircraft."""

from __future__ import annotations

import numpy as np
import pytest

from aeroservo.ase.loads import (
    LoadStation,
    default_load_stations,
    half_model_loads,
    outboard_nodes,
    resultant_rows,
)
from aeroservo.errors import ModelError
from aeroservo.structure import Beam, BeamSection, Constraint, Node, RigidLink, StructuralModel
from aeroservo.structure.assembly import assemble, reduce
from aeroservo.structure.modes import ModalBasis, normal_modes

# a cantilever along y (clamped at y = 0), flap bending in z; the chordwise bending is 100 x
# stiffer and the torsion massless, so that the low modes are the flap-bending ones
LENGTH, EI, MASS, N_EL = 2.0, 1.0e4, 3.0, 40
SECTION = BeamSection(1.0e8, 100 * EI, EI, 1.0e4, MASS, 0.0)


def cantilever(n_el: int = N_EL, extra: dict | None = None) -> StructuralModel:
    nodes = tuple(Node(i + 1, (0.0, LENGTH * i / n_el, 0.0)) for i in range(n_el + 1))
    beams = tuple(Beam(1000 + i, (i + 1, i + 2), SECTION, (1.0, 0.0, 0.0))
                  for i in range(n_el))
    kw = {"constraints": (Constraint((1,), "123456"),), **(extra or {})}
    return StructuralModel(nodes, beams, name="cantilever", **kw)


def flap_modes(model: StructuralModel, n: int) -> ModalBasis:
    """The first ``n`` modes with flap (tz) motion."""
    basis = normal_modes(model, 4 * N_EL)
    tz = np.abs(basis.shapes[2::6]).max(axis=0)
    keep = np.flatnonzero(tz > 1e-6 * tz.max())[:n]
    return ModalBasis(basis.eigenvalues[keep], basis.shapes[:, keep],
                      basis.Mhh[np.ix_(keep, keep)], basis.Khh[np.ix_(keep, keep)],
                      basis.node_ids, name=f"{n} flap modes")


def tip_force(model: StructuralModel, node: int) -> np.ndarray:
    f = np.zeros(model.n_dof)
    f[6 * model.node_index(node) + 2] = 1.0  # 1 N up
    return f


def closed_form_root_loads(omega: float) -> tuple[float, float]:
    """Root shear and bending (the loads the beam transmits to the clamp) of a uniform
    Euler-Bernoulli cantilever under a unit harmonic tip force at omega (rad/s):
    w = c1 cosh(by) + c2 sinh(by) + c3 cos(by) + c4 sin(by), b^4 = m omega^2 / EI, with
    w(0) = w'(0) = 0, w''(L) = 0, EI w'''(L) = -1; shear = -EI w'''(0), bending = EI w''(0)."""
    b = (MASS * omega ** 2 / EI) ** 0.25
    bl = b * LENGTH
    a = np.array([[1.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, 1.0],
                  [np.cosh(bl), np.sinh(bl), -np.cos(bl), -np.sin(bl)],
                  [np.sinh(bl), np.cosh(bl), np.sin(bl), -np.cos(bl)]])
    c = np.linalg.solve(a, [0.0, 0.0, 0.0, -1.0 / (EI * b ** 3)])
    return float(-EI * b ** 3 * (c[1] - c[3])), float(EI * b ** 2 * (c[0] - c[2]))


@pytest.fixture(scope="module")
def beam():
    model = cantilever()
    station = LoadStation("root", 1, 2)
    basis = flap_modes(model, 10)
    loads = half_model_loads(model, basis, [station])
    return model, station, basis, loads


def _modal_response(model, basis, f, omega, n):
    """Modal coordinates of the n-mode truncation under force f at omega (no damping)."""
    phi = basis.shapes[:, :n]
    return phi.T @ f / (basis.eigenvalues[:n] - omega ** 2)


def _md_sf(loads, model, station, basis, f, omega, n):
    """Root shear and bending by the two methods from the library's load rows: MD =
    sum xi_i (P K phi_i), SF = P f - P M Phi xi'' (xi'' = -omega^2 xi)."""
    xi = _modal_response(model, basis, f, omega, n)
    p = resultant_rows(model, outboard_nodes(model, station), model.node(station.node).xyz)
    md = loads.md[:, :n] @ xi
    sf = p @ f + omega ** 2 * (loads.inertia[:, :n] @ xi)
    return md[:2], sf[:2]


def test_static_tip_load_closed_form_and_convergence_of_the_mode_displacement_method(beam):
    """A unit static tip force: shear 1 N, bending L (N m), torsion 0. The summation of
    forces is exact with any number of modes; the mode displacement converges with modes
    (measured shear errors 57 %, 21 %, 6.3 % with 1, 3, 10 modes; bending 14 %, 2.1 %,
    0.20 %) and is exact with the complete basis (the direct FE solution)."""
    model, station, basis, loads = beam
    f = tip_force(model, N_EL + 1)
    errors = []
    for n in (1, 3, 10):
        md, sf = _md_sf(loads, model, station, basis, f, 0.0, n)
        np.testing.assert_allclose(sf, [1.0, LENGTH], rtol=1e-12)
        errors.append(np.abs(md - [1.0, LENGTH]) / [1.0, LENGTH])
    errors = np.array(errors)
    assert np.all(np.diff(errors, axis=0) < 0)  # converging
    assert errors[0, 0] > 0.5 and errors[-1, 0] < 0.07 and errors[-1, 1] < 0.003
    # complete basis: the FE static solution, K u = f, gives exactly the applied loads
    red = reduce(model)
    u = red.T @ np.linalg.solve(red.Kaa.toarray(), red.T.T @ f)
    p = resultant_rows(model, outboard_nodes(model, station), (0.0, 0.0, 0.0))
    np.testing.assert_allclose(p @ (assemble(model)[0] @ u), [1.0, LENGTH, 0.0], atol=1e-9)


@pytest.mark.parametrize("ratio", [0.5, 1.5, 3.0])
def test_harmonic_tip_load_against_the_closed_form(beam, ratio):
    """A unit harmonic tip force at 0.5, 1.5 and 3 times the first flap frequency: the
    summation of forces with 5 modes matches the Euler-Bernoulli closed form to 3e-4 (it
    carries the static part of the truncated modes), the mode displacement with 5 modes is
    off by 6-13 % in shear (converging: 10 modes halve it)."""
    model, station, basis, loads = beam
    omega = ratio * np.sqrt(basis.eigenvalues[0])
    ref = np.array(closed_form_root_loads(omega))
    f = tip_force(model, N_EL + 1)
    md5, sf5 = _md_sf(loads, model, station, basis, f, omega, 5)
    md10, sf10 = _md_sf(loads, model, station, basis, f, omega, 10)
    err = lambda x: np.abs(x - ref) / np.abs(ref)  # noqa: E731
    assert np.all(err(sf5) < 3e-4) and np.all(err(sf10) < 3e-5)
    assert 0.05 < err(md5)[0] < 0.15 and err(md10)[0] < 0.6 * err(md5)[0]
    assert err(md10)[1] < 0.01


def test_concentrated_force_near_the_root_is_where_the_mode_displacement_is_poor(beam):
    """A static force at 10 % span: the summation of forces gives the exact shear (1 N) and
    bending (0.2 N m) with any modes; the mode displacement with 3 modes gives 0.22 N and
    0.10 N m (78 % and 49 % low), with 10 modes still 12 % off in shear (measured)."""
    model, station, basis, loads = beam
    f = tip_force(model, 5)  # node 5: y = 0.2 m = 0.1 L
    exact = np.array([1.0, 0.2])
    md3, sf3 = _md_sf(loads, model, station, basis, f, 0.0, 3)
    md10, _ = _md_sf(loads, model, station, basis, f, 0.0, 10)
    np.testing.assert_allclose(sf3, exact, rtol=1e-12)
    assert abs(md3[0] - 1.0) > 0.7 and abs(md3[1] - 0.2) / 0.2 > 0.4
    assert 0.05 < abs(md10[0] - 1.0) < 0.2


def test_station_checks():
    model = cantilever(4)
    with pytest.raises(ModelError, match="not joined"):
        outboard_nodes(model, LoadStation("s", 1, 3))
    with pytest.raises(ModelError, match="y <= 0"):
        outboard_nodes(model, LoadStation("s", 3, 2))  # inboard: reaches the root
    with pytest.raises(ModelError, match="constrained"):
        outboard_nodes(cantilever(4, {"constraints": (Constraint((1, 5), "123456"),)}),
                       LoadStation("s", 1, 2))
    linked = cantilever(4, {"rigid_links": (RigidLink(9001, 1, (3,), "123456"),)})
    with pytest.raises(ModelError, match="rigid link 9001 crosses the cut"):
        outboard_nodes(linked, LoadStation("s", 1, 2))
    with pytest.raises(ModelError, match="name"):
        LoadStation("1root", 1, 2)
    with pytest.raises(ModelError, match="same node"):
        LoadStation("s", 2, 2)
    assert outboard_nodes(model, LoadStation("s", 1, 2)) == (2, 3, 4, 5)


def test_uav_stations_declared_and_by_the_default_rule(uav):
    """The UAV declares its wing-root cut; the default rule finds the wing's and the T-tail
    stabilizer's roots (the beams from the plane to the right half)."""
    (st,) = uav.stations()
    assert (st.name, st.node) == ("root", 104)
    out = set(outboard_nodes(uav.structure, st))
    assert out == {n.id for n in uav.structure.nodes if 200 < n.id < 400}  # wing, aileron
    default = default_load_stations(uav.structure, uav.splines)
    assert [(s.name, s.node, s.toward) for s in default] == [
        ("wing_root", 104, 201), ("stabilizer_root", 503, 401)]
    with pytest.raises(ModelError, match="duplicate load station"):
        uav.replace(load_stations=(st, st))


def test_load_rows_fit_reproduces_the_plants_own_rows(uav_test_rfas):
    """Fitting the GAF's own rows on the lag states of their Roger fit (same roots, same
    weights, steady data matched) is Roger's least-squares problem: the same coefficients."""
    from aeroservo.rfa import fit_output_rows, term_weights

    for _sym, (_basis, rfa, g) in uav_test_rfas.items():
        again = fit_output_rows(rfa, g.k, g.Q, weights=term_weights(g.Q))
        scale = max(np.abs(rfa.A0).max(), 1.0)
        for f in ("A0", "A1", "A2", "D"):
            np.testing.assert_allclose(getattr(again, f), getattr(rfa, f), rtol=1e-6,
                                       atol=1e-8 * scale, err_msg=f)


@pytest.fixture(scope="module")
def uav_plants(uav_coarse, uav_test_rfas, aic_cache):
    """Roger (2 lags, TEST_K) plants of the UAV (the former, coarser mesh, as the test
    GAFs) with its wing-root loads."""
    from aeroservo.ase.aircraft import node_outputs as sensors
    from aeroservo.ase.aircraft import sensor_accelerations
    from aeroservo.ase.plants import AircraftPlants, aircraft_loads
    from conftest import TEST_K

    bases = {s: v[0] for s, v in uav_test_rfas.items()}
    rfas = {s: v[1] for s, v in uav_test_rfas.items()}
    loads = aircraft_loads(uav_coarse, bases, rfas, k=TEST_K, cache=aic_cache)
    return AircraftPlants(aircraft=uav_coarse, bases=bases, gafs={s: v[2] for s, v in
                                                           uav_test_rfas.items()},
                          rfas=rfas, k_max=max(TEST_K), rfa_kind="roger",
                          node_outputs=sensors(uav_coarse),
                          accelerations=sensor_accelerations(uav_coarse),
                          loads=loads)


def _response(sys, inputs: dict, outputs, f_hz: float) -> np.ndarray:
    s = 2j * np.pi * f_hz
    u = np.zeros(len(sys.inputs))
    for name, v in inputs.items():
        u[sys.input_index(name)] = v
    x = np.linalg.solve(s * np.eye(sys.n_states) - sys.A, sys.B @ u)
    idx = [sys.output_index(o) for o in outputs]
    return sys.C[idx] @ x + sys.D[idx] @ u


@pytest.mark.parametrize("config", ["connected", "disconnected"])
def test_loads_are_appended_rows_the_plant_unchanged_bit_for_bit(uav_plants, config):
    """The loads and accelerations are rows after the plant's own outputs, which are those of
    the plant without them bit for bit; closed by the actuator feedback separately, they are
    what the feedback of the whole plant gives (to round-off)."""
    import dataclasses

    from aeroservo.ase.loads import with_load_outputs

    bare = dataclasses.replace(uav_plants, loads={}, accelerations=())
    for build in (lambda p: p.asymmetric(25.0, config),
                  lambda p: p.half("symmetric", 25.0, config),
                  lambda p: p.half("antisymmetric", 25.0, config)):
        full, ref = build(uav_plants), build(bare)
        n = len(ref.outputs)
        assert full.outputs[:n] == ref.outputs and len(full.outputs) > n
        for f in ("A", "B"):
            assert np.array_equal(getattr(full, f), getattr(ref, f))
        assert np.array_equal(full.C[:n], ref.C) and np.array_equal(full.D[:n], ref.D)
    # the separate closure against the feedback of the plant with its load rows
    open_ = uav_plants._open_half("symmetric", 25.0)
    whole = with_load_outputs(open_, uav_plants.loads["symmetric"])
    k = uav_plants.aircraft.actuator("aileron").k_nominal - uav_plants.bases[
        "symmetric"].spring("aileron_actuator").stiffness
    closed = whole.feedback({("M_aileron", "delta_a_aileron"): -k})
    mine = uav_plants.half("symmetric", 25.0, "connected")
    for name in uav_plants.loads["symmetric"].output_names:
        i, j = closed.output_index(name), mine.output_index(name)
        scale = np.abs(closed.C[i]).max()
        np.testing.assert_allclose(mine.C[j], closed.C[i], rtol=0, atol=1e-10 * scale)
        np.testing.assert_allclose(mine.D[j], closed.D[i], rtol=0,
                                   atol=1e-10 * max(np.abs(closed.D[i]).max(), scale))


def test_uav_load_fit_error_and_outputs(uav_plants):
    """Both half models carry the MD and SF rows; the aerodynamic load rows (plant modal rows
    + residual fitted on the plant's lag states) are within 5 % of the tabulated rows."""
    for sym, loads in uav_plants.loads.items():
        assert loads.fit_error < 0.05, sym
        assert loads.output_names == tuple(f"root_{q}_{m}" for m in ("md", "sf")
                                           for q in ("shear", "bending", "torsion"))
    p = uav_plants.asymmetric(25.0, "connected")
    for name in uav_plants.load_outputs:
        assert name in p.outputs
    assert "acc_tz_roll_rate" in p.outputs and "acc_tz_roll_rate_left" not in p.outputs


@pytest.mark.parametrize("f_hz", [2.0, 3.8, 6.0])
def test_uav_symmetric_motion_equal_loads_antisymmetric_opposite(uav_plants, f_hz):
    """Equal right and left hinge moments (a symmetric motion) give equal right and left
    loads; opposite ones give opposite loads (left loads in mirrored axes); the symmetric
    stabilizer gives equal ones."""
    p = uav_plants.asymmetric(25.0, "connected")
    names = [n.removesuffix("_right") for n in uav_plants.load_outputs if n.endswith("right")]
    right = [f"{n}_right" for n in names]
    left = [f"{n}_left" for n in names]
    for inputs, sign in (({"M_aileron_right": 1.0, "M_aileron_left": 1.0}, 1.0),
                         ({"M_aileron_right": 1.0, "M_aileron_left": -1.0}, -1.0),
                         ({"stabilizer": 0.01}, 1.0)):
        r = _response(p, inputs, right, f_hz)
        lft = _response(p, inputs, left, f_hz)
        assert np.max(np.abs(r)) > 0
        np.testing.assert_allclose(lft, sign * r, rtol=1e-9, atol=1e-12 * np.max(np.abs(r)))
    # the right wing's loads from its own aileron alone: the sum of the two halves
    both = _response(p, {"M_aileron_right": 1.0}, right, f_hz)
    half = 0.5 * (_response(p, {"M_aileron_right": 1.0, "M_aileron_left": 1.0}, right, f_hz)
                  + _response(p, {"M_aileron_right": 1.0, "M_aileron_left": -1.0}, right,
                              f_hz))
    np.testing.assert_allclose(both, half, rtol=1e-9)


def test_uav_methods_agree_near_the_first_wing_bending(uav_plants):
    """At 3.8 Hz (the first symmetric wing bending, where the response is one mode) the two
    methods' root bending and torsion agree within 3 % for the stabilizer input; the shear
    within 15 % (the distributed lift on 17 modes; see the module notes)."""
    p = uav_plants.asymmetric(25.0, "connected")
    outs = [f"root_{q}_{m}_right" for m in ("md", "sf") for q in ("shear", "bending",
                                                                   "torsion")]
    y = _response(p, {"stabilizer": 1.0}, outs, 3.8)
    md, sf = y[:3], y[3:]
    rel = np.abs(md - sf) / np.abs(sf)
    assert rel[1] < 0.03 and rel[2] < 0.05 and rel[0] < 0.15, rel


@pytest.mark.slow
def test_uav_methods_converge_to_each_other_with_modes(uav_coarse, aic_cache):
    """The difference of the two methods' wing-root loads at 2 Hz, 25 m/s (connected
    aileron; inputs: a right hinge moment and the stabilizer), with 10, 17 and 30 modes per
    half model (Roger, 2 lags, TEST_K): measured, hinge moment: shear 18.5 %, 12.0 %, 4.2 %;
    bending 2.5 %, 0.91 %, 0.22 %; torsion 9.4 %, 0.86 %, 0.15 %; stabilizer: shear 24 %,
    15 %, 6.6 %; bending 4.7 %, 2.1 %, 0.69 %; torsion 17 %, 3.0 %, 0.34 %. The shear
    converges slowest (the distributed lift's residual is largest in shear)."""
    from aeroservo.ase.aircraft import node_outputs as sensors
    from aeroservo.ase.plants import AircraftPlants, aircraft_gafs, aircraft_loads
    from aeroservo.rfa import Constraints, Roger
    from conftest import TEST_K

    diffs = []
    for n in (10, 17, 30):
        bases = {s: uav_coarse.plant_basis(s, n) for s in ("symmetric", "antisymmetric")}
        gafs = aircraft_gafs(uav_coarse, bases=bases, k=TEST_K, cache=aic_cache)
        rfas = {s: Roger(n_lags=2).fit(g.k, g.Q, g.reference_length,
                                       constraints=Constraints(steady=True))
                for s, g in gafs.items()}
        loads = aircraft_loads(uav_coarse, bases, rfas, k=TEST_K, cache=aic_cache)
        p = AircraftPlants(aircraft=uav_coarse, bases=bases, gafs=gafs, rfas=rfas, k_max=2.0,
                           rfa_kind="roger", node_outputs=sensors(uav_coarse), loads=loads)
        sys = p.asymmetric(25.0, "connected")
        outs = [f"root_{q}_{m}_right" for m in ("md", "sf") for q in ("shear", "bending",
                                                                       "torsion")]
        row = []
        for u in ({"M_aileron_right": 1.0}, {"stabilizer": 1.0}):
            y = _response(sys, u, outs, 2.0)
            row.append(np.abs(y[:3] - y[3:]) / np.abs(y[3:]))
        diffs.append(np.array(row))
    diffs = np.array(diffs)  # (n, input, quantity)
    assert np.all(np.diff(diffs, axis=0) < 0), diffs
    assert np.all(diffs[-1][:, 0] < 0.08) and np.all(diffs[-1][:, 1:] < 0.01), diffs[-1]


@pytest.mark.parametrize("config", ["connected", "disconnected"])
def test_state_matrices_without_the_extra_rows_are_those_of_the_plants(uav_plants, config):
    """half_state_matrix / asymmetric_state_matrix (what the root loci use) skip the load and
    acceleration rows and give the plants' A bit for bit."""
    for sym in ("symmetric", "antisymmetric"):
        assert np.array_equal(uav_plants.half_state_matrix(sym, 25.0, config),
                              uav_plants.half(sym, 25.0, config).A)
    assert np.array_equal(uav_plants.asymmetric_state_matrix(25.0, config),
                          uav_plants.asymmetric(25.0, config).A)


def test_load_gafs_computed_once_and_reused(uav_coarse, aic_cache):
    """aircraft_plants computes the load stations' GAFs with the plants' GAFs (one AIC fetch)
    and plants built with reuse= take them; they are the GAFs aircraft_loads would compute
    on its own, bit for bit, and the load rows are the same."""
    from aeroservo.ase.plants import aircraft_plants, station_load_gafs
    from conftest import TEST_K

    base = aircraft_plants(uav_coarse, rfa=None, k=TEST_K, cache=aic_cache)
    assert set(base.load_gafs) == {"symmetric", "antisymmetric"}
    fresh = station_load_gafs(uav_coarse, base.bases, k=TEST_K, cache=aic_cache)
    for sym, g in fresh.items():
        assert g.rows == base.load_gafs[sym].rows
        assert np.array_equal(g.Q, base.load_gafs[sym].Q)
    # the GAFs' metadata: the first half model carries the AICs' time, the second is a hit
    assert base.gafs["antisymmetric"].info["cache_hit"]
    fit = aircraft_plants(uav_coarse, rfa="roger", k=TEST_K, cache=aic_cache, reuse=base)
    assert fit.load_gafs["symmetric"] is base.load_gafs["symmetric"]
    alone = aircraft_plants(uav_coarse, rfa="roger", k=TEST_K, cache=aic_cache)
    for sym in ("symmetric", "antisymmetric"):
        a, b = fit.loads[sym], alone.loads[sym]
        assert a.output_names == b.output_names
        assert a.fit_error == b.fit_error
        for f in ("A0", "A1", "A2", "D"):
            assert np.array_equal(getattr(a.aero, f), getattr(b.aero, f))
