"""plot_lco_branches: stable solid, unstable dashed, folds and simulation points drawn."""

from __future__ import annotations

import pytest

from aeroservo.analysis.harmonic import continue_branch
from aeroservo.errors import ModelError
from aeroservo.models.conner import build_conner
from aeroservo.nonlinear.lco import analyze_lco
from aeroservo.plots import plot_lco_branches


def test_branch_figure(tmp_path):
    s = build_conner()
    d = s.params.delta
    br = continue_branch(lambda v: s.harmonic_plant(v), 7.0, frequency_hz=4.8,
                         amplitudes=[1.22 * d], bounds=(3.0, 8.0), direction=-1.0, step=0.05,
                         max_step=0.2)
    res = s.simulate(7.0, duration=20.0, state=s.cycle_state(br.solutions[0], 7.0))
    sim = [(7.0, analyze_lco(res.t, res["beta"], output="beta"))]
    path = tmp_path / "b.png"
    fig = plot_lco_branches([br], sim, path, amplitude_scale=1.0 / d,
                            amplitude_label="beta / delta", names=["low"])
    ax = fig.axes[0]
    styles = {line.get_linestyle() for line in ax.get_lines()}
    assert {"-", "--"} <= styles
    labels = [line.get_label() for line in ax.get_lines()]
    assert "fold" in labels and "time simulation (half peak-to-peak)" in labels
    assert path.read_bytes()[:4] == b"\x89PNG"
    with pytest.raises(ModelError, match="branches"):
        plot_lco_branches([])
    with pytest.raises(ModelError, match="names"):
        plot_lco_branches([br], names=["a", "b"])
