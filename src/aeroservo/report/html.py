"""The self-contained HTML report of the demo: inline CSS, figures embedded as base64 PNG data
URIs, no scripts and no external resources (readable offline)."""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

__all__ = ["SECTIONS", "render_report", "write_text_atomic"]

#: (id, heading) of the report's sections, in order
SECTIONS = (
    ("summary", "Summary"),
    ("modes", "Modes and the Table-1 comparison"),
    ("gafs", "Generalized aerodynamic forces"),
    ("rfa", "Rational function approximation"),
    ("flutter", "Flutter"),
    ("trim", "Trim and controller"),
    ("scenarios", "Maneuver scenarios"),
    ("harmonic", "LCO prediction by harmonic balance"),
    ("files", "Files and inputs"),
)

_CSS = """
body{font-family:-apple-system,"Segoe UI",Helvetica,Arial,sans-serif;margin:2em auto;
max-width:1100px;color:#222;line-height:1.4;padding:0 1em}
h1{border-bottom:2px solid #345;padding-bottom:.2em}
h2{margin-top:2em;border-bottom:1px solid #ccc;color:#234}
table{border-collapse:collapse;margin:.8em 0;font-size:.9em}
th,td{border:1px solid #bbb;padding:.25em .6em;text-align:right}
th{background:#eef2f6}
td.l,th.l{text-align:left}
figure{margin:1em 0;display:inline-block;max-width:100%}
figure img{max-width:100%;border:1px solid #ddd}
figcaption{font-size:.85em;color:#555}
pre{background:#f6f8fa;padding:.6em;white-space:pre-wrap;overflow-wrap:anywhere}
nav a{margin-right:1em}
"""


def write_text_atomic(path: str | Path, text: str) -> None:
    """Atomic text write (:func:`aeroservo.io.atomic.write_text_atomic`)."""
    from aeroservo.io.atomic import write_text_atomic as _write

    _write(path, text)


def _e(v: Any) -> str:
    return html.escape(str(v), quote=True)


def _num(v: Any, fmt: str) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return ""
    return format(float(v), fmt)


def _table(header: Sequence[str], rows: Iterable[Sequence[Any]], left: int = 1,
           caption: str | None = None) -> str:
    out = ["<table>"]
    if caption:
        out.append(f"<caption>{_e(caption)}</caption>")
    out.append("<tr>" + "".join(f'<th class="{"l" if i < left else ""}">{_e(h)}</th>'
                                for i, h in enumerate(header)) + "</tr>")
    for r in rows:
        out.append("<tr>" + "".join(f'<td class="{"l" if i < left else ""}">{_e(c)}</td>'
                                    for i, c in enumerate(r)) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def _figures(figs: Sequence[tuple[str, Path]]) -> str:
    out = []
    for caption, path in figs:
        data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
        out.append(f'<figure><img alt="{_e(caption)}" src="data:image/png;base64,{data}">'
                   f"<figcaption>{_e(caption)} ({_e(Path(path).name)})</figcaption></figure>")
    return "\n".join(out)


def _section(sid: str, body: str, res) -> str:
    head = dict(SECTIONS)[sid]
    sec = res.seconds.get(sid)
    t = "" if sec is None else f' <small>({sec:.1f} s)</small>'
    return f'<section id="{sid}">\n<h2>{_e(head)}{t}</h2>\n{body}\n</section>'


def _modes(res) -> str:
    from aeroservo.io.results import TABLE1_BASES

    parts = ["<p>Natural frequencies (Hz) of the half models, rigid-body modes included: "
             "the fictitious-mass (FM) modes, the FM-cleaned and direct solutions with the "
             "soft (free-play) and nominal actuator, and plain bases without the fictitious "
             "mass.</p>"]
    for sym, cmp in res.table1.items():
        bases = [getattr(getattr(cmp, a), b) for _, (a, b) in TABLE1_BASES]
        n = bases[0].frequencies.size
        rows = [[i + 1, *(f"{abs(float(b.frequencies[i])):.3f}" for b in bases)]
                for i in range(n)]
        parts.append(_table(["mode", *(lbl for lbl, _ in TABLE1_BASES)], rows,
                            caption=f"{sym} half model"))
        s = res.table1_summary[sym]
        parts.append(
            f"<p>{_e(sym)}: FM cleaned vs direct, elastic modes below 40 Hz: max error "
            f"{100 * s['max_error_below_40hz']:.3f} %; min MAC {s['min_mac']:.4f}; aileron "
            f"mode (soft) cleaned {s['aileron_soft_cleaned_hz']:.4f} Hz, direct "
            f"{s['aileron_soft_direct_hz']:.4f} Hz; without FM, soft from the nominal basis: "
            f"max error {100 * s['without_fm_soft_max_error']:.1f} %.</p>")
    parts.append(_figures(res.figures.get("modes", [])))
    return "\n".join(parts)


def _gafs(res) -> str:
    rows = [[g["symmetry"], g["boxes"], g["modes"], ", ".join(g["extra"]) or "none", g["n_k"],
             f"{g['k_max']:g}", f"{g['mach']:g}", f"{g['reference_length_m']:g}",
             f"{g['seconds']:.2f}", "hit" if g["cache_hit"] else "miss"] for g in res.gafs]
    return ("<p>Doublet-lattice GAFs Q(ik) per unit dynamic pressure (PanelAero), reduced "
            "frequency k = omega L / V.</p>"
            + _table(["half model", "boxes", "modes", "extra terms", "k values", "k max",
                      "Mach", "L (m)", "time (s)", "AIC cache"], rows))


def _rfa(res) -> str:
    rows = [[f["symmetry"], f["method"], f["states"], f"{100 * f['relative_error']:.2f} %",
             f"{100 * f['relative_error_plant_fit']:.2f} %"] for f in res.rfa]
    return ("<p>Relative error (Frobenius norm over all terms and k, over the data's) of "
            "the unit-weighted fit, and of the relatively weighted fit the plants use.</p>"
            + _table(["half model", "method", "lag states", "relative error",
                      "plant fit error"], rows, left=2)
            + _figures(res.figures.get("rfa", [])))


def _flutter(res) -> str:
    rows = []
    for c in list(res.flutter_cases) + list(res.pk_cases):
        if not c.points:
            rows.append([c.symmetry, c.actuator, "none", "", "", "", ""])
        for p in c.points:
            rows.append([c.symmetry, c.actuator, p.kind, f"{p.speed:.2f}",
                         f"{p.frequency_hz:.3f}", _num(p.reduced_frequency, ".3f"),
                         _num(p.speed_end, ".2f")])
    n_ext = sum(len(c.extrapolated) for c in res.flutter_cases)
    note = (f"<p>{n_ext} further crossings at reduced frequencies beyond the fitted range "
            "are in results.nc (flutter_extrapolated = 1).</p>" if n_ext else "")
    return ("<p>Sea level, incompressible; state-space plants with a 6-lag Roger "
            "approximation, and the p-k method on the tabulated GAFs as a check.</p>"
            + _table(["plant", "actuator", "kind", "speed (m/s)", "frequency (Hz)", "k",
                      "ends (m/s)"], rows, left=3)
            + note + _figures(res.figures.get("flutter", [])))


def _trim(res) -> str:
    st = res.study
    if st is None:
        return "<p>not run</p>"
    t = st.trim
    rows = [["speed", f"{t.velocity:g}", "m/s"], ["dynamic pressure", f"{t.q:.6g}", "Pa"],
            ["angle of attack", f"{t.alpha_deg:.5f}", "deg"]]
    rows += [[f"control {k}", f"{math.degrees(v):.5f}", "deg"] for k, v in t.controls.items()]
    for a in t.actuators:
        rows += [[f"{a.name}: region", a.region, ""],
                 [f"{a.name}: delta_s", f"{math.degrees(a.delta_s):.5f}", "deg"],
                 [f"{a.name}: delta_t", f"{math.degrees(a.delta_t):.5f}", "deg"],
                 [f"{a.name}: actuator hinge moment", f"{a.moment:.5g}", "N m"]]
    rows += [["lift / weight", f"{t.load_factor:.10f}", ""]]
    d = st.design
    if d is not None:
        rows += [["PI kp", f"{d.kp:.4g}", "rad/(rad/s)"], ["PI ki", f"{d.ki:.4g}", "rad/rad"]]
        m = d.margins.as_dict()
        for key in ("gain_margin_db", "phase_margin_deg"):
            if m.get(key) is not None:
                rows.append([key, f"{float(m[key]):.3f}", ""])
    rows.append(["disconnected plant: unstable root", f"{st.disconnected_root_hz:.3f}", "Hz"])
    return ("<p>1-g level-flight trim with the aileron free play (minimum-state plant).</p>"
            + _table(["quantity", "value", "unit"], rows))


def _scenarios(res) -> str:
    rows = []
    for name, sr in res.scenarios.items():
        for e in sr.lco:
            rows.append([name, e["output"], e.get("status", "episode"),
                         f"{e['amplitude_deg']:.4f}", _num(e.get("frequency_hz"), ".3f"),
                         f"{e['t_start']:.2f}", f"{e['t_end']:.2f}"])
    parts = [_table(["scenario", "output", "kind", "amplitude (deg)", "frequency (Hz)",
                     "t start (s)", "t end (s)"], rows, left=3,
                    caption="oscillations of the aileron spring deformations delta_s")]
    rows = []
    for name, sr in res.scenarios.items():
        sp = sr.step_response or {}
        rows.append([name, sr.result.status, len(sr.result.events),
                     _num(sr.roll_rate_tracking_rms, ".4f"),
                     _num(sp.get("settling_time_5pct"), ".2f")])
    parts.append(_table(["scenario", "status", "free-play switches",
                         "tracking RMS / command", "5 % settling (s)"], rows, left=2))
    passes = [[name, p["output"], p["pass"], f"{p['amplitude_deg']:.4f}"]
              for name, sr in res.scenarios.items() for p in sr.passes]
    if passes:
        parts.append(_table(["scenario", "output", "pass", "LCO amplitude (deg)"], passes,
                            left=3))
    loads = [[name, n, e["unit"], _num(e["amplitude"], ".4g"), _num(e["rms"], ".4g"),
              _num(e["mean"], ".4g"), _num(e.get("frequency_hz"), ".3f")]
             for name, sr in res.scenarios.items()
             if sr.lco and all("status" in e for e in sr.lco)
             for n, e in (getattr(sr, "loads", None) or {}).items()]
    if loads:
        parts.append(_table(
            ["scenario", "signal", "unit", "amplitude", "RMS", "mean", "frequency (Hz)"],
            loads, left=3,
            caption="loads (wing root: md = mode displacement, sf = summation of forces; "
                    "left side in mirrored axes), sensor-node accelerations and free-play "
                    "hinge moments during the LCO: half peak-to-peak, RMS about the mean "
                    "and mean (deviation from the 1-g trim) over the second half of the "
                    "run"))
    parts.append(_figures(res.figures.get("scenarios", [])))
    return "\n".join(parts)


def _harmonic(res) -> str:
    """The harmonic-balance cycles of the periodic scenarios beside the simulated LCOs."""
    rows = []
    harmonic = getattr(res, "harmonic", None) or []
    for h in harmonic:
        if "error" in h:
            rows.append([h["scenario"], h["aerodynamics"], "-", h["error"], "", "", ""])
            continue
        for p in h["points"]:
            for out, e in p["elements"].items():
                rows.append([h["scenario"], h["aerodynamics"], "1", out,
                             f"{p['frequency_hz']:.3f}", f"{e['amplitude_deg']:.4f}",
                             "stable" if p["stable"] else "unstable"])
        for m in h["multi_harmonic"]:
            for out, e in m["elements"].items():
                rows.append([h["scenario"], h["aerodynamics"], f"1-{m['harmonics']}", out,
                             f"{m['frequency_hz']:.3f}", f"{e['half_peak_to_peak_deg']:.4f}",
                             "stable" if m["stable"] else "unstable"])
    for name in dict.fromkeys(h["scenario"] for h in harmonic):
        sr = res.scenarios.get(name)
        for e in (sr.lco if sr is not None else []):
            if "status" in e:  # a settled cycle (not an episode of a maneuver)
                rows.append([name, "time simulation", "-", e["output"],
                             _num(e.get("frequency_hz"), ".3f"), f"{e['amplitude_deg']:.4f}",
                             e["status"]])
    if not rows:
        return "<p>No periodic scenario (constant command with free play) was run.</p>"
    return _table(["scenario", "aerodynamics", "harmonics", "signal", "frequency (Hz)",
                   "amplitude (deg)", "stability"], rows, left=4,
                  caption="limit cycles of the spring deformations delta_s by harmonic "
                          "balance at the scenarios' speed (harmonics 1: the amplitude of the "
                          "first harmonic; harmonics 1-5: half the peak-to-peak of the "
                          "waveform) on the rational approximation the simulation integrates "
                          "and on the tabulated GAFs, and the simulated LCOs (half "
                          "peak-to-peak). One harmonic puts the frequency about 9 % high: the "
                          "free play's waveform is far from a sine; five harmonics agree with "
                          "the simulation")


def _files(res) -> str:
    i = res.inputs
    rows = [[k, v] for k, v in i.items() if k != "cache"]
    rows += [["stage " + k, f"{v:.1f} s"] for k, v in res.seconds.items()]
    return (_table(["input", "value"], rows)
            + "<p>results.nc (netCDF3): reopen with <code>xarray.open_dataset"
              "(\"results.nc\")</code>; the figures are in <code>figures/</code>.</p>")


def render_report(res) -> str:
    """The report of a :class:`~aeroservo.report.result.DemoResult` as one HTML page."""
    from aeroservo.report.result import summary_lines

    bodies = {
        "summary": "<pre>" + _e("\n".join(summary_lines(res))) + "</pre>",
        "modes": _modes(res), "gafs": _gafs(res), "rfa": _rfa(res), "flutter": _flutter(res),
        "trim": _trim(res), "scenarios": _scenarios(res), "harmonic": _harmonic(res),
        "files": _files(res),
    }
    nav = " ".join(f'<a href="#{sid}">{_e(h)}</a>' for sid, h in SECTIONS)
    i = res.inputs
    return "\n".join([
        "<!DOCTYPE html>", '<html lang="en">', "<head>", '<meta charset="utf-8">',
        "<title>aeroservo demo report</title>", f"<style>{_CSS}</style>", "</head>", "<body>",
        "<h1>aeroservo demo: UAV with aileron free play</h1>",
        f"<p>{_e(i['model'])} at {i['speed']:g} m/s, free-play half-gap {i['gap_deg']:g} deg, "
        f"aileron command {i['aileron_command_deg']:g} deg; aeroservo "
        f"{_e(i['aeroservo_version'])}, {_e(i['date'])}.</p>",
        f"<nav>{nav}</nav>",
        *(_section(sid, bodies[sid], res) for sid, _ in SECTIONS),
        "</body>", "</html>", ""])
