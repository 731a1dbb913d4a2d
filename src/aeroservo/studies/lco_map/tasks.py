"""The unit of work sent to a worker: one chunk of cases of a map (:func:`run_chunk`), a pure
function of its inputs. It runs in any process (a pool worker, a dask worker, the caller's)
with one BLAS thread (:func:`aeroservo._blas.single_thread_blas`), so that its results are
bit-identical wherever and however often it runs."""

from __future__ import annotations

import os
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from aeroservo._blas import single_thread_blas
from aeroservo.errors import ExtrapolationWarning
from aeroservo.studies.lco_map.quantities import Quantity
from aeroservo.studies.lco_map.store import CaseStore

__all__ = ["MapJob", "run_chunk"]


@dataclass(frozen=True)
class MapJob:
    """What every case of a map shares: the engines (with the prefixes of their quantities),
    the target and the recorded signals."""

    engines: tuple[tuple[str, Any], ...]
    target: Any
    signals: tuple[str, ...]
    #: the per-case store the worker writes each record into as soon as it is computed
    #: (None: the caller stores them; a worker without the caller's file system)
    store: CaseStore | None = None
    quantities: tuple[Quantity, ...] = ()

    @classmethod
    def of(cls, spec, store: CaseStore | None = None) -> MapJob:
        return cls(engines=tuple((spec.prefix(e), e) for e in spec.engines),
                   target=spec.target, signals=spec.signals, store=store,
                   quantities=spec.quantities() if store is not None else ())

    def run(self, point: dict[str, float]) -> dict[str, float | int]:
        """The record of one case (every engine's quantities, prefixed)."""
        out: dict[str, float | int] = {}
        for prefix, engine in self.engines:
            for k, v in engine.run(self.target, point, self.signals).items():
                out[prefix + k] = v
        return out


def run_chunk(job: MapJob, points: Sequence[tuple[tuple[str, float], ...]],
              keys: Sequence[str] = ()) -> tuple[int, list[dict[str, float | int]]]:
    """The records of the cases at ``points`` (each a tuple of (axis, value)), and the id of
    the process that computed them (for the fault tests and the logs; not part of a
    record). With ``job.store``, each record is stored under its key (``keys``) as soon as
    it is computed, by this process."""
    out = []
    with single_thread_blas(), warnings.catch_warnings():
        # plants below a model's fitted reduced-frequency range are classified by the
        # flutter analyses; a map reports its cases as they are
        warnings.simplefilter("ignore", ExtrapolationWarning)
        for i, p in enumerate(points):
            rec = job.run(dict(p))
            if job.store is not None:
                job.store.save(keys[i], rec, job.quantities)
            out.append(rec)
    return os.getpid(), out
