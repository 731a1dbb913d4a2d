"""The example UAV: half models vs the full aircraft, the fictitious-mass acceptance of the
structural issue (Table-1 study), rigid-body modes vs mass properties."""

from __future__ import annotations

import numpy as np
import pytest

from aeroservo.structure import assemble, mass_properties, normal_modes, rigid_body_vectors
from aeroservo.structure.mass_properties import mass_properties_from_rigid_mass

SYMMETRIES = ("symmetric", "antisymmetric")


@pytest.mark.parametrize("stiffness", ["soft", "nominal"])
def test_half_models_reproduce_full_aircraft_spectrum(uav, stiffness):
    """Union of symmetric and antisymmetric half-model spectra = full-span spectrum."""
    n = 16
    sym = normal_modes(uav.half("symmetric", stiffness), n).frequencies
    anti = normal_modes(uav.half("antisymmetric", stiffness), n).frequencies
    full = normal_modes(uav.full(stiffness), 2 * n).frequencies
    union = np.sort(np.concatenate([sym, anti]))
    # compare elastic modes below the lower of the two half-model cut-offs
    cut = min(sym[-1], anti[-1])
    elastic = (full > 0.01) & (full < cut * 0.999)
    u = union[(union > 0.01) & (union < cut * 0.999)]
    np.testing.assert_allclose(full[elastic], u, rtol=1e-8)
    assert np.sum(np.abs(full) < 1e-3) == 6


@pytest.mark.parametrize("symmetry", SYMMETRIES)
def test_fm_cleaning_matches_direct_analysis(uav_comparison, symmetry):
    cmp = uav_comparison(symmetry)
    r = cmp.n_rigid
    assert r == 3
    for case in (cmp.soft, cmp.nominal):
        f = case.direct.frequencies[r:]
        err = case.frequency_errors(r)
        assert err[f < 40.0].max() < 0.002, (case.stiffness, err)
        assert err[:-1].max() < 0.01, (case.stiffness, err)
        assert case.mac_diagonal(r)[:-1].min() > 0.99
    aileron_soft = cmp.soft.cleaned.frequencies[r]
    assert aileron_soft == pytest.approx(cmp.soft.direct.frequencies[r], abs=0.005)
    assert 0.05 < aileron_soft < 0.07


@pytest.mark.parametrize("symmetry", SYMMETRIES)
def test_without_fm_the_free_play_case_is_lost(uav_comparison, symmetry):
    """The standard approach (a basis of the nominal structure, stiffness then reduced to the
    free-play value) misses the aileron's near-zero frequency by an order of magnitude."""
    cmp = uav_comparison(symmetry)
    r = cmp.n_rigid
    assert cmp.soft.without_fm_errors(r)[0] > 5.0
    # the nominal stiffness from a plain soft basis is reported for comparison
    assert np.all(np.isfinite(cmp.nominal.without_fm_errors(r)))


def test_uav_design_targets(uav, uav_comparison):
    sym = uav_comparison("symmetric")
    r = sym.n_rigid
    soft = sym.soft.direct.frequencies[r:]
    nominal = sym.nominal.direct.frequencies[r:]
    assert 3.5 <= soft[1] <= 4.0  # first wing bending, free-play actuator
    assert 3.5 <= nominal[0] <= 4.0  # first wing bending, nominal actuator
    # aileron rotation on the nominal actuator: the mode storing the largest fraction of its
    # strain energy in the actuator spring, k row^2 / omega^2
    row = sym.nominal.direct.spring(uav.actuator("aileron").spring).row[r:]
    f_aileron = nominal[int(np.argmax(row**2 / sym.nominal.direct.eigenvalues[r:]))]
    assert 8.0 <= f_aileron <= 10.0, f_aileron  # measured 9.59 Hz (the paper's: 8.33 Hz)
    mp = mass_properties(uav.full())
    assert 40.0 <= mp.mass <= 80.0
    assert 0.1 <= mp.cg[0] <= 0.25  # CG between 17 % and 42 % of the wing chord


def test_rigid_body_modes_reproduce_mass_properties(uav):
    full = uav.full("nominal")
    basis = normal_modes(full, 8)
    assert np.all(np.abs(basis.frequencies[:6]) < 1e-3)
    assert basis.frequencies[6] > 1.0
    _, mgg = assemble(full)
    r = rigid_body_vectors(full)
    phi_r = basis.shapes[:, :6]
    g = phi_r.T @ (mgg @ r)  # R = phi_r g when R lies in the span of the rigid modes
    np.testing.assert_allclose(phi_r @ g, r, atol=1e-6 * np.abs(r).max())
    from_modes = mass_properties_from_rigid_mass(g.T @ g)
    direct = mass_properties(full)
    assert from_modes.mass == pytest.approx(direct.mass, rel=1e-9)
    np.testing.assert_allclose(from_modes.cg, direct.cg, atol=1e-9)
    np.testing.assert_allclose(from_modes.inertia, direct.inertia, rtol=1e-8, atol=1e-8)


def test_mass_properties_against_an_independent_sum(uav):
    """Total mass and CG summed from the element definitions, by hand."""
    full = uav.full()
    total = 0.0
    moment = np.zeros(3)
    for b in full.beams:
        xa = np.array(full.node(b.nodes[0]).xyz)
        xb = np.array(full.node(b.nodes[1]).xyz)
        m = b.section.mass_per_length * np.linalg.norm(xb - xa)
        total += m
        moment += m * (0.5 * (xa + xb) + np.array(b.section.mass_offset))
    for cm in full.masses:
        total += cm.mass
        moment += cm.mass * (np.array(full.node(cm.node).xyz) + np.array(cm.offset))
    mp = mass_properties(full)
    assert mp.mass == pytest.approx(total, rel=1e-12)
    np.testing.assert_allclose(mp.cg, moment / total, atol=1e-12)
    assert abs(mp.cg[1]) < 1e-12  # symmetric aircraft


def test_half_model_mass_is_half_the_aircraft(uav):
    full = mass_properties(uav.full()).mass
    for sym in SYMMETRIES:
        assert mass_properties(uav.half(sym)).mass == pytest.approx(full / 2, rel=1e-12)


def test_fm_results_are_bit_reproducible(uav):
    a = uav.fm_basis("antisymmetric").modal_model({uav.actuator("aileron").spring: 30.0})
    b = uav.fm_basis("antisymmetric").modal_model({uav.actuator("aileron").spring: 30.0})
    np.testing.assert_array_equal(a.shapes, b.shapes)
    np.testing.assert_array_equal(a.eigenvalues, b.eigenvalues)
