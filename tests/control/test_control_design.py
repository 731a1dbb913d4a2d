"""PI design: margins met, objective consistent with the time response, monotone in the
requirements, infeasible requirements, step metrics, bad input; the UAV at 25 m/s (slow)."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
from control_helpers import K_THETA, toy_plant, uav_plant_25

from aeroservo.ase.statespace import StateSpaceModel
from aeroservo.control import (
    design_pi,
    loop_margins,
    loop_transfer,
    pi_controller,
    roll_rate_loop,
    step_metrics,
)
from aeroservo.errors import ModelError, SolverError
from aeroservo.nonlinear import simulate

KP = tuple(np.geomspace(1e-3, 1.0, 25))
KI = tuple(np.geomspace(1e-2, 10.0, 25))


@pytest.fixture(scope="module")
def toy():
    return toy_plant()


@pytest.fixture(scope="module")
def toy_design(toy):
    return design_pi(toy, k_theta=K_THETA, kp_values=KP, ki_values=KI)


def test_toy_design_meets_the_margins_exactly(toy, toy_design):
    d = toy_design
    assert d.margins.meets(6.0, 45.0)
    assert d.kp in KP and d.ki in KI
    # recomputed independently of the search
    m = loop_margins(loop_transfer(toy, k_theta=K_THETA), pi_controller(d.kp, d.ki))
    assert m.gain_margin_db == pytest.approx(d.margins.gain_margin_db, rel=1e-9)
    assert m.phase_margin_deg == pytest.approx(d.margins.phase_margin_deg, rel=1e-9)
    assert m.gain_margin_db >= 6.0 and m.phase_margin_deg >= 45.0
    assert d.fixed_unstable and d.fixed_unstable[0].real == pytest.approx(0.05)
    assert d.closed_loop_max_real == pytest.approx(0.05) and d.loop_max_real < 0.0
    assert 1 <= d.checked <= d.margin_candidates <= d.candidates == len(KP) * len(KI)


def test_objective_is_the_time_domain_tracking_ise(toy, toy_design):
    """Parseval's J equals the integral of (p_ref - p)^2 of the simulated step response."""
    d = toy_design
    loop = roll_rate_loop(toy, k_theta=K_THETA, kp=d.kp, ki=d.ki)
    t_end = 40.0
    s = step_metrics(loop, t_end=t_end, n_points=40001)
    assert s.tracking_rms**2 * t_end == pytest.approx(d.tracking_ise, rel=2e-3)


def test_looser_requirements_do_not_worsen_the_objective(toy, toy_design):
    loose = design_pi(toy, k_theta=K_THETA, kp_values=KP, ki_values=KI, phase_margin_deg=30.0,
                      gain_margin_db=4.0)
    assert loose.margins.meets(4.0, 30.0)
    assert loose.tracking_ise <= toy_design.tracking_ise
    assert loose.margin_candidates >= toy_design.margin_candidates


def test_infeasible_requirements_raise(toy):
    with pytest.raises(SolverError, match="60"):
        design_pi(toy, k_theta=K_THETA, kp_values=KP[:3], ki_values=KI[:3],
                  gain_margin_db=60.0)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"gain_margin_db": -6.0}, "gain_margin_db"),
    ({"phase_margin_deg": 180.0}, "phase_margin_deg"),
    ({"kp_values": ()}, "kp_values"),
    ({"kp_values": (0.1, -0.2)}, r"kp_values\[1\]"),
    ({"ki_values": (0.1, math.inf)}, r"ki_values\[1\]"),
    ({"reference_omega": 0.0}, "reference_omega"),
    ({"k_theta": -30.0}, "k_theta"),
])
def test_bad_design_input(toy, kwargs, message):
    args = {"k_theta": K_THETA, **kwargs}
    with pytest.raises(ModelError, match=message):
        design_pi(toy, **args)


def test_step_metrics_of_a_first_order_loop():
    """p' = -2 (p - p_cmd), p_ref = p_cmd: p = 1 - exp(-2t): settling to 5 % at ln(20)/2,
    tracking RMS sqrt((1 - exp(-4T)) / (4T))."""
    loop = StateSpaceModel([[-2.0]], [[2.0]], [[1.0], [0.0]], [[0.0], [1.0]], ["p"],
                           ["p_cmd"], ["roll_rate", "p_ref"])
    t_end = 5.0
    s = step_metrics(loop, t_end=t_end, n_points=50001)
    assert s.settling_time == pytest.approx(math.log(20.0) / 2.0, abs=2e-4)
    assert s.tracking_rms == pytest.approx(math.sqrt((1 - math.exp(-4 * t_end)) / (4 * t_end)),
                                           rel=1e-6)
    assert s.overshoot < 0.0
    slow = step_metrics(loop, t_end=1.0)
    assert slow.settling_time == math.inf
    with pytest.raises(ModelError, match="amplitude"):
        step_metrics(loop, amplitude=0.0)
    with pytest.raises(ModelError, match="n_points"):
        step_metrics(loop, n_points=2)


# --------------------------------------------------------------------------------------
# the example UAV at 25 m/s, sea level (the plant build takes ~10-40 s)


@pytest.fixture(scope="module")
def uav_design():
    plant, k = uav_plant_25()
    return plant, k, design_pi(plant, k_theta=k)


@pytest.mark.slow
def test_uav_design_meets_margins_at_the_actuator_input(uav_design):
    plant, k, d = uav_design
    m = d.margins
    assert m.stable and m.gain_margin_db >= 6.0 and m.phase_margin_deg >= 45.0
    # flexible modes are in the loop: gain crossovers above the rigid-body one are checked
    assert len(m.gain_crossovers) > 1 and max(m.gain_crossovers) > 50.0
    assert all(abs(p) >= 45.0 for p in m.phase_margins_deg)
    # the slow unstable roots: any beyond the neutral band is symmetric, fixed for the
    # antisymmetric loop, and reported (which fit gives one depends on the Minimum-State fit)
    conn = plant.feedback({("M_aileron_right", "delta_a_aileron_right"): -k,
                           ("M_aileron_left", "delta_a_aileron_left"): -k})
    lam, vec = np.linalg.eig(conn.A)
    ns = plant.info["n_states_symmetric"]
    band = m.stability.neutral_band
    beyond = [z for z in lam if z.real > band]
    assert len(beyond) == len(d.fixed_unstable) == len(m.stability.fixed_unstable)
    for z in d.fixed_unstable:
        j = int(np.argmin(np.abs(lam - z)))
        assert abs(lam[j] - z) < 1e-8 * max(abs(z), 1.0)
        assert np.linalg.norm(vec[ns:, j]) < 1e-8 * np.linalg.norm(vec[:ns, j])
    assert d.closed_loop_max_real <= max([band] + [z.real for z in d.fixed_unstable]) + 1e-12
    assert d.loop_max_real <= band


@pytest.mark.slow
def test_uav_roll_step_settles_and_python_control_matches_simulate(uav_design):
    plant, k, d = uav_design
    loop = roll_rate_loop(plant, k_theta=k, kp=d.kp, ki=d.ki)
    s = step_metrics(loop, t_end=10.0)
    assert s.roll_rate[-1] > 0.0
    assert s.settling_time < 5.0 and s.final_error < 0.05
    assert math.sqrt(d.tracking_ise / 10.0) == pytest.approx(s.tracking_rms, rel=1e-3)
    # python-control's own step response of the linear closed loop against ours
    t = np.linspace(0.0, 10.0, 2001)
    outs = ["roll_rate", "p_ref", "delta_a_aileron_right", "delta_a_aileron_left",
            "delta_c_aileron_right", "HM_aileron_right"]
    sub = loop.select(inputs=["p_cmd"], outputs=outs)
    ref = np.asarray(control.step_response(sub.to_control(), T=t).outputs).reshape(len(outs),
                                                                                  -1)
    ours = simulate(loop, t, inputs={"p_cmd": 1.0}, outputs=outs)
    assert ours.ok
    for i, name in enumerate(outs):
        assert np.max(np.abs(ours[name] - ref[i])) < 1e-8 * np.max(np.abs(ref[i])), name
    # right and left ailerons move opposite ways
    assert ours["delta_a_aileron_right"][-1] > 0.0 > ours["delta_a_aileron_left"][-1]
