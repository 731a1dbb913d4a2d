"""The compiled doublet-lattice kernel (aeroservo.aero.dlm_kernel) against PanelAero.

Every influence matrix of the kernel is compared with PanelAero's (``VLM.calc_Ajj`` +
``DLM.calc_Ajj``, the reference) per k, relative Frobenius norm: swept, tapered, dihedral,
T-tail, coplanar and non-coplanar surfaces, M 0 to 0.9, reduced k 0 to 3, both kernels; the
half-model and full-span Qjj of :mod:`aeroservo.aero.dlm` with either implementation; the
runtime switch and the cache key; bit-identical results for 1 and 2 threads.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from aeroservo.aero import dlm_kernel
from aeroservo.aero.cache import AICCache
from aeroservo.aero.dlm import (
    DoubletLattice,
    _calling_panelaero,
    _panelaero,
    reduced_to_dimensional,
)
from aeroservo.aero.dlm_half import full_span_qjj, half_model_qjj
from aeroservo.aero.gaf import cached_half_model_aic
from aeroservo.aero.geometry import AeroModel, MacroPanel
from aeroservo.errors import ModelError

#: agreement required with PanelAero (relative Frobenius norm per k)
TOL = 1e-10
#: reduced frequencies (reference length 0.5 m: omega/V up to 6 1/m)
K_REDUCED = (0.0, 0.05, 0.5, 1.5, 3.0)
LENGTH = 0.5


def t_tail() -> AeroModel:
    """Swept, tapered wing with 5 deg dihedral; fin in y = 0; horizontal tail on the fin tip."""
    dihedral = np.tan(np.radians(5.0))
    wing = MacroPanel("wing", (0.0, 0.0, 0.0), 1.0, (0.8, 3.0, 3.0 * dihedral), 0.5, 6, 3)
    fin = MacroPanel("fin", (3.6, 0.0, 0.2), 0.9, (4.1, 0.0, 1.2), 0.6, 3, 2)
    htp = MacroPanel("htp", (4.1, 0.0, 1.2), 0.6, (4.5, 1.4, 1.2), 0.35, 3, 2)
    return AeroModel((wing, fin, htp), reference_chord=1.0, name="T-tail")


def coplanar() -> AeroModel:
    """Unswept wing and a swept tail in the same plane z = 0 (edges clear of mid-spans)."""
    wing = MacroPanel("wing", (0.0, 0.0, 0.0), 1.0, (0.0, 4.0, 0.0), 1.0, 6, 3)
    tail = MacroPanel("htp", (4.0, 0.0, 0.0), 0.6, (4.4, 1.4, 0.0), 0.4, 3, 2)
    return AeroModel((wing, tail), reference_chord=1.0, name="coplanar")


GEOMETRIES = {"t_tail": t_tail, "coplanar": coplanar}


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


def _panelaero_aic(grid, mach: float, k: float, method: str) -> np.ndarray:
    vlm, dlm = _panelaero()
    ag = grid.panelaero_grid()
    with _calling_panelaero():
        a = vlm.calc_Ajj(copy.deepcopy(ag), mach)[0].astype(np.complex128)
        if k > 0.0:
            a = a + dlm.calc_Ajj(copy.deepcopy(ag), mach, k, method=method)
    return a


@pytest.fixture(scope="module")
def grids():
    return {name: build().grid() for name, build in GEOMETRIES.items()}


# --------------------------------------------------------------------------------------------
# the influence matrices
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("method", ["quartic", "parabolic"])
@pytest.mark.parametrize("mach", [0.0, 0.5, 0.9])
@pytest.mark.parametrize("geometry", sorted(GEOMETRIES))
def test_aic_matches_panelaero(grids, geometry, mach, method):
    full = grids[geometry].full_span()
    kd = np.asarray(reduced_to_dimensional(K_REDUCED, LENGTH))
    ours = dlm_kernel.aic(full, mach, kd, method)
    ref0 = _panelaero_aic(full, mach, 0.0, method)
    # the steady part is PanelAero's arithmetic exactly
    assert kd[0] == 0.0 and np.array_equal(ours[0], ref0)
    for i, k in enumerate(kd[1:], start=1):
        ref = _panelaero_aic(full, mach, float(k), method)
        assert _rel(ours[i], ref) < TOL, (geometry, mach, method, k, _rel(ours[i], ref))
        # the oscillatory increment alone agrees too
        assert _rel(ours[i] - ours[0], ref - ref0) < TOL


def test_aic_frequency_order_and_duplicates(grids):
    full = grids["t_tail"].full_span()
    a = dlm_kernel.aic(full, 0.3, [2.0, 0.0, 0.7, 2.0], "quartic")
    b = dlm_kernel.aic(full, 0.3, [0.7], "quartic")
    assert np.array_equal(a[0], a[3])
    assert np.array_equal(a[2], b[0])
    assert np.all(a[1].imag == 0.0)


def test_vlm_row_zeroing_like_panelaero():
    # a collocation point on another box's trailing line: PanelAero zeroes the trailing legs of
    # that whole row (the wrapper refuses such grids; the kernel reproduces the arithmetic)
    wing = MacroPanel("wing", (0.0, 0.0, 0.0), 1.0, (0.0, 2.0, 0.0), 1.0, 2, 2)
    tail = MacroPanel("htp", (4.0, 0.0, 0.0), 1.0, (4.0, 1.0, 0.0), 1.0, 2, 2)
    grid = AeroModel((wing, tail)).grid()
    ours = dlm_kernel.aic(grid, 0.4, [0.0], "quartic")[0]
    ref = _panelaero_aic(grid, 0.4, 0.0, "quartic")
    assert np.array_equal(ours, ref)


def test_half_model_normalwash_is_the_mirror_reduction(grids):
    grid = grids["t_tail"]
    full = grid.full_span()
    n = grid.n
    i_r = np.flatnonzero(grid.side == 1)
    i_l = n + np.arange(i_r.size)
    kd = [0.0, 1.3]
    s, d = dlm_kernel.half_model_normalwash(grid, 0.6, kd, "quartic")
    a = dlm_kernel.aic(full, 0.6, kd, "quartic")
    for i in range(len(kd)):
        plus = a[i][:n, :n].copy()
        minus = plus.copy()
        plus[:, i_r] += a[i][:n, i_l]
        minus[:, i_r] -= a[i][:n, i_l]
        assert np.array_equal(s[i], plus)
        assert np.array_equal(d[i], minus)


# --------------------------------------------------------------------------------------------
# Qjj through aeroservo.aero.dlm, both implementations
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("method", ["quartic", "parabolic"])
@pytest.mark.parametrize("geometry", sorted(GEOMETRIES))
def test_half_model_qjj_matches_panelaero(grids, geometry, method):
    grid = grids[geometry]
    dl = DoubletLattice(method)
    calls: list[tuple[int, int]] = []
    ours = half_model_qjj(grid, 0.7, K_REDUCED, LENGTH, method=dl, implementation="aeroservo",
                          progress=lambda i, n: calls.append((i, n)))
    ref = half_model_qjj(grid, 0.7, K_REDUCED, LENGTH, method=dl, implementation="panelaero")
    nk = len(K_REDUCED)
    assert calls == [(i, nk) for i in range(nk + 1)]
    for i in range(nk):
        assert _rel(ours.symmetric[i], ref.symmetric[i]) < TOL
        assert _rel(ours.antisymmetric[i], ref.antisymmetric[i]) < TOL
    i_p = np.flatnonzero(grid.side == 0)
    assert np.all(ours.symmetric[:, i_p, :] == 0.0)
    assert np.all(ours.symmetric[:, :, i_p] == 0.0)
    assert np.array_equal(ours.box_weight, ref.box_weight)


def test_full_span_qjj_and_method_objects_match_panelaero(grids):
    full = grids["coplanar"].full_span()
    calls: list[tuple[int, int]] = []
    ours = full_span_qjj(full, 0.5, [0.0, 1.0, 3.0], LENGTH, implementation="aeroservo",
                         progress=lambda i, n: calls.append((i, n)))
    ref = full_span_qjj(full, 0.5, [0.0, 1.0, 3.0], LENGTH, implementation="panelaero")
    assert calls == [(0, 3), (1, 3), (2, 3), (3, 3)]
    for i in range(3):
        assert _rel(ours[i], ref[i]) < TOL
    dl = DoubletLattice("quartic")
    a = dl.aic(full, 0.2, 2.5, implementation="aeroservo")
    assert _rel(a, dl.aic(full, 0.2, 2.5, implementation="panelaero")) < TOL
    q = dl.qjj(full, 0.2, 2.5, implementation="aeroservo")
    assert _rel(q, dl.qjj(full, 0.2, 2.5, implementation="panelaero")) < TOL


def test_streamed_qjj_equals_stored(grids):
    grid = grids["t_tail"]
    kd = np.asarray(reduced_to_dimensional(K_REDUCED, LENGTH))
    q_sym, q_anti = dlm_kernel.half_model_qjj(grid, 0.4, kd, "quartic")
    seen = []
    for i, s, d in dlm_kernel.iter_half_model_qjj(grid, 0.4, kd, "quartic", k_chunk=2):
        seen.append(i)
        np.testing.assert_array_equal(s, q_sym[i])
        np.testing.assert_array_equal(d, q_anti[i])
    assert seen == list(range(kd.size))


def test_in_place_inversions_of_large_matrices(grids, monkeypatch):
    # from _IN_PLACE_MIN rows on: getrf/getri in the arrays' memory (real for k = 0)
    grid = grids["t_tail"]
    kd = np.asarray(reduced_to_dimensional(K_REDUCED, LENGTH))
    ref = dlm_kernel.half_model_qjj(grid, 0.5, kd, "quartic")
    monkeypatch.setattr(dlm_kernel, "_IN_PLACE_MIN", 1)
    q_sym, q_anti = dlm_kernel.half_model_qjj(grid, 0.5, kd, "quartic")
    assert np.all(q_sym[0].imag == 0.0) and np.all(q_anti[0].imag == 0.0)
    for i in range(kd.size):
        assert _rel(q_sym[i], ref[0][i]) < 1e-13
        assert _rel(q_anti[i], ref[1][i]) < 1e-13


def test_results_independent_of_thread_count(grids):
    numba = pytest.importorskip("numba")
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs 2 numba threads")
    grid = grids["t_tail"]
    kd = np.asarray(reduced_to_dimensional(K_REDUCED, LENGTH))
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = dlm_kernel.half_model_normalwash(grid, 0.8, kd, "quartic")
        numba.set_num_threads(2)
        two = dlm_kernel.half_model_normalwash(grid, 0.8, kd, "quartic")
    finally:
        numba.set_num_threads(before)
    assert np.array_equal(one[0], two[0]) and np.array_equal(one[1], two[1])


# --------------------------------------------------------------------------------------------
# the switch, the cache key, input checks and hygiene
# --------------------------------------------------------------------------------------------


def test_runtime_switch(monkeypatch):
    monkeypatch.delenv(dlm_kernel.ENV_VAR, raising=False)
    assert dlm_kernel.resolve_implementation() == "aeroservo"
    monkeypatch.setenv(dlm_kernel.ENV_VAR, "panelaero")
    assert dlm_kernel.resolve_implementation() == "panelaero"
    assert dlm_kernel.resolve_implementation("aeroservo") == "aeroservo"
    assert dlm_kernel.implementation_tag().startswith("panelaero-")
    assert dlm_kernel.implementation_tag("aeroservo") == (
        f"aeroservo-dlm-{dlm_kernel.KERNEL_VERSION}")
    monkeypatch.setenv(dlm_kernel.ENV_VAR, "fortran")
    with pytest.raises(ModelError, match="AEROSERVO_DLM"):
        dlm_kernel.resolve_implementation()
    with pytest.raises(ModelError, match="implementation"):
        dlm_kernel.resolve_implementation("PanelAero")


def test_cache_key_includes_implementation(tmp_path, monkeypatch):
    monkeypatch.delenv(dlm_kernel.ENV_VAR, raising=False)
    grid = MacroPanel("w", (0.0, 0.0, 0.0), 1.0, (0.0, 2.0, 0.0), 1.0, 3, 2)
    grid = AeroModel((grid,)).grid()
    cache = AICCache(tmp_path)
    k = np.array([0.0, 0.5])
    args = (grid, 0.3, k, LENGTH, DoubletLattice("quartic"), cache)
    a, hit = cached_half_model_aic(*args)
    assert not hit
    assert len(list(tmp_path.glob("*.npz"))) == 1
    _, hit = cached_half_model_aic(*args, implementation="aeroservo")
    assert hit
    b, hit = cached_half_model_aic(*args, implementation="panelaero")
    assert not hit
    assert len(list(tmp_path.glob("*.npz"))) == 2
    monkeypatch.setenv(dlm_kernel.ENV_VAR, "panelaero")
    _, hit = cached_half_model_aic(*args)
    assert hit
    for i in range(k.size):
        assert _rel(a.symmetric[i], b.symmetric[i]) < TOL


def test_input_checks(grids):
    grid = grids["coplanar"]
    with pytest.raises(ModelError, match="subsonic"):
        dlm_kernel.aic(grid, 1.0, [0.5])
    with pytest.raises(ModelError, match="omega/V"):
        dlm_kernel.aic(grid, 0.5, [-0.5])
    with pytest.raises(ModelError, match="method"):
        dlm_kernel.aic(grid, 0.5, [0.5], "Quartic")
    with pytest.raises(ModelError, match="half model"):
        dlm_kernel.half_model_normalwash(grid.full_span(), 0.5, [0.5])
    with pytest.raises(ModelError, match="implementation"):
        half_model_qjj(grid, 0.5, [0.5], LENGTH, implementation="numpy")
    with pytest.raises(ModelError, match="range"):  # phases beyond the kernel's sine/cosine
        dlm_kernel.aic(grid, 0.5, [1e5])


def test_error_state_and_inputs_unchanged(grids):
    grid = grids["t_tail"]
    corners = grid.corners.copy()
    before = np.geterr()
    with np.errstate(all="raise"):
        a = dlm_kernel.aic(grid, 0.6, [0.0, 0.8], "parabolic")
    assert np.geterr() == before
    assert np.array_equal(grid.corners, corners)
    assert np.all(np.isfinite(a))
    assert dlm_kernel.warm_up() >= 0.0
