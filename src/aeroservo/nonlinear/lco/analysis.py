"""Classification of a signal's oscillation over an analysis window (:func:`analyze_lco`) and
of the outputs of a simulation result (:func:`lco_analysis`)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from aeroservo.errors import ModelError
from aeroservo.nonlinear.lco.cycles import (
    FLOOR_REL,
    HYSTERESIS,
    MIN_CYCLES,
    _crossings,
    _cycle_features,
    _extremes,
    _fundamental,
    _lag_change,
    _mean_rms,
    _real,
    _signal,
)
from aeroservo.nonlinear.lco.results import LCO


def analyze_lco(
    t: Sequence[float] | np.ndarray,
    y: Sequence[float] | np.ndarray,
    *,
    output: str = "y",
    window: tuple[float, float] | None = None,
    settle_fraction: float = 0.5,
    rtol: float = 1e-3,
    floor: float | None = None,
) -> LCO:
    """Classify and measure the oscillation of one signal over an analysis window.

    Parameters
    ----------
    t : sample times (s), finite and strictly increasing (uniform or not), at least 3.
    y : samples of the signal, same length, finite.
    output : name of the signal, for the result and the messages.
    window : (t_a, t_b), the analysis window (s); default the last ``1 - settle_fraction`` of
        the record (the first part is taken as the transient). It must hold 3 samples or more.
    settle_fraction : fraction of the record skipped by the default window, in [0, 1).
    rtol : relative tolerance of "settled" (see below), in (0, 1). It must exceed the
        resolution of the sampling: about ``(2 pi f dt)**2 / 50`` for the periods of a
        non-sinusoidal waveform sampled every dt.
    floor : amplitude at or below which the signal is "steady" (output units); default
        ``1e-9 * max|y|`` over the whole record (round-off level).

    Returns
    -------
    LCO
        The status and the cycle measures; ``reason`` quotes the criteria values.

    Notes
    -----
    The criteria, in order:

    1. **steady**: half the peak-to-peak of the window <= ``floor``.
    2. **Cycles.** The centre level starts as the window's time average and is replaced
       (twice) by the average over the whole cycles found; cycles are the upward crossings of
       that level with a hysteresis of ``0.1`` times the window's half peak-to-peak (module
       docstring). Fewer than 2 crossings: **irregular** with ``cycles = 0`` (no oscillation
       cycle, e.g. a monotone drift).
    3. **Fundamental.** A waveform can cross its centre several times per period (harmonics,
       period doubling: ``sin(wt) + 0.3 sin(wt/2)`` crosses it every ``2 pi/w`` with
       alternating shapes of equal peak-to-peak). Each crossing cycle j gets the features
       max, min, mean and RMS (relative to the window's half peak-to-peak) and period
       (relative to the mean period); :math:`D_m` is the largest change of a feature between
       cycles j and j + m. When the crossing cycles clearly differ,
       :math:`D_1 > 10\\,\\mathrm{rtol}`, the fundamental period is m crossing cycles for the
       smallest m = 2 ... min(8, half the cycles) with :math:`D_m \\le \\mathrm{rtol}`; else
       (and when none repeats) it is one crossing cycle. (A transient converging to the limit
       cycle with a rotating pattern, :math:`D_1` of the order of rtol, is thus not taken for
       a subharmonic.) The whole cycles are the groups of m crossing cycles;
       ``frequency_hz = cycles / (t_end - t_start)`` (1 / the mean period).
    4. Per cycle k: period :math:`P_k`, amplitude :math:`a_k` = half the peak-to-peak in the
       cycle, time :math:`t_k` = midpoint of its maximum and minimum. ``growth_rate`` g is the
       least-squares slope of :math:`\\ln a_k` against :math:`t_k`; L = t_end - t_start.
    5. Fewer than 3 whole cycles: **irregular** (too few to tell).
    6. **lco** when successive cycles differ by at most rtol: amplitude
       :math:`\\max_k |a_{k+1} - a_k| \\le \\mathrm{rtol}\\,\\bar a`, period
       :math:`\\max_k |P_{k+1} - P_k| \\le \\mathrm{rtol}\\,\\bar P`, and the features of
       criterion 3 of the whole cycles, :math:`D_1 \\le \\mathrm{rtol}`; and the trend over
       the window is within it too, :math:`|g| L \\le \\mathrm{rtol}`.
    7. **growing** / **decaying** (sign of g) when :math:`|g| L > \\mathrm{rtol}` and the cycle
       amplitudes follow the trend: no successive change against the sign of g larger than
       :math:`\\mathrm{rtol}\\,\\bar a`.
       The crossings of a fixed level drift as the envelope changes, so ``frequency_hz`` is
       then 1 / the least-squares slope of :math:`t_k` against k (the extremes of an
       exponentially varying oscillation are periodic).
    8. Otherwise **irregular** (beating, quasi-periodic or chaotic motion, or an LCO not yet
       settled to rtol without a monotone trend).

    amplitude, rms and mean are measured over the whole cycles (over the window when there
    are none).
    """
    tt, yy = _signal(t, y, output)
    rtol = _real("rtol", rtol, output)
    if not 0.0 < rtol < 1.0:
        raise ModelError(f"output {output!r}: rtol must be in (0, 1), got {rtol}")
    sf = _real("settle_fraction", settle_fraction, output)
    if not 0.0 <= sf < 1.0:
        raise ModelError(f"output {output!r}: settle_fraction must be in [0, 1), got {sf}")
    if floor is None:
        fl = FLOOR_REL * float(np.max(np.abs(yy)))
    else:
        fl = _real("floor", floor, output)
        if fl < 0:
            raise ModelError(f"output {output!r}: floor must be >= 0, got {fl}")
    if window is None:
        wa, wb = tt[0] + sf * (tt[-1] - tt[0]), float(tt[-1])
    else:
        try:
            wa, wb = window
        except (TypeError, ValueError):
            raise ModelError(f"output {output!r}: window must be a pair (t_start, t_end), got "
                             f"{window!r}") from None
        wa, wb = _real("window start", wa, output), _real("window end", wb, output)
        if not wb > wa:
            raise ModelError(f"output {output!r}: window ({wa}, {wb}) must have t_end > "
                             "t_start")
    i0 = int(np.searchsorted(tt, wa, side="left"))
    i1 = int(np.searchsorted(tt, wb, side="right"))
    if i1 - i0 < 3:
        raise ModelError(f"output {output!r}: the window [{wa}, {wb}] holds {i1 - i0} samples "
                         f"of the record [{tt[0]}, {tt[-1]}]; need at least 3")
    tw, yw = tt[i0:i1], yy[i0:i1]
    ta, tb = float(tw[0]), float(tw[-1])
    half_ptp = 0.5 * float(np.max(yw) - np.min(yw))

    def whole_window(status: str, reason: str) -> LCO:
        mean, rms = _mean_rms(tw, yw, ta, tb)
        return LCO(output, status, half_ptp, rms, mean, None, None, 0, ta, tb, reason)

    if half_ptp <= fl:
        return whole_window("steady", f"half peak-to-peak {half_ptp:.3g} <= floor {fl:.3g}")

    h = HYSTERESIS * half_ptp
    level = _mean_rms(tw, yw, ta, tb)[0]
    ups = _crossings(tw, yw - level, h)
    for _ in range(2):
        if ups.size < 2:
            break
        new = _mean_rms(tw, yw, float(ups[0]), float(ups[-1]))[0]
        if new == level:
            break
        level = new
        ups = _crossings(tw, yw - level, h)
    if ups.size < 2:
        return whole_window("irregular", f"no whole oscillation cycle in [{ta:.6g}, {tb:.6g}] "
                                         f"({ups.size} upward crossing of the mean)")

    # fundamental: m crossing cycles per period
    m = _fundamental(_cycle_features(tw, yw, ups, half_ptp), rtol)
    bounds = ups[::m]
    ncyc = bounds.size - 1  # >= 1: m <= half the crossing cycles
    t_start, t_end = float(bounds[0]), float(bounds[-1])
    mean, rms = _mean_rms(tw, yw, t_start, t_end)
    ext = [_extremes(tw, yw, float(bounds[k]), float(bounds[k + 1])) for k in range(ncyc)]
    amps = np.array([0.5 * (e[1] - e[3]) for e in ext])
    tk = np.array([0.5 * (e[0] + e[2]) for e in ext])
    periods = np.diff(bounds)
    amplitude = 0.5 * (max(e[1] for e in ext) - min(e[3] for e in ext))
    freq = ncyc / (t_end - t_start)
    growth = None
    if ncyc >= 2 and np.all(amps > 0):
        growth = float(np.polyfit(tk - tk.mean(), np.log(amps), 1)[0])

    def result(status: str, reason: str) -> LCO:
        return LCO(output, status, amplitude, rms, mean, freq, growth, ncyc, t_start, t_end,
                   reason)

    sub = f" (fundamental = {m} crossings of the mean)" if m > 1 else ""
    if ncyc < MIN_CYCLES or growth is None:  # growth is None only for 1 cycle
        return result("irregular", f"only {ncyc} whole cycles in the window; need "
                                   f"{MIN_CYCLES}{sub}")
    abar = float(amps.mean())
    da = float(np.max(np.abs(np.diff(amps)))) / abar
    dp = float(np.max(np.abs(np.diff(periods)))) / float(periods.mean())
    dshape = _lag_change(_cycle_features(tw, yw, bounds, half_ptp), 1)
    trend = abs(growth) * (t_end - t_start)
    values = (f"{ncyc} cycles{sub}: successive change of the amplitude {da:.3g}, period "
              f"{dp:.3g}, cycle features {dshape:.3g}; trend |g| L = {trend:.3g}; rtol "
              f"{rtol:.3g}")
    if max(da, dp, dshape, trend) <= rtol:
        return result("lco", "settled: " + values)
    steps = np.diff(amps) * math.copysign(1.0, growth)
    if trend > rtol and np.all(steps >= -rtol * abar):
        # the crossings of a fixed level drift with the envelope: period from the extremes
        k = np.arange(ncyc, dtype=float)
        freq = 1.0 / float(np.polyfit(k - k.mean(), tk, 1)[0])
        return result("growing" if growth > 0 else "decaying", "monotone trend: " + values)
    return result("irregular", "not settled, no monotone trend: " + values)


def lco_analysis(result: Any, outputs: Sequence[str] | None = None, **kw: Any
                 ) -> dict[str, LCO]:
    """:func:`analyze_lco` of the named outputs of a simulation result.

    Parameters
    ----------
    result : a :class:`~aeroservo.nonlinear.SimulationResult` (attributes ``t``, ``y``,
        ``output_names``, ``status``, ``status_time``; ``result[name]`` a column).
    outputs : names of the outputs to analyse (default all, in order).
    **kw : keyword arguments of :func:`analyze_lco` (window, settle_fraction, rtol, floor).

    Returns
    -------
    dict
        :class:`LCO` by output name. A diverged simulation gives status ``"diverged"`` for
        every output, with amplitude, rms and mean over the finite record and no frequency,
        growth rate or cycles. A simulation stopped by ``max_events`` is analysed over the
        record it reached (``reason`` says so).
    """
    for attr in ("t", "y", "output_names", "status"):
        if not hasattr(result, attr):
            raise ModelError(f"lco_analysis: expected a SimulationResult, got "
                             f"{type(result).__name__} (no attribute {attr!r})")
    unknown = set(kw) - {"window", "settle_fraction", "rtol", "floor"}
    if unknown:
        raise ModelError(f"lco_analysis: unknown keyword arguments {sorted(unknown)}; expected "
                         "window, settle_fraction, rtol, floor")
    if outputs is None:
        names = list(result.output_names)
    else:
        names = [outputs] if isinstance(outputs, str) else list(outputs)
    t = np.asarray(result.t, dtype=float)
    out: dict[str, LCO] = {}
    for name in names:
        y = np.asarray(result[name], dtype=float)
        if result.status == "diverged":
            ok = np.isfinite(y) & np.isfinite(t)
            if ok.sum() >= 2:
                tf, yf = t[ok], y[ok]
                mean, rms = _mean_rms(tf, yf, float(tf[0]), float(tf[-1]))
                amp = 0.5 * float(np.max(yf) - np.min(yf))
                span = (float(tf[0]), float(tf[-1]))
            else:
                mean = rms = amp = 0.0
                span = (float(t[0]), float(t[0])) if t.size else (0.0, 0.0)
            out[name] = LCO(name, "diverged", amp, rms, mean, None, None, 0, *span,
                            reason=f"simulation diverged at t = {result.status_time}")
            continue
        lco = analyze_lco(t, y, output=name, **kw)
        if result.status != "ok":
            lco = dataclasses.replace(lco, reason=f"{lco.reason}; simulation stopped "
                                      f"({result.status}) at t = {result.status_time}")
        out[name] = lco
    return out
