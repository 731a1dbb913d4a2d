"""The results file: dataset layout, netCDF round trip through xarray, atomic writing."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import xarray as xr

from aeroservo.analysis.flutter import RootLocus
from aeroservo.errors import ModelError
from aeroservo.io.results import build_dataset, output_units, scenario_key, write_dataset


class FakeResult:
    """A SimulationResult stand-in: ``t``, ``output_names``, ``result[name]``."""

    def __init__(self, t, columns: dict) -> None:
        self.t = np.asarray(t, float)
        self.output_names = tuple(columns)
        self._c = {k: np.asarray(v, float) for k, v in columns.items()}

    def __getitem__(self, name: str) -> np.ndarray:
        return self._c[name]


def _point(kind, speed, f, k=None, end=None):
    return SimpleNamespace(kind=kind, speed=speed, frequency_hz=f, reduced_frequency=k,
                           speed_end=end)


def _case(sym, act, speeds, roots, inserted, points=(), extrapolated=()):
    loc = RootLocus(speeds=np.asarray(speeds, float), roots=np.asarray(roots, complex),
                    inserted=np.asarray(inserted, bool))
    return SimpleNamespace(symmetry=sym, actuator=act, locus=loc, points=tuple(points),
                           extrapolated=tuple(extrapolated))


def _basis(freqs):
    return SimpleNamespace(frequencies=np.asarray(freqs, float))


def _table1(scale: float):
    f = np.array([0.0, 1.0, 2.0]) * scale
    case = SimpleNamespace(cleaned=_basis(f), direct=_basis(f + 0.01), without_fm=_basis(f + 1))
    return SimpleNamespace(fm=SimpleNamespace(fm_modes=_basis(f - 0.5)), soft=case,
                           nominal=case)


def _trim():
    act = SimpleNamespace(name="aileron", region="above", command=-0.01, gap=0.0087,
                          delta_s=0.012, delta_t=0.002, moment=-0.3, aero_hinge_moment=None)
    return SimpleNamespace(velocity=25.0, density=1.225, q=382.8, alpha=0.05, lift=200.0,
                           weight=200.0, load_factor=1.0, pitching_moment_residual=1e-12,
                           actuators=[act], controls={"stabilizer": -0.02})


@pytest.fixture
def dataset():
    t1 = np.linspace(0.0, 1.0, 11)
    t2 = np.linspace(0.0, 2.0, 5)
    scen = {"roll-step": FakeResult(t1, {"roll_rate": np.sin(t1),
                                         "delta_s_aileron_right": t1 ** 2,
                                         "HM_aileron_right": -t1}),
            "open-loop": FakeResult(t2, {"p_ref": t2 + 1.0})}
    speeds = [5.0, 5.5, 6.0, 7.0]
    roots = [[-1 + 2j, -0.1], [-0.9 + 2.1j, -0.1], [-0.5 + 2.2j, -0.2], [0.2 + 2.5j, -0.3]]
    cases = [_case("symmetric", "connected", speeds, roots, [False, True, False, False],
                   points=[_point("flutter", 6.5, 0.39, 0.12)],
                   extrapolated=[_point("flutter", 6.8, 5.0)]),
             _case("antisymmetric", "disconnected (p-k)", [5.0, 6.0, 7.0],
                   [[-1.0], [0.5], [1.0]], [False, False, False],
                   points=[_point("divergence", 5.5, 0.0, None, 6.9)])]
    ds = build_dataset(scenarios=scen, flutter_cases=cases,
                       structural_branches={"symmetric_connected": [0]},
                       table1={"symmetric": _table1(1.0), "antisymmetric": _table1(2.0)},
                       trim=_trim(),
                       lco=[{"scenario": "open-loop", "output": "delta_s_aileron_right",
                             "amplitude_deg": 0.7, "frequency_hz": 4.6, "t_start": 30.0,
                             "t_end": 60.0}],
                       attrs={"speed_m_per_s": 25.0, "gap_deg": 0.5, "model": "uav",
                              "skipped": None, "flag": True})
    return ds


def test_layout(dataset):
    ds = dataset
    assert ds["roll_step__roll_rate"].dims == ("time_roll_step",)
    assert ds["open_loop__p_ref"].dims == ("time_open_loop",)
    assert ds["roll_step__roll_rate"].attrs["units"] == "rad/s"
    assert ds["roll_step__HM_aileron_right"].attrs["units"] == "N m"
    assert ds["roll_step__delta_s_aileron_right"].attrs["scenario"] == "roll-step"
    # inserted speeds are left out: the common speed coordinate is the requested one
    np.testing.assert_array_equal(ds["speed"].values, [5.0, 6.0, 7.0])
    np.testing.assert_array_equal(ds["locus_symmetric_connected_real"].values[:, 0],
                                  [-1.0, -0.5, 0.2])
    np.testing.assert_array_equal(ds["locus_symmetric_connected_structural"].values, [1, 0])
    assert "locus_antisymmetric_disconnected_pk_imag" in ds
    assert list(ds["flutter_kind"].values) == ["flutter", "flutter", "divergence"]
    np.testing.assert_array_equal(ds["flutter_extrapolated"].values, [0, 1, 0])
    assert np.isnan(ds["flutter_reduced_frequency"].values[1])
    assert ds["flutter_speed_end"].values[2] == 6.9
    assert ds["modal_frequency"].sel(symmetry="antisymmetric", basis="FM").values[2] == 3.5
    assert ds["trim_region"].values[0] == "above"
    assert np.isnan(ds["trim_aero_hinge_moment"].values[0])
    assert ds.attrs == {"speed_m_per_s": 25.0, "gap_deg": 0.5, "model": "uav", "flag": 1}
    for name, var in ds.variables.items():
        assert "units" in var.attrs, name


def test_roundtrip_through_xarray(dataset, tmp_path):
    path = write_dataset(dataset, tmp_path / "results.nc")
    assert path == tmp_path / "results.nc"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results.nc"]
    with xr.open_dataset(path) as back:
        assert set(back.variables) == set(dataset.variables)
        for name, var in dataset.variables.items():
            if var.dtype.kind in "US":
                assert [str(v) for v in back[name].values] == [str(v) for v in var.values]
            else:
                np.testing.assert_array_equal(back[name].values, var.values, err_msg=name)
            assert back[name].attrs["units"] == var.attrs["units"], name
        assert back.attrs["model"] == "uav" and back.attrs["gap_deg"] == 0.5
        assert back["modal_frequency"].sel(symmetry="symmetric", basis="soft direct").values[1] \
            == pytest.approx(1.01)


def test_reopens_without_aeroservo(dataset, tmp_path):
    path = write_dataset(dataset, tmp_path / "r.nc")
    code = ("import sys, xarray; ds = xarray.open_dataset(sys.argv[1]); "
            "print(float(ds['roll_step__roll_rate'][3]), ds['speed'].attrs['units']); "
            "assert 'aeroservo' not in sys.modules")
    out = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True,
                         text=True, check=True)
    assert out.stdout.split() == [repr(float(np.sin(np.linspace(0.0, 1.0, 11)[3]))), "m/s"]


def test_overwrite_replaces_a_complete_file(dataset, tmp_path):
    path = tmp_path / "results.nc"
    write_dataset(xr.Dataset({"a": ("x", [1.0], {"units": "m"})}), path)
    write_dataset(dataset, path)
    with xr.open_dataset(path) as back:
        assert "a" not in back and "speed" in back


def _listing(d: Path) -> list[str]:
    return sorted(p.name for p in d.iterdir())


def test_failing_dataset_leaves_no_file(tmp_path):
    # an object variable of dicts cannot be encoded: to_netcdf raises after creating the file
    bad = xr.Dataset({"ok": ("x", np.arange(3.0)),
                      "bad": ("x", np.array([{"a": 1}, {}, {}], dtype=object))})
    with pytest.raises(Exception):  # noqa: B017 - whichever xarray raises
        write_dataset(bad, tmp_path / "results.nc")
    assert _listing(tmp_path) == []


@pytest.mark.parametrize("exc", [RuntimeError("disk full"), KeyboardInterrupt()])
def test_writer_raising_mid_way_leaves_previous_file(dataset, tmp_path, monkeypatch, exc):
    path = tmp_path / "results.nc"
    write_dataset(xr.Dataset({"a": ("x", [1.0, 2.0], {"units": "m"})}), path)
    before = path.read_bytes()

    def half_write(self, target, *args, **kwargs):
        Path(target).write_bytes(b"CDF\x02" + b"\0" * 100)  # a partial file, then failure
        raise exc

    monkeypatch.setattr(xr.Dataset, "to_netcdf", half_write)
    with pytest.raises(type(exc)):
        write_dataset(dataset, path)
    assert _listing(tmp_path) == ["results.nc"]
    assert path.read_bytes() == before
    monkeypatch.undo()
    path.unlink()
    monkeypatch.setattr(xr.Dataset, "to_netcdf", half_write)
    with pytest.raises(type(exc)):
        write_dataset(dataset, path)
    assert _listing(tmp_path) == []


def test_bad_paths(dataset, tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(ModelError, match="cannot create its directory"):
        write_dataset(dataset, f / "sub" / "results.nc")
    with pytest.raises(ModelError, match="is a directory"):
        write_dataset(dataset, tmp_path)


def test_bad_inputs():
    with pytest.raises(ModelError, match="'q_weird'"):
        output_units("q_weird")
    with pytest.raises(ModelError, match="'a/b'"):
        scenario_key("a/b")
    t = np.linspace(0, 1, 3)
    with pytest.raises(ModelError, match=r"'s'.*'p_ref'"):
        build_dataset(scenarios={"s": FakeResult(t, {"p_ref": [1.0, 2.0]})})
    with pytest.raises(ModelError, match="scenario 's'"):
        build_dataset(scenarios={"s": FakeResult([0.0, 0.0], {"p_ref": [1.0, 2.0]})})
    with pytest.raises(ModelError, match="attribute 'x'"):
        build_dataset(attrs={"x": [1, 2]})
    a = _case("symmetric", "connected", [5.0, 6.0], [[-1.0], [-1.0]], [False, False])
    b = _case("antisymmetric", "connected", [5.0, 7.0], [[-1.0], [-1.0]], [False, False])
    with pytest.raises(ModelError, match="'antisymmetric_connected'"):
        build_dataset(flutter_cases=[a, b])
