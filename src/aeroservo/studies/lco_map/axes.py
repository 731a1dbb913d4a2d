"""The axes of an LCO map: which inputs of a case may be swept (:class:`AxisRule`, with the
unit and bounds of each) and the values of one sweep (:class:`Axis`), read from a
``[map.axes]`` entry ``name = {start = ..., stop = ..., num = ...}`` or
``name = {values = [...]}``."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from aeroservo.errors import ModelError

__all__ = ["MAX_AXIS_VALUES", "MAX_CASES", "Axis", "AxisRule", "axis_values"]

#: most values of one axis
MAX_AXIS_VALUES = 100_000
#: most cases (grid points) of one map
MAX_CASES = 1_000_000


@dataclass(frozen=True)
class AxisRule:
    """An input that a map may sweep: its name (as written in ``[map.axes]``), SI or
    labelled unit, bounds and what it is.

    Attributes
    ----------
    name : the axis name, e.g. ``"speed_ratio"`` or ``"flight.speed"``.
    unit : unit of the values (``"-"`` for ratios).
    minimum, maximum : inclusive bounds (None: unbounded on that side).
    positive : values must be > 0.
    nonzero : values must not be 0.
    description : one line for messages and the dataset's ``long_name``.
    """

    name: str
    unit: str
    minimum: float | None = None
    maximum: float | None = None
    positive: bool = False
    nonzero: bool = False
    description: str = ""

    def check(self, value: float) -> str | None:
        """None when ``value`` is allowed, else what is wrong with it."""
        if not math.isfinite(value):
            return f"must be finite, got {value}"
        if self.positive and value <= 0.0:
            return f"must be positive ({self.unit}), got {value:g}"
        if self.nonzero and value == 0.0:
            return "must not be 0"
        if self.minimum is not None and value < self.minimum:
            return f"must be >= {self.minimum:g} {self.unit}, got {value:g}"
        if self.maximum is not None and value > self.maximum:
            return f"must be <= {self.maximum:g} {self.unit}, got {value:g}"
        return None

    @property
    def dim(self) -> str:
        """The dataset dimension of this axis (dots replaced by underscores)."""
        return self.name.replace(".", "_")


@dataclass(frozen=True)
class Axis:
    """One swept input: the rule it obeys and its values, in the given order."""

    rule: AxisRule
    values: tuple[float, ...]

    def __post_init__(self) -> None:
        if not self.values:
            raise ModelError(f"axis {self.rule.name!r}: no values (an empty range)")
        if len(self.values) > MAX_AXIS_VALUES:
            raise ModelError(f"axis {self.rule.name!r}: {len(self.values)} values; the limit "
                             f"is {MAX_AXIS_VALUES}")
        for v in self.values:
            why = self.rule.check(v)
            if why is not None:
                raise ModelError(f"axis {self.rule.name!r}: {why}")
        if len(set(self.values)) != len(self.values):
            raise ModelError(f"axis {self.rule.name!r}: repeated value in "
                             f"{list(self.values)[:10]}")

    @property
    def name(self) -> str:
        return self.rule.name

    @property
    def dim(self) -> str:
        return self.rule.dim

    def __len__(self) -> int:
        return len(self.values)


def axis_values(start: float, stop: float, num: int) -> tuple[float, ...]:
    """``num`` evenly spaced values from ``start`` to ``stop`` inclusive
    (:func:`numpy.linspace`; ``num = 1`` gives ``start``, which must then equal ``stop``)."""
    if num < 1:
        raise ModelError(f"num: expected at least 1 value, got {num} (an empty range)")
    if num == 1 and start != stop:
        raise ModelError(f"num = 1 with start {start:g} != stop {stop:g}: give num >= 2 or "
                         "start = stop")
    if num >= 2 and start == stop:
        raise ModelError(f"start = stop = {start:g} with num = {num}: an empty range "
                         "(repeated values)")
    return tuple(float(v) for v in np.linspace(start, stop, num))
