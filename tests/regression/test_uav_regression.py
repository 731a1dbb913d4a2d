"""Regression pins of aeroservo's own output (not validation): the UAV's numbers as computed
before the generic-aircraft refactor, at commit 652a0668b550585c4fe4ac98020ee6d8fb00018d; they
must stay within 1e-9 relative.

``data/uav_baseline.json`` was written at that commit by a capture script (outside the
repository, ``baseline_capture.py``) calling what ``aeroservo demo`` calls with its default
inputs: the built-in UAV at 25 m/s, half-gap 0.5 deg, aileron command -0.5 deg, 17 modes,
the default AIC cache, flutter speeds 5-60 m/s by 1 m/s. Each section is recomputed here
through the generic API (``aircraft_plants``, ``flutter_study``, ``pk_case``,
``maneuver_study``, ``run_scenario``, ``lco_speed_sweep``, ``fm_comparison``,
``report.demo.summary_lines``) and compared number by number at a relative tolerance of 1e-9
(no absolute tolerance), strings, integers, booleans, None and the layout exactly.

The doublet-lattice AICs are PanelAero's, as at the baseline (``AEROSERVO_DLM=panelaero``,
:data:`DLM`). aeroservo's compiled kernel gives the same GAFs to round-off (1e-15 relative on
the UAV), but the chain amplifies round-off far beyond 1e-9: measured with the compiled
kernel, 5e-9 on the Roger flutter points, 1e-8 on the PI design, 8e-6 on the p-k divergence
speed (an unrefined zero crossing), 1e-5 on the Minimum-State plant's disconnected flutter
speed and 3e-5 on the scenarios' LCO amplitudes (the ill-conditioned Minimum-State fit, see
:func:`~aeroservo.ase.plants.aircraft_plants`). A pin at 1e-9 holds only for
bit-identical inputs, so it pins the AICs' implementation too; the two implementations are
compared with each other by the DLM tests.

The ``pk`` section was re-captured (same inputs, this module's own computation) when the p-k
method stopped letting two modes converge on one root: the antisymmetric disconnected case
gained the slow free-aileron root (unstable from the first speed, 5 m/s, 0.59 Hz, to 19.5
m/s; before, its mode sat on another mode's root), and the symmetric cases' sixth crossing
beyond the fitted k range (k = 23-24) moved from 60.9 to 64.0 Hz (a mode that had shared a
root); every other p-k number is unchanged.

Signal and actuator names changed with the refactor; the baseline's names are mapped
explicitly (:data:`NAMES`): the trim's actuator ``aileron_actuator`` (the spring's name) is
now the actuator's name ``aileron``, and the loop signals ``delta_c_right``,
``delta_s_right``, ``delta_a_right`` (and ``_left``) are now ``delta_c_aileron_right`` etc.
The hinge moments ``HM_aileron_*``, ``roll_rate``, ``p_ref``, ``delta_cmd`` and the demo's
summary lines (``right 0.727 deg``) kept theirs.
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
SOURCE_COMMIT = "652a0668b550585c4fe4ac98020ee6d8fb00018d"
RTOL = 1e-9
#: the doublet-lattice implementation of the baseline's AICs (module notes)
DLM = "panelaero"

# the demo's default inputs, as captured
SPEED = 25.0
GAP_DEG = 0.5
AILERON_COMMAND_DEG = -0.5
N_MODES = 17
CACHE = "default"
SYMMETRIES = ("symmetric", "antisymmetric")

#: baseline name -> name through the generic API (dictionary keys and string values)
NAMES = {
    "aileron_actuator": "aileron",  # the trim's actuator: was the spring's name
    **{f"delta_{x}_{side}": f"delta_{x}_aileron_{side}"
       for x in ("c", "s", "a") for side in ("right", "left")},
}


# --------------------------------------------------------------------------- comparison

def _rename(x):
    """The baseline with its names mapped to the generic API's (:data:`NAMES`)."""
    if isinstance(x, dict):
        return {NAMES.get(k, k): _rename(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_rename(v) for v in x]
    if isinstance(x, str):
        if x in NAMES:
            return NAMES[x]
        # the trim's outcome notes name the actuator: "not consistent (aileron_actuator: ...)"
        return x.replace("(aileron_actuator: ", "(aileron: ")
    return x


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


# --------------------------------------------------------------------------- the study

@pytest.fixture(scope="module")
def baseline() -> dict:
    doc = json.loads(DATA.read_text())
    assert doc["source_commit"] == SOURCE_COMMIT
    assert doc["inputs"] == {"model": "uav", "speed": SPEED, "gap_deg": GAP_DEG,
                             "aileron_command_deg": AILERON_COMMAND_DEG, "n_modes": N_MODES,
                             "flutter_speeds_m_per_s": [5.0, 60.0, 1.0]}
    return doc


@pytest.fixture(autouse=True)
def _numerics():
    """As the capture: single-threaded BLAS, extrapolation warnings ignored."""
    with single_thread_blas(), warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        yield


@pytest.fixture(scope="module")
def panelaero_aics():
    """The baseline's AICs: PanelAero's doublet lattice (module notes), for this module."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("AEROSERVO_DLM", DLM)
        yield DLM


@pytest.fixture(scope="module")
def aircraft(panelaero_aics):
    from aeroservo.models.registry import resolve_model

    ac = resolve_model("uav")
    assert ac.gaf.n_modes == N_MODES
    return ac


def _speeds() -> np.ndarray:
    from aeroservo.report.demo import _flutter_speeds

    v = _flutter_speeds()
    np.testing.assert_array_equal(v, np.arange(5.0, 60.0 + 1e-9, 1.0))
    return v


@pytest.fixture(scope="module")
def flutter_plants(aircraft):
    """The flutter plants (Roger, 6 optimized lags), as the demo's flutter and p-k stages."""
    from aeroservo.ase.plants import aircraft_plants

    with single_thread_blas():
        return aircraft_plants(aircraft, cache=CACHE)


@pytest.fixture(scope="module")
def flutter_cases(flutter_plants):
    from aeroservo.studies.flutter import flutter_study

    with single_thread_blas(), warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        return flutter_study(flutter_plants, _speeds())


@pytest.fixture(scope="module")
def study(aircraft):
    """The Minimum-State plants, trim with free play and PI design at 25 m/s."""
    from aeroservo.ase.plants import aircraft_plants
    from aeroservo.studies.scenarios import maneuver_study

    with single_thread_blas(), warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        plants = aircraft_plants(aircraft, rfa="minimum_state", cache=CACHE)
        return maneuver_study(plants, speed=SPEED, gap_deg=GAP_DEG,
                              aileron_command_deg=AILERON_COMMAND_DEG)


@pytest.fixture(scope="module")
def scenarios(study):
    from aeroservo.studies.scenarios import SCENARIOS, run_scenario

    with single_thread_blas(), warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        return {name: run_scenario(name, study) for name in SCENARIOS}


# --------------------------------------------------------------------------- sections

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


# --------------------------------------------------------------------------- the pins

def test_table1(baseline, aircraft):
    assert_matches(_rename(baseline["table1"]), _table1(aircraft), "table1")


def test_flutter(baseline, flutter_cases, flutter_plants):
    assert_matches(_rename(baseline["flutter"]), _cases(flutter_cases, flutter_plants),
                   "flutter")


def test_pk(baseline, flutter_plants):
    from aeroservo.studies.flutter import pk_case

    cases = [pk_case(flutter_plants, s, a, _speeds())
             for s in SYMMETRIES for a in ("connected", "disconnected")]
    assert_matches(_rename(baseline["pk"]), _cases(cases), "pk")


def test_trim(baseline, study):
    assert_matches(_rename(baseline["trim"]), study.trim.as_dict(), "trim")


def test_design(baseline, study):
    d = study.design
    assert_matches(_rename(baseline["design"]),
                   {**d.as_dict(), "fixed_unstable": d.fixed_unstable}, "design")


def test_study(baseline, study):
    fl = study.disconnected_flutter
    assert study.actuator == "aileron" and study.roll_rate == "roll_rate"
    assert_matches(_rename(baseline["study"]), {
        "speed": study.speed, "gap_rad": study.gap, "gap_left_rad": study.gap_left,
        "aileron_command_rad": study.aileron_command, "k_theta": study.k_theta,
        "disconnected_root_hz": study.disconnected_root_hz,
        "disconnected_flutter": None if fl is None
        else {"speed": fl[0], "frequency_hz": fl[1]},
        "plant_states": int(study.plant.A.shape[0])}, "study")


@pytest.mark.parametrize("name", ["open-loop-step", "roll-step-linear", "roll-step-freeplay",
                                  "roll-maneuver"])
def test_scenario(baseline, scenarios, name):
    assert list(scenarios) == list(baseline["scenarios"])
    sr = scenarios[name]
    doc = sr.as_dict()
    # new in the generic result: the roll actuator's name (not in the baseline)
    assert doc.pop("actuator") == "aileron"
    # new since the baseline: the loads, accelerations and hinge moments during the LCO
    # and their outputs (tests/studies/test_lco_loads.py); the baseline's outputs unchanged
    assert "root_bending_sf_right" in doc.pop("loads")
    expected = _rename(baseline["scenarios"][name])
    assert_matches(expected["as_dict"], doc, f"scenarios.{name}.as_dict")
    digest = _history_digest(sr.result)
    new = set(digest["outputs"]) - set(expected["history_digest"]["outputs"])
    assert new == set(sr.study.load_outputs) - {f"HM_aileron_{s}" for s in ("right", "left")}
    digest["outputs"] = {k: v for k, v in digest["outputs"].items() if k not in new}
    assert_matches(expected["history_digest"], digest, f"scenarios.{name}.history_digest")


def test_summary(baseline, flutter_cases, study, scenarios):
    """The demo's five summary lines, word for word."""
    from aeroservo.report.demo import DemoResult, summary_lines

    res = DemoResult(out_dir=Path("."), inputs={
        "model": "uav", "speed": SPEED, "gap_deg": GAP_DEG,
        "aileron_command_deg": AILERON_COMMAND_DEG, "n_modes": N_MODES, "cache": CACHE})
    res.flutter_cases, res.study, res.scenarios = flutter_cases, study, scenarios
    assert_matches(baseline["summary"], summary_lines(res), "summary")


def test_lco_sweep(baseline, study):
    from aeroservo.studies.scenarios import lco_speed_sweep

    rows = lco_speed_sweep(study.plants, gap_deg=GAP_DEG)
    assert_matches(_rename(baseline["lco_sweep"]), rows, "lco_sweep")
