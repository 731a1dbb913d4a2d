"""Running a map (:func:`run_map`): the cases of the grid, those already in the store skipped
(``resume``), the others computed in chunks on an executor (:class:`~aeroservo.studies.
lco_map.pool.ProcessPool` by default, or :class:`~aeroservo.studies.lco_map.dask_cluster.
DaskCluster`); each finished case stored under its key, each finished chunk written into the
zarr store; at the end the whole map in netCDF (:mod:`~aeroservo.studies.lco_map.dataset`).

Output directory ``out``::

    out/cases/<key>.npz   one record per finished case (the resume store)
    out/map.zarr          the map while it runs (pending cases NaN / -1)
    out/map.nc            the finished map (netCDF3), written once every case is done
    out/errors.json       the cases whose engine raised (index, point, key, message); an
                          empty list when none did

A case that raises is a record with ``case_status`` "error" (:mod:`~aeroservo.studies.
lco_map.tasks`): the map goes on and finishes, the case is not stored (``--resume`` tries it
again) and :attr:`LCOMap.failed` counts it. When the first :data:`FAIL_FAST` computed cases
all fail, the cause is not the cases but the set-up: the map stops with the first message
(every stored case is kept).
"""

from __future__ import annotations

import functools
import json
import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from aeroservo.errors import ModelError
from aeroservo.studies.lco_map.dataset import ZarrMap, map_dataset, write_netcdf
from aeroservo.studies.lco_map.grid import Case, Chunk, cases, chunks
from aeroservo.studies.lco_map.pool import ProcessPool
from aeroservo.studies.lco_map.spec import MapSpec
from aeroservo.studies.lco_map.store import CaseStore
from aeroservo.studies.lco_map.tasks import ERROR_KEY, MapJob, run_chunk

__all__ = ["LCOMap", "MapProgress", "chunk_size", "run_map"]

log = logging.getLogger(__name__)

#: most cases per chunk (task); fewer on small maps, so that every worker gets several
MAX_CHUNK = 100
#: chunks per worker aimed at (load balance against the per-task overhead)
CHUNKS_PER_WORKER = 16
#: a map whose first this many computed cases all raised stops (module notes)
FAIL_FAST = 10


@dataclass(frozen=True)
class MapProgress:
    """Where a running map is: cases done (reused included) of the total, and how many of
    them came from the store."""

    done: int
    total: int
    reused: int
    pid: int | None = None  #: the process that computed the last chunk (None: reused)


@dataclass(frozen=True, eq=False)
class LCOMap:
    """A finished map.

    Attributes
    ----------
    spec : the map's specification.
    dataset : the map (xarray.Dataset; dims = the axes).
    directory : the output directory; ``zarr``, ``netcdf`` and ``store`` its parts.
    computed, reused : cases computed by this run and taken from the store.
    failed : computed cases whose engine raised (``case_status`` "error"; listed with their
        messages in ``errors``, the file ``errors.json``).
    seconds : wall time of the run.
    executor : what ran it (engine name, workers).
    """

    spec: MapSpec
    dataset: Any
    directory: Path
    zarr: Path
    netcdf: Path
    store: Path
    computed: int
    reused: int
    seconds: float
    executor: dict
    failed: int = 0
    errors: Path | None = None

    def engine_counts(self) -> dict[str, dict]:
        """Per engine of the map: the cases with a limit cycle (its ``lco`` quantity) and,
        for the harmonic balance, the cases of each status."""
        import numpy as np

        ds = self.dataset
        out: dict = {}
        for e in self.spec.engines:
            p = self.spec.prefix(e)
            doc: dict = {"lco_cases": int((np.asarray(ds[f"{p}lco"].values) == 1).sum())}
            st = f"{p}harmonic_status"
            if st in ds:
                codes = np.asarray(ds[st].values)
                meanings = str(ds[st].attrs.get("flag_meanings", "")).split()
                doc["statuses"] = {m: int((codes == i).sum()) for i, m in enumerate(meanings)}
            out[e.name] = doc
        return out

    def summary(self) -> dict:
        """The map in numbers; ``lco_cases`` is that of a single-engine map (None with two
        engines, whose counts are per engine in ``engines``)."""
        ds = self.dataset
        n_lco = int((ds["lco"].values == 1).sum()) if "lco" in ds else None
        return {"case_file": str(self.spec.path), "model": str(self.spec.target.model),
                "axes": {a.name: {"unit": a.rule.unit, "values": list(a.values)}
                         for a in self.spec.axes},
                "signals": list(self.spec.signals), "cases": self.spec.n_cases,
                "computed": self.computed, "reused": self.reused, "failed": self.failed,
                "lco_cases": n_lco, "engines": self.engine_counts(),
                "seconds": self.seconds, "executor": self.executor,
                "files": {"netcdf": str(self.netcdf), "zarr": str(self.zarr),
                          "store": str(self.store),
                          "errors": None if self.errors is None else str(self.errors)}}


def chunk_size(n_cases: int, row: int, workers: int) -> int:
    """Cases per chunk: about ``n_cases / (CHUNKS_PER_WORKER workers)``, at most
    :data:`MAX_CHUNK`, and a row (the last axis, ``row`` cases) cut into equal pieces."""
    target = max(1, min(MAX_CHUNK, n_cases // (CHUNKS_PER_WORKER * max(workers, 1))))
    pieces = math.ceil(row / target)
    return math.ceil(row / pieces)


def run_map(spec: MapSpec, out_dir: str | Path, *, executor: Any = None,
            resume: bool = False, progress: Callable[[MapProgress], None] | None = None,
            chunk: int | None = None) -> LCOMap:
    """Run the map ``spec`` into ``out_dir`` (module notes).

    Parameters
    ----------
    spec : the map (:func:`~aeroservo.studies.lco_map.spec.read_map`).
    out_dir : output directory (created; its store, zarr and netCDF replaced).
    executor : :class:`~aeroservo.studies.lco_map.pool.ProcessPool` (default, one worker) or
        :class:`~aeroservo.studies.lco_map.dask_cluster.DaskCluster`. It is connected before
        anything is written: a scheduler that does not answer writes nothing.
    resume : take the cases already in the store (same key: same inputs and code) instead of
        computing them again.
    progress : called in this process after each chunk (and once for the reused cases).
    chunk : cases per chunk (default :func:`chunk_size`).

    Returns
    -------
    LCOMap
        The dataset (bit-identical whatever the executor, its workers, the chunking and the
        interruptions: each case is a pure function of its inputs) and the files.
    """
    t0 = time.perf_counter()
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ModelError(f"--out {out}: exists and is not a directory")
    executor = ProcessPool() if executor is None else executor
    all_cases = cases(spec)
    quantities = spec.quantities()
    total = len(all_cases)
    say = progress or (lambda _p: None)
    with executor.session() as session:
        size = chunk or chunk_size(total, spec.shape[-1], session.workers)
        parts = chunks(all_cases, size)
        out.mkdir(parents=True, exist_ok=True)
        store = CaseStore(out / "cases")
        zmap = ZarrMap(out / "map.zarr", spec, quantities, size)
        zmap.create()
        records: dict[str, dict] = {}
        reused = 0
        todo: list[Chunk] = []
        for part in parts:
            if resume:
                for c in part.cases:
                    rec = store.load(c.key, quantities)
                    if rec is not None:
                        records[c.key] = rec
                        reused += 1
            if all(c.key in records for c in part.cases):
                zmap.write(part, [records[c.key] for c in part.cases])
            else:
                todo.append(part)
        done = reused
        if reused:
            say(MapProgress(done, total, reused))
        # each task: the cases of a chunk not in the store
        missing = [[c for c in part.cases if c.key not in records] for part in todo]
        # the workers store their records where they share this file system (the pool, a
        # LocalCluster), off this process; else this process stores what they return
        shared = session.shared_filesystem
        fn = functools.partial(run_chunk, MapJob.of(spec, store if shared else None))

        failures: list[tuple[Case, str]] = []
        computed = 0

        def finished(i: int, result: tuple[int, list[dict]]) -> None:
            nonlocal done, computed
            pid, recs = result
            for c, rec in zip(missing[i], recs, strict=True):
                computed += 1
                if ERROR_KEY in rec:
                    failures.append((c, rec[ERROR_KEY]))
                    if len(failures) == 1:
                        log.warning("aeroservo: case %s failed (%s); the map goes on, see "
                                    "errors.json", _point_text(c), rec[ERROR_KEY])
                    if computed == len(failures) == FAIL_FAST:
                        raise ModelError(f"the first {FAIL_FAST} cases all failed; the first, "
                                         f"{_point_text(failures[0][0])}: "
                                         f"{failures[0][1]}")
                elif not shared:
                    store.save(c.key, rec, quantities)
                records[c.key] = rec
            zmap.write(todo[i], [records[c.key] for c in todo[i].cases])
            done += len(recs)
            say(MapProgress(done, total, reused, pid))

        session.run(fn, [(tuple(c.point for c in m), tuple(c.key for c in m))
                         for m in missing], finished)
        workers = session.workers
    ds = map_dataset(spec, quantities, {c.index: records[c.key] for c in all_cases})
    errors = out / "errors.json"
    _write_errors(errors, failures)
    nc = out / "map.nc"
    write_netcdf(ds, nc)
    info = {**executor.describe(), "workers": workers, "chunk": size}
    return LCOMap(spec=spec, dataset=ds, directory=out, zarr=out / "map.zarr", netcdf=nc,
                  store=out / "cases", computed=total - reused, reused=reused,
                  seconds=time.perf_counter() - t0, executor=info, failed=len(failures),
                  errors=errors)


def _point_text(case: Case) -> str:
    return ", ".join(f"{k} = {v:g}" for k, v in case.point)


def _write_errors(path: Path, failures: list[tuple[Case, str]]) -> None:
    """``errors.json``: the failed cases in grid order (index, point, key, message),
    written atomically."""
    from aeroservo._atomic import write_text_atomic

    doc = [{"index": list(c.index), "point": dict(c.point), "key": c.key, "error": msg}
           for c, msg in sorted(failures, key=lambda f: f[0].index)]
    write_text_atomic(path, json.dumps(doc, indent=1) + "\n")
