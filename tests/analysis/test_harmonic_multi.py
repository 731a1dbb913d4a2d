"""Harmonic balance with several harmonics: one harmonic is the describing-function balance,
more harmonics converge to the time simulation's cycle; the Jacobian; bad input."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from aeroservo.analysis.harmonic import (
    StateSpaceHarmonicPlant,
    harmonic_balance,
    multi_harmonic_balance,
)
from aeroservo.analysis.harmonic.multi import _evaluate, _Multi
from aeroservo.errors import ExtrapolationWarning, ModelError
from aeroservo.models.conner import DOFS, build_conner
from aeroservo.nonlinear.elements import FreePlay
from aeroservo.nonlinear.lco import analyze_lco, first_harmonic

U_F = 23.9


@pytest.fixture(scope="module")
def section():
    return build_conner()


@pytest.fixture(scope="module")
def start(section):
    d = section.params.delta
    plant = section.harmonic_plant(0.3 * U_F)
    return plant, harmonic_balance(plant, frequency_hz=4.8, amplitudes=[1.22 * d])


def test_one_harmonic_is_the_describing_function_balance(start):
    plant, one = start
    m = multi_harmonic_balance(plant, one, harmonics=1, samples=4096)
    # the transform's trapezoidal error only (N^-2 across the kinks)
    assert m.frequency_hz == pytest.approx(one.frequency_hz, rel=1e-7)
    assert m.amplitudes[0] == pytest.approx(one.amplitudes[0], rel=1e-6)
    # (the sampled slopes make the Jacobian converge as 1/N only)
    assert m.growth_rate == pytest.approx(one.growth_rate, rel=2e-3)


def test_harmonics_converge_to_the_simulated_cycle(section, start):
    plant, one = start
    v = 0.3 * U_F
    res = section.simulate(v, duration=40.0, state=section.cycle_state(one, v))
    lco = analyze_lco(res.t, res["beta"], output="beta")
    _, a1, _ = first_harmonic(res.t, res["beta"], lco.frequency_hz, lco.t_start, lco.t_end)
    errors = []
    for k in (1, 3, 5, 9):
        m = multi_harmonic_balance(plant, one, harmonics=k)
        errors.append((abs(m.amplitudes[0] / a1 - 1.0), abs(m.frequency_hz
                                                              / lco.frequency_hz - 1.0)))
        assert m.stable and m.residual <= 1e-10
        # a symmetric free play without bias: no even harmonics
        assert np.all(np.abs(m.coefficients[0, 1::2]) <= 1e-9 * m.amplitudes[0])
    amp = [e[0] for e in errors]
    assert amp == sorted(amp, reverse=True)           # monotone convergence
    assert amp[0] > 0.1 and amp[-1] < 1e-3            # 14 % -> below 0.1 %
    assert errors[-1][1] < 1e-3
    # the waveform's peak: the balance's with 9 harmonics against the simulation's
    th = np.linspace(0.0, 2.0 * np.pi, 2001)
    peak = np.max(m.waveform(0, th))
    assert peak == pytest.approx(lco.amplitude, rel=0.02)


def test_jacobian_against_differences(section):
    d, k = section.params.delta, section.params.K_beta
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        ss = section.plant(9.0, "disconnected")
    els = (FreePlay("delta_flap", "M_flap", k / 2, d, preload=0.01 * k * d),
           FreePlay("delta_flap", "M_flap", k / 2, 0.7 * d, offset=0.1 * d))
    plant = StateSpaceHarmonicPlant(ss, els, DOFS)
    lay = _Multi(2, 0, 3, 512)
    z = np.array([[1.0, 0.05 + 0.02j, 0.01 - 0.03j], [0.8 + 0.1j, 0.02j, -0.01]])
    x = lay.pack(31.0, 1.3 * d, z, np.array([0.05 * d, -0.02 * d]))
    h0, s_bar = plant.mean()
    _, jac, _ = _evaluate(plant, lay, x, d, h0, s_bar)
    fd = np.zeros_like(jac)
    for i in range(len(x)):
        e = np.zeros(len(x))
        e[i] = 1e-7 * max(abs(x[i]), d)
        fd[:, i] = (_evaluate(plant, lay, x + e, d, h0, s_bar, jacobian=False)[0]
                    - _evaluate(plant, lay, x - e, d, h0, s_bar, jacobian=False)[0]) / (2 * e[i])
    np.testing.assert_allclose(jac, fd, rtol=1e-4, atol=1e-6 * np.max(np.abs(jac)))


def test_outputs_and_bad_input(start):
    plant, one = start
    m = multi_harmonic_balance(plant, one, harmonics=3)
    amp, ph, mean = m.output("beta")
    assert amp == pytest.approx(m.amplitudes[0], rel=1e-12) and abs(ph) < 1e-12
    assert m.output_coefficients.shape == (3, 3) and mean == pytest.approx(0.0, abs=1e-15)
    with pytest.raises(ModelError, match="no output"):
        m.output("nope")
    with pytest.raises(ModelError, match="harmonics"):
        multi_harmonic_balance(plant, one, harmonics=0)
    with pytest.raises(ModelError, match="samples"):
        multi_harmonic_balance(plant, one, harmonics=8, samples=16)


def test_asymmetric_cycle_past_the_symmetry_breaking(section):
    """At 0.50 U_F the simulated cycle is asymmetric (a mean and a second harmonic): the
    balance seeded with them finds it (or its mirror image), here on the RFA plant of the
    simulation."""
    d = section.params.delta
    v = 0.5 * U_F
    plant = section.harmonic_plant(v, rfa=True)
    one = harmonic_balance(plant, frequency_hz=5.0, amplitudes=[1.25 * d])
    res = section.simulate(v, duration=60.0, state=section.cycle_state(one, v))
    lco = analyze_lco(res.t, res["beta"], output="beta")
    mean, a1, _ = first_harmonic(res.t, res["beta"], lco.frequency_hz, lco.t_start, lco.t_end)
    _, a2, _ = first_harmonic(res.t, res["beta"], 2 * lco.frequency_hz, lco.t_start,
                              lco.t_end)
    assert abs(mean) > 0.2 * d and a2 > 0.3 * d              # asymmetric
    seed = np.zeros((1, 9), dtype=complex)
    seed[0, :2] = (1.1 * d, 0.3 * d)
    m = multi_harmonic_balance(plant, one, harmonics=9, coefficients=seed,
                               offsets=np.array([0.3 * d]))
    assert abs(m.offsets[0]) == pytest.approx(abs(mean), rel=0.03)
    assert abs(m.coefficients[0, 1]) == pytest.approx(a2, rel=0.03)
    assert m.amplitudes[0] == pytest.approx(a1, rel=0.01)
    assert m.frequency_hz == pytest.approx(lco.frequency_hz, rel=0.005)
    with pytest.raises(ModelError, match="coefficients"):
        multi_harmonic_balance(plant, one, harmonics=9, coefficients=np.zeros((1, 9)))
