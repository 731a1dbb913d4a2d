"""Floquet stability of multi-harmonic cycles (aeroservo.analysis.harmonic.floquet): the
trivial multiplier, Hill's method against the monodromy matrix, and the monodromy matrix
against the one of the exact event-driven time simulation (finite differences)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aeroservo.analysis.harmonic import (
    cycle_monodromy,
    cycle_state,
    harmonic_balance,
    hill_exponents,
    multi_harmonic_balance,
    switching_phases,
)
from aeroservo.analysis.harmonic.multi_continuation import continue_multi_branch
from aeroservo.errors import ModelError
from aeroservo.models.conner import build_conner

U_F = 23.9


@pytest.fixture(scope="module")
def section():
    return build_conner()


@pytest.fixture(scope="module")
def cycle(section):
    """The low-branch cycle at 0.30 U_F on the RFA plant, harmonics 1..25."""
    d = section.params.delta
    plant = section.harmonic_plant(0.3 * U_F, rfa=True)
    one = harmonic_balance(plant, frequency_hz=4.8, amplitudes=[1.22 * d])
    return plant, one, multi_harmonic_balance(plant, one, harmonics=25)


def _wrapped(expo: np.ndarray, omega: float) -> np.ndarray:
    """Exponents over omega with the imaginary part brought into [-1/2, 1/2)."""
    z = np.asarray(expo) / omega
    return z.real + 1j * ((z.imag + 0.5) % 1.0 - 0.5)


def test_trivial_exponent_converges_with_the_harmonics(section, cycle):
    plant, one, m25 = cycle
    errs = []
    for kk in (9, 15):
        m = multi_harmonic_balance(plant, one, harmonics=kk)
        errs.append(abs(cycle_monodromy(m, plant).trivial_exponent) / m.omega)
    f = cycle_monodromy(m25, plant)
    errs.append(abs(f.trivial_exponent) / m25.omega)
    assert errs[0] > errs[1] > errs[2]                  # converging, about as K^-3
    assert errs[2] < 1e-3                               # a few 1e-4 omega at K = 25
    assert f.stable and abs(f.critical) == pytest.approx(0.9055, abs=2e-3)
    phases, slopes = switching_phases(m25, plant)
    assert len(phases) == 4                             # two contacts per cycle
    assert np.all(np.diff(phases) > 0.0) and slopes.shape == (4, 1)


def test_hill_agrees_with_the_monodromy(cycle):
    plant, _, m = cycle
    mono = _wrapped(cycle_monodromy(m, plant).exponents, m.omega)
    hill = _wrapped(hill_exponents(m, plant, harmonics=20).exponents, m.omega)
    # every exponent found once (the selection by the eigenvector's centre of harmonics)
    for z in mono:
        assert np.min(np.abs(hill - z)) < 1e-2
    h = hill_exponents(m, plant, harmonics=20)
    assert abs(h.trivial_exponent) / m.omega < 1e-3
    assert h.critical == pytest.approx(cycle_monodromy(m, plant).critical, abs=2e-3)
    with pytest.raises(ModelError, match="harmonics"):
        hill_exponents(m, plant, harmonics=0)


def test_monodromy_against_the_time_simulation(section, cycle):
    """The Jacobian of the exact simulation's one-period flow map from the cycle state, by
    finite differences of the initial state: the same multipliers."""
    plant, _, m = cycle
    v = 0.3 * U_F
    x0 = cycle_state(m, plant)
    period = 1.0 / m.frequency_hz
    base = section.simulate(v, duration=period, dt=period / 100, state=x0,
                            return_states=True)
    assert base.t[-1] == pytest.approx(period, abs=1e-12)
    assert np.linalg.norm(base.x[-1] - x0) < 1e-2 * np.linalg.norm(x0)   # back on the cycle
    eps = 1e-6 * np.linalg.norm(x0)
    phi = np.empty((x0.size, x0.size))
    for i in range(x0.size):
        dx = np.zeros(x0.size)
        dx[i] = eps
        run = section.simulate(v, duration=period, dt=period / 100, state=x0 + dx,
                               return_states=True)
        phi[:, i] = (run.x[-1] - base.x[-1]) / eps
    sim = np.linalg.eigvals(phi)
    mono = cycle_monodromy(m, plant).multipliers
    for mu in mono:
        assert np.min(np.abs(sim - mu)) < 5e-3
    assert math.isclose(float(base["beta"][0]), float(m.waveform(0, np.array([0.0]))[0]),
                        rel_tol=1e-9)


def test_bad_plant(section, cycle):
    _, _, m = cycle
    with pytest.raises(ModelError, match="StateSpaceHarmonicPlant"):
        cycle_monodromy(m, section.harmonic_plant(0.3 * U_F))


def test_continuation_points_are_solutions(section, cycle):
    """Each continued point is the balance's solution at its speed (solved anew there)."""
    plant, one, _ = cycle
    m = multi_harmonic_balance(plant, one, harmonics=5)
    br = continue_multi_branch(lambda v: section.harmonic_plant(v, rfa=True), m, 0.3 * U_F,
                               bounds=(0.2 * U_F, 0.32 * U_F), step=0.01, max_step=0.02,
                               max_points=4)
    assert len(br.values) == 4 and not br.folds
    assert all(b > a for a, b in zip(br.values, br.values[1:], strict=False))
    v = br.values[-1]
    direct = multi_harmonic_balance(section.harmonic_plant(v, rfa=True), one, harmonics=5)
    assert br.solutions[-1].frequency_hz == pytest.approx(direct.frequency_hz, rel=1e-8)
    assert br.solutions[-1].amplitudes[0] == pytest.approx(direct.amplitudes[0], rel=1e-8)
    assert all(f.stable for f in br.stability)
    with pytest.raises(ModelError, match="bounds"):
        continue_multi_branch(lambda v: section.harmonic_plant(v, rfa=True), m, 0.3 * U_F,
                              bounds=(0.31 * U_F, 0.4 * U_F))


def test_asymmetric_cycle_ends_at_a_fold(section):
    """The asymmetric low-branch cycle (harmonics 1-9) seeded at 0.50 U_F folds just above:
    stable before the fold, a real multiplier through +1 at it; past the fold the exact
    simulation started on the cycle finds no periodic cycle."""
    from aeroservo.nonlinear.lco import analyze_lco

    d = section.params.delta
    v = 0.5 * U_F
    plant = section.harmonic_plant(v, rfa=True)
    one = harmonic_balance(plant, frequency_hz=5.0, amplitudes=[1.25 * d])
    seed = np.zeros((1, 9), dtype=complex)
    seed[0, :2] = (1.1 * d, 0.3 * d)
    m = multi_harmonic_balance(plant, one, harmonics=9, coefficients=seed,
                               offsets=np.array([0.3 * d]))
    br = continue_multi_branch(lambda v: section.harmonic_plant(v, rfa=True), m, v,
                               bounds=(0.3 * U_F, 0.6 * U_F), step=0.002, max_step=0.01,
                               max_points=12, max_folds=1)
    assert len(br.folds) == 1
    fold, i = br.folds[0] / U_F, br.fold_points[0]
    assert 0.5 < fold < 0.51
    assert max(br.values) / U_F == pytest.approx(fold, abs=1e-4)
    assert all(f.stable for f in br.stability[:i])
    assert abs(br.stability[i - 1].critical) > 0.95          # approaching +1
    after = br.stability[i].critical
    assert abs(after) > 1.0 and abs(after - 1.0) < 0.05       # through +1: a fold
    x0 = cycle_state(m, plant)
    res = section.simulate(0.505 * U_F, duration=40.0, state=x0)
    assert analyze_lco(res.t, res["beta"], output="beta").status != "lco"


def test_asymmetric_fold_on_the_exact_plant(section):
    """The same continuation on the exact Theodorsen plant (seeded with the RFA plant's
    asymmetric cycle; no states, so no Floquet multipliers): a fold within 1e-3 U_F of the
    RFA plant's."""
    import dataclasses

    d = section.params.delta
    v = 0.5 * U_F
    rfa = section.harmonic_plant(v, rfa=True)
    one = harmonic_balance(rfa, frequency_hz=5.0, amplitudes=[1.25 * d])
    seed = np.zeros((1, 9), dtype=complex)
    seed[0, :2] = (1.1 * d, 0.3 * d)
    m = multi_harmonic_balance(rfa, one, harmonics=9, coefficients=seed,
                               offsets=np.array([0.3 * d]))
    exact = section.harmonic_plant(v)
    one_x = harmonic_balance(exact, frequency_hz=5.0, amplitudes=[1.25 * d])
    mx = multi_harmonic_balance(exact, dataclasses.replace(one_x, frequency_hz=m.frequency_hz),
                                harmonics=9, coefficients=m.coefficients,
                                offsets=np.array(m.offsets), max_iter=80)
    assert abs(mx.offsets[0]) > 0.2 * d                        # the asymmetric cycle
    kw = {"bounds": (0.3 * U_F, 0.6 * U_F), "step": 0.002, "max_step": 0.01,
          "max_points": 12, "max_folds": 1}
    bx = continue_multi_branch(lambda v: section.harmonic_plant(v), mx, v, **kw)
    br = continue_multi_branch(lambda v: section.harmonic_plant(v, rfa=True), m, v, **kw)
    assert all(s is None for s in bx.stability)
    assert len(bx.folds) == 1 and len(br.folds) == 1
    assert bx.folds[0] / U_F == pytest.approx(br.folds[0] / U_F, abs=1e-3)


def test_floquet_stability_of_the_asymmetric_branch_against_the_simulation(section):
    """Continued down from 0.50 U_F, the asymmetric cycle is Floquet-stable at 0.46 U_F and
    the simulation started on it keeps it; near 0.43 U_F a complex pair of multipliers is
    outside the unit circle (a secondary Hopf bifurcation, at about a quarter turn), and the
    simulation leaves the cycle for a modulated motion whose period is several cycles."""
    from aeroservo.nonlinear.lco import analyze_lco

    d = section.params.delta
    v = 0.5 * U_F
    plant = section.harmonic_plant(v, rfa=True)
    one = harmonic_balance(plant, frequency_hz=5.0, amplitudes=[1.25 * d])
    seed = np.zeros((1, 9), dtype=complex)
    seed[0, :2] = (1.1 * d, 0.3 * d)
    m = multi_harmonic_balance(plant, one, harmonics=9, coefficients=seed,
                               offsets=np.array([0.3 * d]))
    br = continue_multi_branch(lambda v: section.harmonic_plant(v, rfa=True), m, v,
                               bounds=(0.425 * U_F, 0.6 * U_F), direction=-1.0, step=0.005,
                               max_step=0.02, max_points=30)
    out = {}
    for target in (0.46, 0.43):
        i = int(np.argmin([abs(p / U_F - target) for p in br.values]))
        p, s, f = br.values[i], br.solutions[i], br.stability[i]
        res = section.simulate(p, duration=60.0,
                               state=cycle_state(s, section.harmonic_plant(p, rfa=True)))
        out[target] = (s, f, analyze_lco(res.t, res["beta"], output="beta"))
    s, f, lco = out[0.46]
    assert f.stable and lco.status == "lco"
    assert lco.frequency_hz == pytest.approx(s.frequency_hz, rel=5e-3)
    s, f, lco = out[0.43]
    assert not f.stable and abs(f.critical.imag) > 0.5 * abs(f.critical)   # complex pair
    assert lco.frequency_hz is not None and lco.frequency_hz < 0.5 * s.frequency_hz
