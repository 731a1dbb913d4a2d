"""Regression pins of aeroservo's own output (not validation): the built-in UAV's numbers as
this module computes them, stored in ``data/uav_baseline.json``; they must stay within 1e-9
relative. A difference means the output changed: if the change is intended, re-capture the
pins and say in the commit which numbers moved and why.

The pins are what ``aeroservo demo`` computes with its default inputs: the built-in UAV
(its doublet-lattice mesh, :data:`~aeroservo.models.uav_aero.CHORD_BOXES`, is stored with
the pins and checked first) at 25 m/s, half-gap 0.5 deg, aileron command -0.5 deg, 17
modes, the default AIC cache, flutter speeds 5-60 m/s by 1 m/s. Each section is computed
through the public API (``aircraft_plants``, ``flutter_study``, ``pk_case``,
``maneuver_study``, ``run_scenario``, ``lco_speed_sweep``, ``fm_comparison``,
``report.demo.summary_lines``) and compared number by number at a relative tolerance of 1e-9
(no absolute tolerance), strings, integers, booleans, None and the layout exactly.

Re-capture (writes ``data/uav_baseline.json`` from this module's own :func:`capture`, the
same functions the tests call)::

    PYTHONPATH=src python tests/regression/test_uav_regression.py

The AICs are those of aeroservo's compiled doublet-lattice kernel (the default
implementation; its tag is stored with the pins). The chain amplifies round-off far beyond
1e-9 (measured on the former 12 / 7 / 8-box mesh between the compiled kernel and PanelAero,
whose GAFs agree to 1e-15 relative: 5e-9 on the Roger flutter points, 1e-8 on the PI
design, 8e-6 on the p-k divergence speed, an unrefined zero crossing, 1e-5 on the
Minimum-State plant's disconnected flutter speed and 3e-5 on the scenarios' LCO amplitudes,
the ill-conditioned Minimum-State fit, see :func:`~aeroservo.ase.plants.aircraft_plants`), so
a pin at 1e-9 holds only for bit-identical inputs: it pins the AICs' implementation too (the
two implementations are compared with each other by the doublet-lattice tests).
"""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from aeroservo._blas import single_thread_blas
from aeroservo.errors import ExtrapolationWarning

DATA = Path(__file__).resolve().parent / "data" / "uav_baseline.json"
RTOL = 1e-9

# the demo's default inputs
SPEED = 25.0
GAP_DEG = 0.5
AILERON_COMMAND_DEG = -0.5
N_MODES = 17
CACHE = "default"
SYMMETRIES = ("symmetric", "antisymmetric")
INPUTS = {"model": "uav", "speed": SPEED, "gap_deg": GAP_DEG,
          "aileron_command_deg": AILERON_COMMAND_DEG, "n_modes": N_MODES,
          "flutter_speeds_m_per_s": [5.0, 60.0, 1.0]}


# --------------------------------------------------------------------------- comparison

def plain(x):
    """numpy scalars -> float/int, complex -> [re, im], tuples/arrays -> lists (as the
    capture script stored them)."""
    if x is None or isinstance(x, bool | str):
        return x
    if isinstance(x, np.bool_):
        return bool(x)
    if isinstance(x, int | np.integer):
        return int(x)
    if isinstance(x, float | np.floating):
        return float(x)
    if isinstance(x, complex | np.complexfloating):
        return [float(x.real), float(x.imag)]
    if isinstance(x, np.ndarray):
        return [plain(v) for v in x.tolist()]
    if isinstance(x, dict):
        return {str(k): plain(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [plain(v) for v in x]
    raise TypeError(f"cannot compare {type(x).__name__}")


def _diff(expected, actual, path: str, out: list[str]) -> None:
    """Append to ``out`` every difference of ``actual`` from ``expected``: numbers beyond
    RTOL relative (NaN only equals NaN), anything else exactly, the same keys in the same
    order and the same list lengths."""
    if isinstance(expected, bool) or expected is None or isinstance(expected, str):
        if type(actual) is not type(expected) or actual != expected:
            out.append(f"{path}: expected {expected!r}, got {actual!r}")
        return
    if isinstance(expected, int):
        if isinstance(actual, bool) or not isinstance(actual, int) or actual != expected:
            out.append(f"{path}: expected {expected!r}, got {actual!r}")
        return
    if isinstance(expected, float):
        if isinstance(actual, bool) or not isinstance(actual, int | float):
            out.append(f"{path}: expected {expected!r}, got {actual!r}")
            return
        a = float(actual)
        if math.isnan(expected) or math.isnan(a):
            if not (math.isnan(expected) and math.isnan(a)):
                out.append(f"{path}: expected {expected!r}, got {a!r}")
            return
        if a != expected and not abs(a - expected) <= RTOL * abs(expected):
            rel = abs(a - expected) / abs(expected) if expected else math.inf
            out.append(f"{path}: expected {expected!r}, got {a!r} (relative {rel:.3g})")
        return
    if isinstance(expected, dict):
        if not isinstance(actual, dict):
            out.append(f"{path}: expected a dict, got {type(actual).__name__}")
            return
        if list(actual) != list(expected):
            out.append(f"{path}: keys {list(actual)}, expected {list(expected)}")
        for k, v in expected.items():
            if k in actual:
                _diff(v, actual[k], f"{path}.{k}", out)
        return
    if isinstance(expected, list):
        if not isinstance(actual, list):
            out.append(f"{path}: expected a list, got {type(actual).__name__}")
            return
        if len(actual) != len(expected):
            out.append(f"{path}: {len(actual)} items, expected {len(expected)}")
        for i, (e, a) in enumerate(zip(expected, actual, strict=False)):
            _diff(e, a, f"{path}[{i}]", out)
        return
    raise TypeError(f"{path}: unexpected {type(expected).__name__} in the baseline")


def assert_matches(expected, actual, path: str) -> None:
    out: list[str] = []
    _diff(expected, plain(actual), path, out)
    shown = "\n".join(out[:40]) + (f"\n... and {len(out) - 40} more" if len(out) > 40 else "")
    assert not out, f"{len(out)} difference(s) from the baseline:\n{shown}"


# --------------------------------------------------------------------------- the computation


def _provenance() -> dict:
    """What the pins depend on besides the code: the built-in mesh and the DLM kernel."""
    from aeroservo.aero.dlm_kernel import implementation_tag
    from aeroservo.models.uav_aero import CHORD_BOXES

    return {"chord_boxes": dict(CHORD_BOXES), "dlm": implementation_tag()}


def _aircraft():
    from aeroservo.models.registry import resolve_model

    ac = resolve_model("uav")
    assert ac.gaf.n_modes == N_MODES
    return ac


def _speeds() -> np.ndarray:
    from aeroservo.report.demo import _flutter_speeds

    v = _flutter_speeds()
    np.testing.assert_array_equal(v, np.arange(5.0, 60.0 + 1e-9, 1.0))
    return v


def _flutter_plants(aircraft):
    """The flutter plants (Roger, 6 optimized lags), as the demo's flutter and p-k stages."""
    from aeroservo.ase.plants import aircraft_plants

    return aircraft_plants(aircraft, cache=CACHE)


def _flutter_cases(flutter_plants):
    from aeroservo.studies.flutter import flutter_study

    return flutter_study(flutter_plants, _speeds())


def _study(aircraft):
    """The Minimum-State plants, trim with free play and PI design at 25 m/s."""
    from aeroservo.ase.plants import aircraft_plants
    from aeroservo.studies.scenarios import maneuver_study

    plants = aircraft_plants(aircraft, rfa="minimum_state", cache=CACHE)
    return maneuver_study(plants, speed=SPEED, gap_deg=GAP_DEG,
                          aileron_command_deg=AILERON_COMMAND_DEG)


def _scenarios(study):
    from aeroservo.studies.scenarios import SCENARIOS, run_scenario

    return {name: run_scenario(name, study) for name in SCENARIOS}


def _table1(aircraft) -> dict:
    """As the demo's modes stage: the first actuator moving in each half model (the UAV's
    aileron), at its free-play and nominal stiffness."""
    from aeroservo.structure.comparison import fm_comparison, table1_summary

    out = {}
    for sym in SYMMETRIES:
        a = aircraft.actuators_in(sym)[0]
        cmp = fm_comparison(aircraft.half(sym, "free_play"), a.spring,
                            list(aircraft.fictitious_masses(sym)),
                            aircraft.half_factor(a) * a.k_nominal, N_MODES)
        r = cmp.n_rigid
        out[sym] = {
            "n_rigid": r,
            "soft_stiffness": cmp.soft.stiffness,
            "nominal_stiffness": cmp.nominal.stiffness,
            "frequencies_hz": cmp.as_dict(),
            "summary": table1_summary(cmp),
            "per_mode": {
                "soft_frequency_errors": cmp.soft.frequency_errors(r),
                "nominal_frequency_errors": cmp.nominal.frequency_errors(r),
                "soft_mac_diagonal": cmp.soft.mac_diagonal(r),
                "nominal_mac_diagonal": cmp.nominal.mac_diagonal(r),
                "soft_without_fm_errors": cmp.soft.without_fm_errors(r),
                "nominal_without_fm_errors": cmp.nominal.without_fm_errors(r),
            },
        }
    return out


def _point(p) -> dict:
    return {"kind": p.kind, "speed": p.speed, "frequency_hz": p.frequency_hz,
            "speed_end": p.speed_end, "reduced_frequency": p.reduced_frequency,
            "branch": p.branch, "root": p.root, "bracketed": p.bracketed,
            "refined": p.refined}


def _cases(cases, plants=None) -> list:
    """Flutter cases as stored; with ``plants``, each locus' structural branches (as the
    demo's flutter stage)."""
    from aeroservo.analysis.branches import structural_branches

    out = []
    for c in cases:
        d = {"symmetry": c.symmetry, "actuator": c.actuator, "k_max": c.k_max,
             "points": [_point(p) for p in c.points],
             "extrapolated_points": [_point(p) for p in c.extrapolated]}
        if plants is not None:
            d["structural_branches"] = (
                None if c.locus is None
                else structural_branches(c.locus, plants.bases[c.symmetry].frequencies))
        out.append(d)
    return out


def _history_digest(res) -> dict:
    outs = {}
    for name in res.output_names:
        y = np.asarray(res[name], dtype=float)
        outs[name] = {"final": y[-1], "min": y.min(), "max": y.max(),
                      "rms": float(np.sqrt(np.mean(y**2)))}
    ev = res.events
    return {"n_t": int(res.t.size), "t_end": res.t[-1], "status": res.status,
            "status_time": res.status_time, "n_events": len(ev),
            "first_event_time": ev[0].time if ev else None,
            "last_event_time": ev[-1].time if ev else None, "outputs": outs}


def _pk(flutter_plants) -> list:
    from aeroservo.studies.flutter import pk_case

    return _cases([pk_case(flutter_plants, s, a, _speeds())
                   for s in SYMMETRIES for a in ("connected", "disconnected")])


def _design(study) -> dict:
    d = study.design
    return {**d.as_dict(), "fixed_unstable": d.fixed_unstable}


def _study_section(study) -> dict:
    fl = study.disconnected_flutter
    return {"speed": study.speed, "gap_rad": study.gap, "gap_left_rad": study.gap_left,
            "aileron_command_rad": study.aileron_command, "k_theta": study.k_theta,
            "disconnected_root_hz": study.disconnected_root_hz,
            "disconnected_flutter": None if fl is None
            else {"speed": fl[0], "frequency_hz": fl[1]},
            "plant_states": int(study.plant.A.shape[0])}


def _scenario_section(sr) -> dict:
    return {"as_dict": sr.as_dict(), "history_digest": _history_digest(sr.result)}


def _summary(flutter_cases, study, scenarios) -> list:
    """The demo's five summary lines."""
    from aeroservo.report.demo import DemoResult, summary_lines

    res = DemoResult(out_dir=Path("."), inputs={
        "model": "uav", "speed": SPEED, "gap_deg": GAP_DEG,
        "aileron_command_deg": AILERON_COMMAND_DEG, "n_modes": N_MODES, "cache": CACHE})
    res.flutter_cases, res.study, res.scenarios = flutter_cases, study, scenarios
    return summary_lines(res)


def _lco_sweep(study) -> list:
    from aeroservo.studies.scenarios import lco_speed_sweep

    return lco_speed_sweep(study.plants, gap_deg=GAP_DEG)


def capture() -> dict:
    """Every pinned section, computed as the tests compute them (the module notes)."""
    with single_thread_blas(), warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        aircraft = _aircraft()
        plants = _flutter_plants(aircraft)
        cases = _flutter_cases(plants)
        study = _study(aircraft)
        scenarios = _scenarios(study)
        doc = {"inputs": INPUTS, **_provenance(),
               "table1": _table1(aircraft),
               "flutter": _cases(cases, plants),
               "pk": _pk(plants),
               "trim": study.trim.as_dict(),
               "design": _design(study),
               "study": _study_section(study),
               "scenarios": {n: _scenario_section(r) for n, r in scenarios.items()},
               "summary": _summary(cases, study, scenarios),
               "lco_sweep": _lco_sweep(study)}
    return plain(doc)


# --------------------------------------------------------------------------- fixtures

@pytest.fixture(scope="module")
def baseline() -> dict:
    doc = json.loads(DATA.read_text())
    assert doc["inputs"] == INPUTS
    assert {"chord_boxes": doc["chord_boxes"], "dlm": doc["dlm"]} == _provenance(), (
        "the pins were captured on another mesh or doublet-lattice kernel: re-capture them "
        "(module notes)")
    return doc


@pytest.fixture(autouse=True)
def _numerics():
    """As the capture: single-threaded BLAS, extrapolation warnings ignored."""
    with single_thread_blas(), warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        yield


@pytest.fixture(scope="module")
def aircraft():
    return _aircraft()


@pytest.fixture(scope="module")
def flutter_plants(aircraft):
    with single_thread_blas():
        return _flutter_plants(aircraft)


@pytest.fixture(scope="module")
def flutter_cases(flutter_plants):
    with single_thread_blas(), warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        return _flutter_cases(flutter_plants)


@pytest.fixture(scope="module")
def study(aircraft):
    with single_thread_blas(), warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        return _study(aircraft)


@pytest.fixture(scope="module")
def scenarios(study):
    with single_thread_blas(), warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        return _scenarios(study)


# --------------------------------------------------------------------------- the pins

def test_table1(baseline, aircraft):
    assert_matches(baseline["table1"], _table1(aircraft), "table1")


def test_flutter(baseline, flutter_cases, flutter_plants):
    assert_matches(baseline["flutter"], _cases(flutter_cases, flutter_plants), "flutter")


def test_pk(baseline, flutter_plants):
    assert_matches(baseline["pk"], _pk(flutter_plants), "pk")


def test_trim(baseline, study):
    assert_matches(baseline["trim"], study.trim.as_dict(), "trim")


def test_design(baseline, study):
    assert_matches(baseline["design"], _design(study), "design")


def test_study(baseline, study):
    assert study.actuator == "aileron" and study.roll_rate == "roll_rate"
    assert_matches(baseline["study"], _study_section(study), "study")


@pytest.mark.parametrize("name", ["open-loop-step", "roll-step-linear", "roll-step-freeplay",
                                  "roll-maneuver"])
def test_scenario(baseline, scenarios, name):
    assert list(scenarios) == list(baseline["scenarios"])
    assert_matches(baseline["scenarios"][name], _scenario_section(scenarios[name]),
                   f"scenarios.{name}")


def test_summary(baseline, flutter_cases, study, scenarios):
    """The demo's five summary lines, word for word."""
    assert_matches(baseline["summary"], _summary(flutter_cases, study, scenarios), "summary")


def test_lco_sweep(baseline, study):
    assert_matches(baseline["lco_sweep"], _lco_sweep(study), "lco_sweep")


if __name__ == "__main__":
    DATA.write_text(json.dumps(capture(), indent=1) + "\n")
    print(f"wrote {DATA}")
