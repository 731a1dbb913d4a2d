"""Figures of aeroservo.plots from small synthetic results objects."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from aeroservo import plots
from aeroservo.analysis.flutter import FlutterPoint, RootLocus, flutter_points
from aeroservo.errors import ModelError
from aeroservo.rfa import Roger
from aeroservo.structure import BeamSection, normal_modes
from aeroservo.studies.flutter import FlutterCase
from conftest import straight_beam

PNG = b"\x89PNG\r\n\x1a\n"


# --------------------------------------------------------------------------------------------
# Synthetic objects
# --------------------------------------------------------------------------------------------


def synthetic_locus(n_v: int = 23) -> RootLocus:
    """Two complex pairs (one flutters at 25 m/s, 4 Hz) and a real aerodynamic lag root."""
    v = np.linspace(5.0, 60.0, n_v)
    w1 = 2 * np.pi * (5.0 - 0.02 * (v - 5.0))
    s1 = -2.0 + 0.1 * (v - 5.0)  # Re = 0 at V = 25 m/s
    w2 = 2 * np.pi * (12.0 + 0.01 * v)
    s2 = -1.0 - 0.05 * v
    lam1, lam2 = s1 + 1j * w1, s2 + 1j * w2
    lag = -3.0 * v + 0j
    roots = np.column_stack([lam1, lam1.conj(), lam2, lam2.conj(), lag])
    inserted = np.zeros(n_v, dtype=bool)
    inserted[3] = True
    return RootLocus(speeds=v, roots=roots, inserted=inserted, reference_length=0.2)


@pytest.fixture(scope="module")
def locus() -> RootLocus:
    return synthetic_locus()


@pytest.fixture(scope="module")
def points(locus) -> list[FlutterPoint]:
    pts = flutter_points(locus)
    assert [p.kind for p in pts] == ["flutter"]
    assert pts[0].speed == pytest.approx(25.0)
    return pts


def assert_png(path: Path) -> None:
    assert path.is_file()
    assert path.read_bytes()[:8] == PNG
    leftovers = [p.name for p in path.parent.iterdir() if p.name.endswith(".tmp")]
    assert leftovers == []


def assert_labelled(ax, *units: str) -> None:
    """Every label given is present and carries its unit after a comma."""
    labels = [ax.get_xlabel(), ax.get_ylabel()]
    if hasattr(ax, "get_zlabel"):
        labels.append(ax.get_zlabel())
    for label, unit in zip(labels, units, strict=False):
        if unit is None:
            continue
        assert "," in label, label
        assert unit in label.rsplit(",", 1)[1], (label, unit)


# --------------------------------------------------------------------------------------------
# Flutter
# --------------------------------------------------------------------------------------------


def test_root_locus_png(tmp_path, locus, points):
    path = tmp_path / "rl.png"
    fig = plots.plot_root_locus(locus, points, title="synthetic", path=path,
                                max_frequency_hz=20.0)
    assert_png(path)
    ax = fig.axes[0]
    assert_labelled(ax, "1/s", "Hz")
    assert ax.get_title() == "synthetic"
    # two upper branches drawn (lag root and lower conjugates left out), plus a colorbar
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["0: 5.00 Hz", "2: 12.05 Hz"]
    assert fig.axes[1].get_ylabel() == "Airspeed V, m/s"
    assert ax.get_ylim()[1] == pytest.approx(20.0)
    assert any("25.0 m/s" in t.get_text() for t in ax.texts)


def test_root_locus_frequency_limit_and_explicit_branches(locus):
    fig = plots.plot_root_locus(locus, max_frequency_hz=8.0)
    assert len(fig.axes[0].get_legend().get_texts()) == 1
    fig = plots.plot_root_locus(locus, branches=[4])
    assert [t.get_text() for t in fig.axes[0].get_legend().get_texts()] == ["4: real"]
    with pytest.raises(ModelError, match="out of range"):
        plots.plot_root_locus(locus, branches=[5])
    with pytest.raises(ModelError, match="RootLocus"):
        plots.plot_root_locus(np.zeros((3, 2)))


@pytest.mark.parametrize(("damping", "unit"), [("zeta", "-"), ("g", "-"), ("real", "1/s")])
def test_vg_vf_png(tmp_path, locus, points, damping, unit):
    path = tmp_path / f"vg_{damping}.png"
    fig = plots.plot_vg_vf(locus, points, path=path, damping=damping)
    assert_png(path)
    ax_d, ax_f = fig.axes
    assert_labelled(ax_d, None, unit)
    assert_labelled(ax_f, "m/s", "Hz")
    assert ax_d.get_shared_x_axes().joined(ax_d, ax_f)
    # same color for a branch in both panels
    assert [ln.get_color() for ln in ax_d.lines[:2]] == [ln.get_color() for ln in ax_f.lines[:2]]
    labels = [t.get_text() for t in ax_d.texts]
    assert labels == ["25.0 m/s\n4.60 Hz"]
    with pytest.raises(ModelError, match="damping"):
        plots.plot_vg_vf(locus, damping="zeta ")


def test_flutter_cases_grid(tmp_path, locus, points):
    late = FlutterPoint("flutter", 55.0, 12.5, 2, 0.0 + 2j * np.pi * 12.5, speed_end=58.0)
    cases = [
        FlutterCase("symmetric", "connected", tuple(points), (), 1.0),
        FlutterCase("antisymmetric", "disconnected", (), (late,), 1.0),
    ]
    path = tmp_path / "cases.png"
    fig = plots.plot_flutter_cases(cases, [locus, locus], path=path, title="study")
    assert_png(path)
    assert len(fig.subfigs) == 2
    assert len(fig.axes) == 4
    assert fig.subfigs[1].get_suptitle() == "antisymmetric, actuator disconnected"
    for ax in fig.axes[1::2]:
        assert_labelled(ax, "m/s", "Hz")
    assert fig.axes[2].texts[0].get_text() == "55.0 m/s\n12.50 Hz\nto 58.0 m/s\n(extrap.)"
    with pytest.raises(ModelError, match="one RootLocus per case"):
        plots.plot_flutter_cases(cases, [locus])


# --------------------------------------------------------------------------------------------
# RFA
# --------------------------------------------------------------------------------------------


def test_rfa_fit_png(tmp_path):
    k = np.linspace(0.0, 1.0, 11)
    ik = 1j * k
    Q = np.empty((k.size, 2, 2), dtype=complex)
    Q[:, 0, 0] = 1.0 + 0.5 * ik / (ik + 0.3)
    Q[:, 0, 1] = -0.2 + 0.1 * ik - 0.05 * ik**2
    Q[:, 1, 0] = 0.3 * ik / (ik + 0.7)
    Q[:, 1, 1] = 2.0 + 0.4 * ik / (ik + 0.1)
    rfa = Roger(lags=(0.3,)).fit(k, Q, reference_length=0.5)
    path = tmp_path / "rfa.png"
    fig = plots.plot_rfa_fit(k, Q, rfa, [(0, 0), ("hinge", "mode 1")],
                             row_names=("mode 1", "hinge"), col_names=("mode 1", "aileron"),
                             path=path)
    assert_png(path)
    assert len(fig.axes) == 4
    for ax in fig.axes:
        assert_labelled(ax, "-", "per unit q")
        assert [ln.get_marker() for ln in ax.lines] == ["o", "None"]
    err = rfa.error_report(Q, k).term_relative_error
    assert fig.subfigs[0].get_suptitle() == (
        f"Q[mode 1, mode 1]: relative error {100 * err[0, 0]:.2f} %"
    )
    assert fig.subfigs[1].get_suptitle().startswith("Q[hinge, mode 1]")
    # the fitted line is drawn on a dense grid
    assert fig.axes[0].lines[1].get_xdata().size == 400
    with pytest.raises(ModelError, match="unknown row"):
        plots.plot_rfa_fit(k, Q, rfa, [("nope", 0)], row_names=("a", "b"))
    with pytest.raises(ModelError, match="shape"):
        plots.plot_rfa_fit(k, Q[:, :1], rfa, [(0, 0)])


# --------------------------------------------------------------------------------------------
# Mode shapes
# --------------------------------------------------------------------------------------------


def test_mode_shape_png(tmp_path):
    sec = BeamSection(EA=1e7, EI1=2e3, EI2=5e2, GJ=1e3, mass_per_length=1.0,
                      torsional_inertia=0.01)
    model = straight_beam(6, 2.0, sec)
    basis = normal_modes(model, 3, name="cantilever")
    path = tmp_path / "mode.png"
    fig = plots.plot_mode_shape(model, basis, 0, path=path)
    assert_png(path)
    ax = fig.axes[0]
    assert_labelled(ax, "m", "m", "m")
    assert f"{basis.frequencies[0]:.4g} Hz" in ax.get_title()
    # the largest deflection is 10 % of the 2 m span
    translations = basis.shapes[:, 0].reshape(-1, 6)[:, :3]
    expected = 0.2 / np.linalg.norm(translations, axis=1).max()
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert texts[0] == "undeformed"
    assert texts[1].startswith("deformed (× ")
    assert float(texts[1][len("deformed (× "):-1]) == pytest.approx(expected, rel=5e-3)
    fig = plots.plot_mode_shape(model, basis, 1, scale=0.0, title="rigid")
    assert fig.axes[0].get_title() == "rigid"
    with pytest.raises(ModelError, match="out of range"):
        plots.plot_mode_shape(model, basis, 3)


# --------------------------------------------------------------------------------------------
# Time histories
# --------------------------------------------------------------------------------------------


def test_time_histories_png(tmp_path):
    t = np.linspace(0.0, 2.0, 201)
    signals = {
        "aileron deflection": {"right": 2.0 * np.sin(3 * t), "left": -2.0 * np.sin(3 * t)},
        "hinge moment": np.column_stack([np.cos(t), np.sin(t)]),
        "roll rate": {"response": np.tanh(t) * 30.0, "command": np.full_like(t, 30.0)},
    }
    units = {"aileron deflection": "deg", "hinge moment": "N m", "roll rate": "deg/s"}
    path = tmp_path / "th.png"
    fig = plots.plot_time_histories(t, signals, units=units, path=path, title="roll maneuver")
    assert_png(path)
    assert len(fig.axes) == 3
    for ax, unit in zip(fig.axes, units.values(), strict=True):
        assert_labelled(ax, None, unit)
        assert len(ax.lines) == 2
    assert_labelled(fig.axes[-1], "s")
    assert fig.axes[0].get_shared_x_axes().joined(fig.axes[0], fig.axes[2])
    with pytest.raises(ModelError, match="roll rate"):
        plots.plot_time_histories(t, {"roll rate": t[:-1]})
    with pytest.raises(ModelError, match="no signal named"):
        plots.plot_time_histories(t, {"roll rate": t}, units={"roll": "deg/s"})


class _Result:
    """A stand-in for a SimulationResult: ``t``, ``output_names`` and ``result[name]``."""

    def __init__(self, t, signals):
        self.t = t
        self._signals = signals
        self.output_names = tuple(signals)

    def __getitem__(self, name):
        return self._signals[name]


def test_maneuver_png_from_signal_names(tmp_path):
    t = np.linspace(0.0, 3.0, 301)
    s = np.sin(2 * t)
    names = {"p_ref": 0.5 * s, "roll_rate": 0.45 * s, "delta_cmd": s,
             "delta_c_aileron_right": 0.01 * s, "delta_c_rate_aileron_right": 0.02 * s,
             "delta_c_aileron_left": -0.01 * s, "delta_s_aileron_right": 0.002 * s,
             "delta_s_aileron_left": -0.002 * s, "HM_aileron_right": 0.3 * s}
    path = tmp_path / "maneuver.png"
    fig = plots.plot_maneuver(_Result(t, names), title="roll", path=path)
    assert_png(path)
    assert [ax.get_ylabel() for ax in fig.axes] == [
        "delta_s, deg", "delta_c, deg", "roll rate, rad/s", "aero hinge moment, N m"]
    legends = [[x.get_text() for x in ax.get_legend().get_texts()] for ax in fig.axes]
    assert legends == [["aileron right", "aileron left"], ["aileron right", "aileron left"],
                       ["roll rate", "reference"], ["aileron right"]]
    # angles in degrees, the rates left out
    np.testing.assert_allclose(fig.axes[0].lines[0].get_ydata(), np.degrees(0.002 * s))
    # another roll-rate sensor name
    fig = plots.plot_maneuver(_Result(t, {"p": s, "p_ref": s}), roll_rate="p")
    assert [ax.get_ylabel() for ax in fig.axes] == ["roll rate, rad/s"]
    with pytest.raises(ModelError, match="none of the maneuver outputs"):
        plots.plot_maneuver(_Result(t, {"x": s}))


def test_lco_amplitude_png(tmp_path):
    rows = [{"speed": v, "amplitude_right_deg": a, "amplitude_left_deg": 0.5 * a,
             "frequency_hz": None if a == 0 else 3.0 + 0.01 * v}
            for v, a in ((10.0, 0.0), (15.0, 0.4), (20.0, 0.9))]
    path = tmp_path / "lco.png"
    fig = plots.plot_lco_amplitude(rows, gap_deg=0.5, flutter_speed=12.0, path=path,
                                   title="sweep")
    assert_png(path)
    ax1, ax2 = fig.axes
    assert_labelled(ax1, None, "deg")
    assert_labelled(ax2, "m/s", "Hz")
    assert np.isnan(ax2.lines[0].get_ydata()[0])
    with pytest.raises(ModelError, match="no rows"):
        plots.plot_lco_amplitude([])


def test_every_public_name_from_the_package():
    """``from aeroservo.plots import <name>`` for every public function of every module."""
    import importlib

    for module in ("_figures", "aero", "flutter", "lco", "modes", "time_histories"):
        mod = importlib.import_module(f"aeroservo.plots.{module}")
        for name in mod.__all__:
            if name == "PathLike":
                continue
            assert getattr(plots, name) is getattr(mod, name), (module, name)
            assert name in plots.__all__, name
    assert set(plots.__all__) == {n for n in dir(plots) if n.startswith("plot_")} | {
        "DPI", "save_figure"}


# --------------------------------------------------------------------------------------------
# Saving
# --------------------------------------------------------------------------------------------


def test_save_creates_missing_directories(tmp_path, locus):
    path = tmp_path / "new" / "deeper" / "rl.png"
    plots.plot_root_locus(locus, path=path)
    assert_png(path)
    assert path.stat().st_mode & 0o777 != 0o600  # not the private mode of a temp file


def test_other_formats_by_suffix(tmp_path, locus):
    path = tmp_path / "vg.svg"
    plots.plot_vg_vf(locus, path=str(path))
    assert path.read_bytes().lstrip().startswith(b"<?xml")
    with pytest.raises(ModelError, match="unsupported figure format"):
        plots.plot_vg_vf(locus, path=tmp_path / "vg.nope")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["vg.svg"]


def test_failed_save_leaves_nothing_behind(tmp_path, locus, monkeypatch):
    from matplotlib.figure import Figure

    path = tmp_path / "rl.png"
    path.write_bytes(b"old")

    def boom(self, *args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(Figure, "savefig", boom)
    with pytest.raises(RuntimeError, match="disk full"):
        plots.plot_root_locus(locus, path=path)
    assert path.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rl.png"]


def test_no_pyplot_and_lazy_import(tmp_path, locus):
    code = (
        "import sys\n"
        "import aeroservo.plots as p\n"
        "assert 'matplotlib' not in sys.modules, 'matplotlib imported eagerly'\n"
        "import numpy as np\n"
        "from aeroservo.analysis.flutter import RootLocus\n"
        "v = np.array([1.0, 2.0])\n"
        "loc = RootLocus(v, np.array([[-1 + 5j], [1 + 5j]]), np.zeros(2, bool))\n"
        f"p.plot_vg_vf(loc, path={str(tmp_path / 'x.png')!r})\n"
        "assert 'matplotlib.pyplot' not in sys.modules, 'pyplot imported'\n"
    )
    env = {key: val for key, val in os.environ.items() if key not in ("MPLBACKEND", "DISPLAY")}
    subprocess.run([sys.executable, "-c", code], check=True, env=env, timeout=60)
    assert_png(tmp_path / "x.png")
