"""Bursts of oscillation about a slowly moving centre (:func:`oscillation_episodes`)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from aeroservo.errors import ModelError
from aeroservo.nonlinear.lco.cycles import (
    GAP_RATIO,
    _crossings,
    _extremes,
    _mean_rms,
    _real,
    _signal,
)
from aeroservo.nonlinear.lco.results import Episode


def _turning_points(y: np.ndarray, delta: float) -> list[int]:
    """Indices of the alternating extremes of y that are followed by a retreat >= delta."""
    tp: list[int] = []
    hi = lo = 0
    direction = 0
    vals = y.tolist()
    for i in range(1, len(vals)):
        v = vals[i]
        if direction == 0:
            if v > vals[hi]:
                hi = i
            if v < vals[lo]:
                lo = i
            if hi < i and vals[hi] - v >= delta:
                tp.append(hi)
                direction, lo = -1, i
            elif lo < i and v - vals[lo] >= delta:
                tp.append(lo)
                direction, hi = 1, i
        elif direction == 1:
            if v > vals[hi]:
                hi = i
            elif vals[hi] - v >= delta:
                tp.append(hi)
                direction, lo = -1, i
        else:
            if v < vals[lo]:
                lo = i
            elif v - vals[lo] >= delta:
                tp.append(lo)
                direction, hi = 1, i
    return tp


def _regular(durations: np.ndarray, lag: int) -> np.ndarray:
    """False where a cycle lasts more than GAP_RATIO times each of its neighbours at +-lag;
    without neighbours, True. A stretch without oscillation between two bursts makes one
    cycle much longer than both neighbours."""
    n = durations.size
    ok = np.ones(n, dtype=bool)
    for k in range(n):
        near = [durations[j] for j in (k - lag, k + lag) if 0 <= j < n]
        if near and durations[k] > GAP_RATIO * max(near):
            ok[k] = False
    return ok


def oscillation_episodes(
    t: Sequence[float] | np.ndarray,
    y: Sequence[float] | np.ndarray,
    *,
    output: str = "y",
    min_amplitude: float,
    min_cycles: int = 3,
) -> list[Episode]:
    """Intervals where a signal oscillates about a slowly moving centre.

    For slowly varying commands (a roll manoeuvre passing through a free-play zone) the
    oscillation rides on a moving centre. The centre line is built from the turning points of
    the signal (extremes followed by a retreat of at least ``min_amplitude``): it joins the
    midpoints (in time and value) of successive turning points, which lie on a linearly
    moving centre exactly. Cycles are the upward crossings of the centre line with a
    hysteresis of ``min_amplitude / 2`` (:mod:`aeroservo.nonlinear.lco`); a cycle's amplitude is
    half the peak-to-peak of ``y - centre`` over it. A cycle lasting more than twice as long
    as both its neighbours spans a stretch without oscillation (between two bursts) and does
    not count. An episode is a run of at least ``min_cycles`` successive counting cycles
    whose amplitudes exceed ``min_amplitude``.

    Parameters
    ----------
    t : sample times (s), finite and strictly increasing.
    y : samples, same length, finite.
    output : name of the signal, for the episodes and the messages.
    min_amplitude : amplitude (output units, > 0) above which a cycle is oscillating.
    min_cycles : fewest successive cycles of an episode (>= 1).

    Returns
    -------
    list of Episode
        In time order; amplitude = the largest cycle amplitude of the episode, center = the
        time average of y over it, frequency_hz = cycles / duration.
    """
    tt, yy = _signal(t, y, output)
    amin = _real("min_amplitude", min_amplitude, output)
    if not amin > 0:
        raise ModelError(f"output {output!r}: min_amplitude must be > 0, got {amin}")
    if isinstance(min_cycles, bool) or not isinstance(min_cycles, int | np.integer) \
            or min_cycles < 1:
        raise ModelError(f"output {output!r}: min_cycles must be an integer >= 1, got "
                         f"{min_cycles!r}")
    tp = np.array(_turning_points(yy, amin), dtype=int)
    if tp.size < 2:
        return []
    tm = 0.5 * (tt[tp[:-1]] + tt[tp[1:]])
    vm = 0.5 * (yy[tp[:-1]] + yy[tp[1:]])
    d = yy - np.interp(tt, tm, vm)
    ups = _crossings(tt, d, 0.5 * amin)
    if ups.size < 2:
        return []
    amps = np.array([0.5 * (e[1] - e[3]) for e in
                     (_extremes(tt, d, float(ups[k]), float(ups[k + 1]))
                      for k in range(ups.size - 1))])
    big = np.concatenate(([False], (amps > amin) & _regular(np.diff(ups), 1), [False]))
    edges = np.flatnonzero(np.diff(big.astype(int)))
    episodes = []
    for k0, k1 in zip(edges[::2], edges[1::2], strict=True):  # cycles k0 .. k1-1
        n = int(k1 - k0)
        if n < min_cycles:
            continue
        a, b = float(ups[k0]), float(ups[k1])
        center, _ = _mean_rms(tt, yy, a, b)
        episodes.append(Episode(output, a, b, float(amps[k0:k1].max()), n / (b - a), center,
                                n))
    return episodes
