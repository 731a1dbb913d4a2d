"""Result types of :func:`aeroservo.nonlinear.simulate`: the switching events, the work
statistics and the time history."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from aeroservo.errors import ModelError

__all__ = ["Event", "SimulationResult", "SimulationStats"]


class Event(NamedTuple):
    """One switch: ``element`` (index into ``elements``) went from region ``from_region`` to
    ``to_region`` at ``time`` (s). (A named tuple: a long LCO run has tens of thousands of
    switches, and these build ten times faster than frozen dataclasses.)"""

    time: float
    element: int
    from_region: int
    to_region: int


@dataclass(frozen=True)
class SimulationStats:
    """Work done by :func:`~aeroservo.nonlinear.simulate`.

    Attributes
    ----------
    steps : propagation steps (intervals between switches, input breakpoints and the
        detection windows).
    events : switches.
    eigendecompositions : distinct region matrices diagonalized (regions that differ only in
        their constant forcing, such as a free play's two contact sides, share one).
    dense_regions : regions propagated with the dense matrix exponential (ill-conditioned
        eigenvectors).
    evaluations : point evaluations of the exact solution in switch refinement.
    """

    steps: int
    events: int
    eigendecompositions: int
    dense_regions: int
    evaluations: int


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Time history of :func:`~aeroservo.nonlinear.simulate`.

    Attributes
    ----------
    t : output times reached (s); all the requested times when ``status == "ok"``.
    y : outputs, ``len(t) x len(output_names)``; ``result["name"]`` is one column.
    output_names : names of the columns of ``y``.
    x : states ``len(t) x n`` (None unless ``return_states=True``).
    state_names : names of the states.
    forces : element forces u_e = f_e(s_e), ``len(t) x len(elements)``.
    regions : region of each element at each output time (at a switch instant: the region
        before the switch).
    events : the switches, in time order.
    stats : :class:`SimulationStats`.
    status : ``"ok"``, ``"diverged"`` (|x| exceeded ``max_state``) or ``"max_events"``.
    status_time : time of the divergence or of the last event allowed (None when ok).
    elements : the elements simulated.
    """

    t: np.ndarray
    y: np.ndarray
    output_names: tuple[str, ...]
    x: np.ndarray | None
    state_names: tuple[str, ...]
    forces: np.ndarray
    regions: np.ndarray
    events: tuple[Event, ...]
    stats: SimulationStats
    status: str
    status_time: float | None
    elements: tuple[Any, ...]

    def __getitem__(self, name: str) -> np.ndarray:
        """The output ``name``, or the force of the element feeding plant input ``name``
        (e.g. ``result["M_aileron_right"]``, the free-play hinge moment; see
        :meth:`element_force`)."""
        if name in self.output_names:
            return self.y[:, self.output_names.index(name)]
        if name in self.force_names:
            return self.element_force(name)
        raise ModelError(f"simulation result: no output named {name!r} "
                         f"(known: {list(self.output_names)}; element forces: "
                         f"{list(self.force_names)})")

    @property
    def force_names(self) -> tuple[str, ...]:
        """Names of the element-force signals: the plant input each element feeds (an input
        fed by several elements is not named: use :attr:`forces`)."""
        inputs = [el.input for el in self.elements]
        return tuple(n for n in inputs if inputs.count(n) == 1)

    def element_force(self, name: str) -> np.ndarray:
        """The force u_e = f_e(s_e) of the element feeding plant input ``name`` at the output
        times (plant-input units, e.g. N m for a hinge moment), from :attr:`forces`."""
        names = [el.input for el in self.elements]
        if names.count(name) != 1:
            raise ModelError(f"simulation result: no single element feeds {name!r} (element "
                             f"inputs: {names})")
        return self.forces[:, names.index(name)]

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def message(self) -> str:
        """One line saying how the simulation ended: every output time reached, stopped at
        its switch limit (``max_events``) or diverged (``max_state``), with the time."""
        end = float(self.t[-1]) if self.t.size else float("nan")
        if self.status == "ok":
            return f"completed: {end:g} s simulated, {len(self.events)} switches"
        at = "" if self.status_time is None else f" at t = {self.status_time:g} s"
        if self.status == "max_events":
            return (f"stopped at its switch limit (max_events) at switch {len(self.events)}"
                    f"{at}; outputs up to {end:g} s")
        if self.status == "diverged":
            return f"diverged (state beyond max_state){at}; outputs up to {end:g} s"
        return f"{self.status}{at}; outputs up to {end:g} s"
