"""The half-model AIC inversions shared with helper processes: the same bits as one process,
errors and a dead helper reported, nothing left behind."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from aeroservo.aero import _invert_parallel as ip
from aeroservo.aero import dlm_kernel
from aeroservo.aero.dlm import reduced_to_dimensional
from aeroservo.aero.geometry import AeroModel, MacroPanel
from aeroservo.errors import ModelError, SolverError

pytestmark = pytest.mark.skipif(not os.path.isdir(ip.SHM_DIR), reason="no /dev/shm")

K_REDUCED = (0.0, 0.05, 0.5, 1.5, 3.0)
LENGTH = 0.5


def _t_tail_grid():
    """A half model with boxes in the plane y = 0 (the fin): both reductions' index paths."""
    dihedral = np.tan(np.radians(5.0))
    wing = MacroPanel("wing", (0.0, 0.0, 0.0), 1.0, (0.8, 3.0, 3.0 * dihedral), 0.5, 6, 3)
    fin = MacroPanel("fin", (3.6, 0.0, 0.2), 0.9, (4.1, 0.0, 1.2), 0.6, 3, 2)
    htp = MacroPanel("htp", (4.1, 0.0, 1.2), 0.6, (4.5, 1.4, 1.2), 0.35, 3, 2)
    return AeroModel((wing, fin, htp), reference_chord=1.0).grid()


def _ours() -> set[str]:
    return {p.name for p in Path(ip.SHM_DIR).glob("aeroservo-aic-*")}


@pytest.mark.parametrize("workers", [2, 3])
def test_same_bits_as_one_process(workers):
    grid = _t_tail_grid()
    kd = np.asarray(reduced_to_dimensional(K_REDUCED, LENGTH))
    before = _ours()
    ref = dlm_kernel.half_model_qjj(grid, 0.5, kd, "quartic", workers=1)
    seen = []
    q = dlm_kernel.half_model_qjj(grid, 0.5, kd, "quartic", workers=workers,
                                  progress=lambda done, total: seen.append((done, total)))
    for a, b in zip(q, ref, strict=True):
        np.testing.assert_array_equal(a, b)
        assert a.flags.writeable  # the caller's, as from one process
    assert seen[0] == (0, kd.size) and seen[-1] == (kd.size, kd.size)
    assert [d for d, _ in seen] == sorted(d for d, _ in seen)
    assert _ours() == before  # the shared file is gone


def test_how_many_processes(monkeypatch):
    monkeypatch.delenv(ip.ENV_VAR, raising=False)
    monkeypatch.setattr(ip, "_usable_cpus", lambda: 4)
    assert ip.inversion_processes(16, ip.PARALLEL_MIN - 1) == 1  # small: one process
    assert ip.inversion_processes(16, ip.PARALLEL_MIN) == 4
    assert ip.inversion_processes(3, ip.PARALLEL_MIN) == 3  # at most one per k
    assert ip.inversion_processes(16, 10, workers=2) == 2  # explicit: no size threshold
    monkeypatch.setenv(ip.ENV_VAR, "1")
    assert ip.inversion_processes(16, 2000) == 1
    monkeypatch.setenv(ip.ENV_VAR, "3")
    assert ip.inversion_processes(16, 10) == 3
    monkeypatch.setattr(ip, "SHM_DIR", "/nonexistent/shm")
    assert ip.inversion_processes(16, 2000) == 1  # no shared memory: one process


@pytest.mark.parametrize("text", ["0", "-2", "two", "1.5"])
def test_bad_environment_value_is_named(monkeypatch, text):
    monkeypatch.setenv(ip.ENV_VAR, text)
    with pytest.raises(ModelError, match=ip.ENV_VAR):
        ip.inversion_processes(16, 2000)


@pytest.mark.parametrize("workers", [0, -1, 1.5, True, "2"])
def test_bad_workers_argument(workers):
    with pytest.raises(ModelError, match="workers"):
        ip.inversion_processes(16, 2000, workers=workers)


def _filled(s, d, seed=0):
    rng = np.random.default_rng(seed)
    n = s.shape[1]
    for a in (s, d):
        a[...] = rng.standard_normal(a.shape) + 1j * rng.standard_normal(a.shape)
        a += 4.0 * np.sqrt(n) * np.eye(n)  # well conditioned


def test_a_helpers_error_is_raised_here():
    n, n_k = 40, 4
    i_r, i_p = np.arange(n), np.zeros(0, dtype=np.intp)
    before = _ours()
    with pytest.raises(SolverError, match="non-finite"):
        with ip.shared_pair(n_k, n, 2, i_r, i_p, dlm_kernel._invert_pair) as (s, d, invert):
            _filled(s, d)
            d[1, 3, 5] = np.nan  # k index 1 is the helper's
            invert(None)
    assert _ours() == before


def test_a_helper_that_cannot_start_leaves_its_pairs_here(caplog):
    """A helper gone before it said ready (here killed; e.g. no interpreter to run it): this
    process inverts its pairs too, with a one-line warning; the same bits."""
    n, n_k = 40, 4
    i_r, i_p = np.arange(n), np.zeros(0, dtype=np.intp)
    before = _ours()
    with ip.shared_pair(n_k, n, 2, i_r, i_p, dlm_kernel._invert_pair) as (s, d, invert):
        _filled(s, d, seed=5)
        s0, d0 = s.copy(), d.copy()
        for h in invert.helpers:
            h._proc.kill()
            h._proc.wait()
        with caplog.at_level("WARNING", logger=ip.__name__):
            invert(None)
    assert "inverting its 2 AIC pairs in this process" in caplog.text
    assert "ended unexpectedly" in caplog.text
    for i in range(n_k):
        dlm_kernel._invert_pair(s0[i], d0[i], i_r, i_p)
    np.testing.assert_array_equal(s, s0)
    np.testing.assert_array_equal(d, d0)
    assert _ours() == before


def test_a_helper_that_dies_at_work_is_an_error(tmp_path):
    """A helper that ends after it started (killed, out of memory): its pairs may be half
    inverted in place, so that is an error naming it, not a silent fallback."""
    n, n_k = 8, 2
    path = tmp_path / "pairs"
    path.write_bytes(b"\0" * (2 * n_k * n * n * 16))
    h = ip._Helper(str(path), n_k, n, [1], np.arange(n), np.zeros(0, dtype=np.intp))
    try:
        h.wait_ready()
        h._proc.kill()
        h._proc.wait()
        with pytest.raises(SolverError, match=r"ended unexpectedly \(exit code -9\)"):
            h.wait_one()
    finally:
        h.stop()


def test_helpers_are_gone_after_an_interrupt():
    n, n_k = 40, 4
    i_r, i_p = np.arange(n), np.zeros(0, dtype=np.intp)
    before = _ours()
    with pytest.raises(KeyboardInterrupt):
        with ip.shared_pair(n_k, n, 3, i_r, i_p, dlm_kernel._invert_pair) as (_s, _d, invert):
            helpers = list(invert.helpers)
            raise KeyboardInterrupt
    assert all(h._proc.poll() is not None for h in helpers)
    assert _ours() == before


def test_shared_inversions_equal_the_serial_ones():
    n, n_k = 50, 5
    i_r, i_p = np.arange(0, n - 6), np.arange(n - 6, n)  # plane boxes at the end
    with ip.shared_pair(n_k, n, 2, i_r, i_p, dlm_kernel._invert_pair) as (s, d, invert):
        _filled(s, d, seed=3)
        s0, d0 = s.copy(), d.copy()
        invert(None)
    for i in range(n_k):
        dlm_kernel._invert_pair(s0[i], d0[i], i_r, i_p)
    np.testing.assert_array_equal(s, s0)
    np.testing.assert_array_equal(d, d0)


def test_no_interpreter_for_the_helpers_leaves_the_work_here(monkeypatch, caplog):
    """Helpers that end at once (here /bin/false in place of the interpreter), whether or not
    their header could be written: every pair is inverted in this process, the same bits."""
    if not os.path.exists("/bin/false"):
        pytest.skip("no /bin/false")
    monkeypatch.setattr(ip.sys, "executable", "/bin/false")
    grid = _t_tail_grid()
    kd = np.asarray(reduced_to_dimensional(K_REDUCED, LENGTH))
    ref = dlm_kernel.half_model_qjj(grid, 0.5, kd, "quartic", workers=1)
    with caplog.at_level("WARNING", logger=ip.__name__):
        q = dlm_kernel.half_model_qjj(grid, 0.5, kd, "quartic", workers=3)
    assert caplog.text.count("ended unexpectedly (exit code 1)") == 2
    for a, b in zip(q, ref, strict=True):
        np.testing.assert_array_equal(a, b)
