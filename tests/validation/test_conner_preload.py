"""A preload of Conner's flap (a constant hinge moment, N m per metre of span like every force
of the section): it holds the flap against its stop and suppresses the LCO, harmonic balance
with the preload in the describing function's mean against the time simulation, the
``lco predict`` branch recomputed (no gap scaling) with a preload, P = 0 bit-identical to the
element without preload, a map with a preload axis, bad input."""

from __future__ import annotations

import json
import math
import textwrap

import numpy as np
import pytest

from aeroservo.analysis.harmonic import harmonic_balance, multi_harmonic_balance
from aeroservo.errors import ModelError
from aeroservo.models.conner import build_conner
from aeroservo.nonlinear import FreePlay, simulate
from aeroservo.nonlinear.lco import analyze_lco, first_harmonic

U_F = 23.9


@pytest.fixture(scope="module")
def section():
    return build_conner()


def _unit(section) -> float:
    """K_beta delta: the flap spring's moment at one half-gap (N m/m), the preloads' scale."""
    return section.params.K_beta * section.params.delta


def test_preload_holds_the_flap_and_suppresses_the_lco(section):
    """At 0.45 U_F the released section settles on an LCO; with a preload of 0.2 K_beta
    delta the flap is pushed beyond the edge of its gap and stays there (the connected
    section is stable below U_F): no LCO, the flap at rest on the loaded side."""
    v = 0.45 * U_F
    d = section.params.delta
    free = section.simulate(v, duration=60.0)
    a0 = analyze_lco(free.t, free["beta"], output="beta")
    assert a0.status == "lco" and a0.amplitude > d
    held = section.simulate(v, duration=60.0, preload=0.2 * _unit(section))
    second = held.t >= 30.0
    beta = held["beta"][second]
    assert np.all(beta > d)                       # against the stop, never in the gap
    assert np.ptp(beta) < 1e-6 * d                # at rest
    a1 = analyze_lco(held.t, held["beta"], output="beta")
    assert a1.status == "steady" and a1.amplitude < 1e-6 * d
    # the opposite preload holds it on the other side
    neg = section.simulate(v, duration=60.0, preload=-0.2 * _unit(section))
    assert np.all(neg["beta"][second] < -d)


def test_harmonic_balance_with_preload_matches_the_simulation(section):
    """0.45 U_F, preload 0.08 K_beta delta: the preload selects the cycle biased its way
    (without it the section has a symmetric cycle and two biased mirror images, mean
    +-0.67 deg; the simulation released from rest settles on the negative one). The
    harmonic balance on the simulation's own RFA plant, the preload a constant force of the
    element (the dual-input describing function's mean), with 9 harmonics seeded by the
    one-harmonic balance, against the simulated cycle: frequency within 2 %, first harmonic
    within 5 %, mean within 1 % (the unpreloaded biased cycle's mean is 8 % away, so the
    mean check sees the preload). The one-harmonic balance alone has the frequency within
    2 % (its amplitude is 8-15 % high: the flap's nearly triangular motion)."""
    v = 0.45 * U_F
    d = section.params.delta
    p = 0.08 * _unit(section)
    res = section.simulate(v, duration=60.0, preload=p)
    lco = analyze_lco(res.t, res["beta"], output="beta")
    assert lco.status == "lco"
    mean, a1, _ = first_harmonic(res.t, res["beta"], lco.frequency_hz, lco.t_start, lco.t_end)
    assert mean > 0.3 * d                          # the preload biases the cycle its way
    plant = section.harmonic_plant(v, rfa=True, preload=p)
    one = harmonic_balance(plant, frequency_hz=5.0, amplitudes=[1.2 * d])
    assert one.stable
    assert one.frequency_hz == pytest.approx(lco.frequency_hz, rel=0.02)
    assert one.offsets[0] > 0.0                    # biased the same way
    m = multi_harmonic_balance(plant, one, harmonics=9)
    assert m.stable
    assert m.frequency_hz == pytest.approx(lco.frequency_hz, rel=0.02)
    assert m.amplitudes[0] == pytest.approx(a1, rel=0.05)
    assert m.offsets[0] == pytest.approx(mean, rel=0.01)
    # the same balance without the preload: the unpreloaded positive cycle, another mean
    m0 = multi_harmonic_balance(section.harmonic_plant(v, rfa=True), one, harmonics=9)
    assert m0.offsets[0] > 0.0 and abs(m0.offsets[0] / mean - 1.0) > 0.05


def test_zero_preload_is_the_element_without_preload(section):
    """preload = 0 is bit for bit the free play built without the argument (the simulation
    and the harmonic plant of before)."""
    v = 0.3 * U_F
    d = section.params.delta
    plain = FreePlay("delta_flap", "M_flap", section.params.K_beta, d)
    assert section.freeplay(d, 0.0) == plain
    plant = section.plant(v, "disconnected")
    t = np.linspace(0.0, 5.0, 2001)
    x0 = section.initial_state(plant, alpha=0.1 * d)
    ref = simulate(plant, t, x0, elements=[plain], outputs=["h", "alpha", "beta"])
    res = section.simulate(v, duration=5.0, preload=0.0)
    assert np.array_equal(ref.y, res.y)
    assert section.harmonic_plant(v, preload=0.0).element == plain


def test_bad_preload(section):
    with pytest.raises(ModelError, match="preload") as exc:
        section.simulate(8.0, duration=1.0, preload=math.inf)
    assert "\n" not in str(exc.value)
    with pytest.raises(ModelError, match="preload"):
        section.freeplay(None, math.nan)


def test_lco_predict_recomputes_with_a_preload():
    """``lco predict conner1997 --preload P --gap-deg G``: the branch is computed at G with
    P (the note says so) and its point at the start speed is the harmonic balance of the
    preloaded section at G; without --preload the gap is scaled (the note says that)."""
    import contextlib
    import io

    from aeroservo.cli import main

    def run(argv: list[str]) -> tuple[int, str, str]:
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(argv)
        return code, out.getvalue(), err.getvalue()

    p = 0.005
    args = ["lco", "predict", "conner1997", "--speed-min", "10.5", "--speed-max", "11.0",
            "--gap-deg", "1.0", "--json"]
    code, text, _ = run([*args, "--preload", str(p)])
    assert code == 0
    doc = json.loads(text)
    assert doc["preload_Nm_per_m"] == p
    low = doc["branches"][0]
    assert "preload 0.005 N m/m" in low["note"] and "no gap scaling" in low["note"]
    pt = low["points"][0]
    label = "delta_flap -> M_flap"
    section = build_conner()
    sol = harmonic_balance(section.harmonic_plant(pt["speed"], gap=math.radians(1.0),
                                                  preload=p),
                           frequency_hz=pt["frequency_hz"],
                           amplitudes=[math.radians(pt["amplitudes_deg"][label])])
    assert sol.frequency_hz == pytest.approx(pt["frequency_hz"], rel=1e-8)
    assert math.degrees(sol.offsets[0]) == pytest.approx(pt["offsets_deg"][label], rel=1e-6)
    assert pt["offsets_deg"][label] > 0.05        # the preload's bias
    code, text, _ = run(args)
    plain = json.loads(text)
    assert "gap scaling" in plain["branches"][0]["note"]
    assert plain["branches"][0]["points"][0]["offsets_deg"][label] == 0.0
    code, out, err = run([*args[:-1], "--preload", "nan"])
    assert code == 2 and "--preload" in out + err
    code, out, err = run(["lco", "predict", "uav", "--preload", "0.1"])
    assert code == 2 and "preload_right_Nm" in out + err


MAP = """
[model]
name = "conner1997"

[map]
duration_s = 40.0
time_step_s = 0.005
rtol = 1e-2
reference_speed_mps = 23.9
signals = ["beta"]

[map.axes]
preload_Nmpm = {{ values = [0.0, 0.0072, 0.0289] }}

[map.fixed]
speed_ratio = 0.45
{fixed}
"""


@pytest.mark.slow  # five 40 s simulations through the pool (~20 s)
def test_map_with_a_preload_axis(tmp_path, section):
    """A Conner map over the flap preload: each case is the section's own simulation with
    that preload (the map's LCO status: an LCO without and with the small preload, none
    with the large one), and the preload is a [map.fixed] input too."""
    from aeroservo.studies.lco_map import ProcessPool, read_map, run_map

    path = tmp_path / "map.toml"
    path.write_text(textwrap.dedent(MAP.format(fixed="")))
    spec = read_map(path)
    ds = run_map(spec, tmp_path / "out", executor=ProcessPool(1)).dataset
    assert list(ds.preload_Nmpm.values) == [0.0, 0.0072, 0.0289]
    assert ds.preload_Nmpm.attrs.get("units", "N m/m") == "N m/m"
    assert list(ds["lco"].values) == [1, 1, 0]
    for i, p in enumerate(ds.preload_Nmpm.values):
        res = section.simulate(0.45 * U_F, duration=40.0, dt=0.005, preload=float(p),
                               outputs=("beta",))
        a = analyze_lco(res.t, res["beta"], output="beta", window=(20.0, 40.0), rtol=1e-2)
        assert ds["beta_amplitude"].values[i] == a.amplitude
    # fixed instead of swept
    path.write_text(textwrap.dedent(MAP.format(fixed="preload_Nmpm = 0.0289")
                                    .replace("preload_Nmpm = { values = [0.0, 0.0072, "
                                             "0.0289] }", "disturbance = { values = "
                                             "[0.1, 0.2] }")))
    fixed = run_map(read_map(path), tmp_path / "out2", executor=ProcessPool(1)).dataset
    assert list(fixed["lco"].values) == [0, 0]


@pytest.mark.parametrize("fixed, message", [
    ("preload_Nmpm = nan", "preload_Nmpm"),
    ("preload_Nm = 0.1", "preload_Nm"),
])
def test_map_bad_preload(tmp_path, fixed, message):
    from aeroservo.studies.lco_map import read_map

    path = tmp_path / "map.toml"
    path.write_text(textwrap.dedent(MAP.format(fixed=fixed)))
    with pytest.raises(ModelError, match=message) as exc:
        read_map(path)
    assert "\n" not in str(exc.value)
