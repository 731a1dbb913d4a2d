"""What an engine records per case: a fixed set of named scalars (:class:`Quantity`), and the
integer codes of the statuses (stored as flags, CF style, since netCDF3 has no strings)."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["CASE_STATUS", "CASE_STATUSES", "HARMONIC_STATUSES", "LCO_STATUSES", "PENDING",
           "SIMULATION_STATUSES", "Quantity", "status_code"]

#: statuses of :func:`aeroservo.nonlinear.lco.analyze_lco`, in code order (0, 1, ...)
LCO_STATUSES = ("lco", "decaying", "growing", "steady", "diverged", "irregular")
#: statuses of :class:`aeroservo.nonlinear.SimulationResult`, in code order
SIMULATION_STATUSES = ("ok", "diverged", "max_events")
#: how a case of a map ended: its engines ran ("ok"), or one raised an exception ("error":
#: every other quantity of the case is then NaN / PENDING, the message is in the map's
#: ``errors.json``)
CASE_STATUSES = ("ok", "error")
#: statuses of a case of the harmonic-balance engine
#: (:class:`~aeroservo.studies.lco_map.harmonic_engine.HarmonicBalanceEngine`), in code order:
#: a stable cycle found; only unstable ones; no start converged; the balance could not be
#: evaluated at the point (or, with K > 1 harmonics, no one-harmonic cycle carried over)
HARMONIC_STATUSES = ("stable-lco", "unstable-only", "no-lco", "failed")
#: the code of a case not computed yet (in the zarr store while a sweep runs)
PENDING = -1


def status_code(status: str, statuses: tuple[str, ...]) -> int:
    """The code of ``status`` in ``statuses`` (ValueError for an unknown one: a new status
    must be added to the table, never stored as another)."""
    try:
        return statuses.index(status)
    except ValueError:
        raise ValueError(f"unknown status {status!r} (known: {list(statuses)})") from None


@dataclass(frozen=True)
class Quantity:
    """One recorded scalar of a case.

    Attributes
    ----------
    name : variable name in the dataset (e.g. ``"beta_amplitude"``).
    unit : its unit (``"1"`` for counts, ``""`` for status codes).
    dtype : ``"float64"``, ``"int32"`` or ``"int8"`` (netCDF3 types).
    description : the dataset's ``long_name``.
    statuses : for a status code: the meanings of codes 0, 1, ... (``flag_meanings``).
    """

    name: str
    unit: str
    dtype: str
    description: str
    statuses: tuple[str, ...] = ()

    @property
    def fill(self) -> float | int:
        """The value of a case not computed yet."""
        return float("nan") if self.dtype == "float64" else PENDING


#: the quantity every map records first, whatever its engines (:data:`CASE_STATUSES`)
CASE_STATUS = Quantity("case_status", "", "int8", "how the case ended: ok, or error (an "
                       "exception in an engine; its message is in errors.json)", CASE_STATUSES)
