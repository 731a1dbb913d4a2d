"""LCO maps (aeroservo.studies.lco_map): the axes and their checks, each case against the
section's own simulation and LCO analysis, the gap-scaling identity, determinism over
executors and workers, a worker killed mid-sweep, an interrupted sweep resumed, a corrupt
record, and the files read back by plain xarray."""

from __future__ import annotations

import logging
import math
import os
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aeroservo.errors import ModelError
from aeroservo.studies.lco_map import DaskCluster, ProcessPool, read_map, run_map
from aeroservo.studies.lco_map.axes import axis_values
from aeroservo.studies.lco_map.grid import cases, chunks

#: a small Conner map: 4 speeds x 2 gaps, 3 s each (fast; long enough to oscillate)
CONNER = """
[model]
name = "conner1997"

[map]
duration_s = 3.0
time_step_s = 0.005
reference_speed_mps = 23.9
signals = ["beta", "alpha", "h"]

[map.axes]
speed_ratio = {{ start = 0.3, stop = 0.6, num = 4 }}
gap_deg = {{ values = [1.0, 2.0] }}
{extra}
"""


def _case(tmp_path, extra: str = "", name: str = "map.toml", text: str = CONNER):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text.format(extra=extra)))
    return p


def _data(ds) -> dict[str, np.ndarray]:
    return {k: np.asarray(ds[k].values) for k in ds.data_vars}


def _same(a, b) -> None:
    da, db = _data(a), _data(b)
    assert sorted(da) == sorted(db)
    for k in da:  # bit-identical (NaN where both are NaN)
        assert da[k].dtype == db[k].dtype, k
        assert np.array_equal(da[k], db[k], equal_nan=True), k


@pytest.fixture(scope="module")
def conner_map(tmp_path_factory):
    """The reference: the map on one pool worker."""
    d = tmp_path_factory.mktemp("ref")
    spec = read_map(_case(d))
    return spec, run_map(spec, d / "out", executor=ProcessPool(1))


# -- axes --------------------------------------------------------------------------------

@settings(max_examples=60, deadline=None)
@given(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3), st.integers(2, 500))
def test_axis_values_are_linspace_with_both_ends(a, b, n):
    if a == b:
        with pytest.raises(ModelError, match="empty range"):
            axis_values(a, b, n)
        return
    v = axis_values(a, b, n)
    assert len(v) == n and v[0] == a and v[-1] == b
    d = np.diff(v)
    assert np.all(d > 0) if b > a else np.all(d < 0)
    assert np.allclose(d, (b - a) / (n - 1), rtol=1e-9, atol=1e-12 * max(abs(a), abs(b)))


@pytest.mark.parametrize("axes, message", [
    ("flap_speed = { start = 1, stop = 2, num = 2 }", "unknown axis 'flap_speed'"),
    ("gap_deg = { start = 1, stop = 2, num = 0 }", "num: must be >= 1"),
    ("gap_deg = { values = [] }", "no values"),
    ("gap_deg = { start = 1.0, stop = 1.0, num = 3 }", "empty range"),
    ("gap_deg = { start = nan, stop = 2, num = 3 }", "must be finite"),
    ("gap_deg = { values = [1.0, inf] }", "must be finite"),
    ("gap_deg = { values = [1.0, 1.0] }", "repeated value"),
    ("gap_deg = { values = [-1.0] }", "must be positive"),
    ("gap_deg = { start = 1, stop = 2 }", "missing 'num'"),
    ("gap_deg = { values = [1.0], num = 2 }", "either values"),
])
def test_bad_axes_name_key_and_line(tmp_path, axes, message):
    text = f"""
[model]
name = "conner1997"

[map]
reference_speed_mps = 23.9
[map.fixed]
speed_ratio = 0.4
[map.axes]
{axes}
"""
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(ModelError, match=message) as exc:
        read_map(p)
    assert "line 10" in str(exc.value) and str(p) in str(exc.value)


def test_speed_given_once(tmp_path):
    text = CONNER.replace("[map.axes]", "[map.fixed]\nspeed_mps = 10.0\n[map.axes]")
    with pytest.raises(ModelError, match="exactly one airspeed"):
        read_map(_case(tmp_path, text=text))


def test_grid_and_chunks_cover_every_case_once(tmp_path):
    spec = read_map(_case(tmp_path))
    cs = cases(spec)
    assert [c.index for c in cs] == [(i, j) for i in range(4) for j in range(2)]
    assert len({c.key for c in cs}) == 8
    for size in (1, 2, 5):
        parts = chunks(cs, size)
        assert [c for p in parts for c in p.cases] == cs
        assert all(len({c.index[0] for c in p.cases}) == 1 for p in parts)


# -- physics -----------------------------------------------------------------------------

def test_each_case_is_the_sections_simulation_and_lco_analysis(conner_map):
    """A case equals ConnerSection.simulate + analyze_lco at its inputs (independent path:
    the model's own simulation entry point)."""
    from aeroservo.models.conner import build_conner
    from aeroservo.nonlinear.lco import analyze_lco

    _, m = conner_map
    ds = m.dataset
    section = build_conner()
    for i, j in ((0, 0), (3, 1)):
        u = float(ds.speed_ratio[i]) * 23.9
        gap = math.radians(float(ds.gap_deg[j]))
        res = section.simulate(u, duration=3.0, dt=0.005, gap=gap, outputs=("beta", "alpha"))
        for s in ("beta", "alpha"):
            a = analyze_lco(res.t, res[s], output=s, window=(1.5, 3.0))
            assert ds[f"{s}_amplitude"].values[i, j] == a.amplitude
            assert ds[f"{s}_rms"].values[i, j] == a.rms
            f = ds[f"{s}_frequency"].values[i, j]
            assert (math.isnan(f) and a.frequency_hz is None) or f == a.frequency_hz
        assert ds["simulation_events"].values[i, j] == len(res.events)


def test_gap_scaling_of_the_response(conner_map):
    """No preload: the closed loop is positively homogeneous in (state, gap), and the
    disturbance is relative to the gap, so amplitude / gap and the frequency are the same at
    every gap (to round-off)."""
    _, m = conner_map
    ds = m.dataset
    g = np.radians(ds.gap_deg.values)
    for s in ("beta", "alpha", "h"):
        amp = ds[f"{s}_amplitude"].values / g[None, :]
        assert np.allclose(amp[:, 0], amp[:, 1], rtol=1e-6, atol=0), s
    f = ds["beta_frequency"].values
    assert np.allclose(f[:, 0], f[:, 1], rtol=1e-6, equal_nan=True)
    # the flap oscillates at every speed of the map, at 4-12 Hz (Conner's branches)
    assert np.all((f > 4.0) & (f < 12.0))


# -- executors, faults, files ------------------------------------------------------------

def test_two_workers_and_resume_identical(conner_map, tmp_path):
    spec, ref = conner_map
    m = run_map(spec, tmp_path / "out", executor=ProcessPool(2), chunk=1)
    _same(m.dataset, ref.dataset)
    assert m.computed == 8 and m.reused == 0
    again = run_map(spec, tmp_path / "out", executor=ProcessPool(1), resume=True)
    assert again.computed == 0 and again.reused == 8
    _same(again.dataset, ref.dataset)


def test_dask_local_cluster_identical_to_pool(conner_map, tmp_path):
    spec, ref = conner_map
    m = run_map(spec, tmp_path / "out", executor=DaskCluster(local_workers=1), chunk=2)
    assert m.executor["engine"] == "dask"
    _same(m.dataset, ref.dataset)


@pytest.fixture(scope="module")
def long_map(tmp_path_factory):
    """The map with 20-s cases (so that work is left when a worker dies) and its records
    computed in this process, without any executor."""
    from aeroservo.studies.lco_map.tasks import MapJob, run_chunk

    d = tmp_path_factory.mktemp("long")
    spec = read_map(_case(d, text=CONNER.replace("duration_s = 3.0", "duration_s = 20.0")))
    _, direct = run_chunk(MapJob.of(spec), [c.point for c in cases(spec)])
    return spec, direct


def _same_as_direct(ds, spec, direct) -> None:
    for c, rec in zip(cases(spec), direct, strict=True):
        for k, v in rec.items():
            got = ds[k].values[c.index]
            assert got == v or (math.isnan(v) and math.isnan(got)), k


def _killer(killed: list[int]):
    def progress(p):
        if not killed and p.pid is not None:
            os.kill(p.pid, signal.SIGKILL)
            killed.append(p.pid)

    return progress


def test_killed_worker_rerun_identical(long_map, tmp_path, caplog):
    """SIGKILL of a pool worker (by its pid) after its first chunk: the pool is restarted,
    the unfinished chunks rerun and the map is identical to the cases computed in this
    process without any executor."""
    spec, direct = long_map
    killed: list[int] = []
    with caplog.at_level(logging.WARNING, logger="aeroservo.studies.lco_map.pool"):
        m = run_map(spec, tmp_path / "out", executor=ProcessPool(2), chunk=1,
                    progress=_killer(killed))
    assert killed
    assert "died" in caplog.text
    _same_as_direct(m.dataset, spec, direct)


@pytest.mark.slow  # a LocalCluster of 2 and a restarted worker (~30 s)
def test_killed_dask_worker_rerun_identical(long_map, tmp_path):
    """SIGKILL of a LocalCluster worker (by its pid) after its first chunk: the scheduler
    reschedules its tasks, the nanny restarts it, and the map is identical."""
    spec, direct = long_map
    killed: list[int] = []
    m = run_map(spec, tmp_path / "out", executor=DaskCluster(local_workers=2), chunk=1,
                progress=_killer(killed))
    assert killed
    _same_as_direct(m.dataset, spec, direct)


def test_interrupt_then_resume_identical(long_map, tmp_path):
    """A KeyboardInterrupt after three chunks stops the pool; the cases finished by then (the
    three, and any the worker stored meanwhile) are in the store, no netCDF is written, and
    --resume computes only the others and gives the identical map.

    The worker runs ahead of this process (every chunk is submitted at once): on a loaded
    machine (other tests beside it) it can store all eight cases before the interrupt stops
    the pool, which leaves nothing to resume. That attempt is repeated in a new folder (at most
    three attempts), with the same checks."""
    spec, direct = long_map
    for attempt in range(3):
        out = tmp_path / f"out{attempt}"
        seen = []

        def progress(p, seen=seen):
            seen.append(p.done)
            if len(seen) == 3:
                raise KeyboardInterrupt

        with pytest.raises(KeyboardInterrupt):
            run_map(spec, out, executor=ProcessPool(1), chunk=1, progress=progress)
        assert not (out / "map.nc").exists()
        stored = len(list((out / "cases").glob("*.npz")))
        assert 3 <= stored <= 8
        if stored < 8:
            break
    assert stored < 8, "the worker finished every case before the interrupt, three times"
    m = run_map(spec, out, executor=ProcessPool(1), resume=True)
    assert m.reused == stored and m.computed == 8 - stored
    _same_as_direct(m.dataset, spec, direct)


def test_corrupt_record_is_recomputed(conner_map, tmp_path):
    spec, ref = conner_map
    run_map(spec, tmp_path / "out", executor=ProcessPool(1))
    victim = sorted((tmp_path / "out" / "cases").glob("*.npz"))[0]
    victim.write_bytes(victim.read_bytes()[:50])
    m = run_map(spec, tmp_path / "out", executor=ProcessPool(1), resume=True)
    assert m.reused == 7 and m.computed == 1
    _same(m.dataset, ref.dataset)


def test_files_open_in_plain_xarray(conner_map):
    """The netCDF and the zarr store read back by xarray in a process without aeroservo."""
    _, m = conner_map
    code = textwrap.dedent(f"""
        import json, sys
        import numpy as np, xarray as xr
        nc = xr.open_dataset({str(m.netcdf)!r}, engine="scipy")
        z = xr.open_zarr({str(m.zarr)!r})
        assert "aeroservo" not in sys.modules
        for k in nc.data_vars:
            assert np.array_equal(nc[k].values, z[k].values, equal_nan=True), k
        print(json.dumps({{"dims": list(nc["lco"].dims), "units": nc.beta_amplitude.units,
                          "flags": nc.beta_status.flag_meanings, "engine": nc.attrs["engine"],
                          "amp": float(nc.beta_amplitude[3, 1])}}))
    """)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=env, timeout=120, cwd="/")
    assert out.returncode == 0, out.stderr
    import json

    doc = json.loads(out.stdout)
    assert doc["dims"] == ["speed_ratio", "gap_deg"]
    assert doc["units"] == "rad" and doc["flags"].split()[0] == "lco"
    assert json.loads(doc["engine"])[0]["name"] == "time-simulation"
    assert doc["amp"] == float(m.dataset.beta_amplitude[3, 1])


def test_unanswered_scheduler_writes_nothing(conner_map, tmp_path):
    spec, _ = conner_map
    with pytest.raises(ModelError, match="no dask scheduler answered"):
        run_map(spec, tmp_path / "out", executor=DaskCluster(address="tcp://127.0.0.1:9",
                                                             timeout=1.0))
    assert not (tmp_path / "out").exists()


# -- aircraft case files -----------------------------------------------------------------

UAV = """
[model]
name = "uav"

[flight]
speed = 25.0

[freeplay]
right_deg = 0.5
left_deg = 0.5

[simulation]
scenario = "open-loop-step"
duration = 2.0
output_rate = 200.0

[outputs]
signals = ["delta_s_aileron_right", "delta_s_aileron_left", "roll_rate"]

[map]
{extra}
"""


@pytest.mark.parametrize("extra, message", [
    ("[map.axes]\nflight.altitude = { values = [1.0, 2.0] }", "unknown axis 'flight.altitude'"),
    ("[map.axes]\ncontroller.kp = { values = [0.1, 0.2] }", "no fixed PI gains"),
    ("[map.axes]\nflight.speed = { values = [25.0, 0.01] }", "below"),
    ("[map.axes]\nfreeplay.left_deg = { values = [0.5, -0.1] }", "must be >= 0"),
    ("signals = [\"p_ref\"]\n[map.axes]\nflight.speed = { values = [25.0] }",
     "unknown signal 'p_ref'"),
])
def test_aircraft_map_bad_input(tmp_path, extra, message):
    with pytest.raises(ModelError, match=message) as exc:
        read_map(_case(tmp_path, extra, text=UAV.replace("{", "{{").replace("}", "}}")
                       .replace("{{extra}}", "{extra}")))
    assert "line " in str(exc.value)


@pytest.mark.slow  # the UAV's plants in a worker and here (~40 s)
def test_aircraft_case_is_the_case_run(tmp_path):
    """A UAV map point equals ``aeroservo run`` of the same case (run_case's LCO analysis of
    the aileron spring deformations over the second half), and the right gap axis is
    applied (the right and left amplitudes differ where the gaps do)."""
    from aeroservo.studies.cases import read_case, run_case

    text = UAV.replace("{", "{{").replace("}", "}}").replace("{{extra}}", "{extra}")
    p = _case(tmp_path, "[map.axes]\nfreeplay.right_deg = { values = [0.5, 0.25] }",
              text=text)
    spec = read_map(p)
    m = run_map(spec, tmp_path / "out", executor=ProcessPool(1))
    plain = tmp_path / "plain.toml"
    plain.write_text(p.read_text().split("[map]")[0])
    doc = run_case(read_case(plain), tmp_path / "run")
    ds = m.dataset
    for side in ("right", "left"):
        name = f"delta_s_aileron_{side}"
        lco = doc["runs"][0]["lco"][name]
        assert math.degrees(ds[f"{name}_amplitude"].values[0]) == lco["amplitude_deg"]
        f = ds[f"{name}_frequency"].values[0]
        assert (lco["frequency_hz"] is None and math.isnan(f)) or f == lco["frequency_hz"]
    r = ds["delta_s_aileron_right_amplitude"].values
    left = ds["delta_s_aileron_left_amplitude"].values
    assert r[0] != r[1] and not np.isclose(r[1], left[1], rtol=1e-3)


def test_heat_map_boundary_between_lco_and_none(tmp_path):
    """The LCO boundary of the heat maps is the 0.5 contour of ``lco``: on a map whose LCO
    region is speed_ratio > 0.45 (grid 0.3, 0.375, ..., 0.6), it runs midway between the
    columns 0.45 and 0.525."""
    from aeroservo.plots.lco_map import plot_lco_map
    from aeroservo.studies.lco_map.dataset import map_dataset

    spec = read_map(_case(tmp_path, text=CONNER.replace("num = 4", "num = 5")))
    qs = spec.quantities()
    recs = {}
    for c in cases(spec):
        u = c.values["speed_ratio"]
        rec = {q.name: (0.01 * u if q.dtype == "float64" else 0) for q in qs}
        rec["lco"] = int(u > 0.45)
        recs[c.index] = rec
    ds = map_dataset(spec, qs, recs)
    fig = plot_lco_map(ds, tmp_path / "m.png")
    assert (tmp_path / "m.png").stat().st_size > 5_000
    for ax in fig.axes[:2]:
        (cs,) = [c for c in ax.collections if hasattr(c, "get_paths")
                 and type(c).__name__ in ("QuadContourSet", "ContourSet")]
        xs = np.concatenate([p.vertices[:, 0] for p in cs.get_paths() if len(p.vertices)])
        assert np.allclose(xs, 0.4875)
    with pytest.raises(ModelError, match="2 axes"):
        plot_lco_map(ds.isel(gap_deg=0))


def test_examples_read():
    from pathlib import Path

    root = Path(__file__).resolve().parents[2] / "examples"
    c = read_map(root / "conner_map.toml")
    assert c.shape == (33, 3) and c.dims == ("speed_ratio", "gap_deg")
    assert c.engines[0].window == (10.0, 20.0) and c.target.reference_speed == 23.9
    u = read_map(root / "uav_freeplay_map.toml")
    assert u.dims == ("flight_speed", "freeplay_right_deg") and u.shape == (3, 4)
    assert u.signals[0] == "delta_s_aileron_right"
