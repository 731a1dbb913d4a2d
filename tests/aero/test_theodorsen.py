"""Tests of the exact Theodorsen aerodynamics (aeroservo.aero.theodorsen).

References
----------
Theodorsen, NACA Report 496 (1935); Bisplinghoff, Ashley & Halfman, *Aeroelasticity* (1955),
ch. 5; Hodges & Pierce, *Introduction to Structural Dynamics and Aeroelasticity* (2011), ch. 5;
Glauert, ARC R&M 1095 (1927) for the steady flap loads; Flax, J. Aero. Sci. 20 (1953) for the
reverse-flow theorem.
"""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad
from scipy.linalg import eig, eigvals
from scipy.optimize import brentq
from scipy.special import exp1, roots_legendre

from aeroservo.aero.theodorsen import (
    FlapCoefficients,
    StripSet,
    TheodorsenSection,
    flap_coefficients,
    section_matrix,
    strip_matrices,
    theodorsen_function,
)
from aeroservo.errors import ModelError
from aeroservo.validation.data import path as data_path

# ---------------------------------------------------------------------------------------------
# Theodorsen's function
# ---------------------------------------------------------------------------------------------

# Four-decimal tabulated values of C(k) = F + iG (as in the classic tables, e.g. Bisplinghoff,
# Ashley & Halfman 1955); checked independently against mpmath below.
C_TABLE = [
    (0.1, 0.8319, -0.1723),
    (0.5, 0.5979, -0.1507),
    (1.0, 0.5394, -0.1003),
]


@pytest.mark.parametrize(("k", "f", "g"), C_TABLE)
def test_theodorsen_function_table(k: float, f: float, g: float) -> None:
    ck = theodorsen_function(k)
    assert abs(ck.real - f) <= 5e-5
    assert abs(ck.imag - g) <= 5e-5


def test_theodorsen_function_against_mpmath() -> None:
    mp = pytest.importorskip("mpmath")
    mp.mp.dps = 30
    ks = [1e-150, 1e-8, 1e-3, 0.01, 0.1, 0.3, 0.5, 1.0, 2.0, 5.0, 50.0, 1e4, 9.99e6, 1.001e7, 1e9]
    got = theodorsen_function(np.array(ks))
    for k, c in zip(ks, got, strict=True):
        h1 = mp.hankel2(1, k)
        h0 = mp.hankel2(0, k)
        exact = complex(h1 / (h1 + 1j * h0))
        assert abs(c - exact) <= 1e-14, k


def test_theodorsen_function_limits_and_shape() -> None:
    c0 = theodorsen_function(0.0)
    assert isinstance(c0, np.complex128)
    assert c0 == 1.0
    # large k: C -> 1/2 - i/(8k)
    for k in (1e3, 1e12, 1e100):
        assert abs(theodorsen_function(k) - (0.5 - 0.125j / k)) <= 1.0 / (16.0 * k * k) + 1e-16
    assert abs(theodorsen_function(1e300) - 0.5) < 1e-15
    # small k: C = 1 - pi k / 2 + i k (ln(k/2) + Euler gamma) + O(k^2 ln^2 k)
    k = 1e-6
    approx = 1.0 - math.pi * k / 2 + 1j * k * (math.log(k / 2) + np.euler_gamma)
    assert abs(theodorsen_function(k) - approx) < 1e-9
    grid = np.linspace(0.0, 3.0, 301).reshape(7, 43)
    c = theodorsen_function(grid)
    assert c.shape == (7, 43)
    assert c.dtype == np.complex128
    f = c.real.ravel()
    assert np.all(np.diff(f) < 0.0)  # F decreases monotonically from 1 towards 1/2
    assert np.all(c.imag.ravel()[1:] < 0.0)  # G < 0 for k > 0


@pytest.mark.parametrize("bad", [-1e-3, math.nan, math.inf, [0.1, -0.2], 0.3 + 0.1j, "x"])
def test_theodorsen_function_rejects_bad_k(bad: object) -> None:
    with pytest.raises(ModelError, match="k"):
        theodorsen_function(bad)  # type: ignore[arg-type]


def test_theodorsen_function_error_names_entry() -> None:
    with pytest.raises(ModelError, match=r"k\[2\]"):
        theodorsen_function([0.0, 0.1, math.nan])


# ---------------------------------------------------------------------------------------------
# Flap coefficients
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("c", [-0.9, -0.3, 0.0, 0.4, 0.6, 0.95])
def test_flap_coefficients_closed_forms(c: float) -> None:
    t = flap_coefficients(c, a=-0.35)
    s = math.sqrt(1 - c * c)
    assert t.T4 == pytest.approx(-math.acos(c) + c * s, abs=1e-15)
    assert t.T10 == pytest.approx(s + math.acos(c), abs=1e-15)
    assert t.T6 == t.T2
    assert t.T14 == pytest.approx(1 / 16 - 0.35 * c / 2)
    # apparent-mass energy must be positive: -T3/pi > 0 (flap apparent inertia)
    assert t.T3 < 0.0


def test_flap_coefficients_limits() -> None:
    a = 0.2
    t = flap_coefficients(1.0 - 1e-14, a=a)  # vanishing flap
    for name in ("T1", "T2", "T3", "T4", "T5", "T7", "T8", "T9", "T10", "T11", "T12", "T13"):
        assert abs(getattr(t, name)) < 1e-6, name
    t = flap_coefficients(-1.0 + 1e-14, a=a)  # whole chord, hinge at the leading edge
    pi = math.pi
    expected = {
        "T1": -pi,
        "T2": -(pi**2),
        "T3": -9 * pi**2 / 8,
        "T4": -pi,
        "T5": -(pi**2),
        "T7": -9 * pi / 8,
        "T8": -pi,
        "T10": pi,
        "T11": 3 * pi,
        "T12": pi,
    }
    for name, value in expected.items():
        assert getattr(t, name) == pytest.approx(value, abs=1e-5), name


@pytest.mark.parametrize("bad", [-1.0, 1.0, 1.5, math.nan, None, "0.5"])
def test_flap_coefficients_rejects_bad_hinge(bad: object) -> None:
    with pytest.raises(ModelError, match="c"):
        flap_coefficients(bad, a=0.0)  # type: ignore[arg-type]


def test_flap_coefficients_is_frozen() -> None:
    t = flap_coefficients(0.5, a=0.0)
    assert isinstance(t, FlapCoefficients)
    with pytest.raises(AttributeError):
        t.T1 = 0.0  # type: ignore[misc]


# ---------------------------------------------------------------------------------------------
# Independent reference: thin-airfoil theory solved numerically from first principles
# ---------------------------------------------------------------------------------------------


def _thin_airfoil_q(k: float, a: float, c: float | None, n_terms: int, n_quad: int) -> np.ndarray:
    """Generalized aerodynamic forces of a harmonically moving flat plate with flap, computed
    from first principles without Theodorsen's closed forms (no C(k), no T functions).

    Nondimensional (b = V = rho = 1). Chord x = -cos(theta). The bound vortex sheet is a Glauert
    series gamma = 2 [A0 cot(theta/2) + sum An sin(n theta)] (Kutta condition built in), which
    induces the upwash -A0 + sum An cos(n theta) on the chord. The wake carries the vorticity
    gamma_w(xi) = -i k Gamma exp(-i k (xi - 1)) shed by the circulation Gamma = pi (2 A0 + A1)
    (Kelvin), whose upwash on the chord is -(i k Gamma / 2 pi) e^z E1(z), z = i k (1 - x).
    The Glauert coefficients follow from projecting the boundary condition (upwash = ik z + z')
    on cos(n theta), with Gamma eliminated from the A0, A1 equations. The pressure jump is the
    linearized Bernoulli equation dp = gamma + i k int_{-1}^x gamma, and Q_ij = int dp_j z_i dx.
    Returns the matrix per dynamic pressure q = 1/2 in the (h/b, alpha, beta) basis.
    """
    th_h = math.acos(-c) if c is not None else 0.5 * math.pi
    u, wu = roots_legendre(n_quad)
    u = 0.5 * (u + 1.0)
    wu = 0.5 * wu
    span2 = math.pi - th_h
    # second panel graded towards the trailing edge (log singularity of the wake upwash)
    th = np.concatenate([th_h * u, th_h + span2 * (1.0 - (1.0 - u) ** 3)])
    wq = np.concatenate([th_h * wu, span2 * 3.0 * (1.0 - u) ** 2 * wu])
    x = -np.cos(th)
    z = [-np.ones_like(x), -(x - a)]
    dz = [np.zeros_like(x), -np.ones_like(x)]
    if c is not None:
        flap = (x > c).astype(float)
        z.append(-(x - c) * flap)
        dz.append(-flap)
    zz = np.array(z)
    upwash = 1j * k * zz + np.array(dz)
    n = np.arange(1, n_terms + 1)
    cos_n = np.cos(np.outer(n, th))
    sin_n = np.sin(np.outer(n, th))

    def project(f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return (f * wq).sum(-1) / math.pi, (2.0 / math.pi) * (f * wq) @ cos_n.T

    if k > 0.0:
        zw = 1j * k * 2.0 * np.cos(0.5 * th) ** 2
        g = -(1j * k / (2.0 * math.pi)) * np.exp(zw) * exp1(zw)
    else:
        g = np.zeros_like(x, dtype=complex)
    g0, gn = project(g)
    w0, wn = project(upwash)
    gamma_tot = math.pi * (wn[:, 0] - 2.0 * w0) / (1.0 - math.pi * (2.0 * g0 - gn[0]))
    a0 = -(w0 - gamma_tot * g0)
    an = wn - gamma_tot[:, None] * gn[None, :]
    gamma_sin = 2.0 * (a0[:, None] * (1.0 + np.cos(th)) + (an @ sin_n) * np.sin(th))
    m = n[1:]
    phi = 2.0 * (a0[:, None] * (th + np.sin(th)) + an[:, :1] * 0.5 * (th - 0.5 * np.sin(2 * th)))
    phi += an[:, 1:] @ (
        np.sin(np.outer(m - 1, th)) / (m - 1)[:, None]
        - np.sin(np.outer(m + 1, th)) / (m + 1)[:, None]
    )
    dp_sin = gamma_sin + 1j * k * phi * np.sin(th)
    return 2.0 * np.einsum("iq,jq,q->ij", zz, dp_sin, wq)


CASES = [
    (0.0, -0.2, 0.5),
    (0.05, -0.4, 0.6),
    (0.3, -0.2, None),
    (0.3, 0.3, -0.3),
    (1.0, -0.5, 0.5),
    (2.5, 0.1, 0.8),
    (0.7, -0.6, -0.8),
]


@pytest.mark.parametrize(("k", "a", "c"), CASES)
def test_section_matrix_matches_first_principles(k: float, a: float, c: float | None) -> None:
    ref = _thin_airfoil_q(k, a, c, n_terms=240, n_quad=720)
    got = section_matrix(k, b=1.0, a=a, c=c)
    # every row (one generalized force) to 1e-4 of its largest entry
    scale = np.abs(got).max(axis=1, keepdims=True)
    assert np.all(np.abs(got - ref) <= 1e-4 * scale)


def test_first_principles_converges_to_section_matrix() -> None:
    # the independent solution converges (second order in the number of Glauert terms)
    # to Theodorsen's closed form, not merely close to it
    k, a, c = 0.6, -0.3, 0.55
    got = section_matrix(k, b=1.0, a=a, c=c)
    err = [
        np.abs(_thin_airfoil_q(k, a, c, n_terms=n, n_quad=4 * n) - got).max() for n in (40, 80, 160)
    ]
    assert err[0] / err[1] > 3.0
    assert err[1] / err[2] > 3.0


def test_steady_flap_loads_glauert() -> None:
    # Glauert's thin-airfoil flap loads, by numerical integration of the camber-line slope
    # (dz/dx = -beta aft of the hinge, beta = 1): Cl = pi (2 A0 + A1), Cm_c/4 = pi/4 (A2 - A1)
    b, a, c = 0.7, -0.15, 0.45
    th_h = math.acos(-c)

    def coeff(nn: int) -> float:
        return (2.0 / math.pi) * quad(lambda t: -math.cos(nn * t), th_h, math.pi)[0]

    a0 = (1.0 / math.pi) * quad(lambda t: 1.0, th_h, math.pi)[0]
    a1, a2 = coeff(1), coeff(2)
    cl = math.pi * (2.0 * a0 + a1)
    cm4 = 0.25 * math.pi * (a2 - a1)
    q0 = section_matrix(0.0, b=b, a=a, c=c)
    assert q0[0, 2].real == pytest.approx(-cl * 2.0 * b, rel=1e-12)  # P = -L, L = q 2b Cl
    m_ea = cm4 * (2.0 * b) ** 2 + cl * 2.0 * b * b * (a + 0.5)
    assert q0[1, 2].real == pytest.approx(m_ea, rel=1e-12)
    assert cl == pytest.approx(2.0 * flap_coefficients(c, a=a).T10, rel=1e-12)


# ---------------------------------------------------------------------------------------------
# Typical section: limits, apparent mass, reciprocity
# ---------------------------------------------------------------------------------------------


def test_steady_limit() -> None:
    b, a = 0.9, -0.3
    q0 = section_matrix(0.0, b=b, a=a)
    assert np.all(q0.imag == 0.0)
    # no steady load from plunge displacement; lift slope 2 pi per chord
    assert np.all(q0[:, 0] == 0.0)
    assert -q0[0, 1].real / (2.0 * b) == pytest.approx(2.0 * math.pi, rel=1e-14)
    # lift at the quarter chord: moment about the elastic axis = L b (a + 1/2)
    assert q0[1, 1].real == pytest.approx(4.0 * math.pi * b * b * (a + 0.5), rel=1e-14)
    # small k approaches the steady limit
    np.testing.assert_allclose(section_matrix(1e-9, b=b, a=a), q0, atol=1e-6)


def test_apparent_mass_loads() -> None:
    # noncirculatory loads (Theodorsen 1935; Hodges & Pierce 2011 eq. for L_nc, M_nc):
    # L_nc = pi rho b^2 (h'' + V alpha' - b a alpha''),
    # M_nc = pi rho b^2 (b a h'' - V b (1/2 - a) alpha' - b^2 (1/8 + a^2) alpha'')
    rho, v, b, a, omega = 1.225, 40.0, 0.3, -0.25, 37.0
    k = omega * b / v
    q = 0.5 * rho * v * v
    h, al = 0.01 + 0.002j, 0.03 - 0.01j
    hd, hdd = 1j * omega * h, -(omega**2) * h
    ad, add = 1j * omega * al, -(omega**2) * al
    prb2 = math.pi * rho * b * b
    l_nc = prb2 * (hdd + v * ad - b * a * add)
    m_nc = prb2 * (b * a * hdd - v * b * (0.5 - a) * ad - b * b * (0.125 + a * a) * add)
    a2, a1, a0 = TheodorsenSection(b=b, a=a).noncirculatory()
    f = q * ((1j * k) ** 2 * a2 + 1j * k * a1 + a0) @ np.array([h, al])
    assert f[0] == pytest.approx(-l_nc, rel=1e-13)
    assert f[1] == pytest.approx(m_nc, rel=1e-13)
    # circulatory lift: 2 pi rho V b C(k) (h' + V alpha + b (1/2 - a) alpha')
    l_c = 2 * math.pi * rho * v * b * theodorsen_function(k) * (hd + v * al + b * (0.5 - a) * ad)
    ftot = q * section_matrix(k, b=b, a=a) @ np.array([h, al])
    assert ftot[0] == pytest.approx(-(l_nc + l_c), rel=1e-13)


@settings(max_examples=40, deadline=None)
@given(a=st.floats(-2.0, 2.0), c=st.floats(-0.99, 0.99), b=st.floats(0.05, 5.0))
def test_apparent_mass_symmetric_negative_definite(a: float, c: float, b: float) -> None:
    # the apparent mass is the Hessian of the fluid kinetic energy: symmetric positive definite;
    # A2 multiplies (ik)^2 = -k^2 in Q, so A2 = -(apparent mass) * 2/(rho b^2) scaling
    a2, _, _ = TheodorsenSection(b=b, a=a, c=c).noncirculatory()
    np.testing.assert_allclose(a2, a2.T, rtol=0, atol=1e-12 * np.abs(a2).max())
    assert np.all(np.linalg.eigvalsh(a2) < 0.0)


@settings(max_examples=30, deadline=None)
@given(
    a1=st.floats(-1.5, 1.5),
    a2=st.floats(-1.5, 1.5),
    c=st.floats(-0.95, 0.95),
    k=st.floats(0.0, 4.0),
)
def test_change_of_elastic_axis_is_a_congruence(a1: float, a2: float, c: float, k: float) -> None:
    # work conjugacy: with x2 = T x1 (h2 = h1 + (a2 - a1) b alpha), Q(a1) = T^T Q(a2) T
    b = 0.8
    t = np.eye(3)
    t[0, 1] = (a2 - a1) * b
    q1 = section_matrix(k, b=b, a=a1, c=c)
    q2 = section_matrix(k, b=b, a=a2, c=c)
    np.testing.assert_allclose(q1, t.T @ q2 @ t, rtol=0, atol=1e-11 * np.abs(q1).max())


@pytest.mark.parametrize("k", [0.0, 0.2, 1.3])
def test_hinge_at_leading_edge_is_pitch_about_leading_edge(k: float) -> None:
    # c -> -1: the flap is the whole chord rotating about the leading edge, i.e. alpha' = alpha
    # + beta and h' = h + (1 + a) b beta for the rigid section
    b, a = 0.6, -0.1
    t = np.array([[1.0, 0.0, (1.0 + a) * b], [0.0, 1.0, 1.0]])
    q3 = section_matrix(k, b=b, a=a, c=-1.0 + 1e-12)
    q2 = section_matrix(k, b=b, a=a)
    np.testing.assert_allclose(q3, t.T @ q2 @ t, rtol=0, atol=2e-5 * np.abs(q2).max())


def test_vanishing_flap() -> None:
    q3 = section_matrix([0.0, 0.5], b=1.0, a=0.0, c=1.0 - 1e-14)
    # flap terms vanish like sqrt(1 - c^2) ~ 1.4e-7 (the section matrix entries are O(10))
    assert np.abs(q3[..., 2, :]).max() < 1e-5
    assert np.abs(q3[..., :, 2]).max() < 1e-5


@pytest.mark.parametrize("k", [0.05, 0.4, 2.0])
def test_reverse_flow_theorem(k: float) -> None:
    # Flax's reverse-flow theorem: <w1, A w2> = <M w2, A M w1> (M mirrors the chord). For the
    # linear upwash basis {1, x/b}: G01 = -G10, G = Z^-T Q (D_k Z)^-1, Z the mode shapes and D_k
    # the upwash operator (i omega/V + d/dx) in that basis. G must not depend on a either.
    b = 1.3
    gs = []
    for a in (-0.6, 0.0, 0.45):
        z = np.array([[-1.0, a * b], [0.0, -b]])
        dk = np.array([[1j * k / b, 1.0 / b], [0.0, 1j * k / b]])
        g = np.linalg.inv(z.T) @ section_matrix(k, b=b, a=a) @ np.linalg.inv(dk @ z)
        assert abs(g[0, 1] + g[1, 0]) < 1e-12 * abs(g[0, 1])
        gs.append(g)
    np.testing.assert_allclose(gs[0], gs[1], rtol=1e-12)
    np.testing.assert_allclose(gs[0], gs[2], rtol=1e-12)


def test_plunge_is_always_damped() -> None:
    # work per cycle of the air on a plunging section, pi q |h|^2 Im Q_hh = -4 pi^2 q k F |h|^2
    k = np.linspace(0.01, 5.0, 50)
    qhh = section_matrix(k, b=0.5, a=0.2)[:, 0, 0]
    assert np.all(qhh.imag < 0.0)
    np.testing.assert_allclose(qhh.imag, -4 * math.pi * k * theodorsen_function(k).real)


def test_shapes_scaling_and_slicing() -> None:
    ks = np.array([0.0, 0.1, 0.5, 1.0])
    q3 = section_matrix(ks, b=0.4, a=-0.2, c=0.6)
    q2 = section_matrix(ks, b=0.4, a=-0.2)
    assert q3.shape == (4, 3, 3)
    assert q2.shape == (4, 2, 2)
    np.testing.assert_array_equal(q2, q3[:, :2, :2])
    assert section_matrix(0.3, b=0.4, a=-0.2, c=0.6).shape == (3, 3)
    np.testing.assert_array_equal(section_matrix(0.1, b=0.4, a=-0.2, c=0.6), q3[1])
    # units: Q_hh dimensionless, h-angle entries ~ b, angle-angle entries ~ b^2
    qb1 = section_matrix(0.37, b=1.0, a=-0.2, c=0.6)
    qb2 = section_matrix(0.37, b=2.5, a=-0.2, c=0.6)
    d = np.diag([1.0, 2.5, 2.5])
    np.testing.assert_allclose(qb2, d @ qb1 @ d, rtol=1e-14)
    sec = TheodorsenSection(b=0.4, a=-0.2, c=0.6)
    assert sec.ndof == 3
    assert TheodorsenSection(b=0.4, a=-0.2).ndof == 2
    np.testing.assert_array_equal(sec.matrix(ks), q3)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"b": 0.0, "a": 0.0}, "b"),
        ({"b": -1.0, "a": 0.0}, "b"),
        ({"b": math.nan, "a": 0.0}, "b"),
        ({"b": 1.0, "a": math.inf}, "a"),
        ({"b": 1.0, "a": 0.0, "c": 1.0}, "c"),
        ({"b": 1.0, "a": 0.0, "c": -1.2}, "c"),
        ({"b": 1.0, "a": 0.0, "c": math.nan}, "c"),
    ],
)
def test_section_rejects_bad_input(kwargs: dict, match: str) -> None:
    with pytest.raises(ModelError, match=match):
        TheodorsenSection(**kwargs)


def test_section_rejects_bad_k() -> None:
    with pytest.raises(ModelError, match="k"):
        section_matrix(-0.1, b=1.0, a=0.0)


# ---------------------------------------------------------------------------------------------
# Hodges & Pierce 2-DOF flutter and divergence (flutter solvers live here, not in the library)
# ---------------------------------------------------------------------------------------------

# Hodges & Pierce (2011) ch. 5 example; reference values derived independently (exact
# Theodorsen, p-k), copied from hodges_pierce/reference.toml of the packaged validation data.
HP = {"a": -0.2, "x_theta": 0.1, "mu": 20.0, "r2": 0.24, "sigma": 0.4}
HP_FLUTTER_SPEED = 2.184  # U_F / (b omega_theta), tolerance 1 %
HP_FLUTTER_FREQ = 0.649  # omega_F / omega_theta, tolerance 2 %
HP_DIVERGENCE = 2.0 * math.sqrt(2.0)  # closed form

_HP_TOML = data_path("hodges_pierce", "reference.toml")


def _hp_structure(b: float = 1.0, rho: float = 1.0, w_theta: float = 1.0):
    m = HP["mu"] * math.pi * rho * b * b
    xt, r2 = HP["x_theta"], HP["r2"]
    mass = m * np.array([[1.0, xt * b], [xt * b, r2 * b * b]])
    stiff = m * np.diag([(HP["sigma"] * w_theta) ** 2, r2 * b * b * w_theta**2])
    return mass, stiff


def test_hp_reference_file_agrees() -> None:
    ref = tomllib.loads(_HP_TOML.read_text())
    assert ref["parameters"] == HP
    assert ref["reference"]["flutter_speed_nondim"] == HP_FLUTTER_SPEED
    assert ref["reference"]["flutter_frequency_ratio"] == HP_FLUTTER_FREQ
    assert ref["reference"]["divergence_speed_nondim"] == pytest.approx(HP_DIVERGENCE, abs=1e-3)


def _k_method_flutter() -> tuple[float, float]:
    """k-method (V-g): [M + rho b^2/(2 k^2) Q(ik)] x = (1 + i g)/omega^2 K x; flutter at g = 0."""
    b = rho = 1.0
    mass, stiff = _hp_structure(b, rho)

    def branch(k: float) -> tuple[np.ndarray, np.ndarray]:
        lam = eig(mass + rho * b * b / (2.0 * k * k) * section_matrix(k, b=b, a=HP["a"]), stiff)[0]
        return 1.0 / np.sqrt(lam.real), lam.imag / lam.real

    def g_of(k: float) -> float:
        w, g = branch(k)
        return float(g[np.argmax(w)])  # the pitch branch (higher frequency) flutters

    ks = np.linspace(0.1, 1.0, 37)
    gs = np.array([g_of(k) for k in ks])
    i = int(np.flatnonzero(np.diff(np.sign(gs)))[0])
    kf = brentq(g_of, ks[i], ks[i + 1], xtol=1e-14)
    wf = float(branch(kf)[0].max())
    return wf * b / kf, wf


def _pk_damping(u: float, p_guess: complex) -> complex:
    """p-k: solve det((p U/b)^2 M + K - q Q(i Im p)) = 0 for the root near p_guess by
    iterating on k = Im p (Hodges & Pierce 2011, ch. 5)."""
    b = rho = 1.0
    mass, stiff = _hp_structure(b, rho)
    q = 0.5 * rho * u * u
    p = p_guess
    for _ in range(200):
        qk = section_matrix(abs(p.imag), b=b, a=HP["a"])
        a_ss = np.block(
            [
                [np.zeros((2, 2)), np.eye(2)],
                [-np.linalg.solve(mass, stiff - q * qk), np.zeros((2, 2))],
            ]
        )
        roots = eigvals(a_ss) * b / u
        p_new = roots[np.argmin(np.abs(roots - p))]
        if abs(p_new - p) < 1e-13:
            return p_new
        p = p_new
    raise AssertionError("p-k iteration did not converge")


def test_hodges_pierce_flutter() -> None:
    uf, wf = _k_method_flutter()
    assert uf == pytest.approx(HP_FLUTTER_SPEED, rel=0.01)
    assert wf == pytest.approx(HP_FLUTTER_FREQ, rel=0.02)
    # p-k: track the pitch branch from low speed and find where its damping changes sign
    us = np.linspace(0.5, 2.5, 21)
    p = 1j / us[0]
    damping = []
    for u_prev, u in zip(np.r_[us[0], us[:-1]], us, strict=True):
        p = _pk_damping(u, p * u_prev / u)
        damping.append((u, p))
    re = np.array([pp.real for _, pp in damping])
    i = int(np.flatnonzero(re > 0.0)[0])
    p_start = damping[i - 1][1]
    u_pk = brentq(
        lambda u: _pk_damping(u, p_start * us[i - 1] / u).real, us[i - 1], us[i], xtol=1e-12
    )
    w_pk = _pk_damping(u_pk, p_start * us[i - 1] / u_pk).imag * u_pk
    assert u_pk == pytest.approx(uf, rel=1e-6)
    assert w_pk == pytest.approx(wf, rel=1e-6)


def test_hodges_pierce_divergence() -> None:
    b = rho = 1.0
    _, stiff = _hp_structure(b, rho)
    q0 = section_matrix(0.0, b=b, a=HP["a"]).real
    lam = eigvals(stiff, q0)  # K x = q Q(0) x
    q_d = min(v.real for v in lam if np.isfinite(v) and v.real > 0 and abs(v.imag) < 1e-12)
    u_d = math.sqrt(2.0 * q_d / rho) / b
    assert u_d == pytest.approx(HP_DIVERGENCE, rel=1e-12)


# ---------------------------------------------------------------------------------------------
# Strip theory
# ---------------------------------------------------------------------------------------------


def test_uniform_strips_integrate_to_section_times_span() -> None:
    n, span, b, a, c = 8, 3.2, 0.45, -0.3, 0.55
    w = np.full(n, span / n)
    strips = StripSet(
        y=(np.arange(n) + 0.5) * span / n, width=w, b=np.full(n, b), a=np.full(n, a), c=[c] * n
    )
    ks = np.array([0.0, 0.2, 0.9])
    qs = strip_matrices(strips, ks, b_ref=b)
    assert qs.shape == (3, n, 3, 3)
    np.testing.assert_allclose(qs.sum(axis=1), span * section_matrix(ks, b=b, a=a, c=c), rtol=1e-13)
    # rigid pitch of the whole wing through a mode shape: sum phi^T Q phi = span Q_alpha_alpha
    phi = np.array([0.0, 1.0, 0.0])
    gaf = np.einsum("i,...jik,k->...", phi, qs, phi)
    np.testing.assert_allclose(gaf, span * section_matrix(ks, b=b, a=a, c=c)[:, 1, 1], rtol=1e-13)


def test_strips_use_local_reduced_frequency() -> None:
    b_ref = 0.5
    strips = StripSet(y=[0.5, 1.5], width=[1.0, 0.5], b=[0.5, 1.0], a=[-0.2, 0.1])
    assert strips.ndof == 2 and strips.n_strips == 2
    q = strip_matrices(strips, 0.3, b_ref=b_ref)
    assert q.shape == (2, 2, 2)
    np.testing.assert_allclose(q[0], section_matrix(0.3, b=0.5, a=-0.2))
    np.testing.assert_allclose(q[1], 0.5 * section_matrix(0.6, b=1.0, a=0.1))


def test_strips_without_flap_in_flapped_set() -> None:
    strips = StripSet(y=[0.5, 1.5], width=[1.0, 1.0], b=[0.4, 0.4], a=[-0.2, -0.2], c=[None, 0.6])
    q = strip_matrices(strips, [0.0, 0.4], b_ref=0.4)
    assert q.shape == (2, 2, 3, 3)
    assert np.all(q[:, 0, 2, :] == 0) and np.all(q[:, 0, :, 2] == 0)
    np.testing.assert_allclose(q[:, 0, :2, :2], section_matrix([0.0, 0.4], b=0.4, a=-0.2))
    np.testing.assert_allclose(q[:, 1], section_matrix([0.0, 0.4], b=0.4, a=-0.2, c=0.6))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"width": [1.0]}, "width"),
        ({"width": [1.0, -1.0]}, r"width\[1\]"),
        ({"b": [0.4, 0.0]}, r"b\[1\]"),
        ({"a": [0.0, math.nan]}, r"a\[1\]"),
        ({"y": []}, "y"),
        ({"c": [0.5]}, "c"),
        ({"c": [0.5, 1.2]}, r"c\[1\]"),
        ({"c": 0.5}, "c"),
    ],
)
def test_strips_reject_bad_input(kwargs: dict, match: str) -> None:
    base = {"y": [0.5, 1.5], "width": [1.0, 1.0], "b": [0.4, 0.4], "a": [-0.2, -0.2]}
    base.update(kwargs)
    with pytest.raises(ModelError, match=match):
        StripSet(**base)


def test_strip_matrices_rejects_bad_arguments() -> None:
    strips = StripSet(y=[0.5], width=[1.0], b=[0.4], a=[0.0])
    with pytest.raises(ModelError, match="b_ref"):
        strip_matrices(strips, 0.1, b_ref=0.0)
    with pytest.raises(ModelError, match="k"):
        strip_matrices(strips, -0.1, b_ref=0.4)
    with pytest.raises(ModelError, match="strips"):
        strip_matrices("strips", 0.1, b_ref=0.4)  # type: ignore[arg-type]
    assert not strips.width.flags.writeable
