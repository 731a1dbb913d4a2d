"""``aeroservo lco map`` as a user runs it: bad input (one line, exit 2, nothing written), a
real SIGINT mid-sweep then ``--resume`` (identical to an uninterrupted run), the JSON summary
and the heat-map plot."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
import xarray as xr

from aeroservo.cli import main

#: 6 speeds x 2 gaps of the Conner section, 20 s each (~0.1 s per case: the sweep lasts
#: long enough for a signal to arrive mid-sweep)
CASE = """
[model]
name = "conner1997"

[map]
duration_s = 20.0
time_step_s = 0.005
reference_speed_mps = 23.9
signals = ["beta", "alpha"]

[map.axes]
speed_ratio = { start = 0.3, stop = 0.8, num = 6 }
gap_deg = { values = [1.0, 2.0] }
"""


def _write(tmp_path, text: str = CASE, name: str = "map.toml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def _cli(*args: str, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "aeroservo.cli", *args], capture_output=True,
                          text=True, timeout=300, **kw)


@pytest.mark.parametrize("edit, message", [
    (("speed_ratio = {", "wing_speed = {"), "unknown axis 'wing_speed'"),
    (("num = 6", "num = 0"), "num: must be >= 1"),
    (("values = [1.0, 2.0]", "values = []"), "no values"),
    (("values = [1.0, 2.0]", "values = [1.0, nan]"), "must be finite"),
    (("stop = 0.8", "stop = inf"), "must be finite"),
])
def test_bad_input_one_line_exit_2_nothing_written(tmp_path, capsys, edit, message):
    p = _write(tmp_path, CASE.replace(*edit))
    out = tmp_path / "out"
    assert main(["lco", "map", str(p), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err and "line " in err
    assert not out.exists()


def test_scheduler_that_does_not_answer(tmp_path):
    p = _write(tmp_path)
    out = tmp_path / "out"
    t0 = time.perf_counter()
    r = _cli("lco", "map", str(p), "--out", str(out), "--scheduler", "tcp://127.0.0.1:9",
             "--json")
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "--scheduler tcp://127.0.0.1:9" in lines[0]
    assert "no dask scheduler answered" in lines[0]
    assert not out.exists() and r.stdout == ""
    assert time.perf_counter() - t0 < 120  # a short timeout, not a hang


@pytest.mark.parametrize("args, message", [
    (("--workers", "0"), "--workers"),
    (("--cluster", "remote:2"), "--cluster: expected local:N"),
    (("--cluster", "local:1", "--scheduler", "tcp://127.0.0.1:9"), "at most one"),
])
def test_bad_executor_options(tmp_path, capsys, args, message):
    p = _write(tmp_path)
    assert main(["lco", "map", str(p), "--out", str(tmp_path / "out"), *args]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err
    assert not (tmp_path / "out").exists()


@pytest.mark.slow  # three runs of the command (~40 s)
def test_sigint_then_resume_identical_json_and_plot(tmp_path):
    """SIGINT to the running command (by its pid) once some cases are stored: exit 130,
    no netCDF; --resume finishes with the stored cases reused and the map identical to an
    uninterrupted run; --plot writes the heat maps."""
    p = _write(tmp_path)
    ref = _cli("lco", "map", str(p), "--out", str(tmp_path / "ref"), "--json")
    assert ref.returncode == 0, ref.stderr
    doc = json.loads(ref.stdout)
    assert doc["cases"] == 12 and doc["computed"] == 12 and doc["reused"] == 0
    assert doc["executor"]["engine"] == "pool"

    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "aeroservo.cli", "lco", "map", str(p),
                             "--out", str(out), "--json"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    store = out / "cases"
    deadline = time.time() + 120
    while time.time() < deadline and proc.poll() is None:
        if store.is_dir() and len(list(store.glob("*.npz"))) >= 1:
            break
        time.sleep(0.005)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    stored = len(list(store.glob("*.npz")))
    if proc.returncode == 0:  # finished before the signal arrived: nothing to resume
        pytest.skip("the sweep finished before SIGINT arrived")
    assert proc.returncode == 130, err
    assert err.strip().splitlines()[-1] == "interrupted"
    assert not (out / "map.nc").exists()
    assert 1 <= stored < 12

    png = tmp_path / "map.png"
    res = _cli("lco", "map", str(p), "--out", str(out), "--resume", "--json",
               "--plot", str(png))
    assert res.returncode == 0, res.stderr
    d2 = json.loads(res.stdout)
    assert d2["reused"] == stored and d2["computed"] == 12 - stored
    assert png.stat().st_size > 10_000
    a = xr.open_dataset(tmp_path / "ref" / "map.nc", engine="scipy")
    b = xr.open_dataset(out / "map.nc", engine="scipy")
    for k in a.data_vars:
        assert np.array_equal(a[k].values, b[k].values, equal_nan=True), k
