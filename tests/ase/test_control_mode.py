"""Control-mode inputs (rigid surface rotation, Q_hc and M_hc) against direct forces (Sec. III)."""

from __future__ import annotations

import numpy as np
import pytest

from aeroservo.aero.gaf import generalized_aero_forces
from aeroservo.ase import aeroelastic_plant
from aeroservo.ase.control_mode import (
    control_mode_shape,
    frequency_response,
    modal_inertia_coupling,
)
from aeroservo.errors import ModelError
from aeroservo.rfa import RFA, Roger
from aeroservo.structure.assembly import assemble
from aeroservo.structure.modes import ModalBasis
from aeroservo.studies.control_mode import compare_control_mode_direct_force

K = (0.0, 0.1, 0.3, 0.6, 1.0, 2.0)
STIFFNESS = (30.0, 3.0e3, 3.0e5)
#: the UAV's actuator spring
ACT = "aileron_actuator"


def _aileron_nodes(uav) -> tuple[int, ...]:
    """The aileron's hinge-line nodes: those of the spline of the aileron surface."""
    surface = uav.actuator("aileron").surface
    return next(sp for sp in uav.splines if sp.control == surface).nodes


@pytest.fixture(scope="module")
def comparison(uav_coarse, aic_cache):
    # Roger with 4 fixed lags: the same lag roots for both bases' fits (see the test below).
    # The two input formulations compared on the coarser mesh (the session's shared cache
    # holds its AICs at these k): an identity of the method, not a number of the built-in UAV
    return compare_control_mode_direct_force(uav_coarse, "antisymmetric", 25.0, STIFFNESS, k=K,
                                             rfa_method=Roger(n_lags=4), cache=aic_cache)


def test_control_mode_shape_is_a_rigid_rotation_about_the_hinge(uav):
    model = uav.half("antisymmetric", "soft")
    aileron_nodes = _aileron_nodes(uav)
    h0 = np.array([0.45, 2.0, 0.0])
    axis = np.array([0.3, 1.0, 0.2])
    phi = control_mode_shape(model, aileron_nodes, h0, 2.0 * axis)
    a = axis / np.linalg.norm(axis)
    xyz = model.coordinates
    for node in model.nodes:
        i = model.node_index(node.id)
        u, th = phi[6 * i : 6 * i + 3], phi[6 * i + 3 : 6 * i + 6]
        if node.id in aileron_nodes:
            np.testing.assert_allclose(th, a, atol=1e-15)
            np.testing.assert_allclose(u, np.cross(a, xyz[i] - h0), atol=1e-15)
            # a point on the hinge line does not move
            np.testing.assert_allclose(np.cross(th, h0 + 0.7 * a - h0), 0.0, atol=1e-15)
        else:
            assert not np.any(phi[6 * i : 6 * i + 6])
    # the UAV aileron nodes lie on the hinge line (y axis): pure ry = 1
    grid_h0, grid_axis = uav.aero.grid().hinges["aileron"]
    phi = control_mode_shape(model, aileron_nodes, grid_h0, grid_axis)
    for nid in aileron_nodes:
        i = model.node_index(nid)
        np.testing.assert_allclose(phi[6 * i : 6 * i + 6], [0, 0, 0, 0, 1, 0], atol=1e-15)
    with pytest.raises(ModelError):
        control_mode_shape(model, aileron_nodes, h0, (0.0, 0.0, 0.0))


def test_modal_inertia_coupling_is_the_mass_product(uav):
    from aeroservo.models.uav import UAVParameters

    params = UAVParameters()  # what build_uav() builds the session's UAV from
    model = uav.half("antisymmetric", "soft")
    basis = uav.fm_basis("antisymmetric").modal_model({ACT: 1e9})
    h0, axis = uav.aero.grid().hinges["aileron"]
    phi = control_mode_shape(model, _aileron_nodes(uav), h0, axis)
    m_hc = modal_inertia_coupling(model, basis, phi)
    mgg = assemble(model)[1].toarray()
    np.testing.assert_allclose(m_hc, basis.shapes.T @ mgg @ phi, rtol=1e-12, atol=1e-15)
    # the control mode's own generalized mass is the aileron's hinge inertia (half model:
    # the right aileron), 0.0075 kg m^2/m over 1 m of span
    np.testing.assert_allclose(phi @ mgg @ phi, params.aileron_hinge_inertia
                               * (params.semispan - params.aileron_start), rtol=1e-6)


def test_control_column_is_the_gaf_of_the_control_mode_shape(uav_coarse, aic_cache):
    """Q_hc from the box-level control mode equals the GAF of the structural control mode
    through the aileron spline: the two sign conventions (trailing edge down) agree (on the
    coarser mesh)."""
    uav = uav_coarse
    sym = "antisymmetric"
    model = uav.half(sym, "soft")
    basis = uav.fm_basis(sym).modal_model({ACT: 1e9})
    h0, axis = uav.aero.grid().hinges["aileron"]
    phi = control_mode_shape(model, _aileron_nodes(uav), h0, axis)
    as_mode = ModalBasis(np.array([1.0]), phi[:, None], np.eye(1), np.eye(1), basis.node_ids)
    g_mode = generalized_aero_forces(uav.aero, uav.splines, model, as_mode, sym, mach=0.0, k=K,
                                     cache=aic_cache)
    g_col = generalized_aero_forces(uav.aero, uav.splines, model, as_mode, sym, mach=0.0, k=K,
                                    control_columns=("aileron",), cache=aic_cache)
    np.testing.assert_allclose(g_col.Q[:, :, 1], g_mode.Q[:, :, 0], rtol=1e-9,
                               atol=1e-12 * np.abs(g_mode.Q).max())


def _zero_rfa(n_cols: int) -> RFA:
    z = np.zeros((1, n_cols))
    return RFA(A0=z, A1=z, A2=z, D=np.zeros((1, 1)), E=np.zeros((1, n_cols)),
               R=-np.eye(1), k=np.array([0.0, 1.0]), reference_length=0.3)


def test_control_inertia_enters_as_minus_mhc_times_the_acceleration():
    """One mode, no air: m xi'' + k xi = -M_hc c'', so xi / c = M_hc w^2 / (k - m w^2)."""
    m, k, m_hc = 2.0, 50.0, 0.3
    basis = ModalBasis(np.array([k / m]), np.ones((6, 1)), np.array([[m]]), np.array([[k]]),
                       (1,))
    kw = dict(velocity=20.0, density=1e-12, control_inputs=("c",), k_max=10.0)
    plain = aeroelastic_plant(basis, _zero_rfa(2), **kw)
    p = aeroelastic_plant(basis, _zero_rfa(2), control_inertia={"c": np.array([m_hc])}, **kw)
    j = p.input_index("c_acc")
    np.testing.assert_allclose(p.B[1, j] - plain.B[1, j], -m_hc / m, rtol=1e-12)
    np.testing.assert_array_equal(np.delete(p.B, j, axis=1), np.delete(plain.B, j, axis=1))
    np.testing.assert_array_equal(p.A, plain.A)
    f = np.array([0.3, 1.0, 2.5])
    w = 2 * np.pi * f
    h = frequency_response(p.select(inputs=["c_acc"], outputs=["xi_1"]), f)[:, 0, 0]
    np.testing.assert_allclose(h * (1j * w) ** 2, m_hc * w**2 / (k - m * w**2), rtol=1e-9)
    with pytest.raises(ModelError):
        aeroelastic_plant(basis, _zero_rfa(2), control_inertia={"d": np.array([m_hc])}, **kw)
    with pytest.raises(ModelError):
        aeroelastic_plant(basis, _zero_rfa(2), control_inertia={"c": np.ones(2)}, **kw)


def test_direct_force_converges_to_the_control_mode_as_the_actuator_stiffens(comparison):
    """delta_c -> (wing-tip tz, hinge rotation), 0.5-20 Hz at 25 m/s, antisymmetric half model.

    Measured relative L2 differences (largest over the two outputs): 2.09 at 30 N m/rad
    (the nominal actuator: the aileron mode near 9.6 Hz amplifies delta_a 3.3 times),
    1.16e-2 at 3e3 and 2.6e-4 at 3e5 N m/rad. The hinge rotation converges as 1/k (the
    spring's deflection under the hinge moment); the tip displacement levels off at ~2.6e-4,
    the difference between the two separate rational approximations and bases. (With
    independently optimized lag roots per fit, ``rfa_methods()["roger"]``, that floor is
    0.8 %.)"""
    rd = comparison.relative_difference
    assert comparison.direct_force.shape == (3, 2, comparison.frequencies_hz.size)
    assert np.all(np.diff(rd) < 0)
    assert rd[0] > 1.0  # the paper's point: markedly different at the nominal stiffness
    assert rd[-1] < 2e-3
    # near the aileron mode the nominal actuator lets the surface overshoot its command
    i = int(np.argmin(np.abs(comparison.frequencies_hz - 9.6)))
    assert abs(comparison.direct_force[0, 1, i]) > 2.0
    np.testing.assert_allclose(np.abs(comparison.control_mode[0, 1]), 1.0, atol=1e-4)
    # hinge-rotation difference ~ 1/k
    by = comparison.relative_difference_by_output[:, 1]
    np.testing.assert_allclose(by[1] / by[2], 100.0, rtol=0.05)


def test_vacuum_responses_agree_for_a_stiff_actuator(uav, aic_cache):
    """Without air the comparison isolates the inertial coupling M_hc. Measured: 3.0e-3 at
    3e5 and 3.0e-4 at 3e6 N m/rad (converging as 1/k); with M_hc dropped the difference is
    ~2e8 (the free aircraft's rigid response is then wrong), with its sign flipped 2.0."""
    r = compare_control_mode_direct_force(uav, "antisymmetric", 25.0, (3.0e5, 3.0e6), k=K,
                                          rfa_method=Roger(n_lags=4), cache=aic_cache,
                                          density=1e-9)
    rd = r.relative_difference
    assert rd[0] < 1e-2
    assert rd[1] < 1e-3
    np.testing.assert_allclose(rd[0] / rd[1], 10.0, rtol=0.1)
