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

__all__ = ["MapJob", "run_chunk"]


@dataclass(frozen=True)
class MapJob:
    """What every case of a map shares: the engines (with the prefixes of their quantities),
    the target and the recorded signals."""

    engines: tuple[tuple[str, Any], ...]
    target: Any
    signals: tuple[str, ...]

    @classmethod
    def of(cls, spec) -> MapJob:
        return cls(engines=tuple((spec.prefix(e), e) for e in spec.engines),
                   target=spec.target, signals=spec.signals)

    def run(self, point: dict[str, float]) -> dict[str, float | int]:
        """The record of one case (every engine's quantities, prefixed)."""
        out: dict[str, float | int] = {}
        for prefix, engine in self.engines:
            for k, v in engine.run(self.target, point, self.signals).items():
                out[prefix + k] = v
        return out


def run_chunk(job: MapJob, points: Sequence[tuple[tuple[str, float], ...]]
              ) -> tuple[int, list[dict[str, float | int]]]:
    """The records of the cases at ``points`` (each a tuple of (axis, value)), and the id of
    the process that computed them (for the fault tests and the logs; not part of a
    record)."""
    with single_thread_blas(), warnings.catch_warnings():
        # plants below a model's fitted reduced-frequency range are classified by the
        # flutter analyses; a map reports its cases as they are
        warnings.simplefilter("ignore", ExtrapolationWarning)
        return os.getpid(), [job.run(dict(p)) for p in points]
