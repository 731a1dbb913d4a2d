"""A preload of the free-play surfaces (a constant hinge moment, N m) in the 1-g trim, the
Eq. (11) deviation laws and the case files, on the UAV's coarser mesh (``uav_coarse``):

* the trimmed state with preload is a static equilibrium of the nonlinear open loop (time
  simulation, with a control run that shows the check can fail);
* the deviation laws are the total laws (spring, gap, preload) about the trimmed state;
* the trim's equilibrium holds with the free-play law of :class:`FreePlay` itself;
* with a zero gap the trim is linear in the preload: a preload P is the command P / k;
* a preload that floats the surface inside its gap, and without preload the construction
  is bit-identical to the one that never heard of one;
* case files: the keys, their defaults, the map axes, bad input.
"""

from __future__ import annotations

import dataclasses
import math
import textwrap
import warnings

import numpy as np
import pytest

from aeroservo.errors import ExtrapolationWarning, ModelError
from aeroservo.nonlinear import FreePlay, simulate

SPEED = 25.0
GAP = math.radians(0.5)
COMMAND = math.radians(-0.5)


@pytest.fixture(scope="module")
def plants(uav_coarse):
    from aeroservo.ase.plants import aircraft_plants

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        return aircraft_plants(uav_coarse, rfa="minimum_state")


@pytest.fixture(scope="module")
def study0(plants):
    from aeroservo.studies.scenarios import maneuver_study

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        return maneuver_study(plants, speed=SPEED)


def _study(plants, study0, preload):
    from aeroservo.studies.scenarios import maneuver_study

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        return maneuver_study(plants, speed=SPEED, preload_Nm=preload, design=study0.design)


@pytest.mark.slow  # the coarse UAV's plants (~20 s) and two studies
def test_antisymmetric_preload_trim_is_an_equilibrium_of_the_open_loop(plants, study0):
    """Preloads +P right, -P left: the trim balances their rolling moment by the
    differential command (the surfaces, and the aircraft, stay where they were without
    preload; each actuator spring takes its side's P). The nonlinear open loop about the
    trim *without* preload (free play laws of that trim, surfaces outside their gaps), with
    the preloads as constant hinge moments on M_aileron_right / M_aileron_left and the
    actuators held at the differential command of the preloaded trim from t = 0 (their
    states at its static value), must then stay at rest: the deviations of delta_s and the
    roll rate over 3 s are below 1e-3 of those of the same run with the differential
    command a trim without the preload would give (0)."""
    from aeroservo.studies.scenarios import _loop, freeplays

    p = 0.05
    sp = _study(plants, study0, (p, -p))
    k = plants.aircraft.actuator("aileron").k_nominal
    # the surfaces do not move; the differential command unloads P from each spring
    assert sp.trim.differential == pytest.approx(-p / k, rel=1e-9)
    n = study0.trim.xi.size
    assert np.abs(sp.trim.xi[:n] - study0.trim.xi).max() <= 1e-9 * np.abs(study0.trim.xi).max()
    assert np.abs(sp.trim.xi[n:]).max() <= 1e-9 * np.abs(study0.trim.xi).max()
    right, left = (sp.trim.actuator(f"aileron_{s}") for s in ("right", "left"))
    (a0,) = study0.trim.actuators
    assert right.delta_s == pytest.approx(a0.delta_s + p / k, rel=1e-9)
    assert left.delta_s == pytest.approx(a0.delta_s - p / k, rel=1e-9)
    assert right.region == left.region == a0.region == "above"

    system = _loop(study0, free_play=True, closed=False)
    t = np.linspace(0.0, 3.0, 601)
    sides = (("right", 1.0), ("left", -1.0))

    def run(d_diff: float) -> list[float]:
        x0 = np.zeros(system.n_states)
        for side, sign in sides:
            for st in ("lag", "delta"):  # the actuator at rest at its command (unit DC gain)
                x0[system.state_index(f"actuator_aileron_{side}_{st}")] = sign * d_diff
        outs = [f"delta_s_aileron_{s}" for s, _ in sides] + [
            f"delta_a_aileron_{s}" for s, _ in sides] + ["roll_rate"]
        r = simulate(system, t, x0, elements=freeplays(study0), outputs=outs,
                     inputs={"delta_cmd_anti": d_diff, "M_aileron_right": p,
                             "M_aileron_left": -p})
        assert r.status == "ok"
        # the springs' deformations change by -/+ d_diff at once (the commanded actuators);
        # after that nothing may move
        dev = [float(np.abs(r[f"delta_s_aileron_{s}"] + sg * d_diff).max()) for s, sg in sides]
        return dev + [float(np.abs(r[o]).max()) for o in outs[2:]]

    at_trim = run(sp.trim.differential)
    without = run(0.0)
    assert min(without) > 1e-4  # the unbalanced preload rolls the aircraft (rad, rad/s)
    for a, b in zip(at_trim, without, strict=True):
        assert a < 1e-3 * b, (at_trim, without)


@pytest.mark.slow
def test_deviation_laws_are_the_total_laws_about_the_trim(plants, study0):
    """Each side's Eq. (11) element is u(delta_t + s) - u(delta_t) of its total law
    FreePlay(k, gap, preload=P) at the trimmed spring deformation of the preloaded trim, on
    both sides of and inside the gap; zero force at s = 0."""
    from aeroservo.studies.scenarios import freeplays

    p = (0.12, -0.04)
    sp = _study(plants, study0, p)
    assert sp.trim.differential is not None  # unequal sides: the asymmetric route
    for el, side, pi in zip(freeplays(sp), ("right", "left"), p, strict=True):
        d_t = sp.trim.actuator(f"aileron_{side}").delta_s
        total = FreePlay(el.output, el.input, sp.k_theta, GAP, preload=pi)
        s = np.linspace(-d_t - 3 * GAP, -d_t + 3 * GAP, 301)
        expect = total.force(d_t + s) - total.force(d_t)
        assert np.allclose(el.force(s), expect, rtol=0, atol=1e-12 * sp.k_theta * GAP)
        assert el.force(0.0) == 0.0


@pytest.mark.slow
def test_trim_equilibrium_holds_with_the_element_law(plants):
    """The modal statics (T1) at the preloaded trim with the actuator moment of the
    free-play element itself (FreePlay with the nominal stiffness, the gap and the preload),
    not the trim's own law: residual at round-off. The same state with the preload left out
    of the moment misses by the preload's share of the load."""
    from aeroservo.studies.trim import aircraft_statics, trim_aircraft

    p = 0.1
    kw = {"commands": {"aileron": COMMAND}, "free_play": {"aileron": GAP}}
    tr = trim_aircraft(plants, SPEED, preload={"aileron": p}, **kw)
    st = aircraft_statics(plants, preload={"aileron": p}, **kw).statics
    (act,) = st.actuators
    (a,) = tr.actuators
    z = np.concatenate([tr.xi, [tr.controls[c] for c in st.controls]])
    aero = tr.q * (st.Q0 @ z)

    def residual(preload: float) -> float:
        law = FreePlay("s", "M", act.stiffness, GAP, preload=preload)
        m = float(law.force(act.row @ tr.xi - act.command))
        res = st.Khh @ tr.xi - aero - st.gravity - act.input_factor * m * act.row
        return float(np.abs(res).max() / np.abs(st.gravity).max())

    assert residual(p) < 1e-10
    assert residual(0.0) > 1e3 * residual(p)
    assert a.moment == pytest.approx(float(FreePlay("s", "M", act.stiffness, GAP,
                                                    preload=p).force(a.delta_s)), rel=1e-12)
    assert tr.load_factor == pytest.approx(1.0, rel=1e-9)


@pytest.mark.slow
def test_connected_trim_is_linear_in_the_preload(plants):
    """Zero gap (the connected spring): the preload P acts as the command P / k (M = -k (s -
    P/k)), so the preloaded trim is the trim commanded delta_cmd + P / k: the same aircraft
    (modes, attitude, stabilizer) and surface position, and a spring deformation larger by
    P / k; unequal sides alike on the asymmetric route."""
    from aeroservo.studies.trim import trim_aircraft

    k = plants.aircraft.actuator("aileron").k_nominal
    for p in (0.1, (0.08, -0.03)):
        pr, pl = p if isinstance(p, tuple) else (p, p)
        route = "symmetric" if pr == pl else "asymmetric"
        with_p = trim_aircraft(plants, SPEED, commands={"aileron": COMMAND},
                               free_play={"aileron": 0.0}, preload={"aileron": p},
                               route=route)
        shifted = trim_aircraft(plants, SPEED, free_play={"aileron": 0.0},
                                commands={"aileron": (COMMAND + pr / k, COMMAND + pl / k)
                                          if route == "asymmetric" else COMMAND + pr / k},
                                route=route)
        scale = np.abs(shifted.xi).max()
        assert np.abs(with_p.xi - shifted.xi).max() <= 1e-9 * scale
        assert with_p.alpha == pytest.approx(shifted.alpha, rel=1e-9)
        for c in shifted.controls:
            assert with_p.controls[c] == pytest.approx(shifted.controls[c], rel=1e-9)
        for a, b, pi in zip(with_p.actuators, shifted.actuators, (pr, pl), strict=False):
            assert a.delta_t == pytest.approx(b.delta_t, rel=1e-9)
            assert a.delta_s == pytest.approx(b.delta_s + pi / k, rel=1e-9)
            assert a.moment == pytest.approx(b.moment, rel=1e-9)


@pytest.mark.slow
def test_preload_inside_the_gap(plants, study0):
    """A preload against the steady hinge moment floats the surface inside its gap (the
    actuator moment is then the preload alone); the scenarios sized for a loaded actuator
    refuse it with a message that names the preload."""
    from aeroservo.studies.scenarios import scenario_setup

    sp = _study(plants, study0, -0.3)
    (a,) = sp.trim.actuators
    assert a.region == "inside" and abs(a.delta_s) < GAP
    assert a.moment == -0.3
    with pytest.raises(ModelError, match=r"inside its free-play zone \(its preload -0.3 N m"):
        scenario_setup("open-loop-step", sp)


@pytest.mark.slow
def test_zero_preload_is_bit_identical(plants, study0):
    """preload 0 given explicitly builds exactly the trim and the laws of no preload."""
    from aeroservo.studies.scenarios import freeplays
    from aeroservo.studies.trim import trim_aircraft

    kw = {"commands": {"aileron": COMMAND}, "free_play": {"aileron": (GAP, 0.6 * GAP)}}
    a = trim_aircraft(plants, SPEED, **kw)
    b = trim_aircraft(plants, SPEED, preload={"aileron": (0.0, 0.0)}, **kw)
    assert a.as_dict() == b.as_dict()
    s0 = _study(plants, study0, 0.0)
    assert s0.trim.as_dict() == study0.trim.as_dict()
    assert freeplays(s0) == freeplays(study0)


# -- case files --------------------------------------------------------------------------

CASE = """
[model]
name = "uav"

[flight]
speed = 25.0

[freeplay]
right_deg = 0.5
{freeplay}

[simulation]
scenario = "open-loop-step"
"""


def _read(tmp_path, freeplay: str):
    from aeroservo.studies.case_file import read_case

    p = tmp_path / "case.toml"
    p.write_text(textwrap.dedent(CASE.format(freeplay=freeplay)))
    return read_case(p)


def test_case_file_preload_keys(tmp_path):
    """Defaults 0, the values read in N m, part of the spec's content hash (map keys)."""
    from aeroservo.aero.cache import content_hash

    plain = _read(tmp_path, "")
    assert (plain.preload_right_Nm, plain.preload_left_Nm) == (0.0, 0.0)
    spec = _read(tmp_path, "preload_right_Nm = 0.25\npreload_left_Nm = -1")
    assert (spec.preload_right_Nm, spec.preload_left_Nm) == (0.25, -1.0)
    assert content_hash(spec) != content_hash(plain)
    assert content_hash(dataclasses.replace(spec, preload_right_Nm=0.0,
                                            preload_left_Nm=0.0)) == content_hash(plain)


@pytest.mark.parametrize("line, message", [
    ("preload_right_Nm = inf", r"\[freeplay\] preload_right_Nm.*must be finite"),
    ("preload_left_Nm = nan", r"\[freeplay\] preload_left_Nm.*must be finite"),
    ("preload_left_Nm = \"1\"", r"\[freeplay\] preload_left_Nm.*expected a number \(N m\)"),
    ("preload_Nm = 1.0", r"preload_Nm"),
])
def test_case_file_bad_preload(tmp_path, line, message):
    with pytest.raises(ModelError, match=message) as exc:
        _read(tmp_path, line)
    text = str(exc.value)
    assert "\n" not in text and "line " in text


def test_map_axes_of_the_preloads(tmp_path):
    """freeplay.preload_right_Nm / _left_Nm are aircraft map axes, replacing the spec's
    fields; a non-finite value is refused naming the axis."""
    from aeroservo.studies.lco_map.aircraft_target import AIRCRAFT_AXES, AircraftTarget

    spec = _read(tmp_path, "")
    target = AircraftTarget(spec, "builtin:uav")
    case = target.case_at({"freeplay.preload_right_Nm": 0.2, "freeplay.preload_left_Nm": -0.1})
    assert (case.preload_right_Nm, case.preload_left_Nm) == (0.2, -0.1)
    assert AIRCRAFT_AXES["freeplay.preload_left_Nm"].unit == "N m"
    assert "finite" in AIRCRAFT_AXES["freeplay.preload_right_Nm"].check(math.inf)
    assert AIRCRAFT_AXES["freeplay.preload_right_Nm"].check(-5.0) is None
