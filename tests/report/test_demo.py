"""``aeroservo demo``: the self-contained report, bad output directories, interruption (SIGINT)
and the full run (slow)."""

from __future__ import annotations

import base64
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from aeroservo.cli import main
from aeroservo.report import SECTIONS, STAGES, DemoResult, render_report

PNG = b"\x89PNG\r\n\x1a\n"


def _demo_cmd(out: Path) -> list[str]:
    return [sys.executable, "-m", "aeroservo.cli", "demo", "--out", str(out)]


def check_self_contained(text: str) -> list[bytes]:
    """Assert that an HTML page loads nothing from outside; return its decoded images."""
    assert "<script" not in text.lower() and "<link" not in text.lower()
    assert "<style>" in text
    for attr, value in re.findall(r'\b(src|href)\s*=\s*"([^"]*)"', text, flags=re.I):
        if attr.lower() == "href":
            assert value.startswith("#"), value
        else:
            assert value.startswith("data:image/png;base64,"), value[:60]
    without_data = re.sub(r'"data:image/png;base64,[A-Za-z0-9+/=]*"', '""', text)
    assert "http" not in without_data.lower()  # no external resource, not even a link
    assert "url(" not in text  # no CSS resources
    images = [base64.b64decode(m, validate=True)
              for m in re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', text)]
    assert all(img.startswith(PNG) for img in images)
    return images


def test_report_is_self_contained_with_every_section(tmp_path):
    from aeroservo.plots import plot_time_histories

    fig_path = tmp_path / "figures" / "th.png"
    t = np.linspace(0.0, 1.0, 50)
    plot_time_histories(t, {"x": {"a": np.sin(t)}}, units={"x": "m"}, path=fig_path)
    res = DemoResult(out_dir=tmp_path, inputs={
        "model": "uav", "speed": 25.0, "gap_deg": 0.5, "aileron_command_deg": -0.5,
        "density": 1.225, "n_modes": 17, "cache": "default", "aeroservo_version": "0.1.0",
        "date": "2026-01-01T00:00:00Z"})
    res.figures["scenarios"] = [("time <history> & co", fig_path)]
    res.seconds["modes"] = 1.25
    text = render_report(res)
    images = check_self_contained(text)
    assert images == [fig_path.read_bytes()]
    for sid, heading in SECTIONS:
        assert f'<section id="{sid}">' in text
        assert heading in text
    assert "time &lt;history&gt; &amp; co" in text  # captions are escaped
    assert "(1.2 s)" in text


@pytest.mark.parametrize("kind", ["under_a_file", "a_file"])
def test_cli_unwritable_out_one_line_exit_2(tmp_path, capsys, kind):
    f = tmp_path / "plain"
    f.write_text("not a directory")
    out = f / "sub" if kind == "under_a_file" else f
    assert main(["demo", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: ") and str(out) in err
    assert f.read_text() == "not a directory"


def test_cli_unwritable_out_subprocess(tmp_path):
    f = tmp_path / "plain"
    f.write_text("")
    proc = subprocess.run(_demo_cmd(f / "x"), capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert "--out" in proc.stderr


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    return True


@pytest.mark.slow
@pytest.mark.parametrize("delay", [6.0, 25.0])
def test_sigint_leaves_no_or_a_complete_results_file(tmp_path, delay):
    import xarray as xr

    out = tmp_path / "demo"
    out.mkdir()
    (out / "report.html").write_text("the previous run's report")
    proc = subprocess.Popen(_demo_cmd(out), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    try:
        time.sleep(delay)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode in (0, 130), err
    assert "Traceback" not in err  # typer turns the interrupt into exit 130
    nc = out / "results.nc"
    if proc.returncode == 130:  # the set appears whole at the end: the old one is untouched
        assert sorted(p.name for p in out.iterdir()) == ["report.html"]
        assert (out / "report.html").read_text() == "the previous run's report"
    else:  # finished before the interrupt: the complete new set
        assert (out / "report.html").read_text() != "the previous run's report"
        with xr.open_dataset(nc) as ds:
            assert "speed" in ds and "roll_maneuver__roll_rate" in ds
    # no temporary files anywhere, no process left behind (the p-k check's child)
    leftovers = [p.name for p in tmp_path.rglob("*") if p.name.startswith(".")]
    assert leftovers == []
    deadline = time.monotonic() + 10.0
    while _group_alive(proc.pid) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not _group_alive(proc.pid)


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo") / "out"
    t0 = time.perf_counter()
    proc = subprocess.run(_demo_cmd(out), capture_output=True, text=True, timeout=900)
    seconds = time.perf_counter() - t0
    print(f"\naeroservo demo: {seconds:.1f} s wall time")
    assert proc.returncode == 0, proc.stderr
    return out, proc.stdout, seconds


@pytest.mark.slow
def test_full_demo(demo_run, record_property):
    import xarray as xr

    out, stdout, seconds = demo_run
    record_property("demo_seconds", seconds)
    lines = stdout.strip().splitlines()
    for _, label in STAGES:  # an elapsed-time line per stage
        assert any(re.fullmatch(rf"\s*{re.escape(label)}: \d+\.\d s", ln) for ln in lines), label
    summary = lines[-5:]
    assert summary[0].startswith("flutter, actuator connected")
    assert summary[1].startswith("flutter, actuator disconnected")
    assert [s.split()[1] for s in summary[2:]] == ["open-loop-step", "roll-step-freeplay",
                                                  "roll-maneuver"]
    # the LCO sides of the roll actuator by side alone (not its signal key aileron_right)
    for s in summary[2:]:
        assert ": right " in s and ", left " in s and "aileron_" not in s, s
    assert f"report: {out / 'report.html'}" in lines[-6]

    text = (out / "report.html").read_text(encoding="utf-8")
    images = check_self_contained(text)
    pngs = sorted((out / "figures").glob("*.png"))
    assert len(pngs) >= 19
    assert sorted(images) == sorted(p.read_bytes() for p in pngs)
    for sid, _ in SECTIONS:
        assert f'<section id="{sid}">' in text

    with xr.open_dataset(out / "results.nc") as ds:
        assert ds.attrs["speed_m_per_s"] == 25.0 and ds.attrs["gap_deg"] == 0.5
        assert ds.attrs["aileron_command_deg"] == -0.5 and "aeroservo_version" in ds.attrs
        for scen in ("open_loop_step", "roll_step_linear", "roll_step_freeplay",
                     "roll_maneuver"):
            assert ds[f"time_{scen}"].attrs["units"] == "s"
            assert ds[f"{scen}__delta_s_aileron_right"].attrs["units"] == "rad"
        np.testing.assert_array_equal(ds["speed"].values, np.arange(5.0, 60.5, 1.0))
        for cfg in ("symmetric_connected", "antisymmetric_disconnected",
                    "symmetric_connected_pk"):
            assert ds[f"locus_{cfg}_real"].dims == ("speed", f"branch_{cfg}")
        f = ds["modal_frequency"].sel(symmetry="antisymmetric", basis="soft cleaned")
        assert f.size == 17 and f.attrs["units"] == "Hz"
        # the summary's LCO amplitudes are the file's
        sel = ds["lco_scenario"].values == "open-loop-step"
        amps = ds["lco_amplitude"].values[sel]
        for a in amps:
            assert f"{a:.3f} deg" in summary[2]
        # flutter speeds of the summary are in the file
        speeds = ds["flutter_speed"].values[(ds["flutter_kind"].values == "flutter")
                                            & (ds["flutter_extrapolated"].values == 0)]
        for v in re.findall(r"(\d+\.\d\d) m/s", summary[0] + summary[1]):
            assert np.min(np.abs(speeds - float(v))) < 0.006
    assert [p.name for p in out.rglob(".*")] == []


def _browser() -> str | None:
    import shutil

    for name in ("chromium", "chromium-browser", "google-chrome", "chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


@pytest.mark.slow
@pytest.mark.skipif(_browser() is None, reason="no headless browser (chromium) installed")
def test_report_renders_in_headless_browser(demo_run, tmp_path):
    """The report opened by a real browser, offline: a screenshot that is not blank."""
    from matplotlib.image import imread

    out, _, _ = demo_run
    shot = tmp_path / "report.png"
    proc = subprocess.run(
        [_browser(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-extensions",
         "--no-first-run", f"--user-data-dir={tmp_path / 'profile'}",
         "--window-size=1200,3000", f"--screenshot={shot}",
         (out / "report.html").resolve().as_uri()],
        capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    img = imread(shot)
    assert img.shape[0] >= 1000 and img.shape[1] >= 1000
    rgb = img[..., :3]
    assert float(rgb.std()) > 0.05  # text, tables and figures, not an empty page
    assert float((rgb.mean(axis=2) < 0.5).mean()) > 0.005  # dark pixels: text and lines


UNGUARDED = '''
import numpy as np
from aeroservo.report.demo import _PkCheck


class Data:
    bases = {"symmetric": np.zeros(200_000)}  # 1.6 MB: more than a pipe's buffer
    gafs = {}


check = _PkCheck("uav", None, np.array([10.0]), Data())
try:
    check.result()
except Exception as exc:
    print("ERROR:", type(exc).__name__, exc)
'''


def test_pk_check_of_a_script_without_main_guard_fails_instead_of_hanging(tmp_path):
    """A script without ``if __name__ == "__main__":`` that starts the demo's p-k check: the
    spawned child re-runs the script and dies while starting. The parent reports that in a
    ModelError naming the guard, instead of blocking for ever on writing megabytes of modes
    and GAFs into the child's start-up pipe (it did, before they went through a file), and
    leaves no file of them behind."""
    script = tmp_path / "unguarded.py"
    script.write_text(UNGUARDED)
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                          timeout=120, cwd=tmp_path, env={**os.environ, "TMPDIR": str(tmp)})
    assert proc.returncode == 0, proc.stderr
    assert "ERROR: ModelError" in proc.stdout and "__main__" in proc.stdout, proc.stdout
    assert "ended without a result" in proc.stdout
    assert list(tmp.iterdir()) == []
