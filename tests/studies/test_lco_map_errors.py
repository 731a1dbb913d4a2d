"""A case of an LCO map that raises: recorded as ``case_status`` "error" with its message in
``errors.json``, the map finishes, the other cases are those of a clean map, a failed case is
not stored (``--resume`` computes it again), a map whose first cases all fail stops, and
interrupts and memory errors are not case errors."""

from __future__ import annotations

import builtins
import dataclasses
import json
import math
import textwrap
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest

from aeroservo.errors import ModelError
from aeroservo.studies.lco_map import ProcessPool, SimulationEngine, read_map, run_map
from aeroservo.studies.lco_map.quantities import CASE_STATUSES
from aeroservo.studies.lco_map.run import FAIL_FAST
from aeroservo.studies.lco_map.tasks import ERROR_KEY, MapJob, error_message, run_chunk

CONNER = """
[model]
name = "conner1997"

[map]
duration_s = 2.0
time_step_s = 0.005
reference_speed_mps = 23.9
signals = ["beta", "alpha"]

[map.axes]
speed_ratio = { start = 0.3, stop = 0.6, num = 4 }
gap_deg = { values = [1.0, 2.0] }
"""


@dataclass(frozen=True)
class Failing(SimulationEngine):
    """The time-simulation engine, raising at the listed speed ratios (a picklable engine the
    spawned workers import from this module; ``error`` names a builtin exception)."""

    speed_ratios: tuple[float, ...] = ()
    error: str = "RuntimeError"

    def run(self, target: Any, point: Mapping[str, float], signals: Sequence[str]) -> dict:
        if point["speed_ratio"] in self.speed_ratios:
            raise getattr(builtins, self.error)(
                f"no solution at\n  U/U_F = {point['speed_ratio']:g}")
        return super().run(target, point, signals)


def _failing(spec, fail: tuple[float, ...], error: str = "RuntimeError") -> Failing:
    return Failing(**dataclasses.asdict(spec.engines[0]), speed_ratios=fail, error=error)


def _write(tmp_path, text: str = CONNER):
    p = tmp_path / "map.toml"
    p.write_text(textwrap.dedent(text))
    return p


def _spec(tmp_path, fail: tuple[float, ...], error: str = "RuntimeError"):
    spec = read_map(_write(tmp_path))
    return spec, dataclasses.replace(spec, engines=(_failing(spec, fail, error),))


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    d = tmp_path_factory.mktemp("clean")
    spec, _ = _spec(d, ())
    return run_map(spec, d / "out", executor=ProcessPool(1))


def test_failed_cases_are_recorded_and_the_map_finishes(clean, tmp_path):
    u = read_map(_write(tmp_path)).axes[0].values[1]  # the second speed ratio, about 0.4
    _, spec = _spec(tmp_path, (u,))
    m = run_map(spec, tmp_path / "out", executor=ProcessPool(2), chunk=1)
    ds, ref = m.dataset, clean.dataset
    status = ds["case_status"].values
    bad = ds["speed_ratio"].values == u  # the row of the failed cases
    assert ds["case_status"].attrs["flag_meanings"] == " ".join(CASE_STATUSES)
    assert (status[bad] == CASE_STATUSES.index("error")).all()
    assert (status[~bad] == CASE_STATUSES.index("ok")).all()
    assert m.failed == 2 and m.computed == 8
    for k in ref.data_vars:
        if k == "case_status":
            continue
        a, b = ds[k].values, ref[k].values
        assert np.array_equal(a[~bad], b[~bad], equal_nan=True), k  # the others: clean
        fill = np.nan if a.dtype.kind == "f" else -1
        assert np.array_equal(a[bad], np.full((1, 2), fill), equal_nan=True), k
    errors = json.loads((tmp_path / "out" / "errors.json").read_text())
    assert [e["index"] for e in errors] == [[1, 0], [1, 1]]
    assert errors[0]["point"] == {"speed_ratio": u, "gap_deg": 1.0}
    assert errors[0]["error"] == f"RuntimeError: no solution at U/U_F = {u:g}"  # one line
    assert m.summary()["failed"] == 2
    # the failed cases are not stored: a resume computes exactly them again
    again = run_map(spec, tmp_path / "out", executor=ProcessPool(1), resume=True)
    assert again.reused == 6 and again.computed == 2 and again.failed == 2
    assert len(list((tmp_path / "out" / "cases").glob("*.npz"))) == 6


def test_a_clean_map_writes_an_empty_error_list(clean):
    assert json.loads(clean.errors.read_text()) == []
    assert clean.failed == 0
    assert (clean.dataset["case_status"].values == 0).all()


def test_map_whose_first_cases_all_fail_stops(tmp_path):
    spec = read_map(_write(tmp_path, CONNER.replace("num = 4", f"num = {FAIL_FAST}")))
    speeds = tuple(spec.axes[0].values)
    spec = dataclasses.replace(spec, engines=(_failing(spec, speeds),))
    with pytest.raises(ModelError, match=f"first {FAIL_FAST} cases all failed.*"
                       "speed_ratio = 0.3, gap_deg = 1: RuntimeError: no solution"):
        run_map(spec, tmp_path / "out", executor=ProcessPool(1), chunk=1)
    assert not (tmp_path / "out" / "map.nc").exists()


@pytest.mark.parametrize("error", ["KeyboardInterrupt", "MemoryError"])
def test_interrupts_and_memory_errors_are_not_case_errors(tmp_path, error):
    _, spec = _spec(tmp_path, (0.3,), error)  # the first speed ratio, 0.3 exactly
    job = MapJob.of(spec)
    with pytest.raises(getattr(builtins, error)):
        run_chunk(job, [(("speed_ratio", 0.3), ("gap_deg", 1.0))])


def test_run_chunk_keeps_going_past_a_failed_case(tmp_path):
    _, spec = _spec(tmp_path, (0.3,))
    job = MapJob.of(spec)
    _, recs = run_chunk(job, [(("speed_ratio", 0.3), ("gap_deg", 1.0)),
                              (("speed_ratio", 0.4), ("gap_deg", 1.0))])
    assert ERROR_KEY in recs[0] and ERROR_KEY not in recs[1]
    assert recs[1]["case_status"] == 0 and recs[0]["case_status"] == 1
    assert math.isfinite(recs[1]["beta_rms"])


def test_error_message_is_one_bounded_line():
    assert error_message(ValueError("a\n  b\tc")) == "ValueError: a b c"
    assert error_message(ValueError()) == "ValueError"
    long = error_message(ValueError("x" * 2000))
    assert len(long) == 500 and long.endswith("...")
