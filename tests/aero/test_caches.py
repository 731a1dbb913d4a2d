"""The on-disk caches (AICs, rational approximations, flutter and p-k cases, the demo's
figures): a hit is the computed result bit for bit; an unreadable entry (truncated, garbage,
empty, missing arrays) is reported in one line, recomputed and replaced; an interrupted write
leaves neither an entry nor its temporary file; keys follow the content."""

from __future__ import annotations

import dataclasses
import logging
import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from aeroservo.aero.cache import AICCache, content_hash, resolve_cache, source_fingerprint
from aeroservo.aero.gaf import generalized_aero_forces
from aeroservo.ase.plants import fit_rfa
from aeroservo.rfa import RFA, MinimumState, Roger

CORRUPTIONS = {
    "truncated": lambda b: b[: len(b) // 3],
    "garbage": lambda b: b"not a zip file at all" * 10,
    "empty": lambda b: b"",
    "flipped bytes": lambda b: b[:40] + bytes(x ^ 0xFF for x in b[40:400]) + b[400:],
}


def _entries(d: Path) -> list[Path]:
    return sorted(p for p in d.rglob("*") if p.is_file())


def _gaf(uav, cache):
    model = uav.half("antisymmetric")
    basis = uav.fm_basis("antisymmetric", 8).modal_model()
    return generalized_aero_forces(uav.aero, uav.splines, model, basis, "antisymmetric",
                                   mach=0.0, k=(0.0, 0.5), cache=cache)


@pytest.mark.parametrize("kind", sorted(CORRUPTIONS))
def test_unreadable_aic_entry_is_recomputed_and_replaced(uav_coarse, tmp_path, caplog, kind):
    uav = uav_coarse  # the cache's machinery: the coarser mesh is enough
    cache = AICCache(tmp_path)
    fresh = _gaf(uav, cache)
    (entry,) = _entries(tmp_path)
    good = entry.read_bytes()
    entry.write_bytes(CORRUPTIONS[kind](good))
    with caplog.at_level(logging.WARNING, logger="aeroservo.aero.cache"):
        again = _gaf(uav, cache)
    assert not again.info["cache_hit"]
    np.testing.assert_array_equal(again.Q, fresh.Q)
    msgs = [r.getMessage() for r in caplog.records if r.levelno >= logging.WARNING]
    assert len(msgs) == 1 and "\n" not in msgs[0]
    assert "unreadable cache entry" in msgs[0] and entry.name in msgs[0]
    assert entry.read_bytes() == good  # replaced by the recomputed entry
    assert _gaf(uav, cache).info["cache_hit"]


def test_entry_missing_an_array_is_recomputed(tmp_path, caplog):
    cache = AICCache(tmp_path)
    cache.save("k1", a=np.arange(3.0))
    with caplog.at_level(logging.WARNING):
        assert cache.load("k1", fields=("a", "b")) is None
    assert "no array 'b'" in caplog.text
    assert not cache.path("k1").exists()


@pytest.mark.parametrize("error", [KeyboardInterrupt, OSError, RuntimeError])
def test_interrupted_save_leaves_nothing(tmp_path, monkeypatch, error):
    cache = AICCache(tmp_path)

    def boom(*args, **kwargs):
        raise error("interrupted")

    monkeypatch.setattr(np, "savez", boom)
    if error is OSError:  # a write error is reported and ignored
        cache.save("k", a=np.ones(3))
    else:
        with pytest.raises(error):
            cache.save("k", a=np.ones(3))
    assert _entries(tmp_path) == []


def test_unwritable_cache_does_not_fail(tmp_path, caplog):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    cache = AICCache(blocker / "sub")  # a directory below a file: cannot be created
    with caplog.at_level(logging.WARNING):
        cache.save("k", a=np.ones(2))
    assert "could not write a cache entry" in caplog.text
    assert cache.load("k") is None


def test_resolve_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("AEROSERVO_CACHE_DIR", str(tmp_path))
    assert resolve_cache("default") == AICCache(tmp_path)
    assert resolve_cache(None) is None
    c = AICCache(tmp_path / "x")
    assert resolve_cache(c) is c
    with pytest.raises(TypeError, match="cache"):
        resolve_cache("elsewhere")
    assert c.sub("rfa").directory == tmp_path / "x" / "rfa"


# -- content hashes ---------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class _Item:
    a: np.ndarray
    b: float
    meta: dict = dataclasses.field(default_factory=dict, compare=False)


@settings(max_examples=40, deadline=None)
@given(hnp.arrays(np.float64, hnp.array_shapes(max_dims=2, max_side=6),
                  elements=st.floats(-1e6, 1e6)), st.floats(-1e3, 1e3))
def test_content_hash_follows_content(a, b):
    h = content_hash(_Item(a, b, {"seconds": 1.0}))
    assert h == content_hash(_Item(a.copy(), b, {"seconds": 2.0}))  # metadata ignored
    if a.size:
        c = a.copy()
        c.flat[0] = c.flat[0] + 1.0
        assert content_hash(_Item(c, b)) != h
        assert content_hash(_Item(a.reshape(-1), b)) != h or a.ndim == 1
    assert content_hash(_Item(a, b + 1.0)) != h
    assert content_hash(_Item(a.astype(np.float32), b)) != h


def test_content_hash_refuses_what_it_cannot_see():
    with pytest.raises(TypeError, match="function"):
        content_hash({"f": lambda x: x})
    with pytest.raises(TypeError, match="object arrays"):
        content_hash(np.array([object()]))
    big = np.zeros(10_000)
    other = big.copy()
    other[5_000] = 1.0  # the abbreviated repr of both is the same
    assert repr(big) == repr(other) and content_hash(big) != content_hash(other)


def test_source_fingerprint_is_stable():
    assert source_fingerprint() == source_fingerprint()
    assert len(source_fingerprint()) == 64


# -- rational approximations --------------------------------------------------------------------

def _fields_equal(a: RFA, b: RFA) -> None:
    for name in RFA._ARRAYS:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert a.reference_length == b.reference_length and a.method == b.method
    assert a.info == b.info


@pytest.mark.parametrize("method", [Roger(n_lags=2, optimize_roots=True),
                                    MinimumState(n_lags=3)], ids=["roger", "minimum_state"])
def test_rfa_cache_hit_is_the_fit_bit_for_bit(uav_test_gafs, tmp_path, method, caplog):
    g = uav_test_gafs["antisymmetric"]
    cache = AICCache(tmp_path)
    fresh = fit_rfa(g, method, cache=None)
    stored = fit_rfa(g, method, cache=cache)
    (entry,) = _entries(tmp_path / "rfa")
    hit = fit_rfa(g, method, cache=cache)
    _fields_equal(fresh, stored)
    _fields_equal(fresh, hit)
    assert RFA.from_arrays(fresh.to_arrays()).info == fresh.info
    # another weighting, another method setting or other data: other entries
    fit_rfa(g, method, weights="unit", cache=cache)
    fit_rfa(g, dataclasses.replace(method, n_lags=method.n_lags + 1), cache=cache)
    other = dataclasses.replace(g, Q=g.Q * 1.01)
    fit_rfa(other, method, cache=cache)
    assert len(_entries(tmp_path / "rfa")) == 4
    entry.write_bytes(entry.read_bytes()[:50])
    with caplog.at_level(logging.WARNING):
        again = fit_rfa(g, method, cache=cache)
    _fields_equal(fresh, again)
    assert "unreadable cache entry" in caplog.text


def test_rfa_cache_off_writes_nothing(uav_test_gafs, tmp_path, monkeypatch):
    monkeypatch.setenv("AEROSERVO_CACHE_DIR", str(tmp_path))
    fit_rfa(uav_test_gafs["symmetric"], Roger(n_lags=1), cache=None)
    assert _entries(tmp_path) == []
    fit_rfa(uav_test_gafs["symmetric"], Roger(n_lags=1))  # "default": $AEROSERVO_CACHE_DIR
    assert len(_entries(tmp_path / "rfa")) == 1


# -- flutter and p-k cases -----------------------------------------------------------------------

def _same(x, y) -> bool:
    if dataclasses.is_dataclass(x):
        return type(x) is type(y) and all(
            _same(getattr(x, f.name), getattr(y, f.name))
            for f in dataclasses.fields(x) if f.name != "solver")
    if isinstance(x, tuple):
        return len(x) == len(y) and all(_same(a, b) for a, b in zip(x, y, strict=True))
    if isinstance(x, np.ndarray):  # NaN where no root was tracked: equal to NaN
        return x.dtype == y.dtype and np.array_equal(x, y, equal_nan=x.dtype.kind in "fc")
    if isinstance(x, float | complex | np.number) and not isinstance(x, bool):
        return isinstance(y, float | complex | np.number) and x == y  # value, not box type
    return type(x) is type(y) and x == y


@pytest.fixture(scope="module")
def test_plants(uav_coarse, uav_test_gafs, uav_test_rfas):
    from aeroservo.ase.plants import AircraftPlants

    return AircraftPlants(aircraft=uav_coarse, bases={s: v[0] for s, v in uav_test_rfas.items()},
                          gafs=dict(uav_test_gafs), rfas={s: v[1] for s, v in
                                                          uav_test_rfas.items()},
                          k_max=float(max(uav_test_gafs["symmetric"].k)))


def test_flutter_and_pk_cases_cached_bit_for_bit(test_plants, tmp_path):
    from aeroservo.studies.flutter import FlutterCase, flutter_study, pk_case

    speeds = np.arange(10.0, 50.0 + 1e-9, 8.0)
    cache = AICCache(tmp_path)
    kw = dict(symmetries=("symmetric", "antisymmetric"), actuators=("disconnected",))
    fresh = flutter_study(test_plants, speeds, cache=None, **kw)
    flutter_study(test_plants, speeds, cache=cache, **kw)
    assert len(_entries(tmp_path / "flutter")) == 2
    hit = flutter_study(test_plants, speeds, cache=cache, **kw)
    assert all(_same(a, b) for a, b in zip(fresh, hit, strict=True))
    assert all(c.locus is not None and c.locus.solver is None for c in hit)
    assert any(c.points for c in fresh)  # the comparison covers flutter points
    for c in fresh:
        assert _same(FlutterCase.from_arrays(c.to_arrays()), c)
    # other speeds: other entries
    flutter_study(test_plants, speeds[:-1], cache=cache, **kw)
    assert len(_entries(tmp_path / "flutter")) == 4
    p0 = pk_case(test_plants, "antisymmetric", "connected", speeds, cache=None)
    pk_case(test_plants, "antisymmetric", "connected", speeds, cache=cache)
    p2 = pk_case(test_plants, "antisymmetric", "connected", speeds, cache=cache)
    assert _same(p0, p2)
    assert len(_entries(tmp_path / "flutter")) == 5
    for entry in _entries(tmp_path / "flutter"):
        entry.write_bytes(b"")
    again = flutter_study(test_plants, speeds, cache=cache, **kw)
    assert all(_same(a, b) for a, b in zip(fresh, again, strict=True))


# -- the demo's figures --------------------------------------------------------------------------

def test_demo_figure_cache(tmp_path):
    from aeroservo.report.demo import _figure
    from aeroservo.report.result import DemoResult

    res = DemoResult(out_dir=tmp_path, inputs={"cache": AICCache(tmp_path / "cache")})
    calls = []

    def plot(p):
        calls.append(p)
        Path(p).write_bytes(b"\x89PNG fake figure " + os.urandom(8))

    first, second = tmp_path / "a.png", tmp_path / "b" / "a.png"
    _figure(res, "flutter", "caption", first, plot, data=(np.arange(3.0), "x"))
    _figure(res, "flutter", "caption", second, plot, data=(np.arange(3.0), "x"))
    assert len(calls) == 1 and first.read_bytes() == second.read_bytes()
    _figure(res, "flutter", "caption", tmp_path / "c.png", plot, data=(np.arange(4.0), "x"))
    _figure(res, "flutter", "caption", tmp_path / "d.png", plot, data=({"f": plot},))
    _figure(res, "flutter", "caption", tmp_path / "e.png", plot)  # no data: drawn
    assert len(calls) == 4
    assert [c for c, _ in res.figures["flutter"]] == ["caption"] * 5


def test_half_model_aic_keeps_private_read_only_arrays_without_a_copy(tmp_path):
    """A HalfModelAIC keeps arrays read-only through their whole base chain (computed ones,
    cache hits) as they are, and copies any other (writeable, or a read-only view of
    writeable memory); a cache hit is the computed AICs bit for bit."""
    from aeroservo.aero.dlm import DoubletLattice
    from aeroservo.aero.dlm_half import HalfModelAIC, freeze
    from aeroservo.aero.gaf import cached_half_model_aic
    from aeroservo.aero.geometry import AeroModel, MacroPanel

    n, k = 3, np.array([0.0, 0.5])
    mem = np.arange(k.size * n * n, dtype=np.complex128)
    view = mem.reshape(k.size, n, n)
    view.setflags(write=False)  # the base stays writeable: copied
    args = (k, 1.0, 0.0)
    kept = HalfModelAIC(*args, view, view, np.ones(n), np.ones(n, int))
    assert not np.shares_memory(kept.symmetric, mem)
    frozen = freeze(np.array(view).reshape(-1).reshape(k.size, n, n))
    assert frozen.base is not None and not frozen.base.flags.writeable
    kept = HalfModelAIC(*args, frozen, frozen, np.ones(n), np.ones(n, int))
    assert kept.symmetric is frozen

    wing = MacroPanel("w", (0.0, 0.0, 0.0), 1.0, (0.0, 2.0, 0.0), 1.0, 3, 2)
    grid = AeroModel((wing,), reference_chord=1.0).grid()
    store = AICCache(tmp_path)
    computed, hit = cached_half_model_aic(grid, 0.0, k, 0.5, DoubletLattice(), store)
    assert not hit and not computed.symmetric.flags.writeable
    loaded, hit = cached_half_model_aic(grid, 0.0, k, 0.5, DoubletLattice(), store)
    assert hit
    for f in ("symmetric", "antisymmetric"):
        a = getattr(loaded, f)
        assert a.base is None or not a.base.flags.writeable  # kept as loaded, read-only
        assert np.array_equal(a, getattr(computed, f))
