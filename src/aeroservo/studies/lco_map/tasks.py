"""The unit of work sent to a worker: one chunk of cases of a map (:func:`run_chunk`), a pure
function of its inputs. It runs in any process (a pool worker, a dask worker, the caller's)
with one BLAS thread (:func:`aeroservo._blas.single_thread_blas`), so that its results are
bit-identical wherever and however often it runs.

A case whose engine raises an exception does not stop its chunk: its record
(:func:`failed_record`) has ``case_status`` "error", every other quantity NaN / PENDING, and
the one-line message under :data:`ERROR_KEY` (not a quantity: it goes into the map's
``errors.json``). Such a record is not stored, so ``--resume`` computes the case again.
``KeyboardInterrupt``, ``SystemExit`` and ``MemoryError`` are not case errors: they stop the
chunk as before."""

from __future__ import annotations

import os
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from aeroservo._blas import single_thread_blas
from aeroservo.errors import ExtrapolationWarning
from aeroservo.studies.lco_map.quantities import (
    CASE_STATUS,
    CASE_STATUSES,
    Quantity,
    status_code,
)
from aeroservo.studies.lco_map.store import CaseStore

__all__ = ["ERROR_KEY", "MapJob", "error_message", "failed_record", "run_chunk"]

#: the key of a failed case's message in its record (not a quantity; never stored)
ERROR_KEY = "_error"
#: longest message kept of a failed case
MAX_MESSAGE = 500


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
    #: the quantities of a record (what the store saves, what a failed record fills)
    quantities: tuple[Quantity, ...] = ()

    @classmethod
    def of(cls, spec, store: CaseStore | None = None) -> MapJob:
        return cls(engines=tuple((spec.prefix(e), e) for e in spec.engines),
                   target=spec.target, signals=spec.signals, store=store,
                   quantities=spec.quantities())

    def run(self, point: dict[str, float]) -> dict[str, float | int]:
        """The record of one case (every engine's quantities, prefixed, and
        ``case_status`` "ok"); an engine's exception propagates."""
        out: dict[str, float | int] = {CASE_STATUS.name: status_code("ok", CASE_STATUSES)}
        for prefix, engine in self.engines:
            for k, v in engine.run(self.target, point, self.signals).items():
                out[prefix + k] = v
        return out


def error_message(exc: BaseException) -> str:
    """``exc`` as one line: its type and message, whitespace folded, at most
    :data:`MAX_MESSAGE` characters."""
    text = " ".join(str(exc).split())
    line = f"{type(exc).__name__}: {text}" if text else type(exc).__name__
    return line if len(line) <= MAX_MESSAGE else line[:MAX_MESSAGE - 3] + "..."


def failed_record(quantities: Sequence[Quantity], message: str) -> dict[str, Any]:
    """The record of a case whose engine raised: ``case_status`` "error", every other
    quantity its fill value (NaN, or PENDING for codes and counts), the message under
    :data:`ERROR_KEY`."""
    rec: dict[str, Any] = {q.name: q.fill for q in quantities}
    rec[CASE_STATUS.name] = status_code("error", CASE_STATUSES)
    rec[ERROR_KEY] = message
    return rec


def run_chunk(job: MapJob, points: Sequence[tuple[tuple[str, float], ...]],
              keys: Sequence[str] = ()) -> tuple[int, list[dict[str, float | int]]]:
    """The records of the cases at ``points`` (each a tuple of (axis, value)), and the id of
    the process that computed them (for the fault tests and the logs; not part of a
    record). With ``job.store``, each record is stored under its key (``keys``) as soon as
    it is computed, by this process. A case that raises gets :func:`failed_record` (module
    notes), which is not stored."""
    out = []
    with single_thread_blas(), warnings.catch_warnings():
        # plants below a model's fitted reduced-frequency range are classified by the
        # flutter analyses; a map reports its cases as they are
        warnings.simplefilter("ignore", ExtrapolationWarning)
        for i, p in enumerate(points):
            try:
                rec = job.run(dict(p))
            except MemoryError:
                raise
            except Exception as exc:  # a case error: recorded, the chunk goes on
                out.append(failed_record(job.quantities, error_message(exc)))
                continue
            if job.store is not None:
                job.store.save(keys[i], rec, job.quantities)
            out.append(rec)
    return os.getpid(), out
