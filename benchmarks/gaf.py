"""Benchmark: doublet-lattice AICs, aeroservo's compiled kernel against PanelAero, same run.

Cases (``"boxes"``: boxes of the full span, as PanelAero sees them; the half model has about
half of them):

``uav_both_halves_12k``
    The example UAV at its GAF Mach number and 12 reduced frequencies (k = 0 ... 3).
    ``aeroservo_s``: :func:`aeroservo.aero.dlm_half.half_model_qjj` with
    ``implementation="aeroservo"``, the symmetric and the antisymmetric Qjj at all k (kernel
    pass + inversions, one BLAS thread as in the GAFs), best of ``--repeat``.
    ``baseline_s``: PanelAero's ``DLM.calc_Qjj`` on the full-span grid at the same k (the
    matrices the PanelAero path needs; quartic kernel), best of ``--baseline-repeat``.
    ``max_rel_difference``: the largest, over k and both symmetries, relative Frobenius
    difference between aeroservo's Qjj and the same matrices taken from PanelAero's
    full-span Qjj (R right half, L its mirror, P the plane y = 0):
    :math:`Q_{RR} + Q_{RL}` and :math:`[[Q_{RR} - Q_{RL}, Q_{RP}], [Q_{PR} - Q_{PL}, Q_{PP}]]`
    (the half-model matrices are these exactly; the two differ by round-off in the kernels
    and in the inversions). Also: bit identity of the results with 1 and 2 numba threads,
    and the GAFs of both half models from aeroservo's AICs, cold and from a warm cache.

``wing_tail_4000_20k``
    A generated swept, tapered wing with dihedral and a horizontal tail above its plane,
    4,000 boxes on the full span (2,000 in the half model), M 0.6, 20 reduced frequencies
    0 ... 3 (semi-chord 0.5 m). ``aeroservo_s`` as above. PanelAero would take about 45
    minutes and 9 GB: ``baseline_s`` is null, ``baseline_extrapolated_s`` is
    ``t(k = 0) + 19 t(k = 1.2)`` from two measured ``calc_Qjj`` calls (its time does not
    depend on k > 0), and ``max_rel_difference`` is measured at those two k.

``--json`` prints ``{"cases": [{"name", "boxes", "reduced_frequencies", "aeroservo_s",
"baseline_s", "speedup", "max_rel_difference", ...}], ...}``. The numba kernel is compiled
(or loaded from its cache) before any timing; ``kernel_warm_up_s`` says how long that took.

    python benchmarks/gaf.py [--json] [--repeat 3] [--baseline-repeat 1] [--skip-large]
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from collections.abc import Callable

import numpy as np

from aeroservo._blas import single_thread_blas
from aeroservo.aero import dlm_kernel
from aeroservo.aero.cache import AICCache
from aeroservo.aero.dlm import (
    _calling_panelaero,
    _panelaero,
    reduced_to_dimensional,
)
from aeroservo.aero.dlm_half import half_model_qjj
from aeroservo.aero.gaf import DEFAULT_METHOD, cached_half_model_aic, generalized_aero_forces
from aeroservo.aero.geometry import AeroModel, BoxGrid, MacroPanel
from aeroservo.models import build_uav

K12 = (0.0, 0.05, 0.1, 0.2, 0.3, 0.5, 0.75, 1.0, 1.5, 2.0, 2.5, 3.0)
K20 = (0.0, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.75, 0.9, 1.05, 1.2, 1.4, 1.6,
       1.9, 2.2, 2.6, 3.0)
#: the measured PanelAero frequencies of the large case (their indices in K20)
LARGE_MEASURED = (0, 13)


def wing_tail_4000() -> AeroModel:
    """The generated 4,000-box (full span) wing and horizontal tail."""
    wing = MacroPanel("wing", (0.0, 0.0, 0.0), 1.2, (0.5, 6.0, 0.3), 0.6, 64, 25)
    htp = MacroPanel("htp", (4.5, 0.0, 0.6), 0.7, (4.8, 2.0, 0.6), 0.4, 25, 16)
    return AeroModel((wing, htp), reference_chord=1.0, name="wing-tail 4000")


def best_of(n: int, fn: Callable[[], object]) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(max(1, n)):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def ours(grid: BoxGrid, mach: float, k, length: float):
    with single_thread_blas():
        return half_model_qjj(grid, mach, k, length, method=DEFAULT_METHOD,
                              implementation="aeroservo")


def panelaero_qjj(full: BoxGrid, mach: float, k_dim: float) -> np.ndarray:
    _, dlm = _panelaero()
    with _calling_panelaero():
        return np.asarray(dlm.calc_Qjj(full.panelaero_grid(), mach, float(k_dim),
                                       method=DEFAULT_METHOD.method), dtype=np.complex128)


def reduce_full(q: np.ndarray, grid: BoxGrid) -> tuple[np.ndarray, np.ndarray]:
    """The symmetric and antisymmetric half-model Qjj contained in a full-span Qjj."""
    n = grid.n
    i_r = np.flatnonzero(grid.side == 1)
    i_p = np.flatnonzero(grid.side == 0)
    i_l = n + np.arange(i_r.size)
    sym = np.zeros((n, n), dtype=np.complex128)
    sym[np.ix_(i_r, i_r)] = q[np.ix_(i_r, i_r)] + q[np.ix_(i_r, i_l)]
    idx = np.concatenate([i_r, i_p])
    anti = np.zeros((n, n), dtype=np.complex128)
    anti[np.ix_(idx, idx)] = np.block([
        [q[np.ix_(i_r, i_r)] - q[np.ix_(i_r, i_l)], q[np.ix_(i_r, i_p)]],
        [q[np.ix_(i_p, i_r)] - q[np.ix_(i_p, i_l)], q[np.ix_(i_p, i_p)]],
    ])
    return sym, anti


def rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


def difference(aic, i: int, q_full: np.ndarray, grid: BoxGrid) -> float:
    sym, anti = reduce_full(q_full, grid)
    return max(rel(aic.symmetric[i], sym), rel(aic.antisymmetric[i], anti))


def thread_identity(grid: BoxGrid, mach: float, k, length: float) -> bool | None:
    import numba

    if numba.config.NUMBA_NUM_THREADS < 2:
        return None
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = ours(grid, mach, k, length)
        numba.set_num_threads(2)
        two = ours(grid, mach, k, length)
    finally:
        numba.set_num_threads(before)
    return bool(np.array_equal(one.symmetric, two.symmetric)
                and np.array_equal(one.antisymmetric, two.antisymmetric))


def kernel_seconds(grid: BoxGrid, mach: float, k, length: float) -> float:
    kd = np.asarray(reduced_to_dimensional(k, length))
    t0 = time.perf_counter()
    dlm_kernel.half_model_normalwash(grid, mach, kd, DEFAULT_METHOD.method)
    return time.perf_counter() - t0


def uav_case(repeat: int, baseline_repeat: int) -> dict:
    uav = build_uav()
    mach = float(uav.gaf.mach)
    length = float(uav.aero.reference_length)
    grid = uav.aero.grid()
    full = grid.full_span()
    k = np.array(K12)
    t_ours, aic = best_of(repeat, lambda: ours(grid, mach, k, length))
    t_kernel = min(kernel_seconds(grid, mach, k, length) for _ in range(max(1, repeat)))

    def baseline():
        return [panelaero_qjj(full, mach, kd) for kd in reduced_to_dimensional(k, length)]

    t_base, q_pa = best_of(baseline_repeat, baseline)
    diff = max(difference(aic, i, q, grid) for i, q in enumerate(q_pa))
    del q_pa
    identical = thread_identity(grid, mach, k, length)

    # the GAFs of both half models from aeroservo's AICs (splines and modal products included)
    setups = {s: (uav.half(s, "free_play"), uav.plant_basis(s))
              for s in ("symmetric", "antisymmetric")}

    def gafs(cache):
        a, _ = cached_half_model_aic(grid, mach, k, length, DEFAULT_METHOD, cache,
                                     implementation="aeroservo")
        return [generalized_aero_forces(uav.aero, uav.splines, m, b, s, mach=mach, k=K12,
                                        control_columns=uav.trim_columns(s),
                                        hinge_moment_rows=uav.hinge_moment_rows(s), aic=a)
                for s, (m, b) in setups.items()]

    t_gaf, _ = best_of(repeat, lambda: gafs(None))
    with tempfile.TemporaryDirectory() as d:
        cache = AICCache(d)
        gafs(cache)
        t_warm, _ = best_of(repeat, lambda: gafs(cache))
    return {
        "name": "uav_both_halves_12k",
        "boxes": full.n,
        "boxes_half_model": grid.n,
        "reduced_frequencies": len(K12),
        "mach": mach,
        "aeroservo_s": t_ours,
        "baseline_s": t_base,
        "speedup": t_base / t_ours,
        "max_rel_difference": diff,
        "aeroservo_kernel_s": t_kernel,
        "bit_identical_1_2_threads": identical,
        "aeroservo_gaf_both_halves_s": t_gaf,
        "aeroservo_gaf_cached_s": t_warm,
        "baseline": "panelaero DLM.calc_Qjj on the full-span grid at each k (quartic)",
    }


def large_case(repeat: int) -> dict:
    model = wing_tail_4000()
    mach = 0.6
    length = float(model.reference_length)
    grid = model.grid()
    full = grid.full_span()
    k = np.array(K20)
    t_ours, aic = best_of(repeat, lambda: ours(grid, mach, k, length))
    t_kernel = kernel_seconds(grid, mach, k, length)
    kd = np.asarray(reduced_to_dimensional(k, length))
    measured, diffs = {}, []
    for i in LARGE_MEASURED:
        t0 = time.perf_counter()
        q = panelaero_qjj(full, mach, kd[i])
        measured[f"k={K20[i]:g}"] = time.perf_counter() - t0
        diffs.append(difference(aic, i, q, grid))
        del q
    t0_, t1_ = (measured[f"k={K20[i]:g}"] for i in LARGE_MEASURED)
    extrapolated = t0_ + (len(K20) - 1) * t1_
    return {
        "name": "wing_tail_4000_20k (PanelAero time extrapolated from 2 of the 20 k: "
                "t(k=0) + 19 t(k=1.2))",
        "boxes": full.n,
        "boxes_half_model": grid.n,
        "reduced_frequencies": len(K20),
        "mach": mach,
        "aeroservo_s": t_ours,
        "baseline_s": None,
        "baseline_extrapolated_s": extrapolated,
        "baseline_measured_s": measured,
        "speedup": extrapolated / t_ours,
        "max_rel_difference": max(diffs),
        "aeroservo_kernel_s": t_kernel,
        "target_s": 120.0,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--repeat", type=int, default=3, help="runs of aeroservo (best is kept)")
    ap.add_argument("--baseline-repeat", type=int, default=1,
                    help="runs of the PanelAero baseline on the UAV (about 90 s each)")
    ap.add_argument("--skip-large", action="store_true", help="UAV case only")
    args = ap.parse_args()
    import numba

    warm = dlm_kernel.warm_up()
    cases = [uav_case(args.repeat, args.baseline_repeat)]
    if not args.skip_large:
        cases.append(large_case(1))
    res = {
        "cases": cases,
        "kernel_warm_up_s": warm,
        "numba_threads": numba.get_num_threads(),
        "cpus": os.cpu_count(),
        "load_average_end": os.getloadavg(),
    }
    if args.json:
        print(json.dumps(res, indent=1))
        return
    for c in cases:
        base = c["baseline_s"] if c["baseline_s"] is not None else c["baseline_extrapolated_s"]
        print(f"{c['name']}: {c['boxes']} boxes, {c['reduced_frequencies']} k: aeroservo "
              f"{c['aeroservo_s']:.2f} s, PanelAero {base:.1f} s, speedup "
              f"{c['speedup']:.1f}, max rel. difference {c['max_rel_difference']:.1e}")


if __name__ == "__main__":
    main()
