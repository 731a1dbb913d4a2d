"""Control blocks: DC gains, poles, frequency responses, exports and bad input."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from aeroservo.control import (
    ACTUATOR_OMEGA,
    ACTUATOR_TAU,
    ACTUATOR_ZETA,
    ActuatorParameters,
    from_control,
    pi_controller,
    reference_model,
    third_order_actuator,
)
from aeroservo.errors import ModelError


def dc_gain(m):
    return m.D - m.C @ np.linalg.solve(m.A, m.B)


def test_actuator_dc_gain_poles_rate_output_and_names():
    w, z, tau = 50.0, 0.6, 0.02
    act = third_order_actuator("aileron_right", omega=w, zeta=z, tau=tau)  # a loop's side key
    assert act.inputs == ("delta_cmd_aileron_right",)
    assert act.outputs == ("delta_c_aileron_right", "delta_c_rate_aileron_right")
    np.testing.assert_allclose(dc_gain(act), [[1.0], [0.0]], atol=1e-14)
    wd = w * math.sqrt(1.0 - z * z)
    expected = np.array([-1.0 / tau, -z * w + 1j * wd, -z * w - 1j * wd])
    got = np.linalg.eigvals(act.A)
    np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(expected), rtol=1e-12)
    # the rate output is the time derivative of delta_c (no feedthrough: relative degree 3)
    np.testing.assert_allclose(act.C[1], act.C[0] @ act.A, atol=1e-12)
    assert np.all(act.D == 0.0)


def test_actuator_frequency_response_is_lag_times_second_order():
    act = third_order_actuator("left").to_control()
    for f in (0.3, 2.0, 8.0, 30.0):
        s = 2j * math.pi * f
        w, z, tau = ACTUATOR_OMEGA, ACTUATOR_ZETA, ACTUATOR_TAU
        expected = w * w / ((tau * s + 1.0) * (s * s + 2.0 * z * w * s + w * w))
        assert abs(complex(act(s)[0, 0]) - expected) < 1e-12


def test_default_actuator_bandwidth_is_the_documented_9_hz():
    act = third_order_actuator("right").to_control()
    f = np.linspace(1.0, 20.0, 19001)
    mag = np.abs(np.asarray(act(2j * np.pi * f))[0, 0])
    f3 = f[np.argmax(mag < 1.0 / math.sqrt(2.0))]
    assert 8.5 < f3 < 9.5
    p = ActuatorParameters()
    assert (p.omega, p.zeta, p.tau) == (ACTUATOR_OMEGA, ACTUATOR_ZETA, ACTUATOR_TAU)


def test_pi_controller_response_and_state():
    pi = pi_controller(0.4, 3.0)
    assert pi.inputs == ("p_error",) and pi.outputs == ("delta_cmd",)
    assert pi.states == ("pi_integral",)
    sys = pi.to_control()
    for w in (0.1, 1.0, 10.0):
        assert abs(complex(sys(1j * w)) - (0.4 + 3.0 / (1j * w))) < 1e-13
    # pure proportional: the integral state is not seen in the output
    p_only = pi_controller(2.0, 0.0)
    assert p_only.C[0, 0] == 0.0 and p_only.D[0, 0] == 2.0


def test_reference_model_dc_gain_poles_and_step():
    ref = reference_model()
    assert ref.outputs == ("p_ref", "p_ref_rate")
    np.testing.assert_allclose(dc_gain(ref), [[1.0], [0.0]], atol=1e-14)
    w, z = 5.0, 0.7
    expected = np.array([-z * w + 1j * w * math.sqrt(1 - z * z),
                         -z * w - 1j * w * math.sqrt(1 - z * z)])
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(ref.A)),
                               np.sort_complex(expected), rtol=1e-12)
    t = np.linspace(0.0, 4.0, 401)
    y = control.step_response(ref.select(outputs=["p_ref"]).to_control(), T=t).outputs
    y = np.asarray(y).reshape(-1)
    # overshoot of a second-order system: exp(-pi z / sqrt(1 - z^2))
    assert y.max() - 1.0 == pytest.approx(math.exp(-math.pi * z / math.sqrt(1 - z * z)),
                                          rel=1e-3)


def test_from_control_round_trip_and_exports():
    act = third_order_actuator("right")
    sys = act.to_control()
    assert isinstance(sys, control.StateSpace)
    assert list(sys.input_labels) == list(act.inputs)
    back = from_control(sys)
    for name in ("A", "B", "C", "D"):
        np.testing.assert_array_equal(getattr(back, name), getattr(act, name))
    assert back.states == act.states and back.outputs == act.outputs
    with pytest.raises(ModelError, match="discrete-time"):
        from_control(control.ss(0.5, 1.0, 1.0, 0.0, dt=0.1))
    with pytest.raises(ModelError, match=r"control\.StateSpace"):
        from_control(act)


@pytest.mark.parametrize(("build", "message"), [
    (lambda: third_order_actuator("right", omega=-1.0), "omega"),
    (lambda: third_order_actuator("right", zeta=0.0), "zeta"),
    (lambda: third_order_actuator("right", tau=math.nan), "tau"),
    (lambda: third_order_actuator(""), "name"),
    (lambda: pi_controller(1.0, -0.5), "ki"),
    (lambda: pi_controller(0.0, 0.0), "both zero"),
    (lambda: pi_controller("1", 1.0), "kp"),
    (lambda: reference_model(omega=0.0), "omega"),
    (lambda: reference_model(zeta=-0.7), "zeta"),
    (lambda: ActuatorParameters(tau=-0.01), "tau"),
])
def test_bad_block_input_names_the_item(build, message):
    with pytest.raises(ModelError, match=message):
        build()
