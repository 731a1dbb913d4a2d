"""Benchmark: an LCO map of Conner's section (``aeroservo lco map``'s machinery) on the local
process pool and on a dask.distributed LocalCluster, with 1 and 2 workers.

The map sweeps U/U_F (0.1-0.9) and the free-play half-gap (0.5-2.5 deg): ``--cases`` time
simulations of 20 s each (output step 2.5 ms, the model's), each followed by the LCO analysis
of beta, alpha and h over the second half; every case is stored, written into the zarr store
and the netCDF file as in a real sweep (the wall time includes starting the workers). The
baseline is the same cases computed serially in this process without any executor (the
chunk function itself, on at most 1,000 cases), and every run's map must be bit-identical to
the first. Targets: the 1 -> 2 speed-up printed; dask within 15 % of the pool.

    python benchmarks/lco_map.py [--cases N] [--json]

JSON: ``{"runs": [{"engine", "workers", "cases", "seconds", "cases_per_second", ...}], ...}``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from aeroservo._blas import single_thread_blas
from aeroservo.studies.lco_map import DaskCluster, ProcessPool, read_map, run_map
from aeroservo.studies.lco_map.grid import cases
from aeroservo.studies.lco_map.tasks import MapJob, run_chunk

CASE = """
[model]
name = "conner1997"

[map]
duration_s = 20.0
time_step_s = 0.0025
reference_speed_mps = 23.9
signals = ["beta", "alpha", "h"]

[map.axes]
speed_ratio = {{ start = 0.1, stop = 0.9, num = {n_speed} }}
gap_deg = {{ start = 0.5, stop = 2.5, num = {n_gap} }}
"""


def _spec(n_cases: int, directory: Path):
    n_speed = min(n_cases, 100)
    n_gap = max(1, math.ceil(n_cases / n_speed))
    p = directory / "bench_map.toml"
    p.write_text(CASE.format(n_speed=n_speed, n_gap=n_gap))
    return read_map(p)


def _serial(spec, limit: int) -> dict:
    job = MapJob.of(spec)
    cs = cases(spec)[:limit]
    run_chunk(job, [cs[0].point])  # warm-up: the section, the compiled kernel
    t0 = time.perf_counter()
    with single_thread_blas():
        run_chunk(job, [c.point for c in cs])
    s = time.perf_counter() - t0
    return {"engine": "serial", "workers": 1, "cases": len(cs), "seconds": s,
            "cases_per_second": len(cs) / s}


def _same(a, b) -> bool:
    return all(np.array_equal(a[k].values, b[k].values, equal_nan=True) for k in a.data_vars)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=10_000)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="aeroservo-lco-map-") as tmp:
        d = Path(tmp)
        spec = _spec(args.cases, d)
        baseline = _serial(spec, min(spec.n_cases, 1000))
        baseline["load_average"] = os.getloadavg()[0]
        runs, first = [], None
        # pool and dask side by side at each worker count: this shared machine's load
        # changes over minutes, and the pair it compares should see the same
        for name, workers in (("pool", 1), ("dask", 1), ("pool", 2), ("dask", 2)):
            ex = ProcessPool(workers) if name == "pool" else DaskCluster(local_workers=workers)
            load0 = os.getloadavg()[0]
            t0 = time.perf_counter()
            m = run_map(spec, d / f"{name}{workers}", executor=ex)
            s = time.perf_counter() - t0
            identical = True if first is None else _same(first, m.dataset)
            first = m.dataset if first is None else first
            runs.append({"engine": name, "workers": workers, "cases": spec.n_cases,
                         "seconds": s, "cases_per_second": spec.n_cases / s,
                         "cases_per_second_per_worker": spec.n_cases / s / workers,
                         "identical_to_first": identical, "chunk": m.executor["chunk"],
                         "load_average_before": load0,
                         "load_average_after": os.getloadavg()[0]})
            print(json.dumps(runs[-1]), file=sys.stderr, flush=True)  # each run as it ends
    rate = {(r["engine"], r["workers"]): r["cases_per_second"] for r in runs}
    doc = {"runs": runs, "baseline": baseline,
           "speedup_1_to_2": {e: rate[(e, 2)] / rate[(e, 1)] for e in ("pool", "dask")},
           "dask_over_pool": {str(w): rate[("dask", w)] / rate[("pool", w)] for w in (1, 2)},
           "cpu_count": os.cpu_count()}
    if args.json:
        print(json.dumps(doc, indent=1))
        return
    print(f"LCO map of conner1997: {spec.n_cases} cases of 20 s "
          f"({spec.shape[0]} speeds x {spec.shape[1]} gaps), {os.cpu_count()} cores")
    print(f"  serial baseline ({baseline['cases']} cases, no executor): "
          f"{baseline['cases_per_second']:.1f} cases/s")
    for r in runs:
        print(f"  {r['engine']:4s} {r['workers']} worker(s): {r['seconds']:7.1f} s, "
              f"{r['cases_per_second']:6.1f} cases/s ({r['cases_per_second_per_worker']:.1f} "
              f"per worker), identical {r['identical_to_first']}, load "
              f"{r['load_average_before']:.2f} -> {r['load_average_after']:.2f}")
    for e, v in doc["speedup_1_to_2"].items():
        print(f"  {e}: speed-up 1 -> 2 workers {v:.2f}")
    for w, v in doc["dask_over_pool"].items():
        print(f"  {w} worker(s): dask / pool throughput {v:.2f} (target >= 0.85)")


if __name__ == "__main__":
    main()
