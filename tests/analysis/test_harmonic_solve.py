"""Harmonic balance (aeroservo.analysis.harmonic.harmonic_balance): the balance verified by
independent Fourier integrals, several elements, a stuck element, the Jacobian, errors."""

from __future__ import annotations

import itertools
import math
import warnings

import numpy as np
import pytest
import scipy.integrate

from aeroservo.analysis.harmonic import StateSpaceHarmonicPlant, harmonic_balance
from aeroservo.analysis.harmonic.solve import _evaluate, _Layout
from aeroservo.ase.statespace import StateSpaceModel
from aeroservo.errors import ExtrapolationWarning, ModelError
from aeroservo.models.conner import DOFS, build_conner
from aeroservo.nonlinear.elements import FreePlay, PiecewiseLinear

U_F = 23.9


@pytest.fixture(scope="module")
def section():
    return build_conner()


def _plant(section, v):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        return section.plant(v, "disconnected")


def _fourier(element, a, b, phase):
    """Mean and complex first harmonic of f(b + a cos(theta + phase)) by quadrature split at
    the breakpoint crossings (independent of the closed-form describing functions)."""
    cuts = {0.0, 2 * math.pi}
    for beta in element.breakpoints:
        if abs(beta - b) < a:
            t = math.acos((beta - b) / a)
            cuts |= {(t - phase) % (2 * math.pi), (-t - phase) % (2 * math.pi)}
    cuts = sorted(cuts)

    def u(t):
        return float(element.force(b + a * math.cos(t + phase)))

    u0 = sum(scipy.integrate.quad(u, lo, hi, epsabs=1e-14)[0]
             for lo, hi in itertools.pairwise(cuts)) / (2 * math.pi)
    re = sum(scipy.integrate.quad(lambda t: u(t) * math.cos(t), lo, hi, epsabs=1e-14)[0]
             for lo, hi in itertools.pairwise(cuts)) / math.pi
    im = sum(scipy.integrate.quad(lambda t: u(t) * math.sin(t), lo, hi, epsabs=1e-14)[0]
             for lo, hi in itertools.pairwise(cuts)) / math.pi
    return u0, re - 1j * im          # u = U0 + Re(U1 e^{i theta})


def _check_balance(plant, sol, rtol=1e-9):
    """S = H U1 and b = H0 U0 + s_bar with U from quadrature of the element laws."""
    n = len(plant.elements)
    s1 = np.array([a * np.exp(1j * p) for a, p in zip(sol.amplitudes, sol.phases, strict=True)])
    u0 = np.zeros(n)
    u1 = np.zeros(n, dtype=complex)
    for j, e in enumerate(plant.elements):
        u0[j], u1[j] = _fourier(e, sol.amplitudes[j], sol.offsets[j], sol.phases[j])
    h0, s_bar = plant.mean()
    np.testing.assert_allclose(plant.harmonic(sol.omega) @ u1, s1, rtol=0,
                               atol=rtol * np.max(np.abs(s1)))
    np.testing.assert_allclose(h0 @ u0 + s_bar, np.array(sol.offsets), rtol=0,
                               atol=rtol * np.max(np.abs(s1)))
    np.testing.assert_allclose(u0, sol.forces_mean, rtol=0, atol=1e-9 * np.max(np.abs(u1)))


def test_conner_cycle_satisfies_the_balance(section):
    v = 0.35 * U_F
    plant = section.harmonic_plant(v)
    sol = harmonic_balance(plant, frequency_hz=4.8, amplitudes=[1.2 * section.params.delta],
                           case="test")
    assert sol.converged and sol.residual <= 1e-11 and sol.stable
    _check_balance(plant, sol)
    # the flap's own output is the element's signal
    amp, ph, _mean = sol.output("beta")
    assert amp == pytest.approx(sol.amplitudes[0], rel=1e-12) and abs(ph) < 1e-12
    assert sol.element("delta_flap") == (sol.amplitudes[0], 0.0, sol.offsets[0])
    # the determinant of the equivalent linear section vanishes (the old formulation)
    p = section.params
    z = plant.dynamic_matrix(sol.omega)
    z[2, 2] -= sol.gains[0]
    assert abs(np.linalg.det(z)) <= 1e-9 * abs(np.linalg.det(p.stiffness_matrix()))


def test_preload_gives_an_offset_that_balances(section):
    d, k = section.params.delta, section.params.K_beta
    el = FreePlay("delta_flap", "M_flap", k, d, preload=0.005 * k * d)
    plant = StateSpaceHarmonicPlant(_plant(section, 0.35 * U_F), (el,), DOFS)
    sol = harmonic_balance(plant, frequency_hz=4.8, amplitudes=[1.2 * d])
    assert sol.offsets[0] > 0.005 * d
    _check_balance(plant, sol)
    h_mean = sol.output("h")[2]
    g0, _ = plant.output_mean()
    assert h_mean == pytest.approx(float(g0[0] @ np.array(sol.forces_mean)), rel=1e-12)


def test_two_elements_sharing_the_spring_are_the_one_element_cycle(section):
    """The flap spring split into two free plays (1/3 and 2/3 of K_beta and of the preload,
    same gap) acting in parallel: the same cycle, the second element in phase."""
    d, k = section.params.delta, section.params.K_beta
    ss = _plant(section, 0.4 * U_F)
    one = StateSpaceHarmonicPlant(ss, (FreePlay("delta_flap", "M_flap", k, d,
                                                preload=0.004 * k * d),), DOFS)
    two = StateSpaceHarmonicPlant(ss, (FreePlay("delta_flap", "M_flap", k / 3, d,
                                                preload=0.004 * k * d / 3),
                                       FreePlay("delta_flap", "M_flap", 2 * k / 3, d,
                                                preload=0.008 * k * d / 3)), DOFS)
    s1 = harmonic_balance(one, frequency_hz=4.9, amplitudes=[1.25 * d])
    s2 = harmonic_balance(two, frequency_hz=4.8, amplitudes=[1.2 * d, 1.1 * d],
                          phases=[0.0, 0.3], offsets=[0.0, 0.01 * d])
    assert s2.frequency_hz == pytest.approx(s1.frequency_hz, rel=1e-10)
    np.testing.assert_allclose(s2.amplitudes, [s1.amplitudes[0]] * 2, rtol=1e-9)
    np.testing.assert_allclose(s2.offsets, [s1.offsets[0]] * 2, rtol=1e-9, atol=1e-14)
    assert abs(s2.phases[1]) < 1e-9 and s2.jacobian.shape == (6, 6)
    assert s2.growth_rate == pytest.approx(s1.growth_rate, rel=1e-6)
    _check_balance(two, s2)


def test_an_uncoupled_element_is_stuck(section):
    """Block-diagonal plant: the section and a separate damped oscillator with its own free
    play; the oscillator does not move, its phase is undefined and reported so."""
    ss = _plant(section, 0.3 * U_F)
    n = ss.n_states
    a_osc = np.array([[0.0, 1.0], [-400.0, -4.0]])
    a = np.block([[ss.A, np.zeros((n, 2))], [np.zeros((2, n)), a_osc]])
    b = np.zeros((n + 2, len(ss.inputs) + 1))
    b[:n, :-1] = ss.B
    b[n + 1, -1] = 1.0
    c = np.zeros((len(ss.outputs) + 1, n + 2))
    c[:-1, :n] = ss.C
    c[-1, n] = 1.0
    d = np.zeros((c.shape[0], b.shape[1]))
    d[:-1, :-1] = ss.D
    big = StateSpaceModel(a, b, c, d, (*ss.states, "q", "q_dot"), (*ss.inputs, "F"),
                          (*ss.outputs, "q_out"), name="block")
    dl = section.params.delta
    els = (section.freeplay(), FreePlay("q_out", "F", 50.0, 0.01))
    plant = StateSpaceHarmonicPlant(big, els, ("alpha",))
    sol = harmonic_balance(plant, frequency_hz=4.8, amplitudes=[1.2 * dl, 0.001],
                           phases=[0.0, 1.0])
    alone = harmonic_balance(section.harmonic_plant(0.3 * U_F, rfa=True), frequency_hz=4.8,
                             amplitudes=[1.2 * dl])
    assert sol.stuck == (False, True) and sol.phases[1] == 0.0
    assert sol.amplitudes[1] <= 1e-12 * sol.amplitudes[0]
    assert sol.frequency_hz == pytest.approx(alone.frequency_hz, rel=1e-10)
    assert sol.amplitudes[0] == pytest.approx(alone.amplitudes[0], rel=1e-10)


def test_jacobian_against_differences(section):
    d, k = section.params.delta, section.params.K_beta
    ss = _plant(section, 9.0)
    els = (FreePlay("delta_flap", "M_flap", k / 2, d, preload=0.01 * k * d),
           PiecewiseLinear.from_points("delta_flap", "M_flap", [-0.5 * d, 0.7 * d],
                                       [0.2 * k * d, -0.3 * k * d], -k, -0.4 * k))
    two = StateSpaceHarmonicPlant(ss, els)
    one = StateSpaceHarmonicPlant(ss, els[1:])
    cases = [(two, _Layout(2, 0), np.array([1.0, 0.7 + 0.2j]), 0.0),
             (one, _Layout(1, 0), np.array([1.0 + 0j]), 0.0),
             (one, _Layout(1, 0), np.array([1.0 + 0j]), k)]     # the inverse form (n = 1)
    for plant, lay, z, inverse in cases:
        n = lay.n
        x = lay.pack(30.0, 1.3 * d, z, np.array([0.1 * d, -0.05 * d][:n]))
        h0, s_bar = plant.mean()
        _, jac, _ = _evaluate(plant, lay, x, d, h0, s_bar, inverse=inverse)
        fd = np.zeros_like(jac)
        for i in range(len(x)):
            e = np.zeros(len(x))
            e[i] = 1e-6 * max(abs(x[i]), d)
            fd[:, i] = (_evaluate(plant, lay, x + e, d, h0, s_bar, jacobian=False,
                                  inverse=inverse)[0]
                        - _evaluate(plant, lay, x - e, d, h0, s_bar, jacobian=False,
                                    inverse=inverse)[0]) / (2 * e[i])
        np.testing.assert_allclose(jac, fd, rtol=1e-5, atol=1e-6 * np.max(np.abs(jac)))


def test_no_cycle_is_a_clear_error(section):
    # well below the fold there is no cycle at all
    with pytest.raises(ModelError, match=r"harmonic balance \(conner at 2 m/s\): no convergence|"
                                         r"harmonic balance \(conner at 2 m/s\): singular"):
        harmonic_balance(section.harmonic_plant(2.0), frequency_hz=4.5,
                         amplitudes=[1.2 * section.params.delta], case="conner at 2 m/s")


@pytest.mark.parametrize(("kw", "match"), [
    ({"frequency_hz": -1.0, "amplitudes": [0.04]}, "frequency_hz"),
    ({"frequency_hz": 4.0, "amplitudes": [0.04, 0.01]}, "amplitudes must be 1"),
    ({"frequency_hz": 4.0, "amplitudes": [0.0]}, "reference element"),
    ({"frequency_hz": 4.0, "amplitudes": [-0.1]}, ">= 0"),
    ({"frequency_hz": 4.0, "amplitudes": [0.04], "phases": [math.nan]}, "phases"),
])
def test_bad_guesses(section, kw, match):
    with pytest.raises(ModelError, match=match):
        harmonic_balance(section.harmonic_plant(8.0), **kw)
