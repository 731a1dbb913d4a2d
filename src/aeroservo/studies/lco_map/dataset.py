"""The map as an :class:`xarray.Dataset` (dims = the axes, one variable per recorded
quantity), written while the sweep runs into a zarr store (one region write per chunk of
cases, :class:`ZarrMap`) and consolidated at the end into a netCDF3 file (xarray's scipy
engine, :func:`write_netcdf`). Both open in plain xarray (``xr.open_zarr``,
``xr.open_dataset``) without aeroservo: status codes are integers with CF ``flag_values`` and
``flag_meanings``, attributes are strings and numbers (the inputs and the engines as JSON
text), and the zarr store is in format 2 with consolidated metadata, which every zarr reader
knows."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from aeroservo._json import dumps
from aeroservo.studies.lco_map.grid import Case, Chunk
from aeroservo.studies.lco_map.quantities import PENDING, Quantity

__all__ = ["ZARR_CHUNK_CASES", "ZarrMap", "map_attributes", "map_dataset", "write_netcdf"]

#: cases per zarr chunk aimed at (a few hundred kB per variable, a few files per variable)
ZARR_CHUNK_CASES = 10_000


def _engine_doc(engine) -> dict:
    import dataclasses

    return {"name": engine.name, **{f.name: getattr(engine, f.name)
                                    for f in dataclasses.fields(engine)}}


def map_attributes(spec) -> dict[str, str]:
    """The dataset's global attributes: model, engines and inputs (JSON text), signals and
    their units."""
    from aeroservo.aero.cache import source_fingerprint

    target = spec.target
    return {
        "title": f"LCO map of {target.model}",
        "model": str(target.model),
        "engine": dumps([_engine_doc(e) for e in spec.engines], indent=None),
        "inputs": dumps(spec.inputs, indent=None),
        "case_file": str(spec.path),
        "axes": " ".join(a.name for a in spec.axes),
        "signals": " ".join(spec.signals),
        "signal_units": json.dumps({s: target.signal_units.get(s, "rad")
                                    for s in spec.signals}),
        "source_fingerprint": source_fingerprint(),
        "history": "aeroservo lco map",
    }


def _variable_attrs(q: Quantity) -> dict:
    attrs: dict = {"units": q.unit, "long_name": q.description}
    if q.statuses:
        attrs["flag_values"] = np.arange(len(q.statuses), dtype=np.int8)
        attrs["flag_meanings"] = " ".join(q.statuses)
    if q.dtype != "float64":
        attrs["pending_value"] = np.int32(PENDING)  # a case not computed yet
    return attrs


def map_dataset(spec, quantities: Sequence[Quantity],
                records: Mapping[tuple[int, ...], Mapping[str, float | int]]):
    """The map with the records given (grid index -> record); the other cases are NaN (floats)
    or :data:`~aeroservo.studies.lco_map.quantities.PENDING` (codes and counts)."""
    import xarray as xr

    shape = spec.shape
    data = {q.name: np.full(shape, q.fill, dtype=q.dtype) for q in quantities}
    for index, rec in records.items():
        for q in quantities:
            data[q.name][index] = rec[q.name]
    coords = {a.dim: xr.Variable(a.dim, np.asarray(a.values, dtype=float),
                                 {"units": a.rule.unit, "long_name": a.rule.description,
                                  "axis_name": a.name})
              for a in spec.axes}
    dims = spec.dims
    ds = xr.Dataset({q.name: xr.Variable(dims, data[q.name], _variable_attrs(q))
                     for q in quantities}, coords=coords, attrs=map_attributes(spec))
    return ds


def _zarr_kwargs() -> dict:
    import zarr

    return {"zarr_format": 2} if int(zarr.__version__.split(".")[0]) >= 3 else {}


class ZarrMap:
    """The zarr store of a running map: created whole (every case pending), then one region
    write per finished chunk."""

    def __init__(self, path: Path, spec, quantities: Sequence[Quantity], chunk: int) -> None:
        self.path = Path(path)
        self.spec = spec
        self.quantities = tuple(quantities)
        self.chunk = chunk

    @property
    def zarr_chunks(self) -> tuple[int, ...]:
        """The zarr chunk shape: whole rows (the last axis), as many of the second-to-last
        axis as make about :data:`ZARR_CHUNK_CASES` cases. One writer (the caller's process)
        fills them region by region, so a region may cover part of a chunk."""
        shape = self.spec.shape
        row = shape[-1]
        if len(shape) == 1:
            return (row,)
        k = max(1, min(shape[-2], ZARR_CHUNK_CASES // row))
        return (*(1,) * (len(shape) - 2), k, row)

    def create(self) -> None:
        """A new store (an old one at the path is replaced) with every case pending."""
        ds = map_dataset(self.spec, self.quantities, {})
        enc = {q.name: {"chunks": self.zarr_chunks} for q in self.quantities}
        ds.to_zarr(self.path, mode="w", encoding=enc, consolidated=True, **_zarr_kwargs())

    def write(self, chunk: Chunk, records: Sequence[Mapping[str, float | int]]) -> None:
        """The records of one chunk of cases, in their region of the store."""
        import xarray as xr

        region = chunk.region
        shape = tuple(s.stop - s.start for s in region)
        data = {}
        for q in self.quantities:
            a = np.array([r[q.name] for r in records], dtype=q.dtype).reshape(shape)
            data[q.name] = (self.spec.dims, a)
        xr.Dataset(data).to_zarr(self.path, mode="r+",
                                 region=dict(zip(self.spec.dims, region, strict=True)),
                                 **_zarr_kwargs())


def write_netcdf(ds, path: Path) -> None:
    """``ds`` as a netCDF3 (64-bit offset) file through xarray's scipy engine, atomically."""
    from aeroservo._atomic import atomic_path

    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="scipy", format="NETCDF3_64BIT")


def records_by_index(cases: Sequence[Case], records: Sequence[Mapping]) -> dict:
    """Grid index -> record."""
    return {c.index: r for c, r in zip(cases, records, strict=True)}
