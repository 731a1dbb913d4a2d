"""Benchmark: an LCO map of Conner's section (``aeroservo lco map``'s machinery) on the local
process pool and on a dask.distributed LocalCluster, with 1 and 2 workers.

The map sweeps U/U_F (0.1-0.9) and the free-play half-gap (0.5-2.5 deg): ``--cases`` time
simulations of 20 s each (output step 2.5 ms, the model's), each followed by the LCO analysis
of beta, alpha and h over the second half; every case is stored, written into the zarr store
and the netCDF file as in a real sweep (the wall time includes starting the workers). On a
shared machine the load changes over minutes, so the map is run in ``--rounds`` parts
(slices of the speeds; default 4), the pool and dask alternating in each part in ABBA
order, and each engine's seconds are the sum over the parts (each part starts its own
executor, so the start-up is paid ``rounds`` times by both). The baseline is at most 1,000
cases spread over the map computed serially in this process without any executor (the
chunk function itself), and every run's map must be bit-identical to the first run
of its part. Targets: the 1 -> 2 speed-up printed; dask within 15 % of the pool.

    python benchmarks/lco_map.py [--cases N] [--rounds R] [--json]

JSON: ``{"runs": [{"engine", "workers", "cases", "seconds", "cases_per_second", "rounds":
[...], ...}], "speedup_1_to_2", "dask_over_pool", "identical", ...}``.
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
speed_ratio = {{ values = [{speeds}] }}
gap_deg = {{ start = 0.5, stop = 2.5, num = {n_gap} }}
"""


def _grid(n_cases: int) -> tuple[np.ndarray, int]:
    """The speed ratios (0.1-0.9) and the number of gaps of a map of about ``n_cases``."""
    n_speed = max(1, min(n_cases // 2, 100))
    n_gap = max(2, math.ceil(n_cases / n_speed))
    return np.linspace(0.1, 0.9, n_speed), n_gap


def _spec(speeds: np.ndarray, n_gap: int, path: Path):
    path.write_text(CASE.format(speeds=", ".join(repr(float(v)) for v in speeds),
                                n_gap=n_gap))
    return read_map(path)


def _serial(specs, limit: int) -> dict:
    """At most ``limit`` cases spread evenly over the whole map (every part, every speed:
    the cost of a case grows with the speed), computed in this process."""
    job = MapJob.of(specs[0])
    every = [c for sp in specs for c in cases(sp)]
    cs = every[::max(1, math.ceil(len(every) / limit))]
    run_chunk(job, [cs[0].point])  # warm-up: the section, the compiled kernel
    t0 = time.perf_counter()
    with single_thread_blas():
        run_chunk(job, [c.point for c in cs])
    s = time.perf_counter() - t0
    return {"engine": "serial", "workers": 1, "cases": len(cs), "seconds": s,
            "cases_per_second": len(cs) / s}


def _same(a, b) -> bool:
    return all(np.array_equal(a[k].values, b[k].values, equal_nan=True) for k in a.data_vars)


def _executor(name: str, workers: int):
    return ProcessPool(workers) if name == "pool" else DaskCluster(local_workers=workers)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=10_000)
    ap.add_argument("--rounds", type=int, default=4,
                    help="the map is run in this many parts (slices of the speeds), the "
                         "engines alternating within each (ABBA), so that the load of a "
                         "shared machine falls on both alike")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    speeds, n_gap = _grid(args.cases)
    rounds = max(1, min(args.rounds, len(speeds)))
    parts = np.array_split(speeds, rounds)
    with tempfile.TemporaryDirectory(prefix="aeroservo-lco-map-") as tmp:
        d = Path(tmp)
        specs = [_spec(p, n_gap, d / f"part{i}.toml") for i, p in enumerate(parts)]
        n_cases = sum(sp.n_cases for sp in specs)
        baseline = _serial(specs, 1000)
        baseline["load_average"] = os.getloadavg()[0]
        totals: dict = {}
        reference: dict[int, object] = {}  # part -> its first map (every run must equal it)
        identical = True
        for workers in (1, 2):
            for i, sp in enumerate(specs):
                order = ("pool", "dask") if (i + workers) % 2 == 0 else ("dask", "pool")
                for name in order:
                    load0 = os.getloadavg()[0]
                    t0 = time.perf_counter()
                    m = run_map(sp, d / f"{name}{workers}-{i}", executor=_executor(name,
                                                                                   workers))
                    sec = time.perf_counter() - t0
                    if i in reference:
                        identical = identical and _same(reference[i], m.dataset)
                    else:
                        reference[i] = m.dataset
                    r = totals.setdefault((name, workers), {
                        "engine": name, "workers": workers, "cases": 0, "seconds": 0.0,
                        "rounds": [], "chunk": m.executor["chunk"]})
                    r["cases"] += sp.n_cases
                    r["seconds"] += sec
                    r["rounds"].append({"cases": sp.n_cases, "seconds": sec,
                                        "load_average_before": load0,
                                        "load_average_after": os.getloadavg()[0]})
                    print(json.dumps({"engine": name, "workers": workers, "part": i,
                                      "cases": sp.n_cases, "seconds": sec}),
                          file=sys.stderr, flush=True)  # each part as it ends
    runs = []
    for r in totals.values():
        r["cases_per_second"] = r["cases"] / r["seconds"]
        r["cases_per_second_per_worker"] = r["cases_per_second"] / r["workers"]
        runs.append(r)
    rate = {(r["engine"], r["workers"]): r["cases_per_second"] for r in runs}
    doc = {"runs": runs, "baseline": baseline, "cases": n_cases, "rounds": rounds,
           "identical": identical,
           "speedup_1_to_2": {e: rate[(e, 2)] / rate[(e, 1)] for e in ("pool", "dask")},
           "dask_over_pool": {str(w): rate[("dask", w)] / rate[("pool", w)] for w in (1, 2)},
           "cpu_count": os.cpu_count()}
    if args.json:
        print(json.dumps(doc, indent=1))
        return
    print(f"LCO map of conner1997: {n_cases} cases of 20 s ({len(speeds)} speeds x {n_gap} "
          f"gaps) in {rounds} parts, {os.cpu_count()} cores; every map identical on every "
          f"executor: {identical}")
    print(f"  serial baseline ({baseline['cases']} cases, no executor): "
          f"{baseline['cases_per_second']:.1f} cases/s")
    for r in runs:
        loads = [x["load_average_before"] for x in r["rounds"]]
        print(f"  {r['engine']:4s} {r['workers']} worker(s): {r['seconds']:7.1f} s, "
              f"{r['cases_per_second']:6.1f} cases/s ({r['cases_per_second_per_worker']:.1f} "
              f"per worker), load {min(loads):.2f}-{max(loads):.2f}")
    for e, v in doc["speedup_1_to_2"].items():
        print(f"  {e}: speed-up 1 -> 2 workers {v:.2f}")
    for w, v in doc["dask_over_pool"].items():
        print(f"  {w} worker(s): dask / pool throughput {v:.2f} (target >= 0.85)")


if __name__ == "__main__":
    main()
