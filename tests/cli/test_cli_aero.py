"""The aerodynamic and flutter commands, as a user runs them (subprocesses) and in-process on
model files. They use the user's AIC cache ($AEROSERVO_CACHE_DIR or ~/.cache/aeroservo): the
UAV's AICs take about 90 s the first time, and every model file here has the UAV's panels."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from cli_models import model_files

from aeroservo.cli import main


@pytest.fixture(scope="module")
def env():
    return dict(os.environ)


def _run(env, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "aeroservo.cli", *args], capture_output=True,
                          text=True, timeout=900, env=env)


def test_gaf_then_cached_rerun(env):
    first = _run(env, "gaf", "uav", "--json")
    assert first.returncode == 0, first.stderr
    rows = json.loads(first.stdout)["half_models"]
    assert [r["symmetry"] for r in rows] == ["symmetric", "antisymmetric"]
    assert rows[0]["inputs"] == ["control stabilizer"]
    assert rows[0]["outputs"] == ["hinge moment aileron"]
    assert rows[0]["k"][0] == 0.0 and rows[0]["k"][-1] == 3.0
    again = json.loads(_run(env, "gaf", "uav", "--json").stdout)["half_models"]
    assert all(r["cache_hit"] for r in again)


def test_flutter_json_and_plots(env, tmp_path):
    proc = _run(env, "flutter", "uav", "--json", "--no-pk", "--v-min", "8", "--v-max", "40",
                "--dv", "2", "--plot", str(tmp_path))
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert doc["configurations"] == ["connected", "disconnected"]
    cases = {(c["symmetry"], c["actuator"]): c for c in doc["cases"]}
    assert set(cases) == {(s, a) for s in ("symmetric", "antisymmetric", "asymmetric")
                          for a in ("connected", "disconnected")}
    # actuator connected: no flutter in the 10-40 m/s envelope
    for (_, act), c in cases.items():
        if act == "connected":
            assert not [p for p in c["points"] if 10 <= p["speed"] <= 40]
    # disconnected: the symmetric aileron flutter near the first wing bending (3.76 Hz)
    sym = [p for p in cases[("symmetric", "disconnected")]["points"] if p["kind"] == "flutter"]
    assert 8.0 < sym[0]["speed"] < 13.0 and 2.8 < sym[0]["frequency"] < 3.8
    names = sorted(p.name for p in tmp_path.iterdir())
    assert "uav_symmetric_disconnected_vg.png" in names
    assert "uav_antisymmetric_connected_root_locus.png" in names


def test_validate_typical_section_and_bad_case(env):
    ok = _run(env, "validate", "typical_section", "--json")
    assert ok.returncode == 0, ok.stderr
    results = json.loads(ok.stdout)["results"]
    assert results and all(r["passed"] for r in results)
    assert {"case", "quantity", "value", "reference", "tolerance", "unit", "passed"} <= set(
        results[0])
    bad = _run(env, "validate", "nosuchcase")
    assert bad.returncode == 2 and "unknown validation case" in bad.stderr
    assert "Traceback" not in bad.stderr
    bad = _run(env, "flutter", "uav", "--v-min", "30", "--v-max", "10")
    assert bad.returncode == 2 and "speed range" in bad.stderr


def test_gaf_of_a_model_file(tmp_path_factory, capsys):
    files = model_files(tmp_path_factory)
    assert main(["gaf", str(files["uav"]), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["model"] == str(files["uav"])
    sym, anti = doc["half_models"]
    assert sym["modes"] == anti["modes"] == 17
    assert sym["inputs"] == ["control stabilizer"] and anti["inputs"] == []
    assert sym["outputs"] == anti["outputs"] == ["hinge moment aileron"]
    assert len(sym["k"]) == 16 and sym["k"][-1] == 3.0
    # the modes come from the file, the extra terms from its actuators
    assert main(["gaf", str(files["rudder_light"]), "--json"]) == 0
    sym, anti = json.loads(capsys.readouterr().out)["half_models"]
    assert sym["modes"] == anti["modes"] == 10
    assert sym["outputs"] == ["hinge moment aileron"]
    assert anti["outputs"] == ["hinge moment aileron", "hinge moment rudder"]


def test_rfa_of_a_model_file_uses_its_settings(tmp_path_factory, tmp_path, capsys):
    """The light file's [rfa] settings: Roger with 1 lag, Minimum-State with 2 lag states."""
    files = model_files(tmp_path_factory)
    assert main(["rfa", str(files["light"]), "--no-sweep", "--json", "--plot",
                 str(tmp_path)]) == 0
    doc = json.loads(capsys.readouterr().out)
    fits = {(f["symmetry"], f["method"]): f for f in doc["fits"]}
    assert set(fits) == {(s, m) for s in ("symmetric", "antisymmetric")
                         for m in ("roger", "minimum_state")}
    assert fits[("symmetric", "minimum_state")]["states"] == 2
    # one lag per GAF column: 10 modes and, symmetric, the stabilizer
    assert fits[("symmetric", "roger")]["states"] == 11
    assert fits[("antisymmetric", "roger")]["states"] == 10
    assert all(0.0 < f["relative_error"] < 0.2 for f in fits.values())
    assert doc["sweep"] == []
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        f"uav_{s}_{m}_rfa.png" for s in ("antisymmetric", "symmetric")
        for m in ("minimum_state", "roger")]


def test_flutter_of_a_model_file_with_two_actuators(tmp_path_factory, tmp_path, capsys):
    """Every configuration: all connected, all disconnected, each actuator disconnected
    alone; state-space and p-k."""
    files = model_files(tmp_path_factory)
    assert main(["flutter", str(files["rudder_light"]), "--json", "--v-min", "6",
                 "--v-max", "30", "--dv", "4", "--plot", str(tmp_path)]) == 0
    doc = json.loads(capsys.readouterr().out)
    configs = ["connected", "disconnected", "aileron disconnected", "rudder disconnected"]
    assert doc["configurations"] == configs
    assert [(c["symmetry"], c["actuator"]) for c in doc["cases"]] == [
        (s, a) for a in configs for s in ("symmetric", "antisymmetric", "asymmetric")]
    assert [(c["symmetry"], c["actuator"]) for c in doc["pk_cases"]] == [
        (s, f"{a} (p-k)") for s in ("symmetric", "antisymmetric") for a in configs]
    # the aileron free: the symmetric aileron flutter near 10 m/s, with or without the rudder
    for a in ("disconnected", "aileron disconnected"):
        (case,) = [c for c in doc["cases"] if c["symmetry"] == "symmetric"
                   and c["actuator"] == a]
        assert [p for p in case["points"] if p["kind"] == "flutter" and 8 < p["speed"] < 13]
    assert (tmp_path / "uav_rudder_antisymmetric_rudder_disconnected_vg.png").is_file()
