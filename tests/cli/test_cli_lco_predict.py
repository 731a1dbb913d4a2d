"""``aeroservo lco predict``: the Conner section's branches (JSON, table, figure), the gap
scaling, and bad input (one line, exit 2, nothing written)."""

from __future__ import annotations

import json

import pytest

from aeroservo.cli import main

U_F = 23.9


@pytest.fixture(scope="module")
def doc():
    import contextlib
    import io

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(["lco", "predict", "conner1997", "--ratio", "--speed-min", "0.12",
                     "--speed-max", "0.65", "--json"])
    assert code == 0
    return json.loads(out.getvalue())


def test_json_branches(doc):
    names = [b["name"] for b in doc["branches"]]
    assert names == ["low-frequency", "high-frequency"]
    low, high = doc["branches"]
    (fold,) = low["folds"]
    assert 0.14 < fold["u_over_uf"] < 0.20 and fold["speed"] == pytest.approx(
        fold["u_over_uf"] * U_F)
    speeds = [p["speed"] for p in low["points"]]
    assert fold["speed"] <= min(speeds) < 1.01 * fold["speed"]
    assert all(0.12 * U_F - 1e-9 <= v <= 0.65 * U_F + 1.0 for v in speeds)
    # at 0.30 U_F the stable cycle is the validated one (4.80 Hz, beta 1.22 delta)
    p30 = next(p for p in low["points"] if abs(p["u_over_uf"] - 0.30) < 1e-9)
    assert p30["stable"] and p30["frequency_hz"] == pytest.approx(4.797, abs=2e-3)
    assert p30["amplitudes_deg"]["delta_flap -> M_flap"] == pytest.approx(1.2208 * 2.12,
                                                                          rel=1e-3)
    assert {p["stable"] for p in low["points"]} == {True, False}
    assert high["folds"] and 9.0 < high["folds"][0]["frequency_hz"] < 11.0
    assert doc["gap_deg"] == pytest.approx(2.12, rel=1e-3)


def test_gap_scaling(doc, capsys):
    assert main(["lco", "predict", "conner1997", "--ratio", "--speed-min", "0.12",
                 "--speed-max", "0.65", "--gap-deg", "1.06", "--json"]) == 0
    half = json.loads(capsys.readouterr().out)
    assert "gap scaling" in half["branches"][0]["note"]
    for a, b in zip(doc["branches"][0]["points"], half["branches"][0]["points"], strict=True):
        assert b["speed"] == a["speed"] and b["frequency_hz"] == a["frequency_hz"]
        (va,), (vb,) = a["amplitudes_deg"].values(), b["amplitudes_deg"].values()
        assert vb == pytest.approx(0.5 * va, rel=1e-12)


def test_table_and_plot(tmp_path, capsys):
    png = tmp_path / "branches.png"
    assert main(["lco", "predict", "conner1997", "--speed-min", "3", "--speed-max", "8",
                 "--plot", str(png)]) == 0
    out = capsys.readouterr().out
    assert "low-frequency branch" in out and "fold at" in out
    assert png.stat().st_size > 10_000 and png.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize(("args", "match"), [
    (["nosuch"], "unknown model"),
    (["conner1997", "--speed-min", "8", "--speed-max", "5"], "empty speed range"),
    (["conner1997", "--speed-min", "nan"], "--speed-min"),
    (["conner1997", "--speed-max", "inf"], "--speed-max"),
    (["conner1997", "--gap-deg", "-1"], "--gap-deg"),
    (["uav", "--ratio"], "--ratio"),
])
def test_bad_input_one_line_exit_2(args, match, tmp_path, capsys):
    png = tmp_path / "x.png"
    assert main(["lco", "predict", *args, "--plot", str(png)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and match in err[0]
    assert not png.exists() and list(tmp_path.iterdir()) == []


def test_no_branch_below_the_fold(capsys, tmp_path):
    png = tmp_path / "x.png"
    assert main(["lco", "predict", "conner1997", "--speed-min", "1", "--speed-max", "3"]) == 0
    assert "no LCO branch" in capsys.readouterr().out
    assert main(["lco", "predict", "conner1997", "--speed-min", "1", "--speed-max", "3",
                 "--plot", str(png)]) == 2
    assert not png.exists()


def test_harmonics_option(capsys):
    assert main(["lco", "predict", "conner1997", "--ratio", "--speed-min", "0.28",
                 "--speed-max", "0.32", "--harmonics", "5", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    low = doc["branches"][0]
    p30 = next(p for p in low["points"] if abs(p["u_over_uf"] - 0.30) < 1e-9)
    m = p30["harmonics"]
    (one,), (five,), (peak,) = (p30["amplitudes_deg"].values(), m["amplitudes_deg"].values(),
                                m["peak_deg"].values())
    # the validated cycle at 0.30 U_F: first harmonic 1.0736 delta, peak 1.297 delta (sim)
    assert m["harmonics"] == 5 and m["stable"]
    assert five == pytest.approx(1.0772 * 2.12, rel=2e-3) and five < one < peak
    assert m["frequency_hz"] == pytest.approx(4.771, abs=2e-3)
    assert main(["lco", "predict", "conner1997", "--harmonics", "0"]) == 2
    assert "--harmonics" in capsys.readouterr().err
