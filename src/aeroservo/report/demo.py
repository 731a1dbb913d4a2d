"""The demo study: the whole chain of the reference paper on the built-in UAV.

:func:`run_demo` runs the stages (modes and the Table-1 comparison, GAFs, rational
approximation quality, flutter of every configuration, trim, the four maneuver scenarios),
writes the figures (PNG), ``results.nc`` and ``report.html`` into a directory and returns a
:class:`DemoResult`. It prints nothing: the caller gets stage start/end callbacks (the CLI draws
its progress display from them).
"""

from __future__ import annotations

import contextlib
import math
import os
import time
import warnings
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from aeroservo._atomic import atomic_directory, atomic_path
from aeroservo.aero.cache import content_hash, resolve_cache, source_fingerprint
from aeroservo.errors import ExtrapolationWarning, ModelError
from aeroservo.report.result import DV, STAGES, V_MAX, V_MIN, DemoResult, summary_lines

__all__ = ["STAGES", "DemoResult", "run_demo", "summary_lines"]

StageCallback = Callable[[str, str], None]
EndCallback = Callable[[str, str, float], None]


def _figure(res: DemoResult, stage: str, caption: str, path: Path, plot: Callable,
            data: tuple = ()) -> None:
    """Draw ``plot(path)`` and list it in the report. A figure whose ``data`` (everything it
    shows) has a content hash is kept in the on-disk cache (sub-directory ``figures``, keyed
    by that hash, the caption, the file name and the package's source code): a figure of
    unchanged data is the same file, copied instead of drawn again."""
    res.figures.setdefault(stage, []).append((caption, path))
    store = resolve_cache(res.inputs["cache"])
    key = None
    if store is not None and data:
        store = store.sub("figures")
        try:
            key = content_hash("figure", source_fingerprint(), stage, caption, path.name, *data)
        except TypeError:  # data without a content hash: drawn every time
            key = None
        if key is not None:
            hit = store.load(key, fields=("png",))
            if hit is not None:
                with atomic_path(path) as tmp:
                    tmp.write_bytes(hit["png"].tobytes())
                return
    plot(path)
    if key is not None:
        store.save(key, png=np.frombuffer(path.read_bytes(), dtype=np.uint8))


def _check_out_dir(out: Path) -> None:
    """``out`` can be written: not a file, and its parent folder (where the set is written
    before it appears in ``out``) can be created and written to. Creates nothing but the
    parent folders."""
    if out.exists() and not out.is_dir():
        raise ModelError(f"--out {str(out)!r}: exists and is not a directory")
    parent = out.absolute().parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ModelError(f"--out {str(out)!r}: cannot create the directory "
                         f"({exc.strerror or exc})") from exc
    probe = parent / f".{out.name}.aeroservo-write-test"
    try:
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise ModelError(f"--out {str(out)!r}: not writable ({exc.strerror or exc})") from exc


def _stage_modes(res: DemoResult, aircraft) -> None:
    from aeroservo.plots import plot_mode_shape
    from aeroservo.studies.modes import aircraft_comparisons

    # Table 1 of each half model: every actuator moving in it at its nominal stiffness (the
    # one actuator's comparison for a single-actuator aircraft such as the UAV)
    _, combined = aircraft_comparisons(aircraft, res.inputs["n_modes"])
    for sym, cmp in combined.items():
        res.table1[sym] = cmp
        res.table1_summary[sym] = cmp.summary()
    # the first elastic modes of the antisymmetric half model (free actuators, direct)
    cmp = res.table1["antisymmetric"]
    model = aircraft.half("antisymmetric", "free_play")
    basis = cmp.soft.direct
    for j in range(cmp.n_rigid, min(cmp.n_rigid + 3, basis.n_modes)):
        f = float(basis.frequencies[j])
        _figure(res, "modes", f"antisymmetric mode {j + 1}, {f:.3f} Hz (soft actuator)",
                res.out_dir / "figures" / f"mode_antisymmetric_{j + 1}.png",
                lambda p, j=j: plot_mode_shape(model, basis, j, path=p), data=(model, basis, j))


def _stage_gafs(res: DemoResult, aircraft, holder: dict) -> dict:
    """The plant bases and their GAFs, once for all the later stages' plants."""
    from aeroservo.ase.plants import aircraft_plants

    holder["data"] = aircraft_plants(aircraft, rfa=None, cache=res.inputs["cache"])
    gafs = holder["data"].gafs
    for sym, g in gafs.items():
        res.gafs.append({"symmetry": sym, "boxes": g.info["n_boxes"], "modes": g.n_modes,
                         "extra": list(g.cols[g.n_modes:]) + list(g.rows[g.n_modes:]),
                         "n_k": len(g.k), "k_max": float(g.k[-1]), "mach": g.mach,
                         "reference_length_m": g.reference_length,
                         "seconds": g.info["seconds"], "cache_hit": g.info["cache_hit"]})
    return gafs


def _stage_rfa(res: DemoResult, aircraft, holder: dict) -> None:
    """The fit quality of ``aeroservo rfa`` (without its sweep): unit-weighted fits' relative
    error and that of the relatively weighted fits the plants use. The Minimum-State plants
    of the trim and scenarios are built here and their fits reused."""
    from aeroservo.ase.plants import aircraft_plants, fit_rfa, rfa_methods
    from aeroservo.plots import plot_gaf_fit

    plants = aircraft_plants(aircraft, rfa="minimum_state", cache=res.inputs["cache"],
                             reuse=holder["data"])
    holder["plants_minimum_state"] = plants
    floor = aircraft.rfa.weight_floor
    for sym, g in plants.gafs.items():
        for name, method in rfa_methods(aircraft).items():
            if name == "flutter":
                continue
            r_rel = plants.rfas[sym] if name == "minimum_state" else fit_rfa(
                g, method, floor=floor, cache=res.inputs["cache"])
            r = fit_rfa(g, method, weights="unit", cache=res.inputs["cache"])
            res.rfa.append({"symmetry": sym, "method": name, "states": r.n_states,
                            "relative_error": r.error_report(g.Q, g.k).relative_error,
                            "relative_error_plant_fit":
                                r_rel.error_report(g.Q, g.k).relative_error})
            n = g.n_modes
            terms = [(4, 4), (4, 3), (n, 3)]  # as `aeroservo rfa --plot`
            _figure(res, "rfa", f"{sym} half model, {name} (unit weights): data and fit",
                    res.out_dir / "figures" / f"rfa_{sym}_{name}.png",
                    lambda p, g=g, r=r, terms=terms, sym=sym, name=name: plot_gaf_fit(
                        g, r, terms, title=f"{aircraft.name} {sym}, {name}", path=p),
                    data=(g, r.to_arrays(), terms, aircraft.name))


def _flutter_speeds() -> np.ndarray:
    return np.arange(V_MIN, V_MAX + 1e-9, DV)


def _pk_worker(conn, model: str, cache: str | None, speeds: list[float], inputs: str) -> None:
    """Child process of the p-k check: the four half-model cases of ``aeroservo flutter``,
    sent back through ``conn`` (loci without their eigen-solver, which does not pickle).
    ``inputs``: the file of the parent's bases and GAFs (pickled bit for bit), so that the
    child neither recomputes the modes nor reads the AICs from the cache."""
    import dataclasses
    import pickle

    from aeroservo._blas import single_thread_blas
    from aeroservo.ase.plants import AircraftPlants, aircraft_plants, configurations
    from aeroservo.models.registry import resolve_model
    from aeroservo.studies.flutter import pk_case

    try:
        with open(inputs, "rb") as fh:
            bases, gafs = pickle.load(fh)
        with single_thread_blas(), warnings.catch_warnings():
            warnings.simplefilter("ignore", ExtrapolationWarning)
            aircraft = resolve_model(model)
            given = AircraftPlants(aircraft=aircraft, bases=bases, gafs=gafs, rfas={},
                                   k_max=float(np.max(aircraft.gaf.reduced_frequencies)))
            plants = aircraft_plants(aircraft, rfa=None, cache=cache, reuse=given)
            out = []
            for s in ("symmetric", "antisymmetric"):
                for a in configurations(plants.aircraft):
                    c = pk_case(plants, s, a, np.asarray(speeds), cache=cache)
                    loc = None if c.locus is None else dataclasses.replace(c.locus, solver=None)
                    out.append(dataclasses.replace(c, locus=loc))
        conn.send(("ok", out))
    except KeyboardInterrupt:
        pass
    except BaseException as exc:  # reported by the parent
        conn.send(("error", f"{type(exc).__name__}: {exc}"))
    finally:
        conn.close()


class _PkCheck:
    """The p-k check (about 30 s) in a second process, so that it overlaps the other stages
    on a 2-core machine; terminated if the demo is interrupted."""

    def __init__(self, model: str, cache: str | None, speeds: np.ndarray, data) -> None:
        import multiprocessing as mp
        import pickle
        import tempfile

        # the bases and GAFs (megabytes) go through a file, not through the child's start-up
        # pipe: multiprocessing keeps the pipe's read end open while it writes, so a child
        # that dies while starting (e.g. re-running the caller's script, which lacks an
        # ``if __name__ == "__main__":`` guard) would block that write for ever
        fd, self._inputs = tempfile.mkstemp(prefix="aeroservo-pk-", suffix=".pickle")
        try:
            with os.fdopen(fd, "wb") as fh:
                pickle.dump((dict(data.bases), dict(data.gafs)), fh,
                            protocol=pickle.HIGHEST_PROTOCOL)
            ctx = mp.get_context("spawn")
            self._recv, send = ctx.Pipe(duplex=False)
            self._proc = ctx.Process(target=_pk_worker,
                                     args=(send, model, cache, list(map(float, speeds)),
                                           self._inputs),
                                     daemon=True)
            self._proc.start()
            send.close()
        except BaseException:
            self._remove_inputs()
            raise

    def _remove_inputs(self) -> None:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(self._inputs)

    def result(self) -> list:
        try:
            status, payload = self._recv.recv()
        except EOFError:
            self._proc.join()
            self._remove_inputs()
            raise ModelError(f"demo: the p-k check process ended without a result (exit code "
                             f"{self._proc.exitcode}; a script that runs the demo needs an "
                             "if __name__ == '__main__' guard: multiprocessing re-imports "
                             "it)") from None
        except BaseException:  # interrupted while waiting: stop the check, do not wait for it
            self.cancel()
            raise
        self._proc.join()
        self._remove_inputs()
        if status != "ok":
            raise ModelError(f"demo: p-k check failed: {payload}")
        return payload

    def cancel(self) -> None:
        if self._proc.is_alive():
            self._proc.terminate()
        self._proc.join()
        self._remove_inputs()


def _stage_flutter(res: DemoResult, aircraft, holder: dict) -> None:
    """As ``aeroservo flutter uav --plot DIR``: state-space study and figures (the p-k check
    runs in a second process, started before the ``rfa`` stage and collected by ``pk``)."""
    from aeroservo.analysis.branches import structural_branches as _structural_branches
    from aeroservo.ase.plants import aircraft_plants
    from aeroservo.io.results import scenario_key
    from aeroservo.plots import plot_root_locus, plot_vg_vf
    from aeroservo.studies.flutter import flutter_study

    speeds = _flutter_speeds()
    plants = aircraft_plants(aircraft, cache=res.inputs["cache"], reuse=holder["data"])
    res.flutter_cases = flutter_study(plants, speeds, cache=res.inputs["cache"])
    for c in res.flutter_cases:
        if c.locus is None:
            continue
        branches = _structural_branches(c.locus, plants.bases[c.symmetry].frequencies)
        key = scenario_key(f"{c.symmetry}_{c.actuator}")
        res.structural[key] = branches
        label = f"{aircraft.name} {c.symmetry}, actuator {c.actuator}"
        _figure(res, "flutter", f"{c.symmetry}, actuator {c.actuator}: root locus",
                res.out_dir / "figures" / f"root_locus_{key}.png",
                lambda p, c=c, b=branches, label=label: plot_root_locus(
                    c.locus, c.points, title=label, path=p, max_frequency_hz=30.0,
                    branches=b), data=(c.to_arrays(), branches, label))
        _figure(res, "flutter", f"{c.symmetry}, actuator {c.actuator}: V-g and V-f",
                res.out_dir / "figures" / f"vg_{key}.png",
                lambda p, c=c, b=branches, label=label: plot_vg_vf(
                    c.locus, c.points, title=label, path=p, max_frequency_hz=30.0,
                    branches=b), data=(c.to_arrays(), branches, label))


def _stage_trim(res: DemoResult, holder: dict) -> None:
    from aeroservo.studies.scenarios import maneuver_study

    res.study = maneuver_study(holder.pop("plants_minimum_state"), speed=res.inputs["speed"],
                          gap_deg=res.inputs["gap_deg"],
                          aileron_command_deg=res.inputs["aileron_command_deg"])


def _stage_scenarios(res: DemoResult) -> None:
    from aeroservo.io.results import scenario_key
    from aeroservo.plots import plot_maneuver
    from aeroservo.studies.scenarios import SCENARIOS, run_scenario

    i = res.inputs
    for name in SCENARIOS:
        sr = run_scenario(name, res.study)
        res.scenarios[name] = sr
        _figure(res, "scenarios", f"{name}: time histories",
                res.out_dir / "figures" / f"scenario_{scenario_key(name)}.png",
                lambda p, sr=sr, name=name: plot_maneuver(
                    sr.result, title=f"{i['model']} {name}, {i['speed']:g} m/s, free play "
                    f"+-{i['gap_deg']:g} deg", path=p),
                data=(sr.result, i["model"], i["speed"], i["gap_deg"]))
    # LCO amplitude against speed of the free aircraft (no trim, no control)
    from aeroservo.plots import plot_lco_amplitude
    from aeroservo.studies.scenarios import lco_speed_sweep

    res.lco_sweep = lco_speed_sweep(res.study.plants, gap_deg=i["gap_deg"])
    fl = res.study.disconnected_flutter
    _figure(res, "scenarios", "free-aircraft LCO amplitude and frequency against airspeed "
            "(actuators with free play, no trim, no control; impulsive start)",
            res.out_dir / "figures" / "lco_vs_speed.png",
            lambda p: plot_lco_amplitude(res.lco_sweep, gap_deg=i["gap_deg"],
                                         flutter_speed=None if fl is None else fl[0],
                                         title=f"{i['model']} free-play LCO against airspeed",
                                         path=p),
            data=(res.lco_sweep, i["gap_deg"], None if fl is None else fl[0], i["model"]))


#: harmonics of the multi-harmonic balance of the demo's harmonic-balance stage
HARMONICS = 5


def _stage_harmonic(res: DemoResult) -> None:
    """The limit cycles of the periodic scenarios (a constant command: the open-loop step and
    the roll step with free play) by harmonic balance at the demo's speed, beside their time
    simulations: one harmonic and harmonics 1..:data:`HARMONICS`, on the rational
    approximation the simulation integrates and on the tabulated GAFs
    (:func:`~aeroservo.studies.lco_prediction.predict_aircraft_lco`, started without the
    simulation). A case without a cycle is a row with its message."""
    from aeroservo.studies.harmonic import RationalAero, TabulatedAero
    from aeroservo.studies.lco_prediction import PERIODIC_SCENARIOS, predict_aircraft_lco

    speed = res.inputs["speed"]
    for name in PERIODIC_SCENARIOS:
        if name not in res.scenarios:
            continue
        for label, aero in (("rational", RationalAero()), ("tabulated", TabulatedAero())):
            row = {"scenario": name, "aerodynamics": label}
            try:
                p = predict_aircraft_lco(name, lambda _v: res.study, speeds=[speed], aero=aero,
                                         harmonics=HARMONICS, model=res.inputs["model"])
                row.update(p.as_dict())
            except ModelError as exc:
                row["error"] = str(exc)
            res.harmonic.append(row)


def _stage_files(res: DemoResult) -> None:
    from aeroservo.io.results import build_dataset, write_dataset
    from aeroservo.report.html import render_report, write_text_atomic

    i = res.inputs
    attrs = {
        "title": f"aeroservo demo: {i['model']} aeroservoelastic study with free play",
        "model": i["model"], "speed_m_per_s": i["speed"], "gap_deg": i["gap_deg"],
        "aileron_command_deg": i["aileron_command_deg"], "density_kg_per_m3": i["density"],
        "flutter_speeds_m_per_s": f"{V_MIN:g}:{V_MAX:g}:{DV:g}",
        "flutter_rfa": "roger, 6 optimized lags", "simulation_rfa": "minimum_state, 8 lags",
        "n_modes": i["n_modes"], "aeroservo_version": i["aeroservo_version"],
        "date": i["date"],
    }
    from aeroservo.studies.cases import signal_table

    units = None if res.study is None else signal_table(res.study.plants.aircraft,
                                                        res.study.actuator)[0]
    ds = build_dataset(scenarios={n: sr.result for n, sr in res.scenarios.items()},
                       units=units,
                       flutter_cases=list(res.flutter_cases) + list(res.pk_cases),
                       structural_branches=res.structural, table1=res.table1,
                       trim=res.study.trim if res.study is not None else None,
                       lco=res.lco_rows(), lco_sweep=res.lco_sweep, attrs=attrs)
    res.results_path = write_dataset(ds, res.out_dir / "results.nc")
    res.report_path = res.out_dir / "report.html"
    write_text_atomic(res.report_path, render_report(res))


def run_demo(out_dir: str | Path = "aeroservo-demo", *, speed: float = 25.0,
             gap_deg: float = 0.5, aileron_command_deg: float = -0.5, cache: str | None = "default",
             on_start: StageCallback | None = None, on_end: EndCallback | None = None,
             model: str = "uav") -> DemoResult:
    """Run the demo study on ``model`` (a built-in aircraft or a model-file path) and write
    ``report.html``, ``results.nc`` and ``figures/*.png`` into ``out_dir``.
    ``on_start(key, label)`` and ``on_end(key, label, seconds)`` are called around each stage
    of :data:`STAGES`."""
    from aeroservo import __version__
    from aeroservo._blas import single_thread_blas
    from aeroservo.models.registry import resolve_model

    out = Path(out_dir)
    _check_out_dir(out)
    for label, v in (("speed (m/s)", speed), ("gap_deg", gap_deg)):
        if not (math.isfinite(v) and v > 0):
            raise ModelError(f"demo: {label} must be a positive number, got {v}")
    if not math.isfinite(aileron_command_deg):
        raise ModelError(f"demo: aileron_command_deg must be finite, got {aileron_command_deg}")
    aircraft = resolve_model(model)
    inputs = {"model": aircraft.name, "speed": float(speed), "gap_deg": float(gap_deg),
              "aileron_command_deg": float(aileron_command_deg),
              "density": aircraft.gaf.density, "n_modes": aircraft.gaf.n_modes, "cache": cache,
              "aeroservo_version": __version__,
              "date": datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ")}
    res = DemoResult(out_dir=out, inputs=inputs)
    holder: dict = {}
    steps = {
        "modes": lambda: _stage_modes(res, aircraft),
        "gafs": lambda: _stage_gafs(res, aircraft, holder),
        # the p-k check starts once the GAFs are on disk, overlapping the next stages
        "rfa": lambda: (holder.__setitem__("pk", _PkCheck(model, cache, _flutter_speeds(),
                                                          holder["data"])),
                        _stage_rfa(res, aircraft, holder)),
        "flutter": lambda: _stage_flutter(res, aircraft, holder),
        "trim": lambda: _stage_trim(res, holder),
        "scenarios": lambda: _stage_scenarios(res),
        "harmonic": lambda: _stage_harmonic(res),
        "pk": lambda: setattr(res, "pk_cases", holder.pop("pk").result()),
        "files": lambda: _stage_files(res),
    }
    try:
        # the whole set (figures, results.nc, report.html) is written into a temporary folder
        # beside ``out`` and appears there together at the end, or not at all
        with atomic_directory(out) as tmp, single_thread_blas(), warnings.catch_warnings():
            res.out_dir = tmp
            (tmp / "figures").mkdir()
            warnings.simplefilter("ignore", ExtrapolationWarning)
            for key, label in STAGES:
                if on_start is not None:
                    on_start(key, label)
                t0 = time.perf_counter()
                steps[key]()
                res.seconds[key] = time.perf_counter() - t0
                if on_end is not None:
                    on_end(key, label, res.seconds[key])
    finally:
        if "pk" in holder:  # interrupted or failed before the p-k stage
            holder.pop("pk").cancel()
    _moved(res, tmp, out)
    return res


def _moved(res: DemoResult, tmp: Path, out: Path) -> None:
    """Point the result's paths at ``out``, where the set written in ``tmp`` now is."""
    def move(p: Path) -> Path:
        return out / Path(p).relative_to(tmp)

    res.out_dir = out
    res.figures = {k: [(c, move(p)) for c, p in v] for k, v in res.figures.items()}
    if res.results_path is not None:
        res.results_path = move(res.results_path)
    if res.report_path is not None:
        res.report_path = move(res.report_path)
