"""The plant of Eq. (6), its actuator closures and the asymmetric assembly of Eq. (9)."""

from __future__ import annotations

import numpy as np
import pytest

from aeroservo.ase import ActuatorPort, NodeOutput, aeroelastic_plant, asymmetric_plant
from aeroservo.errors import ModelError

#: the UAV's actuator: spring "aileron_actuator", signals M_aileron / delta_a_aileron
ACT = "aileron_actuator"
NAME = "aileron"


def _sorted(ev: np.ndarray) -> np.ndarray:
    return np.sort_complex(np.round(ev, 10))


def _plant(uav_test_rfas, sym, **kw):
    basis, rfa, g = uav_test_rfas[sym]
    cols = tuple(c.removeprefix("control ") for c in g.cols[g.n_modes:])
    return aeroelastic_plant(basis, rfa, actuators=[ACT], actuator_labels=[NAME],
                             control_inputs=cols, hinge_moment_names=("aileron",), **kw)


def _k_nominal(uav) -> float:
    return uav.actuator(NAME).k_nominal


@pytest.mark.parametrize("sym", ["symmetric", "antisymmetric"])
def test_vanishing_air_gives_the_structural_modes_and_the_connected_actuator(
        uav, uav_test_rfas, sym):
    """At negligible density the plant's roots are +-i omega of the soft basis; closing the
    actuator loop with k_theta = 30 N m/rad (minus the soft 0.001 in the basis) gives the
    FM-cleaned nominal-stiffness frequencies (Eqs. 2-5) to round-off."""
    basis, _, _ = uav_test_rfas[sym]
    p = _plant(uav_test_rfas, sym, velocity=20.0, density=1e-12)

    def oscillatory_hz(ev: np.ndarray) -> np.ndarray:
        return np.sort(ev[ev.imag > 0.1].imag) / (2 * np.pi)  # rigid and lag roots excluded

    elastic = lambda f: np.sort(f[f > 0.1 / (2 * np.pi)])  # noqa: E731
    np.testing.assert_allclose(oscillatory_hz(p.eigenvalues()), elastic(basis.frequencies),
                               rtol=1e-7)
    assert basis.spring(ACT).stiffness == uav.actuator(NAME).k_free_play
    k = _k_nominal(uav) - basis.spring(ACT).stiffness
    closed = p.feedback({(f"M_{NAME}", f"delta_a_{NAME}"): -k})
    nominal = uav.fm_basis(sym).modal_model({ACT: _k_nominal(uav)}).frequencies
    np.testing.assert_allclose(oscillatory_hz(closed.eigenvalues()), elastic(nominal),
                               rtol=1e-7)


def test_asymmetric_eigenvalues_are_the_union_of_the_halves(uav, uav_test_rfas):
    kw = dict(velocity=25.0, density=1.225)
    sym = _plant(uav_test_rfas, "symmetric", **kw)
    anti = _plant(uav_test_rfas, "antisymmetric", **kw)
    bs, rs, _ = uav_test_rfas["symmetric"]
    ba, ra, _ = uav_test_rfas["antisymmetric"]
    asym = asymmetric_plant(sym, anti, actuators=[ActuatorPort(NAME, hinge_moment="aileron")],
                            plane_nodes=uav.plane_nodes)
    assert asym.inputs[:3] == (f"M_{NAME}_right", f"M_{NAME}_left", "stabilizer")
    assert asym.outputs[:4] == (f"delta_a_{NAME}_right", f"delta_a_{NAME}_left",
                                "HM_aileron_right", "HM_aileron_left")
    union = np.concatenate([sym.eigenvalues(), anti.eigenvalues()])
    ev = asym.eigenvalues()
    scale = np.abs(union).max()
    for lam in union:
        assert np.min(np.abs(ev - lam)) < 1e-9 * scale
    assert asym.n_states == 2 * (bs.n_modes + ba.n_modes) + rs.n_states + ra.n_states  # Eq. 12
    # both actuators connected alike: the union of the connected halves
    k = _k_nominal(uav) - bs.spring(ACT).stiffness
    closed = asym.feedback({(f"M_{NAME}_right", f"delta_a_{NAME}_right"): -k,
                            (f"M_{NAME}_left", f"delta_a_{NAME}_left"): -k})
    halves = np.concatenate([
        sym.feedback({(f"M_{NAME}", f"delta_a_{NAME}"): -k}).eigenvalues(),
        anti.feedback({(f"M_{NAME}", f"delta_a_{NAME}"): -k}).eigenvalues()])
    ev = closed.eigenvalues()
    for lam in halves:
        assert np.min(np.abs(ev - lam)) < 1e-8 * scale


def test_outputs_are_consistent(uav, uav_test_rfas):
    wing = next(sp for sp in uav.splines if sp.name == "wing")
    node = wing.nodes[-1]  # the wing tip
    outs = [NodeOutput(node, 3, "displacement"), NodeOutput(node, 3, "velocity"),
            NodeOutput(node, 3, "acceleration")]
    p = _plant(uav_test_rfas, "symmetric", velocity=25.0, density=1.225, node_outputs=outs)
    rng = np.random.default_rng(0)
    x = rng.standard_normal(p.n_states)
    u = rng.standard_normal(len(p.inputs))
    y = p.C @ x + p.D @ u
    xdot = p.A @ x + p.B @ u
    i_d, i_v, i_a = (p.output_index(o.label) for o in outs)
    assert y[i_v] == pytest.approx(p.C[i_d] @ xdot, rel=1e-12)
    assert y[i_a] == pytest.approx(p.C[i_v] @ xdot, rel=1e-10)
    assert p.output_index("HM_aileron") >= 0
    assert "stabilizer_rate" in p.inputs


def test_python_control_export_matches(uav_test_rfas):
    control = pytest.importorskip("control")
    p = _plant(uav_test_rfas, "antisymmetric", velocity=25.0, density=1.225)
    sys = p.to_control()
    assert isinstance(sys, control.StateSpace)
    assert list(sys.input_labels) == list(p.inputs)
    assert list(sys.output_labels) == list(p.outputs)
    np.testing.assert_array_equal(sys.A, p.A)


def test_bad_flight_condition_and_mismatch(uav_test_rfas):
    basis, rfa, _ = uav_test_rfas["antisymmetric"]
    with pytest.raises(ModelError, match=r"velocity -1\.0 m/s"):
        aeroelastic_plant(basis, rfa, velocity=-1.0, density=1.2)
    with pytest.raises(ModelError, match=r"density 0\.0"):
        aeroelastic_plant(basis, rfa, velocity=10.0, density=0.0)
    sym_basis, _, _ = uav_test_rfas["symmetric"]
    with pytest.raises(ModelError, match="mismatched modal bases"):
        aeroelastic_plant(basis, uav_test_rfas["symmetric"][1], velocity=10.0, density=1.2)
    with pytest.raises(ModelError, match="no spring named"):
        aeroelastic_plant(sym_basis, uav_test_rfas["symmetric"][1], velocity=10.0, density=1.2,
                          actuators=["nope"], control_inputs=("stabilizer",))


def test_speed_outside_the_rfa_range(uav_test_rfas):
    """Beyond the fitted k the plant warns; if even the lowest elastic mode is beyond it, the
    speed is outside the approximation's range: an error."""
    import warnings

    from aeroservo.errors import ExtrapolationWarning

    basis, rfa, _ = uav_test_rfas["antisymmetric"]
    with pytest.warns(ExtrapolationWarning, match="highest mode"):
        aeroelastic_plant(basis, rfa, velocity=10.0, density=1.2)  # 76 Hz at k = 14 > 2
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        aeroelastic_plant(basis, rfa, velocity=80.0, density=1.2)  # k <= 1.8
    with pytest.raises(ModelError, match="outside the RFA's reduced-frequency range"):
        aeroelastic_plant(basis, rfa, velocity=1e-3, density=1.2)
