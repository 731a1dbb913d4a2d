"""Doublet-lattice wrapper: steady lift slopes, Theodorsen limit, half/full-span identity,
input checks and PanelAero hygiene (numpy error state, logging, no mutation)."""

from __future__ import annotations

import logging
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from aeroservo.aero.dlm import (
    DoubletLattice,
    reduced_to_dimensional,
)
from aeroservo.aero.dlm_half import HalfModelAIC, full_span_qjj, half_model_qjj
from aeroservo.aero.geometry import AeroModel, MacroPanel
from aeroservo.errors import ModelError
from aeroservo.validation.aero_dlm import (
    CLA_BOXES,
    CLA_REFERENCE,
    dlm_validation_results,
    lift_curve_slope,
    rectangular_wing,
    strip_comparison,
)


def wing_tail_fin() -> AeroModel:
    """Half model with a swept dihedral wing, a horizontal tail and a fin in y = 0."""
    wing = MacroPanel("wing", (0.0, 0.0, 0.0), 1.0, (0.3, 4.0, 0.4), 0.6, 6, 3)
    tail = MacroPanel("htp", (4.0, 0.0, 0.5), 0.6, (4.3, 1.5, 0.5), 0.4, 3, 2)
    fin = MacroPanel("vtp", (3.8, 0.0, 0.5), 0.8, (4.2, 0.0, 1.7), 0.5, 3, 2)
    return AeroModel((wing, tail, fin), reference_chord=1.0, name="wing-tail-fin")


@pytest.fixture(scope="module")
def strips():
    return strip_comparison()


# --------------------------------------------------------------------------------------------
# physics
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("ar", sorted(CLA_REFERENCE))
def test_steady_lift_curve_slope(ar):
    cla = lift_curve_slope(ar, *CLA_BOXES)
    assert cla == pytest.approx(CLA_REFERENCE[ar], rel=0.02)


def test_lift_curve_slope_half_equals_full_span():
    half = lift_curve_slope(4, *CLA_BOXES)
    full = lift_curve_slope(4, *CLA_BOXES, full_span=True)
    assert half == pytest.approx(full, rel=1e-10)


def test_small_k_tends_to_steady():
    grid = rectangular_wing(4, 6, 3).grid()
    dl = DoubletLattice()
    a0 = dl.aic(grid, 0.3, 0.0)
    a1 = dl.aic(grid, 0.3, 1e-6)
    assert np.all(a0.imag == 0.0)
    assert np.max(np.abs(a1 - a0)) < 1e-4 * np.max(np.abs(a0))


def test_mid_span_section_matches_theodorsen(strips):
    assert strips.case.aspect_ratio >= 20
    assert min(strips.k) <= 0.05 and max(strips.k) >= 1.0
    mag = strips.magnitude_error
    phase = strips.phase_error_deg
    assert mag.max() < 0.05, mag
    assert phase.max() < 3.0, phase


def test_theodorsen_loads_have_expected_signs(strips):
    # plunging down at low k: lift up, P = -L ~ -4 pi i k C h (h down, e^{i omega t})
    i = int(np.argmin(strips.k))
    assert strips.dlm[i, 0, 0].imag < 0.0
    # quasi-steady pitch nose up: lift up, P ~ -4 pi b alpha
    assert strips.dlm[i, 0, 1].real < 0.0


def test_validation_results_pass():
    results = dlm_validation_results()
    names = [r.quantity for r in results]
    assert {"cla_ar2", "cla_ar4", "cla_ar6", "strip_lift_error_max",
            "strip_moment_error_max"} <= set(names)
    assert all(r.case == "aero" for r in results)
    failed = [(r.quantity, r.value) for r in results if not r.passed]
    assert not failed


# --------------------------------------------------------------------------------------------
# symmetry
# --------------------------------------------------------------------------------------------


def test_half_model_matches_full_span():
    model = wing_tail_fin()
    grid = model.grid()
    assert set(np.unique(grid.side)) == {0, 1}
    k = [0.0, 0.3, 1.2]
    length = float(model.reference_length)
    half = half_model_qjj(grid, 0.5, k, length)
    full = full_span_qjj(grid.full_span(), 0.5, k, length)
    i_r = np.flatnonzero(grid.side == 1)
    i_p = np.flatnonzero(grid.side == 0)
    n = grid.n
    rng = np.random.default_rng(7)
    for i in range(len(k)):
        for s, q_half in ((1.0, half.symmetric[i]), (-1.0, half.antisymmetric[i])):
            w = rng.standard_normal(n) + 1j * rng.standard_normal(n)
            if s > 0:
                w[i_p] = 0.0
            w_full = np.concatenate([w, s * w[i_r]])
            dcp_full = full[i] @ w_full
            dcp_half = q_half @ w
            keep = np.concatenate([i_r, i_p])
            err = np.linalg.norm(dcp_half[keep] - dcp_full[keep]) / np.linalg.norm(dcp_full)
            assert err < 1e-8, (i, s, err)
            # the mirror boxes carry s times the right-half pressures
            left = dcp_full[n:]
            assert np.allclose(left, s * dcp_full[i_r], rtol=1e-8, atol=1e-10)
    assert np.all(half.symmetric[:, i_p, :] == 0.0)
    assert np.all(half.symmetric[:, :, i_p] == 0.0)
    assert np.all(half.box_weight[i_r] == 1.0) and np.all(half.box_weight[i_p] == 0.5)


def test_qjj_is_minus_inverse_of_aic():
    grid = wing_tail_fin().grid()
    dl = DoubletLattice("quartic")
    a = dl.aic(grid, 0.4, 0.7)
    q = dl.qjj(grid, 0.4, 0.7)
    assert np.allclose(q, -np.linalg.inv(a), rtol=1e-10, atol=1e-12)


def test_half_model_result_is_frozen():
    grid = rectangular_wing(2, 3, 2).grid()
    res = half_model_qjj(grid, 0.0, [0.0, 0.5], 0.5)
    assert isinstance(res, HalfModelAIC)
    assert res.symmetric.shape == (2, grid.n, grid.n)
    assert np.allclose(res.k_dimensional, [0.0, 1.0])
    with pytest.raises(ValueError):
        res.symmetric[0, 0, 0] = 1.0
    assert res.qjj("antisymmetric") is res.antisymmetric
    with pytest.raises(ModelError):
        res.qjj("sym")


# --------------------------------------------------------------------------------------------
# input checks
# --------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def small_grid():
    return rectangular_wing(4, 3, 2).grid()


@pytest.mark.parametrize("mach", [1.0, 1.2, -0.1, float("nan")])
def test_mach_out_of_range(small_grid, mach):
    with pytest.raises(ModelError, match="subsonic"):
        half_model_qjj(small_grid, mach, [0.1], 0.5)
    with pytest.raises(ModelError, match="subsonic"):
        DoubletLattice().aic(small_grid, mach, 0.1)


def test_mach_message():
    with pytest.raises(ModelError) as exc:
        DoubletLattice().aic(rectangular_wing(2, 2, 1).grid(), 1.2, 0.1)
    assert "Mach number 1.2: the doublet-lattice method is subsonic (0 <= M < 1)" in str(exc.value)


@pytest.mark.parametrize(
    ("k", "match"),
    [
        ([0.1, -0.2], r"k_reduced\[1\] = -0.2"),
        ([0.1, 0.5, 0.5], r"k_reduced\[2\] = 0.5 duplicates"),
        ([0.1, float("nan")], r"k_reduced\[1\] = nan"),
        ([0.5, 0.1], r"k_reduced\[1\] = 0.1 is smaller"),
        ([], "non-empty"),
    ],
)
def test_bad_k_lists(small_grid, k, match):
    with pytest.raises(ModelError, match=match):
        half_model_qjj(small_grid, 0.5, k, 0.5)


def test_bad_scalars(small_grid):
    with pytest.raises(ModelError, match="finite and >= 0"):
        reduced_to_dimensional(-1.0, 0.5)
    with pytest.raises(ModelError, match="finite and >= 0"):
        reduced_to_dimensional(float("nan"), 0.5)
    with pytest.raises(ModelError, match="reference_length"):
        reduced_to_dimensional(0.3, 0.0)
    assert reduced_to_dimensional(0.3, 0.5) == pytest.approx(0.6)
    assert np.allclose(reduced_to_dimensional([0.0, 0.3], 0.5), [0.0, 0.6])
    with pytest.raises(ModelError, match="omega/V"):
        DoubletLattice().aic(small_grid, 0.5, -0.1)
    with pytest.raises(ModelError, match="parabolic"):
        DoubletLattice("Parabolic")  # type: ignore[arg-type]


def test_left_boxes_refused(small_grid):
    with pytest.raises(ModelError, match="left half"):
        half_model_qjj(small_grid.full_span(), 0.5, [0.1], 0.5)


def test_collocation_point_on_trailing_line_refused():
    # tail box edge at y = 0.5, in the wing plane, where a wing box has its mid-span point:
    # PanelAero's VLM would drop every trailing vortex of that wing box's row
    wing = MacroPanel("wing", (0.0, 0.0, 0.0), 1.0, (0.0, 2.0, 0.0), 1.0, 2, 2)
    tail = MacroPanel("htp", (4.0, 0.0, 0.0), 1.0, (4.0, 1.0, 0.0), 1.0, 2, 2)
    grid = AeroModel((wing, tail)).grid()
    with pytest.raises(ModelError, match="trailing-vortex line"):
        DoubletLattice().aic(grid, 0.0, 0.0)


# --------------------------------------------------------------------------------------------
# PanelAero hygiene
# --------------------------------------------------------------------------------------------


def test_no_global_state_change_in_fresh_process():
    code = textwrap.dedent(
        """
        import logging, sys
        import numpy as np
        np.seterr(divide="raise", over="warn", under="ignore", invalid="call")
        before = np.geterr()
        from aeroservo.aero import dlm
        from aeroservo.validation.aero_dlm import rectangular_wing
        assert "panelaero.DLM" not in sys.modules, "panelaero imported eagerly"
        grid = rectangular_wing(4, 3, 2).grid()
        dlm.DoubletLattice().aic(grid, 0.5, 1.0)  # the compiled kernel: no PanelAero
        assert "panelaero.DLM" not in sys.modules, "panelaero imported by the default kernel"
        dlm.DoubletLattice().aic(grid, 0.5, 1.0, implementation="panelaero")
        from aeroservo.aero.dlm_half import half_model_qjj
        half_model_qjj(grid, 0.3, [0.0, 0.4], 0.5, implementation="panelaero")
        assert "panelaero.DLM" in sys.modules
        assert np.geterr() == before, (np.geterr(), before)
        assert logging.getLogger().handlers == [], logging.getLogger().handlers
        print("ok")
        """
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"
    assert out.stderr == ""


def test_error_state_and_inputs_unchanged(small_grid):
    before = np.geterr()
    corners = small_grid.corners.copy()
    side = small_grid.side.copy()
    root_handlers = list(logging.getLogger().handlers)
    with np.errstate(all="raise"):
        inner = np.geterr()
        a = DoubletLattice().aic(small_grid, 0.6, 0.8)  # M > 0: PanelAero scales x in place
        assert np.geterr() == inner
    half_model_qjj(small_grid, 0.6, [0.0, 0.8], 0.5)
    assert np.geterr() == before
    assert logging.getLogger().handlers == root_handlers
    assert np.array_equal(small_grid.corners, corners)
    assert np.array_equal(small_grid.side, side)
    assert np.all(np.isfinite(a))
    # repeated calls give identical matrices (nothing accumulated on our objects)
    assert np.array_equal(DoubletLattice().aic(small_grid, 0.6, 0.8), a)
