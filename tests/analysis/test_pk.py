"""Tests of the p-k method on tabulated Q(ik) (aeroservo.analysis.pk).

References: Hassig, J. Aircraft 8(11), 1971 (p-k method); Rodden & Bellinger, J. Aircraft
19(7), 1982 (British form, divergence); Hodges & Pierce, *Introduction to Structural Dynamics
and Aeroelasticity* (2011), ch. 5; validation/hodges_pierce/reference.toml.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import tomllib

import numpy as np
import pytest

from aeroservo.analysis import (
    PK,
    ExtrapolationWarning,
    PKResult,
    flutter_points,
    pk_analysis,
    root_locus,
    vg_data,
)
from aeroservo.errors import ModelError
from aeroservo.models.typical_section import Flap, hodges_pierce_section
from aeroservo.rfa import Constraints, MinimumState, Roger
from conftest import VALIDATION

HP_FILE = VALIDATION / "hodges_pierce" / "reference.toml"

#: Tabulated reduced frequencies for the p-k: k = 0 and a logarithmic grid to k = 6 (the pitch
#: mode at the lowest speed has k = omega_theta b / V ~ 5).
K_TAB = np.concatenate([[0.0], np.geomspace(1e-4, 6.0, 120)])
SPEEDS_ND = np.linspace(0.2, 3.2, 61)  # U / (b omega_theta)


def hp_reference() -> dict:
    with HP_FILE.open("rb") as fh:
        return tomllib.load(fh)["reference"]


@functools.cache
def pk_result(form: str = "british", b: float = 1.0, omega_theta: float = 1.0):
    sec = hodges_pierce_section(b=b, omega_theta=omega_theta)
    res = pk_analysis_of(sec, form)
    return sec, res, flutter_points(res.locus)


def pk_analysis_of(sec, form: str, k_tab: np.ndarray = K_TAB, **kw) -> PKResult:
    return pk_analysis(
        sec.Mhh,
        None,
        sec.Khh,
        k_tab,
        sec.gaf(k_tab),
        reference_length=sec.b,
        rho=sec.rho,
        speeds=kw.pop("speeds", SPEEDS_ND * sec.b * sec.omega_theta),
        method=PK(form=form),
        **kw,
    )


def single(points, kind: str):
    found = [p for p in points if p.kind == kind]
    assert len(found) == 1, points
    return found[0]


def test_pk_hodges_pierce_british() -> None:
    sec, res, points = pk_result()
    ref = hp_reference()
    f, d = single(points, "flutter"), single(points, "divergence")
    # measured: U_F/(b omega_theta) = 2.18392, omega_F/omega_theta = 0.64898, k_F = 0.29716
    assert sec.speed_ratio(f.speed) == pytest.approx(ref["flutter_speed_nondim"], rel=0.01)
    assert f.frequency_rad_s / sec.omega_theta == pytest.approx(
        ref["flutter_frequency_ratio"], rel=0.02
    )
    assert f.reduced_frequency == pytest.approx(f.frequency_rad_s * sec.b / f.speed)
    # divergence: a real root through zero exactly where K - q Q(0) is singular
    assert sec.speed_ratio(d.speed) == pytest.approx(ref["divergence_speed_nondim"], rel=0.01)
    assert sec.speed_ratio(d.speed) == pytest.approx(2.0 * math.sqrt(2.0), rel=1e-9)
    assert f.refined and d.refined and f.speed_end is None
    assert res.converged.all()
    assert not res.extrapolated.any()
    assert res.locus.n_roots == 4
    np.testing.assert_allclose(res.structural_frequencies, [0.3984, 1.0255], atol=1e-4)
    # the plunge mode turns into a pair of real roots before divergence (k = 0 there)
    assert res.real[-1, 0] and not res.real[0, 0]
    assert np.all(res.k[res.real] == 0.0)
    assert np.all(res.roots[res.real.repeat(2, axis=1)].imag == 0.0)


def test_pk_hassig_form_gives_the_same_flutter_point() -> None:
    # both forms coincide where Re p = 0
    _, _, points_b = pk_result("british")
    _, res, points_h = pk_result("hassig")
    fb, fh = single(points_b, "flutter"), single(points_h, "flutter")
    assert fh.speed == pytest.approx(fb.speed, rel=1e-8)
    assert fh.frequency_hz == pytest.approx(fb.frequency_hz, rel=1e-8)
    assert res.form == "hassig" and res.converged.all()


def test_pk_and_state_space_agree() -> None:
    sec, _, points = pk_result()
    f_pk, d_pk = single(points, "flutter"), single(points, "divergence")
    k_fit = np.concatenate([[0.0], np.geomspace(1e-3, 2.0, 60)])
    for method in (Roger(n_lags=4, optimize_roots=True), MinimumState(n_lags=4)):
        rfa = method.fit(k_fit, sec.gaf(k_fit), sec.b, constraints=Constraints(steady=True))
        locus = root_locus(sec.state_family(rfa), SPEEDS_ND, reference_length=sec.b)
        ss = flutter_points(locus)
        f_ss, d_ss = single(ss, "flutter"), single(ss, "divergence")
        # measured: relative differences 5e-4 (Roger) / 1e-3 (MS) in speed, < 2e-3 in
        # frequency; divergence from the steady forces, matched exactly by both fits
        assert f_ss.speed == pytest.approx(f_pk.speed, rel=0.003)
        assert f_ss.frequency_hz == pytest.approx(f_pk.frequency_hz, rel=0.005)
        assert d_ss.speed == pytest.approx(d_pk.speed, rel=1e-6)


def test_pk_speed_scaling_invariance() -> None:
    # b = 0.5 m, omega_theta = 2 pi 5 rad/s at sea level: same U/(b omega_theta), omega/omega_theta
    sec1, _, p1 = pk_result()
    sec2, _, p2 = pk_result("british", 0.5, 2.0 * math.pi * 5.0)
    assert len(p1) == len(p2)
    for a, b in zip(p1, p2, strict=True):
        assert a.kind == b.kind
        assert sec2.speed_ratio(b.speed) == pytest.approx(sec1.speed_ratio(a.speed), rel=1e-8)
        assert b.frequency_rad_s / sec2.omega_theta == pytest.approx(
            a.frequency_rad_s / sec1.omega_theta, rel=1e-8, abs=1e-12
        )
    assert single(p2, "flutter").frequency_hz == pytest.approx(0.649 * 5.0, rel=0.02)


def test_pk_is_exact_for_quasi_steady_aerodynamics() -> None:
    # Q(ik) = Q0 + ik Q1 (quasi-steady, no apparent mass): the British p-k equation is then the
    # exact characteristic equation s^2 M + s (-q L/V Q1) + K - q Q0 = 0, so its roots are the
    # eigenvalues of the corresponding state matrix at every speed, real roots included
    sec = hodges_pierce_section()
    r, s0, s1 = sec.aero.circulatory()
    _, a1, a0 = sec.aero.noncirculatory()
    q0, q1 = a0 + np.outer(r, s0), a1 + np.outer(r, s1)
    k_tab = np.linspace(0.0, 6.0, 31)
    q_tab = q0[None] + 1j * k_tab[:, None, None] * q1[None]
    m_inv = np.linalg.inv(sec.Mhh)

    def family(speed: float) -> np.ndarray:
        q = 0.5 * sec.rho * speed**2
        return np.block(
            [
                [np.zeros((2, 2)), np.eye(2)],
                [-m_inv @ (sec.Khh - q * q0), m_inv @ (q * sec.b / speed * q1)],
            ]
        )

    res = pk_analysis(
        sec.Mhh,
        np.zeros((2, 2)),
        sec.Khh,
        k_tab,
        q_tab,
        reference_length=sec.b,
        rho=sec.rho,
        speeds=SPEEDS_ND,
    )
    for i, speed in enumerate(res.speeds):
        exact = np.sort_complex(np.linalg.eigvals(family(speed)))
        np.testing.assert_allclose(np.sort_complex(res.roots[i]), exact, atol=1e-10)
    assert res.real.any()
    p_pk = flutter_points(res.locus)
    p_ss = flutter_points(root_locus(family, SPEEDS_ND))
    assert [p.kind for p in p_pk] == [p.kind for p in p_ss] == ["flutter", "divergence"]
    for a, b in zip(p_pk, p_ss, strict=True):
        assert a.speed == pytest.approx(b.speed, rel=1e-9)
        assert a.frequency_hz == pytest.approx(b.frequency_hz, rel=1e-9, abs=1e-12)


def test_pk_three_dof_with_stiff_flap_approaches_two_dof() -> None:
    sec2, _, p2 = pk_result()
    sec3 = dataclasses.replace(sec2, flap=Flap(c=0.6, x_beta=0.0, r2_beta=0.001, sigma_beta=20.0))
    k_tab = np.concatenate([[0.0], np.geomspace(1e-4, 120.0, 160)])
    res = pk_analysis_of(sec3, "british", k_tab, speeds=SPEEDS_ND[1:])
    points = flutter_points(res.locus)
    f3, f2 = single(points, "flutter"), single(p2, "flutter")
    # measured: 2.1832 (3 DOF) vs 2.1839 (2 DOF)
    assert f3.speed == pytest.approx(f2.speed, rel=0.002)
    assert f3.frequency_hz == pytest.approx(f2.frequency_hz, rel=0.002)
    d3 = single(points, "divergence")
    assert d3.speed == pytest.approx(sec3.divergence_speed(), rel=1e-9)
    assert res.locus.n_roots == 6


def test_pk_vectors_and_vg_data() -> None:
    sec = hodges_pierce_section()
    res = pk_analysis_of(sec, "british", store_vectors=True, speeds=[1.0, 1.5, 2.0, 2.5])
    assert res.locus.vectors.shape == (4, 2, 4)
    np.testing.assert_allclose(np.linalg.norm(res.locus.vectors, axis=1), 1.0)
    vg = vg_data(res.locus)
    assert vg.frequency_hz.shape[0] == 4
    # the pitch-dominated flutter branch: its damping ratio changes sign between 2.0 and 2.5
    j = vg.branches.index(2)
    assert vg.damping_ratio[2, j] > 0.0 > vg.damping_ratio[3, j]
    np.testing.assert_allclose(vg.g, 2.0 * vg.damping_ratio)
    # solutions satisfy the p-k equation at their own k (Hassig form residual at Re p ~ 0 is
    # checked at the flutter point)
    sec, _, points = pk_result()
    f = single(points, "flutter")
    q = 0.5 * sec.rho * f.speed**2
    k = f.reduced_frequency
    dyn = f.root**2 * sec.Mhh + sec.Khh - q * sec.gaf(k)
    assert np.linalg.norm(dyn @ f.eigenvector) <= 1e-6 * np.linalg.norm(sec.Khh)


def test_pk_warns_outside_the_table() -> None:
    sec = hodges_pierce_section()
    k_short = np.linspace(0.0, 0.5, 21)
    with pytest.warns(ExtrapolationWarning, match="outside the tabulated range"):
        res = pk_analysis_of(sec, "british", k_short, speeds=[0.5, 1.0, 2.0])
    assert res.extrapolated[0].all()  # k = omega b / V ~ 0.8 and 2 at V = 0.5
    assert not res.extrapolated[2, 1]


# ---------------------------------------------------------------------------------------------
# Bad input
# ---------------------------------------------------------------------------------------------


def _args(sec):
    return (sec.Mhh, None, sec.Khh, K_TAB, sec.gaf(K_TAB))


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"rho": 0.0}, "rho"),
        ({"rho": -1.225}, "rho"),
        ({"reference_length": 0.0}, "reference_length"),
        ({"speeds": [1.0, 0.5]}, "increasing"),
        ({"speeds": [0.0, 1.0]}, "> 0"),
        ({"speeds": [-1.0]}, "> 0"),
        ({"method": "british"}, "PK"),
    ],
)
def test_pk_bad_arguments(kw: dict, match: str) -> None:
    sec = hodges_pierce_section()
    opts = {"reference_length": sec.b, "rho": sec.rho, "speeds": [1.0, 2.0]} | kw
    with pytest.raises(ModelError, match=match):
        pk_analysis(*_args(sec), **opts)


def test_pk_bad_tables_and_matrices() -> None:
    sec = hodges_pierce_section()
    opts = {"reference_length": sec.b, "rho": sec.rho, "speeds": [1.0, 2.0]}
    q = sec.gaf(K_TAB)
    with pytest.raises(ModelError, match="Q: expected shape"):
        pk_analysis(sec.Mhh, None, sec.Khh, K_TAB, q[:, :1], **opts)
    with pytest.raises(ModelError, match="increasing"):
        pk_analysis(sec.Mhh, None, sec.Khh, K_TAB[::-1], q, **opts)
    bad = q.copy()
    bad[0, 0, 1] += 1j
    with pytest.raises(ModelError, match="Im Q"):
        pk_analysis(sec.Mhh, None, sec.Khh, K_TAB, bad, **opts)
    with pytest.raises(ModelError, match="Mhh"):
        pk_analysis(np.zeros((2, 2)), None, sec.Khh, K_TAB, q, **opts)
    with pytest.raises(ModelError, match="Khh"):
        pk_analysis(sec.Mhh, None, np.eye(3), K_TAB, q, **opts)
    with pytest.raises(ModelError, match="Bhh"):
        pk_analysis(sec.Mhh, np.full((2, 2), np.nan), sec.Khh, K_TAB, q, **opts)
    with pytest.raises(ModelError, match="form"):
        PK(form="v-g")
    with pytest.raises(ModelError, match="rtol"):
        PK(rtol=0.0)
    _, res, _ = pk_result()
    with pytest.raises(ModelError, match="speed"):
        res.locus.solver(-1.0)


def test_repeated_reduced_frequency_reuses_the_solution():
    """The p-k eigenproblem at one speed solved again at the same k returns the first
    solution (read-only, bit for bit what a fresh solve gives) without solving again."""
    from aeroservo.analysis.pk.iteration import _Aero, _Problem

    k = np.array([0.0, 0.5, 1.0, 2.0])
    rng = np.random.default_rng(3)
    q = rng.normal(size=(4, 2, 2)) + 1j * rng.normal(size=(4, 2, 2))
    q[0].imag = 0.0

    def problem():
        return _Problem(np.eye(2), 0.1 * np.eye(2), np.diag([4.0, 9.0]), _Aero(k, q),
                        "british", 20.0, 245.0, 0.3)

    prob = problem()
    w1, x1 = prob.solve(0.7)
    w2, x2 = prob.solve(0.7)
    assert w2 is w1 and x2 is x1 and prob.n_solves == 1
    assert not w1.flags.writeable and not x1.flags.writeable
    r1, none = prob.solve(0.7, vectors=False)
    assert none is None and prob.n_solves == 2
    fresh = problem()
    assert np.array_equal(fresh.solve(0.7)[0], w1)
    assert np.array_equal(fresh.solve(0.7, vectors=False)[0], r1)
