"""The roll-rate loop of Fig. 5: signals, sign conventions, the connected loop against the
free-play loop closed by the spring, python-control's time response against
aeroservo.nonlinear.simulate, exports, bad input."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
from control_helpers import K_THETA, toy_plant

from aeroservo.control import (
    ActuatorParameters,
    actuated_plant,
    loop_transfer,
    roll_rate_loop,
    third_order_actuator,
)
from aeroservo.errors import ModelError
from aeroservo.nonlinear import FreePlay, simulate

GAINS = {"kp": 0.05, "ki": 0.5}


@pytest.fixture(scope="module")
def toy():
    return toy_plant()


def spring_gains(k):
    """M = -k (delta_a - delta_c) on both sides, as StateSpaceModel.feedback gains."""
    g = {}
    for s in ("right", "left"):
        g[(f"M_aileron_{s}", f"delta_a_aileron_{s}")] = -k
        g[(f"M_aileron_{s}", f"delta_c_aileron_{s}")] = k
    return g


def control_response(model, t, u_by_name):
    """python-control's forced_response of a StateSpaceModel, inputs by name."""
    u = np.zeros((len(model.inputs), t.size))
    for name, values in u_by_name.items():
        u[model.input_index(name)] = values
    res = control.forced_response(model.to_control(), T=t, U=u)
    return np.asarray(res.outputs)


def rel_err(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def test_loop_signals(toy):
    loop = roll_rate_loop(toy, k_theta=K_THETA, **GAINS)
    for name in ("p_cmd", "delta_cmd_anti", "M_aileron_right", "M_aileron_left", "stabilizer"):
        loop.input_index(name)
    for name in ("p_ref", "roll_rate", "p_error", "delta_cmd", "delta_c_aileron_right",
                 "delta_c_aileron_left", "delta_a_aileron_right", "delta_a_aileron_left",
                 "delta_s_aileron_right", "delta_s_aileron_left", "HM_aileron_right",
                 "HM_aileron_left", "h"):
        loop.output_index(name)
    assert loop.n_states == toy.n_states + 2 * 3 + 2 + 1
    assert loop.info["kp"] == GAINS["kp"] and loop.info["free_play"] is False
    # the free-play elements may read delta_a and delta_c: no feedthrough from M to them
    fp = roll_rate_loop(toy, k_theta=K_THETA, free_play=True, **GAINS)
    for s in ("right", "left"):
        for y in (f"delta_a_aileron_{s}", f"delta_c_aileron_{s}"):
            for u in ("M_aileron_right", "M_aileron_left"):
                assert fp.D[fp.output_index(y), fp.input_index(u)] == 0.0


def test_positive_roll_command_gives_positive_roll_rate_and_opposite_ailerons(toy):
    loop = roll_rate_loop(toy, k_theta=K_THETA, **GAINS)
    t = np.linspace(0.0, 6.0, 1201)
    y = control_response(loop, t, {"p_cmd": np.ones_like(t)})
    get = {name: y[loop.output_index(name)] for name in loop.outputs}
    assert get["roll_rate"][-1] == pytest.approx(1.0, abs=0.02)
    assert get["delta_cmd"][-1] > 0.0 and get["delta_c_aileron_right"][-1] > 0.0
    scale = np.max(np.abs(get["delta_c_aileron_right"]))
    np.testing.assert_allclose(get["delta_c_aileron_left"], -get["delta_c_aileron_right"],
                               atol=1e-12 * scale)
    np.testing.assert_allclose(get["delta_a_aileron_left"], -get["delta_a_aileron_right"],
                               atol=1e-10 * scale)
    np.testing.assert_allclose(get["p_error"], get["p_ref"] - get["roll_rate"], atol=1e-12)
    # the antisymmetric loop does not excite the symmetric mode
    assert np.max(np.abs(get["h"])) < 1e-10


def test_open_loop_variant_drives_right_plus_left_minus(toy):
    sys = actuated_plant(toy, k_theta=K_THETA)
    assert "p_cmd" not in sys.inputs and "p_ref" not in sys.outputs
    j = sys.input_index("delta_cmd_anti")
    # DC of the actuator outputs (their states are not coupled back to the plant)
    t = np.linspace(0.0, 2.0, 2001)
    y = control_response(sys, t, {"delta_cmd_anti": np.full(t.size, 0.01)})
    assert y[sys.output_index("delta_c_aileron_right"), -1] == pytest.approx(0.01, rel=1e-6)
    assert y[sys.output_index("delta_c_aileron_left"), -1] == pytest.approx(-0.01, rel=1e-6)
    assert np.all(y[sys.output_index("delta_cmd")] == 0.01)
    assert y[sys.output_index("roll_rate"), -1] > 0.0
    assert j == 0


def test_loop_transfer_is_actuator_times_connected_plant(toy):
    g = loop_transfer(toy, k_theta=K_THETA).to_control()
    act = third_order_actuator("x").select(outputs=["delta_c_x"]).to_control()
    conn = toy.feedback({("M_aileron_right", "delta_a_aileron_right"): -K_THETA,
                         ("M_aileron_left", "delta_a_aileron_left"): -K_THETA})
    b = K_THETA * (conn.B[:, 0] - conn.B[:, 1])  # M = k delta_c: right +, left -
    c = conn.C[conn.output_index("roll_rate")]
    for w in (0.05, 1.0, 10.0, 59.0, 300.0):
        s = 1j * w
        plant = c @ np.linalg.solve(s * np.eye(conn.n_states) - conn.A, b)
        expected = complex(act(s)) * plant
        assert abs(complex(g(s)) - expected) < 1e-10 * abs(expected)


def test_connected_loop_equals_free_play_loop_closed_by_the_spring(toy):
    act = ActuatorParameters(omega=40.0, zeta=0.5, tau=0.015)
    conn = roll_rate_loop(toy, k_theta=K_THETA, actuator=act, **GAINS)
    fp = roll_rate_loop(toy, k_theta=K_THETA, actuator=act, free_play=True, **GAINS)
    closed = fp.feedback(spring_gains(K_THETA))
    assert closed.states == conn.states and closed.inputs == conn.inputs
    assert closed.outputs == conn.outputs
    for name in ("A", "B", "C", "D"):
        x, y = getattr(closed, name), getattr(conn, name)
        assert np.max(np.abs(x - y)) <= 1e-12 * max(np.max(np.abs(y)), 1.0), name
    # and the open-loop variant likewise
    o1 = actuated_plant(toy, k_theta=K_THETA, actuator=act)
    o2 = actuated_plant(toy, k_theta=K_THETA, actuator=act, free_play=True)
    np.testing.assert_allclose(o2.feedback(spring_gains(K_THETA)).A, o1.A, rtol=0,
                               atol=1e-12 * np.max(np.abs(o1.A)))


def test_control_forced_response_matches_simulate_to_1e8(toy):
    loop = roll_rate_loop(toy, k_theta=K_THETA, **GAINS)
    t = np.linspace(0.0, 5.0, 2001)
    cmd = 0.3 + 0.7 * np.sin(1.3 * t)  # step at t = 0 plus a sine, linear between samples
    ref = control_response(loop, t, {"p_cmd": cmd, "delta_cmd_anti": 0.01 * t})
    ours = simulate(loop, t, inputs={"p_cmd": (t, cmd), "delta_cmd_anti": (t, 0.01 * t)})
    assert ours.ok
    for i, name in enumerate(loop.outputs):
        scale = max(np.max(np.abs(ref[i])), 1e-3)
        assert np.max(np.abs(ours[name] - ref[i])) < 1e-8 * scale, name


def test_free_play_loop_with_zero_gap_elements_is_the_connected_loop(toy):
    conn = roll_rate_loop(toy, k_theta=K_THETA, **GAINS)
    fp = roll_rate_loop(toy, k_theta=K_THETA, free_play=True, **GAINS)
    els = [FreePlay(f"delta_a_aileron_{s}", f"M_aileron_{s}", K_THETA, 0.0,
                    command=f"delta_c_aileron_{s}")
           for s in ("right", "left")]
    t = np.linspace(0.0, 3.0, 1501)
    a = simulate(fp, t, elements=els, inputs={"p_cmd": 1.0}, outputs=["roll_rate"])
    b = simulate(conn, t, inputs={"p_cmd": 1.0}, outputs=["roll_rate"])
    assert rel_err(a.y, b.y) < 1e-9
    # with a gap the elements switch, and the loop still follows the command
    gap = math.radians(0.5)
    els = [FreePlay(f"delta_a_aileron_{s}", f"M_aileron_{s}", K_THETA, gap,
                    command=f"delta_c_aileron_{s}")
           for s in ("right", "left")]
    c = simulate(fp, t, elements=els, inputs={"p_cmd": 1.0}, outputs=["roll_rate"])
    assert c.ok and len(c.events) > 0
    assert not np.allclose(c.y, b.y, atol=1e-6)


def test_exports_to_control_statespace(toy):
    loop = roll_rate_loop(toy, k_theta=K_THETA, **GAINS)
    sys = loop.to_control()
    assert isinstance(sys, control.StateSpace)
    assert list(sys.output_labels) == list(loop.outputs)
    assert list(sys.state_labels) == list(loop.states)
    pole_ct = np.sort_complex(control.poles(sys))
    np.testing.assert_allclose(pole_ct, np.sort_complex(np.linalg.eigvals(loop.A)),
                               rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"k_theta": -1.0}, "k_theta"),
    ({"k_theta": "30"}, "k_theta"),
    ({"free_play": "yes"}, "free_play"),
    ({"actuator": {"omega": 60.0}}, "ActuatorParameters"),
    ({"kp": 0.0, "ki": 0.0}, "both zero"),
    ({"roll_rate": "p_body"}, "p_body"),
])
def test_bad_loop_input_names_the_item(toy, kwargs, message):
    args = {"k_theta": K_THETA, **GAINS, **kwargs}
    with pytest.raises(ModelError, match=message):
        roll_rate_loop(toy, **args)


def test_bad_plant_is_refused():
    plant = toy_plant()
    with pytest.raises(ModelError, match="M_aileron_right"):
        roll_rate_loop(plant.select(inputs=["M_aileron_left", "stabilizer"]), k_theta=K_THETA,
                       **GAINS)
    with pytest.raises(ModelError, match="delta_a_aileron_left"):
        actuated_plant(plant.select(outputs=["delta_a_aileron_right", "roll_rate"]),
                       k_theta=K_THETA)
    with pytest.raises(ModelError, match="StateSpaceModel"):
        roll_rate_loop(plant.to_control(), k_theta=K_THETA, **GAINS)
