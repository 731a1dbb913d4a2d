"""Harmonic-balance plants: the state-space plant's H against python-control's frequency
response, the exact Theodorsen plant against the RFA plant, analytic dH/domega against
finite differences."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from aeroservo.aero.theodorsen.function import theodorsen_function
from aeroservo.analysis.harmonic import HarmonicPlant, StateSpaceHarmonicPlant
from aeroservo.analysis.harmonic.solve import harmonic_derivative
from aeroservo.errors import ExtrapolationWarning, ModelError
from aeroservo.models.conner import build_conner
from aeroservo.models.conner.harmonic import theodorsen_derivative
from aeroservo.nonlinear.elements import FreePlay


@pytest.fixture(scope="module")
def section():
    return build_conner()


def test_protocol(section):
    assert isinstance(section.harmonic_plant(7.0), HarmonicPlant)
    assert isinstance(section.harmonic_plant(7.0, rfa=True), HarmonicPlant)


def test_state_space_plant_is_the_frequency_response_of_the_disconnected_plant(section):

    v = 8.0
    hp = section.harmonic_plant(v, rfa=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        ss = section.plant(v, "disconnected")
    sys = ss.to_control()
    i_in = ss.input_index("M_flap")
    rows = [ss.output_index(o) for o in ("delta_flap", "h", "alpha", "beta")]
    for f in (0.5, 3.0, 4.8, 9.7, 20.0):
        w = 2.0 * math.pi * f
        g = np.asarray(sys(1j * w))                     # python-control: C (sI - A)^-1 B + D
        ref = g[rows, i_in]
        h = hp.harmonic(w)[0, 0]
        out = hp.output_harmonic(w)[:, 0]
        scale = np.max(np.abs(ref))
        assert abs(h - ref[0]) <= 1e-10 * scale
        np.testing.assert_allclose(out, ref[1:], rtol=0, atol=1e-10 * scale)
    h0, s_bar = hp.mean()
    dc = np.asarray(sys.dcgain())[rows[0], i_in]
    assert h0[0, 0] == pytest.approx(float(dc), rel=1e-10) and s_bar.tolist() == [0.0]


def test_state_space_derivative_against_differences(section):
    hp = section.harmonic_plant(8.0, rfa=True)
    for w in (10.0, 30.0, 60.0):
        np.testing.assert_allclose(hp.harmonic_derivative(w), _richardson(hp.harmonic, w),
                                   rtol=1e-8)
        np.testing.assert_allclose(hp.output_harmonic_derivative(w),
                                   _richardson(hp.output_harmonic, w), rtol=1e-8, atol=1e-15)


def test_exact_plant_against_the_rfa_plant(section):
    # the RFA fits Theodorsen's matrix to ~1e-3: the two plants agree to that
    for v in (5.0, 8.0, 12.0):
        ex, rf = section.harmonic_plant(v), section.harmonic_plant(v, rfa=True)
        for f in (2.0, 4.5, 6.0, 10.0):
            w = 2 * math.pi * f
            a, b = ex.output_harmonic(w), rf.output_harmonic(w)
            assert np.max(np.abs(a - b)) <= 1e-2 * np.max(np.abs(a))
        assert ex.mean()[0][0, 0] == pytest.approx(rf.mean()[0][0, 0], rel=1e-6)


def test_exact_derivatives_against_differences(section):
    for k in (0.05, 0.3, 1.0, 2.5):
        h = 1e-5 * k
        fd = (theodorsen_function(k + h) - theodorsen_function(k - h)) / (2 * h)
        assert abs(theodorsen_derivative(k) - fd) <= 1e-8 * abs(fd)
    hp = section.harmonic_plant(9.0)
    for w in (8.0, 30.0, 70.0):
        np.testing.assert_allclose(hp.harmonic_derivative(w),
                                   _richardson(hp.harmonic, w), rtol=1e-8)
        np.testing.assert_allclose(hp.output_harmonic_derivative(w),
                                   _richardson(hp.output_harmonic, w), rtol=1e-7, atol=1e-14)


def _richardson(f, w):
    h = 1e-4 * w
    d1 = (f(w + h) - f(w - h)) / (2 * h)
    d2 = (f(w + h / 2) - f(w - h / 2)) / h
    return (4 * d2 - d1) / 3


def test_numerical_derivative_fallback_is_accurate(section):
    """A plant without harmonic_derivative: the solver's differences match the analytic
    derivative (the accuracy the solver relies on)."""
    exact = section.harmonic_plant(9.0)

    class Bare:
        elements = exact.elements
        outputs = exact.outputs
        harmonic = staticmethod(exact.harmonic)
        mean = staticmethod(exact.mean)
        output_harmonic = staticmethod(exact.output_harmonic)
        output_mean = staticmethod(exact.output_mean)

    for w in (10.0, 30.0, 60.0):
        np.testing.assert_allclose(harmonic_derivative(Bare(), w), exact.harmonic_derivative(w),
                                   rtol=1e-9)


def test_bad_plants(section):
    ss = section.plant(8.0, "disconnected")
    fp = FreePlay("delta_flap", "M_flap", 1.0, 0.1)
    with pytest.raises(ModelError, match="no output named"):
        StateSpaceHarmonicPlant(ss, (FreePlay("nope", "M_flap", 1.0, 0.1),))
    with pytest.raises(ModelError, match="command"):
        StateSpaceHarmonicPlant(ss, (FreePlay("delta_flap", "M_flap", 1.0, 0.1,
                                              command="pilot"),))
    with pytest.raises(ModelError, match="at least one element"):
        StateSpaceHarmonicPlant(ss, ())
    hp = StateSpaceHarmonicPlant(ss, (fp,))
    with pytest.raises(ModelError, match="omega"):
        hp.harmonic(-1.0)
    with pytest.raises(ModelError, match="omega"):
        section.harmonic_plant(8.0).harmonic(0.0)
