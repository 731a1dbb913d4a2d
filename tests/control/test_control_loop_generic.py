"""The generic control loop (controllers as data): several actuators, command channels mixing
into actuator commands, a python-control block from a plant output, free play per actuator.
Checked against the open-loop frequency response (closed loop = G / (1 - K G)) and against
the paper's roll-rate loop, which is one instance."""

from __future__ import annotations

import control
import numpy as np
import pytest

from aeroservo.ase.statespace import StateSpaceModel
from aeroservo.control.loop import (
    ActuatorLoop,
    ActuatorParameters,
    CommandChannel,
    Controller,
    control_loop,
    roll_rate_loop,
)
from aeroservo.errors import ModelError

KEYS = ("aileron_right", "aileron_left", "elevator_right", "elevator_left", "rudder")


def _plant(seed: int = 3) -> StateSpaceModel:
    """A stable random plant with the signal names of an asymmetric aircraft plant of two
    mirrored actuators and one in the plane, and roll- and pitch-rate sensors."""
    rng = np.random.default_rng(seed)
    n = 12
    a = rng.normal(size=(n, n))
    a -= (np.max(np.linalg.eigvals(a).real) + 1.0) * np.eye(n)
    b = rng.normal(size=(n, len(KEYS)))
    c = rng.normal(size=(len(KEYS) + 2, n))
    d = np.zeros((len(KEYS) + 2, len(KEYS)))
    return StateSpaceModel(a, b, c, d, states=[f"x{i}" for i in range(n)],
                           inputs=[f"M_{k}" for k in KEYS],
                           outputs=[f"delta_a_{k}" for k in KEYS] + ["roll_rate",
                                                                     "pitch_rate"],
                           name="toy")


def _actuators():
    dyn = ActuatorParameters(omega=40.0, zeta=0.6, tau=0.01)
    return [ActuatorLoop("aileron", 30.0, True), ActuatorLoop("elevator", 20.0, True, dyn),
            ActuatorLoop("rudder", 50.0, False)]


def _response(sys: StateSpaceModel, u: str, y: str, s: complex) -> complex:
    i, j = sys.output_index(y), sys.input_index(u)
    n = sys.A.shape[0]
    return complex(sys.C[i] @ np.linalg.solve(s * np.eye(n) - sys.A, sys.B[:, j]) + sys.D[i, j])


def test_closed_loop_equals_open_loop_feedback_formula():
    plant = _plant()
    pitch = CommandChannel("pitch_cmd", {"elevator_right": 1.0, "elevator_left": 1.0},
                           external="pitch_ext")
    roll = CommandChannel("roll_cmd", {"aileron_right": 1.0, "aileron_left": -1.0},
                          external="roll_ext")
    open_loop = control_loop(plant, actuators=_actuators(), channels=[pitch, roll])
    # a lead-lag from the pitch-rate sensor, as a python-control system
    k = control.ss(control.tf([0.3, 1.2], [0.05, 1.0]), inputs=["pitch_rate"],
                   outputs=["pitch_cmd"], name="pitch_damper")
    closed = control_loop(plant, actuators=_actuators(), channels=[pitch, roll],
                          controller=Controller(k))
    kk = control.tf([0.3, 1.2], [0.05, 1.0])
    for w in (0.3, 2.0, 11.0):
        s = 1j * w
        g = _response(open_loop, "pitch_ext", "pitch_rate", s)
        kv = complex(kk(s))
        assert _response(closed, "pitch_ext", "pitch_rate", s) == pytest.approx(
            g / (1.0 - kv * g), rel=1e-9)
        # the roll channel's external command, through the pitch loop
        g_rp = _response(open_loop, "roll_ext", "pitch_rate", s)
        g_rr = _response(open_loop, "roll_ext", "roll_rate", s)
        g_pr = _response(open_loop, "pitch_ext", "roll_rate", s)
        expect = g_rr + g_pr * kv * g_rp / (1.0 - kv * g)
        assert _response(closed, "roll_ext", "roll_rate", s) == pytest.approx(expect, rel=1e-9)


def test_actuator_commands_follow_the_channel_mix_at_steady_state():
    plant = _plant()
    ch = CommandChannel("c", {"elevator_right": 2.0, "aileron_left": -0.5, "rudder": 1.0},
                        external="c_ext")
    sys = control_loop(plant, actuators=_actuators(), channels=[ch])
    # the actuators have unit DC gain: delta_c = mix * command
    for key, gain in (("elevator_right", 2.0), ("aileron_left", -0.5), ("rudder", 1.0),
                      ("aileron_right", 0.0)):
        assert _response(sys, "c_ext", f"delta_c_{key}", 1e-9j).real == pytest.approx(
            gain, abs=1e-7)
    assert set(sys.outputs) >= {f"delta_s_{k}" for k in KEYS}


def test_free_play_leaves_only_the_named_actuators_open():
    plant = _plant()
    ch = CommandChannel("c", {"aileron_right": 1.0}, external="c_ext")
    sys = control_loop(plant, actuators=_actuators(), channels=[ch], free_play=["elevator"])
    linear = control_loop(plant, actuators=_actuators(), channels=[ch])
    # closing the elevator's springs, M = -k delta_s (Eq. 10), turns the one into the other
    a = sys.A.copy()
    for key in ("elevator_right", "elevator_left"):
        j, i = sys.input_index(f"M_{key}"), sys.output_index(f"delta_s_{key}")
        assert not np.any(sys.D[i])
        a -= 20.0 * np.outer(sys.B[:, j], sys.C[i])
    np.testing.assert_allclose(a, linear.A, rtol=0, atol=1e-12 * np.abs(linear.A).max())
    assert not np.allclose(sys.A, linear.A)
    with pytest.raises(ModelError, match="unknown actuator"):
        control_loop(plant, actuators=_actuators(), channels=[ch], free_play=["flap"])


def test_roll_rate_loop_is_an_instance_of_the_generic_loop():
    plant = _plant()
    ref = roll_rate_loop(plant, k_theta=30.0, kp=0.3, ki=1.0)
    assert ref.inputs[:2] == ("p_cmd", "delta_cmd_anti")
    assert "delta_s_aileron_right" in ref.outputs and "delta_c_aileron_left" in ref.outputs
    # the same loop built from its parts by hand
    from aeroservo.control.loop import roll_controller

    hand = control_loop(plant, actuators=[ActuatorLoop("aileron", 30.0)],
                        channels=[CommandChannel("delta_cmd", {"aileron_right": 1.0,
                                                               "aileron_left": -1.0},
                                                 external="delta_cmd_anti")],
                        controller=roll_controller(0.3, 1.0))
    np.testing.assert_array_equal(ref.A, hand.A)
    np.testing.assert_array_equal(ref.B, hand.B)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"channels": [CommandChannel("c", {"flap_right": 1.0})]}, "unknown actuator side"),
    ({"controller": Controller(control.ss([], [], [], [[1.0]], inputs=["yaw_rate"],
                                          outputs=["c"]))}, "yaw_rate"),
    ({"controller": Controller(control.ss([], [], [], [[1.0]], inputs=["roll_rate"],
                                          outputs=["d"]))}, "not a command channel"),
])
def test_bad_loop_descriptions_name_the_item(kwargs, match):
    args = {"actuators": _actuators(),
            "channels": [CommandChannel("c", {"aileron_right": 1.0}, external="c_ext")]}
    args.update(kwargs)
    with pytest.raises(ModelError, match=match):
        control_loop(_plant(), **args)
