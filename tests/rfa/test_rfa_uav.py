"""The UAV acceptance of the RFA issue: the ``rfa`` validation case's quantities (on synthetic
data, fast) and the fit errors on the example UAV's GAFs (slow)."""

from __future__ import annotations

import importlib
from types import SimpleNamespace

import numpy as np
import pytest

from aeroservo.validation import rfa_case

K = np.array([0.0, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5,
              3.0])


def synthetic_gaf(n_rows: int, n_cols: int, seed: int) -> SimpleNamespace:
    """A GAF-like object (k, Q, reference_length) of two lagged terms and apparent mass."""
    rng = np.random.default_rng(seed)
    p = 1j * K[:, None, None]
    q = rng.normal(size=(n_rows, n_cols)) + rng.normal(size=(n_rows, n_cols)) * 0.5 * p
    q = q + rng.normal(size=(n_rows, n_cols)) * 0.2 * p**2
    for gamma in (0.2, 1.0):
        u, v = rng.normal(size=n_rows), rng.normal(size=n_cols)
        q = q + (p / (p + gamma)) * u[None, :, None] * v[None, None, :]
    return SimpleNamespace(k=K, Q=q, reference_length=0.3)


def test_rfa_case_reports_the_uav_acceptance(monkeypatch) -> None:
    gafs = {"symmetric": synthetic_gaf(3, 4, 1), "antisymmetric": synthetic_gaf(3, 3, 2)}
    # the module by import: the package attribute aeroservo.ase.plants is the
    # function of that name (re-exported by aeroservo.ase), not the module
    plants_module = importlib.import_module("aeroservo.ase.plants")
    monkeypatch.setattr(plants_module, "aircraft_gafs", lambda aircraft, **kw: gafs)
    monkeypatch.setattr(rfa_case, "MS_SWEEP", (1, 2, 3))
    monkeypatch.setattr(rfa_case, "ROGER_SWEEP", (1, 2))
    res = {r.quantity: r for r in rfa_case.rfa_case()}
    for sym, gaf in gafs.items():
        n_cols = gaf.Q.shape[2]
        ms = res[f"uav_minimum_state_error_{sym}"]
        assert ms.tolerance == rfa_case.UAV_ERROR_BOUND and ms.passed  # two lags fit exactly
        assert res[f"uav_minimum_state_states_{sym}"].value == 8
        assert res[f"uav_minimum_state_states_{sym}"].passed
        assert res[f"uav_roger_lags_{sym}"].value == rfa_case.UAV_ROGER_LAGS
        assert res[f"uav_roger_error_{sym}"].passed
        for name in ("roger", "minimum_state"):
            assert res[f"uav_{name}_steady_error_{sym}"].passed
        # the error-vs-states series: every swept fit of both methods, errors non-increasing
        rows = ms.series
        assert [(r["method"], r["lags"]) for r in rows] == [
            ("minimum_state", 1), ("minimum_state", 2), ("minimum_state", 3),
            ("roger", 1), ("roger", 2)]
        assert all(r["symmetry"] == sym for r in rows)
        assert [r["states"] for r in rows] == [1, 2, 3, n_cols, 2 * n_cols]
        errors = [r["relative_error"] for r in rows if r["method"] == "minimum_state"]
        assert errors[1] < 1e-6 and errors[2] <= errors[1] + 1e-9
        needed = res[f"uav_minimum_state_states_for_2pct_{sym}"]
        assert needed.value == min(r["states"] for r in rows
                                   if r["method"] == "minimum_state"
                                   and r["relative_error"] <= rfa_case.UAV_ERROR_BOUND)
        assert needed.passed


def test_states_needed_when_the_bound_is_not_reached() -> None:
    rows = [{"method": "minimum_state", "states": n, "relative_error": e}
            for n, e in ((2, 0.05), (4, 0.03))]
    assert rfa_case.states_needed(rows, "minimum_state", 0.02)[0] == 5.0
    assert rfa_case.states_needed(rows, "minimum_state", 0.04) == (4.0, "error 3.00 %")


@pytest.fixture(scope="module")
def uav_full_gafs():
    from aeroservo.ase.plants import aircraft_gafs
    from aeroservo.models import build_uav

    return aircraft_gafs(build_uav())  # the default on-disk cache, as `aeroservo rfa uav`


@pytest.mark.slow
@pytest.mark.parametrize("sym", ["symmetric", "antisymmetric"])
def test_uav_roger_four_lags_within_two_percent(uav, uav_full_gafs, sym: str) -> None:
    from aeroservo.ase.plants import fit_rfa, rfa_methods

    g = uav_full_gafs[sym]
    rfa = fit_rfa(g, rfa_methods(uav)["roger"], weights="unit")
    assert rfa.n_states == 4 * g.Q.shape[2]
    # measured: 0.48 % symmetric, 0.42 % antisymmetric (the former 12 / 7 / 8-box mesh: 0.88 %,
    # 0.56 %; 8/4/4: 1.01 %, 0.70 %)
    assert rfa.error_report(g.Q, g.k).relative_error <= 0.02
    assert np.all(rfa.lag_roots > 0)


@pytest.mark.slow
@pytest.mark.parametrize("sym", ["symmetric", "antisymmetric"])
def test_uav_minimum_state_eight_states_within_two_percent(uav, uav_full_gafs, sym: str) -> None:
    from aeroservo.ase.plants import fit_rfa, rfa_methods

    g = uav_full_gafs[sym]
    rfa = fit_rfa(g, rfa_methods(uav)["minimum_state"], weights="unit")
    assert rfa.n_states <= 8 and np.all(rfa.lag_roots > 0)
    np.testing.assert_allclose(rfa.evaluate(0.0)[0], g.Q[0], rtol=0,
                               atol=1e-10 * np.abs(g.Q[0]).max())
    # measured: 0.52 % symmetric, 0.47 % antisymmetric (the former 12 / 7 / 8-box mesh: 1.45 %,
    # 1.06 %; 8/4/4, coarser than the doublet-lattice rule at 60 Hz: 2.12 %, 1.79 %)
    assert rfa.error_report(g.Q, g.k).relative_error <= 0.02


#: measured errors of the 8-state fits with complex lag pairs (p = 0..4), unit weights
MS_PAIRS_ERRORS = {"symmetric": (0.00522, 0.00521, 0.00505, 0.00507, 0.00578),
                   "antisymmetric": (0.00468, 0.00479, 0.00446, 0.00458, 0.00456)}


@pytest.mark.slow
@pytest.mark.parametrize("sym", ["symmetric", "antisymmetric"])
def test_uav_minimum_state_with_complex_pairs(uav, uav_full_gafs, sym: str) -> None:
    """Two complex lag pairs among the eight states: every pole stable, k = 0 exact, the
    error below the real-root fit's (measured: 0.505 % symmetric, 0.446 % antisymmetric,
    against 0.522 % and 0.468 % with real roots)."""
    from aeroservo.ase.plants import fit_rfa, rfa_methods
    from aeroservo.rfa import MinimumState

    g = uav_full_gafs[sym]
    real = fit_rfa(g, rfa_methods(uav)["minimum_state"], weights="unit")
    rfa = fit_rfa(g, MinimumState(n_lags=8, n_complex_pairs=2), weights="unit")
    assert rfa.n_states == 8 and rfa.n_complex_pairs == 2
    assert np.all(rfa.lag_poles.real < 0) and np.all(np.linalg.eigvals(rfa.R).real < 0)
    np.testing.assert_allclose(rfa.evaluate(0.0)[0], g.Q[0], rtol=0,
                               atol=1e-10 * np.abs(g.Q[0]).max())
    err = rfa.error_report(g.Q, g.k).relative_error
    assert err < real.error_report(g.Q, g.k).relative_error
    assert err == pytest.approx(MS_PAIRS_ERRORS[sym][2], abs=2e-4)
