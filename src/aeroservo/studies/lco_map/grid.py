"""The cases of a map (:class:`Case`: grid index, point, content key) and their grouping into
tasks (:class:`Chunk`: a run of neighbouring cases along the last axis, one region of the
dataset)."""

from __future__ import annotations

import itertools
from dataclasses import dataclass

from aeroservo.aero.cache import content_hash, source_fingerprint

__all__ = ["KEY_VERSION", "Case", "Chunk", "case_key", "cases", "chunks"]

#: bump when the meaning of a stored case record changes
KEY_VERSION = "lco-map-case-2"  # 2: every record has its case_status


@dataclass(frozen=True)
class Case:
    """One grid point: its index (one per axis), the axis values by name and the key of its
    record (:func:`case_key`)."""

    index: tuple[int, ...]
    point: tuple[tuple[str, float], ...]
    key: str

    @property
    def values(self) -> dict[str, float]:
        return dict(self.point)


@dataclass(frozen=True)
class Chunk:
    """Neighbouring cases along the last axis (same leading indices): one task of an
    executor and one region write of the dataset."""

    cases: tuple[Case, ...]

    @property
    def region(self) -> tuple[slice, ...]:
        """The dataset region (one slice per axis) of the chunk."""
        first, last = self.cases[0].index, self.cases[-1].index
        return (*(slice(i, i + 1) for i in first[:-1]), slice(first[-1], last[-1] + 1))


def case_key(spec, point: tuple[tuple[str, float], ...]) -> str:
    """SHA-256 of everything that determines a case's record: the engines, the target's
    content, the recorded signals, the point and the source code
    (:func:`~aeroservo.aero.cache.source_fingerprint`), so that a change of any of them is
    never answered from the store."""
    return content_hash(KEY_VERSION, spec.engines, spec.target.content(), spec.signals,
                        point, source_fingerprint())


def cases(spec) -> list[Case]:
    """Every case of ``spec`` in C order (the last axis fastest)."""
    out = []
    names = [a.name for a in spec.axes]
    for index in itertools.product(*(range(len(a)) for a in spec.axes)):
        point = tuple((n, a.values[i]) for n, a, i in zip(names, spec.axes, index, strict=True))
        out.append(Case(index=index, point=point, key=case_key(spec, point)))
    return out


def chunks(all_cases: list[Case], size: int) -> list[Chunk]:
    """``all_cases`` (C order) cut into chunks of at most ``size`` neighbouring cases along the
    last axis; a chunk never spans two rows (leading indices)."""
    if size < 1:
        raise ValueError(f"chunk size must be >= 1, got {size}")
    out: list[Chunk] = []
    for _, row in itertools.groupby(all_cases, key=lambda c: c.index[:-1]):
        row = list(row)
        for i in range(0, len(row), size):
            out.append(Chunk(tuple(row[i:i + size])))
    return out
