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
