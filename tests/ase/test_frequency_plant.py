"""The aircraft plant in the frequency domain (ase.frequency, ase.gaf_plant, Eq. 6 and Eq. 9
on the tabulated GAFs) against the state-space plant, direct evaluations and closed forms."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from aeroservo.ase.frequency import FrequencyModel, state_space_response, steady_gain
from aeroservo.ase.gaf_plant import GafInterpolation, gaf_plant
from aeroservo.ase.plant import dynamic_pressure
from aeroservo.ase.statespace import StateSpaceModel
from aeroservo.errors import ExtrapolationWarning, ModelError

V = 25.0
SYMS = ("symmetric", "antisymmetric")


@pytest.fixture(scope="module")
def plants():
    from aeroservo.ase.plants import aircraft_plants
    from aeroservo.models import build_uav

    return aircraft_plants(build_uav(), rfa="minimum_state")


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        yield


def _half_kwargs(plants, sym):
    ac = plants.aircraft
    acts = ac.actuators_in(sym)
    return dict(velocity=V, density=plants.density, actuators=[a.spring for a in acts],
                actuator_labels=[a.name for a in acts], control_inputs=ac.trim_columns(sym),
                damping=plants.damping, node_outputs=plants.node_outputs,
                hinge_moment_names=[a.hinge_moment for a in acts])


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


@pytest.mark.parametrize("sym", SYMS)
def test_rational_aerodynamics_in_the_frequency_domain_is_the_state_space_plant(plants, sym):
    """Eq. (6) evaluated in the frequency domain with the RFA at p = ik is
    C (i w I - A)^-1 B + D of the state-space plant: every output (modes, rates, hinge
    rotations, sensors, hinge moments), with the derivative in omega. Rounding only: the two
    evaluations differ by 4.3e-8 relative on the built-in 36 / 21 / 24 mesh's Minimum-State
    plant (at 0.7 rad/s; below 1e-8 on the former 12 / 7 / 8 mesh), hence 1e-7."""
    fr = gaf_plant(plants.bases[sym], plants.rfas[sym], **_half_kwargs(plants, sym))
    ss = state_space_response(plants.half(sym, V)).select(
        inputs=[u for u in fr.inputs if u.startswith("M_")], outputs=fr.outputs)
    n_m = len(ss.inputs)
    for w in (0.7, 2 * np.pi * 4.6, 150.0):
        assert _rel(fr.response(w)[:, :n_m], ss.response(w)) < 1e-7
        assert _rel(fr.derivative(w)[:, :n_m], ss.derivative(w)) < 1e-7


@pytest.mark.parametrize("sym", SYMS)
def test_tabulated_plant_at_a_tabulated_frequency_is_the_direct_solution(plants, sym):
    """At k of the table the interpolation returns the data: the plant's response equals
    the modal solution with the tabulated Q(ik) assembled here by hand."""
    basis, gaf = plants.bases[sym], plants.gafs[sym]
    fr = plants.half_response(sym, V)
    n = basis.n_modes
    k = float(gaf.k[4])
    w = k * V / gaf.reference_length
    q = dynamic_pressure(plants.density, V)
    z = -w**2 * basis.Mhh + basis.Khh - q * gaf.Q[4, :n, :n]  # no damping (asserted)
    a = plants.aircraft.actuators_in(sym)[0]
    row = basis.spring(a.spring).row
    xi = np.linalg.solve(z, row)
    g = fr.response(w)
    j = fr.input_index(f"M_{a.name}")
    assert plants.damping == 0.0
    assert g[fr.output_index(f"delta_a_{a.name}"), j] == pytest.approx(row @ xi, rel=1e-10)
    hm = gaf.rows.index(f"hinge moment {a.surface}")
    assert g[fr.output_index(f"HM_{a.hinge_moment}"), j] == pytest.approx(
        q * gaf.Q[4, hm, :n] @ xi, rel=1e-10)
    assert g[fr.output_index("xi_dot_2"), j] == pytest.approx(1j * w * xi[1], rel=1e-10)


def test_interpolation_reproduces_the_table_with_the_parity_of_q(plants):
    """The cubic splines pass through the data, Re Q has zero slope at k = 0 (even in k),
    Im Q zero curvature (odd); dQ/dk is the splines' derivative (central differences)."""
    gaf = plants.gafs["antisymmetric"]
    table = GafInterpolation().table(gaf)
    for i, k in enumerate(gaf.k):
        assert np.allclose(table.at(float(k))[0], gaf.Q[i], rtol=0, atol=1e-12 * np.abs(
            gaf.Q).max())
    scale = np.abs(gaf.Q).max()
    assert np.abs(table.re(0.0, 1)).max() < 1e-12 * scale
    assert np.abs(table.im(0.0, 2)).max() < 1e-12 * scale
    h = 1e-6
    k = 0.37
    fd = (table.at(k + h)[0] - table.at(k - h)[0]) / (2 * h)
    assert _rel(table.at(k)[1], fd) < 1e-7
    q0, q1 = table.steady()
    assert np.array_equal(q0, gaf.Q[0].real)
    assert np.allclose(q1, table.im(0.0, 1))


def test_eq9_assembly_in_the_frequency_domain(plants):
    """Eq. (9) on frequency responses: the asymmetric response from the RFA half models is the
    state-space asymmetric plant's, and its symmetric/antisymmetric parts of the aileron
    columns are the half models' (the factor 1/2 of the physical moments)."""
    ac = plants.aircraft
    halves = [gaf_plant(plants.bases[s], plants.rfas[s], **_half_kwargs(plants, s))
              for s in SYMS]
    from aeroservo.ase.asymmetric import asymmetric_response

    fr = asymmetric_response(*halves, actuators=[plants._port(a) for a in ac.actuators],
                             plane_nodes=ac.plane_nodes, node_outputs=plants.node_outputs)
    ins = ["M_aileron_right", "M_aileron_left"]
    outs = ["delta_a_aileron_right", "delta_a_aileron_left", "roll_rate", "HM_aileron_right"]
    ss = state_space_response(plants.asymmetric(V)).select(inputs=ins, outputs=outs)
    tab = plants.asymmetric_response(V)
    hs, ha = plants.half_response("symmetric", V), plants.half_response("antisymmetric", V)
    for w in (1.0, 29.0):
        assert _rel(fr.select(inputs=ins, outputs=outs).response(w), ss.response(w)) < 1e-8
        g = tab.select(inputs=ins, outputs=["delta_a_aileron_right"]).response(w)[0]
        d_s = hs.select(inputs=["M_aileron"], outputs=["delta_a_aileron"]).response(w)[0, 0]
        d_a = ha.select(inputs=["M_aileron"], outputs=["delta_a_aileron"]).response(w)[0, 0]
        assert g[0] + g[1] == pytest.approx(d_s, rel=1e-12)
        assert g[0] - g[1] == pytest.approx(d_a, rel=1e-12)


def test_connected_actuators_are_the_static_feedback(plants):
    """'connected': the actuator spring closed in the frequency domain,
    (I - G K)^-1 G with K = -(k_nominal - k_free_play) on each side, and its derivative."""
    a = plants.aircraft.actuator("aileron")
    ins = ["M_aileron_right", "M_aileron_left"]
    outs = ["delta_a_aileron_right", "delta_a_aileron_left"]
    free = plants.asymmetric_response(V).select(inputs=ins, outputs=outs)
    conn = plants.asymmetric_response(V, "connected").select(inputs=ins, outputs=outs)
    soft = plants.bases["antisymmetric"].spring(a.spring).stiffness
    kk = -(a.k_nominal - soft) * np.eye(2)
    w, h = 20.0, 1e-4
    g = free.response(w)
    assert _rel(conn.response(w), np.linalg.solve(np.eye(2) - g @ kk, g)) < 1e-12
    fd = (conn.response(w + h) - conn.response(w - h)) / (2 * h)
    assert _rel(conn.derivative(w), fd) < 1e-6


def test_tabulated_response_tends_to_the_quasi_steady_steady_state(plants):
    """omega -> 0: the connected tabulated plant's response to the hinge moments tends to
    the steady gain (rigid-body rates allowed) of the quasi-steady plant; the roll rate is
    finite (a rolling moment gives a steady rate)."""
    ins = ["M_aileron_right", "M_aileron_left"]
    outs = ["delta_a_aileron_right", "delta_a_aileron_left", "roll_rate"]
    fr = plants.asymmetric_response(V, "connected").select(inputs=ins, outputs=outs)
    g0 = steady_gain(plants.quasi_steady().asymmetric(V, "connected"), inputs=ins,
                     outputs=outs)
    g = fr.response(3e-3)
    assert np.abs(g.imag).max() < 2e-3 * np.abs(g0).max()
    assert _rel(g.real, g0) < 2e-3
    assert g0[2, 0] > 0.0 > g0[2, 1]  # right hinge moment rolls right
    with pytest.raises(ModelError, match="grows steadily"):
        steady_gain(plants.quasi_steady().asymmetric(V, "connected"), inputs=ins,
                    outputs=["a_xi_2"])


def _system(a, b, c, d, inputs, outputs):
    n = np.asarray(a).shape[0]
    return StateSpaceModel(np.asarray(a, float), np.asarray(b, float), np.asarray(c, float),
                           np.asarray(d, float), [f"x{i}" for i in range(n)], inputs, outputs)


def test_steady_gain_closed_forms():
    """m x'' + c x' + k x = F: x -> F/k; without the spring the velocity settles at F/c and
    the position grows; an integrator without feedback has no steady state."""
    m, c, k = 2.0, 3.0, 5.0
    sp = _system([[0, 1], [-k / m, -c / m]], [[0], [1 / m]], [[1, 0], [0, 1]], [[0], [0]],
                 ["F"], ["x", "v"])
    assert np.allclose(steady_gain(sp, inputs=["F"], outputs=["x", "v"]), [[1 / k], [0]],
                       atol=1e-15)
    free = _system([[0, 1], [0, -c / m]], [[0], [1 / m]], [[1, 0], [0, 1]], [[0], [0]],
                   ["F"], ["x", "v"])
    assert steady_gain(free, inputs=["F"], outputs=["v"])[0, 0] == pytest.approx(1 / c)
    with pytest.raises(ModelError, match="'x' grows steadily"):
        steady_gain(free, inputs=["F"], outputs=["x"])
    integ = _system([[0]], [[1]], [[1]], [[0]], ["e"], ["z"])
    with pytest.raises(ModelError, match="grows steadily"):
        steady_gain(integ, inputs=["e"], outputs=["z"])


def test_frequency_model_operations_and_bad_input():
    """select / feedback of a FrequencyModel agree with the state-space ones; omega must be
    a finite positive number."""
    rng = np.random.default_rng(3)
    a = rng.normal(size=(4, 4)) - 4 * np.eye(4)
    sys = _system(a, rng.normal(size=(4, 2)), rng.normal(size=(2, 4)), np.zeros((2, 2)),
                  ["u1", "u2"], ["y1", "y2"])
    gains = {("u1", "y2"): 0.7, ("u2", "y1"): -0.3}
    fr = state_space_response(sys).feedback(gains)
    ref = state_space_response(sys.feedback(gains))
    for w in (0.3, 3.0):
        assert _rel(fr.response(w), ref.response(w)) < 1e-12
        assert _rel(fr.derivative(w), ref.derivative(w)) < 1e-10
    assert fr.select(inputs=["u2"], outputs=["y1"]).response(1.0)[0, 0] == \
        fr.response(1.0)[0, 1]
    for bad in (0.0, -1.0, float("nan"), "x"):
        with pytest.raises(ModelError, match="omega"):
            fr.response(bad)
    with pytest.raises(ModelError, match="duplicate"):
        FrequencyModel(("u", "u"), ("y",), lambda w: (np.zeros((1, 2)), np.zeros((1, 2))))
