"""Stability of harmonic-balance cycles confirmed by time simulations from the cycles
(studies.lco_confirm): the verdicts on synthetic records, the run lengths, the Conner
section's branches (the stable low branch stays, its unstable lower part decays to rest, the
low branch above 0.54 U_F moves to the high branch: the published jump), the UAV's open-loop
cycle on the coarse mesh, and ``aeroservo lco predict --confirm``."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
from typer.testing import CliRunner

from aeroservo.errors import ExtrapolationWarning, ModelError
from aeroservo.studies.lco_confirm import (
    AMPLITUDE_TOLERANCE,
    E_FOLDS,
    MAX_DURATION,
    PERIODS,
    judge,
    run_times,
)

F = 5.0  # Hz


def _t(n_periods: float = 30.0) -> np.ndarray:
    return np.linspace(0.0, n_periods / F, int(n_periods * 200) + 1)


@pytest.mark.parametrize(("y", "verdict"), [
    (lambda t: 0.3 + np.cos(2 * np.pi * F * t), "stays"),
    (lambda t: np.exp(-0.5 * t) * np.cos(2 * np.pi * F * t), "decays"),
    (lambda t: np.exp(0.5 * t) * np.cos(2 * np.pi * F * t), "grows"),
    (lambda t: np.cos(2 * np.pi * F * t * (1.0 + 1.0 * (t > 3.0))), "moves"),  # 2 F
    (lambda t: 0.5 * np.cos(2 * np.pi * F * t), "off-cycle"),
])
def test_verdicts_on_synthetic_records(y, verdict):
    t = _t()
    got, a0, a1, f1 = judge(t, y(t), F, 1.0)
    assert got == verdict
    if verdict == "stays":
        assert a0 == pytest.approx(1.0, rel=1e-4) and a1 == pytest.approx(1.0, rel=1e-4)
        assert f1 == pytest.approx(F, rel=1e-4)


def test_amplitude_tolerance_is_the_boundary():
    t = _t()
    inside = 1.0 - 0.9 * AMPLITUDE_TOLERANCE * (t > 5.0)
    outside = 1.0 - 1.1 * AMPLITUDE_TOLERANCE * (t > 5.0)
    w = np.cos(2 * np.pi * F * t)
    assert judge(t, inside * w, F, 1.0)[0] == "stays"
    assert judge(t, outside * w, F, 1.0)[0] == "decays"


def test_a_diverged_record_grows():
    t = _t()
    y = np.cos(2 * np.pi * F * t)
    y[-5:] = np.nan
    assert judge(t, y, F, 1.0)[0] == "grows"


def test_run_lengths():
    t = run_times(F, -100.0)  # fast: the periods decide
    assert t[-1] == pytest.approx(PERIODS / F) and t[1] - t[0] == pytest.approx(1 / F / 200)
    assert run_times(F, 0.1)[-1] == pytest.approx(E_FOLDS / 0.1)  # slow: the e-folds
    assert run_times(F, 1e-6)[-1] == pytest.approx(MAX_DURATION)  # capped
    assert run_times(0.1, 1e-6)[-1] == pytest.approx(PERIODS / 0.1)  # never below periods
    with pytest.raises(ModelError, match="frequency"):
        run_times(0.0, 1.0)


@pytest.fixture(scope="module")
def conner():
    from aeroservo.cli.lco_predict import CONNER_U_F, PredictRequest, _conner_branches
    from aeroservo.models.conner import build_conner

    branches, _ = _conner_branches(PredictRequest("conner1997", 0.12 * CONNER_U_F,
                                                  0.6 * CONNER_U_F, None))
    return build_conner(), {b.name: b.branch for b in branches}, CONNER_U_F


def _point(branch, u_f, ratio: float, stable: bool):
    """The branch point nearest ``ratio`` U/U_F with the given stability."""
    cands = [(abs(v / u_f - ratio), v, s) for v, s in zip(branch.values, branch.solutions,
                                                          strict=True) if s.stable == stable]
    _, v, s = min(cands, key=lambda c: c[0])
    return v, s


def test_conner_stable_low_branch_stays(conner):
    from aeroservo.studies.lco_confirm import confirm_conner_cycle

    section, branches, u_f = conner
    for ratio in (0.30, 0.42):
        v, s = _point(branches["low-frequency"], u_f, ratio, stable=True)
        c = confirm_conner_cycle(section, s, v)
        assert c.simulated == "stays" and c.agrees is True
        # on the cycle from the start (its half range within the one-harmonic error)
        assert c.start_amplitude == pytest.approx(s.amplitudes[0], rel=0.15)


def test_conner_unstable_lower_branch_decays_to_rest(conner):
    from aeroservo.studies.lco_confirm import confirm_conner_cycle

    section, branches, u_f = conner
    v, s = _point(branches["low-frequency"], u_f, 0.22, stable=False)
    c = confirm_conner_cycle(section, s, v)
    assert c.simulated == "decays" and c.agrees is True
    assert c.end_amplitude < 0.1 * c.start_amplitude


def test_conner_low_branch_jumps_above_the_published_range(conner):
    """At 0.60 U_F the low-branch cycle is stable to one harmonic, but the simulation from it
    goes to the high-frequency cycle: the jump that the section shows between 0.50 and 0.58
    U_F (``validate conner1997``, harmonic_branch_jump_ratio)."""
    from aeroservo.studies.lco_confirm import confirm_conner_cycle

    section, branches, u_f = conner
    v, s = _point(branches["low-frequency"], u_f, 0.60, stable=True)
    c = confirm_conner_cycle(section, s, v)
    assert c.simulated == "moves" and c.agrees is False
    assert c.end_frequency_hz > 1.8 * s.frequency_hz  # the high branch, about 11 Hz


def test_uav_open_loop_cycle_stays(uav_coarse):
    """The open-loop step's cycle at 25 m/s on the coarse UAV, on both aerodynamics."""
    from aeroservo.analysis.harmonic import harmonic_balance
    from aeroservo.ase.plants import aircraft_plants
    from aeroservo.studies.harmonic import RationalAero, TabulatedAero
    from aeroservo.studies.lco_confirm import confirm_aircraft_cycle
    from aeroservo.studies.lco_prediction import (
        initial_guess,
        model_study_factory,
        scenario_family,
    )

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        study_at = model_study_factory(aircraft_plants(uav_coarse, rfa="minimum_state"))
        st = study_at(25.0)
        for aero in (RationalAero(), TabulatedAero()):
            p = scenario_family("open-loop-step", study_at, aero=aero)(25.0)
            sol = harmonic_balance(p, **initial_guess(p, st.disconnected_root_hz))
            assert sol.stable
            c = confirm_aircraft_cycle("open-loop-step", st, sol)
            assert c.simulated == "stays" and c.agrees is True, (aero, c)
            assert c.signal == "delta_s_aileron_right"  # the first element's input


def test_cli_confirm_json(conner):
    from aeroservo.cli import app

    r = CliRunner().invoke(app, ["lco", "predict", "conner1997", "--ratio", "--speed-min",
                                 "0.25", "--speed-max", "0.35", "--confirm", "--json"])
    assert r.exit_code == 0, r.output
    doc = json.loads(r.output)
    pts = [p for b in doc["branches"] for p in b["points"]]
    assert pts and all("confirmation" in p for p in pts)
    stable = [p["confirmation"] for p in pts if p["stable"]]
    assert stable and all(c["simulated"] == "stays" and c["agrees"] for c in stable)


def test_cli_confirm_plot_draws_the_simulated_cycles(tmp_path, monkeypatch):
    from aeroservo.cli import app
    from aeroservo.plots import lco_branches

    drawn = []
    real = lco_branches.plot_lco_branches

    def spy(branches, simulations=(), *args, **kwargs):
        drawn.extend(simulations)
        return real(branches, simulations, *args, **kwargs)

    monkeypatch.setattr(lco_branches, "plot_lco_branches", spy)
    monkeypatch.setattr("aeroservo.plots.plot_lco_branches", spy)
    png = tmp_path / "b.png"
    r = CliRunner().invoke(app, ["lco", "predict", "conner1997", "--ratio", "--speed-min",
                                 "0.25", "--speed-max", "0.35", "--confirm", "--plot",
                                 str(png)])
    assert r.exit_code == 0, r.output
    assert png.stat().st_size > 0
    settled = [(v, lco) for v, lco in drawn if lco.status == "lco"]
    assert settled and all(4.0 < lco.frequency_hz < 5.5 for _, lco in settled)
