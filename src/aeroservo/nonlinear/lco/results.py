"""Results of the LCO analysis: the classification of one output (:class:`LCO`) and one burst
of oscillation (:class:`Episode`)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class LCO:
    """Limit-cycle analysis of one output (see :func:`analyze_lco` for the criteria).

    Attributes
    ----------
    output : name of the output analysed.
    status : ``"lco"`` (settled periodic), ``"decaying"``, ``"growing"``, ``"steady"`` (no
        oscillation above the floor), ``"diverged"`` (the simulation diverged) or
        ``"irregular"`` (oscillating but not periodic, not settled and without a clear trend,
        or too few cycles to tell).
    amplitude : (max - min) / 2 over the whole cycles of the window (output units).
    rms : root mean square of ``y - mean`` over the whole cycles.
    mean : time average over the whole cycles.
    frequency_hz : fundamental frequency (Hz), ``cycles / (t_end - t_start)`` (from the
        extremes' times for a growing or decaying oscillation); None when no whole cycle was
        found.
    growth_rate : d ln(cycle amplitude) / dt (1/s), least-squares fit over the cycles; about 0
        for an LCO; None with fewer than 2 cycles.
    cycles : whole fundamental cycles analysed.
    t_start, t_end : span actually analysed (s): the whole cycles, or the window when there
        are none.
    reason : a short explanation of the status (criteria values).
    """

    output: str
    status: str
    amplitude: float
    rms: float
    mean: float
    frequency_hz: float | None
    growth_rate: float | None
    cycles: int
    t_start: float
    t_end: float
    reason: str = ""

    @property
    def settled(self) -> bool:
        """True for a settled limit cycle (``status == "lco"``)."""
        return self.status == "lco"


@dataclass(frozen=True)
class Episode:
    """One burst of oscillation found by :func:`oscillation_episodes`.

    Attributes
    ----------
    output : name of the signal.
    t_start, t_end : first and last cycle boundary of the episode (s).
    amplitude : largest cycle amplitude (half peak-to-peak about the moving centre).
    frequency_hz : cycles / (t_end - t_start).
    center : time average of the signal over the episode.
    cycles : cycles in the episode.
    """

    output: str
    t_start: float
    t_end: float
    amplitude: float
    frequency_hz: float
    center: float
    cycles: int
