"""Dual-input describing functions (aeroservo.nonlinear.describing) against numerical Fourier
integrals, split at the breakpoint crossings (the integrand is smooth on each piece: a
trigonometric polynomial of degree <= 3, which a 48-point Gauss-Legendre rule integrates to
round-off; adaptive quadrature asked for 1e-13 warned of round-off on large laws)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from aeroservo.errors import ModelError
from aeroservo.models.conner import freeplay_amplitude_ratio, freeplay_describing_function
from aeroservo.nonlinear.describing import describing_function
from aeroservo.nonlinear.elements import FreePlay, PiecewiseLinear

TOL = 1e-10


def _pieces(law, a: float, b: float) -> list[float]:
    """0 .. 2 pi split where b + a sin(theta) crosses a breakpoint."""
    cuts = {0.0, 0.5 * math.pi, 1.5 * math.pi, 2.0 * math.pi}
    for beta in law.breakpoints:
        if a > 0.0 and abs(beta - b) <= a:
            t = math.asin((beta - b) / a)
            cuts.update({t % (2 * math.pi), (math.pi - t) % (2 * math.pi)})
    return sorted(cuts)


_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(48)


def _gauss(g, lo: float, hi: float) -> float:
    """Integral of g over [lo, hi] by the 48-point Gauss-Legendre rule."""
    half, mid = 0.5 * (hi - lo), 0.5 * (hi + lo)
    return half * math.fsum(w * g(mid + half * x) for x, w in zip(_NODES, _WEIGHTS,
                                                                  strict=True))


def _integrals(law, a: float, b: float) -> dict[str, float]:
    """F0, F1 and their derivatives (differentiated under the integral: f' is piecewise
    constant) by Gauss-Legendre quadrature on each piece between crossings."""
    def f(t):
        return float(law.force(b + a * math.sin(t)))

    weights = {"mean": (0, 0.5), "first": (1, 1.0), "cosine": (-1, 1.0)}
    slope_weights = {"mean_db": (0, 0.5), "mean_da": (1, 0.5), "first_db": (1, 1.0),
                     "first_da": (2, 1.0)}
    cuts = _pieces(law, a, b)
    out = dict.fromkeys([*weights, *slope_weights], 0.0)
    for lo, hi in itertools.pairwise(cuts):
        if not hi > lo:
            continue
        # the slope of the piece, from its middle (a piece never straddles a breakpoint)
        k = law.slopes[law.region_index(b + a * math.sin(0.5 * (lo + hi)))]
        for name, (p, scale) in weights.items():
            g = ((lambda t: f(t) * math.cos(t)) if p < 0
                 else (lambda t, p=p: f(t) * math.sin(t) ** p))
            out[name] += scale / math.pi * _gauss(g, lo, hi)
        for name, (p, scale) in slope_weights.items():
            out[name] += scale / math.pi * k * _gauss(lambda t, p=p: math.sin(t) ** p, lo, hi)
    return out


def _scale(law, a: float, b: float) -> float:
    return max(1.0, max(abs(k) for k in law.slopes) * (abs(b) + a)
               + max(abs(v) for v in law.values))


def _check(law, a: float, b: float) -> None:
    df = describing_function(law, a, b)
    ref = _integrals(law, a, b)
    sc = _scale(law, a, b)
    for name in ("mean", "first"):
        assert abs(float(getattr(df, name)) - ref[name]) <= TOL * sc, (name, a, b)
    k = max(1.0, max(abs(v) for v in law.slopes))
    for name in ("mean_da", "mean_db", "first_da", "first_db"):
        assert abs(float(getattr(df, name)) - ref[name]) <= TOL * k, (name, a, b)
    assert abs(ref["cosine"]) <= TOL * sc           # memoryless: no quadrature component
    # gain = first / a, checked where a is a normal float: at a subnormal amplitude (a =
    # 5e-324, hypothesis's find) first = 1.5 a rounds to 2 a, and first / a means nothing
    if a >= np.finfo(float).tiny:
        assert float(df.gain) == pytest.approx(float(df.first) / a, rel=1e-12, abs=1e-12 * k)
        assert float(df.gain_da) == pytest.approx((float(df.first_da) - float(df.gain)) / a,
                                                  rel=1e-9, abs=1e-9 * k / a)
        assert float(df.gain_db) == pytest.approx(float(df.first_db) / a, rel=1e-9,
                                                  abs=1e-9 * k / a)


FREEPLAY = FreePlay("delta", "M", stiffness=2.5, gap=0.3)
TRIMMED = FreePlay.trimmed("delta", "M", stiffness=2.5, gap=0.3, trim=-0.8)
BILINEAR = PiecewiseLinear.from_points("y", "u", [0.0], [0.0], -1.0, -4.0)
PRELOAD = FreePlay("delta", "M", stiffness=1.5, gap=0.2, offset=0.1, preload=0.4)
STOPS = PiecewiseLinear.from_points("y", "u", [-1.0, -0.2, 0.2, 1.0],
                                    [3.2, 0.2, -0.2, -3.2], -20.0, -20.0)
LAWS = {"freeplay": FREEPLAY, "trimmed": TRIMMED, "bilinear": BILINEAR, "preload": PRELOAD,
        "stops": STOPS}


@pytest.mark.parametrize("name", sorted(LAWS))
@pytest.mark.parametrize(("a", "b"), [(0.05, 0.0), (0.3, 0.0), (0.31, 0.02), (1.7, 0.0),
                                      (0.9, -0.4), (2.5, 1.1), (0.25, 0.05), (0.0, 0.7),
                                      (0.4, 9.0), (0.4, -9.0), (1e-9, 0.1)])
def test_elements_against_fourier_integrals(name, a, b):
    _check(LAWS[name], a, b)


#: laws with dyadic breakpoints, so that b = beta +- a is exact in floating point (near the
#: tangency the derivatives in a vary like sqrt(1 - x^2): a rounded b would change them)
DYADIC = {"freeplay": FreePlay("delta", "M", stiffness=2.5, gap=0.375, offset=0.125,
                               preload=0.5),
          "stops": PiecewiseLinear.from_points("y", "u", [-1.0, -0.25, 0.25, 1.0],
                                               [3.25, 0.25, -0.25, -3.25], -20.0, -20.0),
          "bilinear": BILINEAR}


def test_breakpoint_exactly_at_the_extremes_and_the_bias():
    for law in DYADIC.values():
        for beta in law.breakpoints:
            for a in (0.125, 0.625):
                _check(law, a, beta - a)       # the cycle's top touches the breakpoint
                _check(law, a, beta + a)       # its bottom touches it
                _check(law, a, beta)           # centred on it


def test_amplitude_zero_limit_is_the_local_slope():
    law = STOPS
    for b in (-3.0, -0.5, 0.0, 0.6, 4.0):
        df0 = describing_function(law, 0.0, b)
        df = describing_function(law, 1e-7, b)
        k = law.slopes[law.region_index(b)]
        assert float(df0.gain) == k and float(df.gain) == pytest.approx(k, abs=1e-12)
        assert float(df0.mean) == pytest.approx(float(law.force(b)), abs=1e-15)
        assert float(df0.gain_da) == 0.0 and float(df0.gain_db) == 0.0
    # exactly on a breakpoint: the mean of the two slopes; the b-derivative does not exist
    g = describing_function(law, 1e-12, -0.2).gain
    assert float(g) == pytest.approx(0.5 * (law.slopes[1] + law.slopes[2]), abs=1e-12)
    with pytest.raises(ModelError, match="breakpoint"):
        describing_function(law, 0.0, -0.2)


def test_far_beyond_the_breakpoints_is_exactly_linear():
    # the breakpoints out of reach contribute exactly nothing
    df = describing_function(FREEPLAY, 0.25, 7.0)
    assert float(df.gain) == -2.5 and float(df.first) == -2.5 * 0.25
    assert float(df.mean) == float(FREEPLAY.force(7.0))


def test_classical_freeplay_formula_and_the_conner_wrapper():
    x = np.array([1e-12, 0.1, 0.5, 0.9, 1.0])
    n = describing_function(FREEPLAY, FREEPLAY.gap / x, 0.0).gain / -FREEPLAY.stiffness
    classical = 1.0 - 2.0 / math.pi * (np.arcsin(x) + x * np.sqrt(1.0 - x * x))
    np.testing.assert_allclose(n, classical, rtol=0, atol=1e-12)
    ratio = np.array([0.0, 0.5, 1.0, 2.0, 10.0])
    np.testing.assert_allclose(freeplay_describing_function(ratio),
                               -describing_function(FreePlay("y", "u", 1.0, 1.0), ratio).gain,
                               atol=1e-15)
    for kr in (0.05, 0.3, 0.9):
        r = freeplay_amplitude_ratio(kr)
        assert float(freeplay_describing_function(r)) == pytest.approx(kr, abs=1e-13)


def test_broadcasting_and_bad_input():
    df = describing_function(FREEPLAY, np.array([0.1, 0.5, 1.0]), np.array([[0.0], [0.2]]))
    assert df.gain.shape == (2, 3)
    for a, b in ((-0.1, 0.0), (math.nan, 0.0), (0.1, math.inf)):
        with pytest.raises(ModelError, match="describing_function"):
            describing_function(FREEPLAY, a, b)
    with pytest.raises(ModelError, match="expected a FreePlay"):
        describing_function("free play", 0.1)  # type: ignore[arg-type]


@st.composite
def pwl_laws(draw, dyadic: bool = False):
    """A random continuous law of 0-4 breakpoints (multiples of 1/16 if ``dyadic``)."""
    n = draw(st.integers(0, 4))
    if dyadic:
        bps = sorted(v / 16.0 for v in draw(st.lists(st.integers(-48, 48), min_size=n,
                                                      max_size=n, unique=True)))
    else:
        bps = sorted(draw(st.lists(st.floats(-3, 3), min_size=n, max_size=n, unique=True)))
        if any(b2 - b1 < 1e-3 for b1, b2 in itertools.pairwise(bps)):
            bps = [float(i) - 1.5 for i in range(n)]
    slopes = draw(st.lists(st.floats(-5, 5), min_size=n + 1, max_size=n + 1))
    u0 = draw(st.floats(-2, 2))
    forces = [u0]
    for i in range(1, n):
        forces.append(forces[-1] + slopes[i] * (bps[i] - bps[i - 1]))
    if n == 0:
        return PiecewiseLinear("y", "u", (), (slopes[0],), (u0,))
    return PiecewiseLinear.from_points("y", "u", bps, forces[:n], slopes[0], slopes[-1])


@settings(max_examples=60, deadline=None)
@given(law=pwl_laws(), a=st.floats(0.0, 4.0), b=st.floats(-5.0, 5.0))
@example(law=PiecewiseLinear("y", "u", (), (1.5,), (0.0,)), a=5e-324, b=0.0)
def test_random_laws_against_fourier_integrals(law, a, b):
    # a bias on a breakpoint with an amplitude below its resolution (b + a sin t == b in
    # floating point, e.g. a = 4e-262): the reference quadrature cannot see the kink (it
    # takes one region's slope for both halves) while the describing function has the
    # one-sided limit; a == 0 there has no derivative at all
    if a <= 1e-9 * max(1.0, abs(b)) and any(beta == b for beta in law.breakpoints):
        return
    _check(law, a, b)


@settings(max_examples=30, deadline=None)
@given(law=pwl_laws(dyadic=True), m=st.integers(1, 200), pick=st.integers(0, 3),
       side=st.sampled_from([-1, 0, 1]))
def test_random_laws_with_a_breakpoint_at_the_extremes(law, m, pick, side):
    if not law.breakpoints:
        return
    a = m / 64.0
    beta = law.breakpoints[pick % len(law.breakpoints)]
    _check(law, a, beta + side * a)
