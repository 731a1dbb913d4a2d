"""What the demo computed (:class:`DemoResult`), its stages and its five-line summary: shared
by the demo run (:mod:`aeroservo.report.demo`) and the report page
(:mod:`aeroservo.report.html`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["DV", "STAGES", "V_MAX", "V_MIN", "DemoResult", "summary_lines"]

#: (key, label) of the demo's stages, in order
STAGES = (
    ("modes", "modes and Table 1"),
    ("gafs", "generalized aerodynamic forces"),
    ("rfa", "rational function approximation"),
    ("flutter", "flutter of every configuration"),
    ("trim", "trim and controller design"),
    ("scenarios", "maneuver scenarios"),
    ("harmonic", "harmonic-balance LCO prediction"),
    ("pk", "p-k check of the flutter speeds"),
    ("files", "results file and report"),
)

#: flutter sweep of ``aeroservo flutter uav`` (m/s)
V_MIN, V_MAX, DV = 5.0, 60.0, 1.0


@dataclass
class DemoResult:
    """Everything the demo computed, and where it wrote its files."""

    out_dir: Path
    inputs: dict
    table1: dict = field(default_factory=dict)  #: symmetry -> FMComparison
    table1_summary: dict = field(default_factory=dict)  #: symmetry -> error figures
    gafs: list = field(default_factory=list)  #: rows per half model
    rfa: list = field(default_factory=list)  #: fit-quality rows
    flutter_cases: list = field(default_factory=list)  #: state-space FlutterCase objects
    pk_cases: list = field(default_factory=list)  #: p-k FlutterCase objects
    structural: dict = field(default_factory=dict)  #: config key -> structural branches
    study: Any = None  #: UAVStudy (trim, PI design)
    scenarios: dict = field(default_factory=dict)  #: name -> ScenarioResult
    lco_sweep: list = field(default_factory=list)  #: rows of lco_speed_sweep
    #: harmonic-balance cycles of the periodic scenarios (rows, see report.demo)
    harmonic: list = field(default_factory=list)
    figures: dict = field(default_factory=dict)  #: stage -> [(caption, path)]
    seconds: dict = field(default_factory=dict)  #: stage -> wall time, s
    report_path: Path | None = None
    results_path: Path | None = None

    def lco_rows(self) -> list[dict]:
        """The oscillations of every scenario (one row per LCO or episode)."""
        rows = []
        for name, sr in self.scenarios.items():
            for e in sr.lco:
                rows.append({"scenario": name, **e})
        return rows


def _first_flutter(cases, actuator: str) -> str:
    parts = []
    for c in cases:
        if c.actuator != actuator:
            continue
        pts = [p for p in c.points if p.kind == "flutter"]
        parts.append(f"{c.symmetry} " + (f"{pts[0].speed:.2f} m/s ({pts[0].frequency_hz:.2f} Hz)"
                                         if pts else "none"))
    return "; ".join(parts)


def summary_lines(res: DemoResult) -> list[str]:
    """Five lines: the lowest flutter speed of each plant (actuator connected, then
    disconnected) and the LCO amplitudes and frequencies of the free-play scenarios."""
    lines = [
        f"flutter, actuator connected (up to {V_MAX:g} m/s): "
        + _first_flutter(res.flutter_cases, "connected"),
        f"flutter, actuator disconnected (up to {V_MAX:g} m/s): "
        + _first_flutter(res.flutter_cases, "disconnected"),
    ]
    prefix = "delta_s_" + (f"{res.study.actuator}_" if res.study is not None else "")
    for name in ("open-loop-step", "roll-step-freeplay", "roll-maneuver"):
        sr = res.scenarios.get(name)
        if sr is None:
            lines.append(f"LCO {name}: not run")
            continue
        items = []
        if name == "roll-maneuver":
            for p in sr.passes:
                side = p["output"].removeprefix(prefix)
                items.append(f"{side} {p['pass']} pass {p['amplitude_deg']:.3f} deg")
            freqs = [e["frequency_hz"] for e in sr.lco if e.get("frequency_hz") is not None]
            if freqs:
                items.append(f"{min(freqs):.2f}-{max(freqs):.2f} Hz")
        else:
            for e in sr.lco:
                side = e["output"].removeprefix(prefix)
                f = e.get("frequency_hz")
                items.append(f"{side} {e['amplitude_deg']:.3f} deg"
                             + ("" if f is None else f" at {f:.2f} Hz")
                             + ("" if e.get("status") in (None, "lco") else f" ({e['status']})"))
        lines.append(f"LCO {name} (delta_s, {res.inputs['speed']:g} m/s): "
                     + (", ".join(items) if items else "none"))
    return lines
