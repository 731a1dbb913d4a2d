"""The per-case store of a map: each finished case's record (its named scalars) in one file
under the case's content key (:func:`~aeroservo.studies.lco_map.grid.case_key`), written
atomically (:class:`~aeroservo.aero.cache.AICCache`: temporary file, fsync, rename), so that
an interrupted or crashed sweep keeps every case it finished and ``--resume`` skips them."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aeroservo.aero.cache import AICCache
from aeroservo.studies.lco_map.quantities import Quantity

__all__ = ["CaseStore"]


@dataclass(frozen=True)
class CaseStore:
    """A directory of case records (``<key>.npz``, one 0-d array per quantity)."""

    directory: Path

    @property
    def _files(self) -> AICCache:
        return AICCache(Path(self.directory))

    def load(self, key: str, quantities: Sequence[Quantity]) -> dict[str, float | int] | None:
        """The record under ``key``, or None when there is none (an unreadable or incomplete
        one is reported, deleted and answered with None)."""
        data = self._files.load(key, fields=[q.name for q in quantities])
        if data is None:
            return None
        return {q.name: (float(data[q.name]) if q.dtype == "float64" else int(data[q.name]))
                for q in quantities}

    def save(self, key: str, record: dict[str, float | int],
             quantities: Sequence[Quantity]) -> None:
        """Store ``record`` under ``key`` atomically."""
        self._files.save(key, **{q.name: np.asarray(record[q.name], dtype=q.dtype)
                                 for q in quantities})
