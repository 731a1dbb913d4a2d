"""A :class:`~aeroservo.analysis.harmonic.HarmonicPlant` from a state-space plant
(:class:`StateSpaceHarmonicPlant`): the frequency response of the disconnected plant of
Eq. (6) (the rational approximation of the aerodynamics, Eq. 7), between the elements'
inputs and their controlling signals.

For :math:`\\dot x = A x + B u`, :math:`y = C x + D u`, element ``j`` reading output
:math:`y_{o_j}` (minus the command output :math:`y_{c_j}` if it has one) and feeding input
:math:`u_{i_j}`:

.. math::

    H(\\omega) = C_s (i\\omega I - A)^{-1} B_e + D_{se}, \\qquad
    \\frac{dH}{d\\omega} = -i\\,C_s (i\\omega I - A)^{-2} B_e, \\qquad
    H_0 = D_{se} - C_s A^{-1} B_e,

with :math:`C_s` the rows :math:`C_{o_j} - C_{c_j}` and :math:`B_e` the columns
:math:`B_{i_j}`. The plant's other inputs are held at zero, so :math:`\\bar s = 0`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from aeroservo.ase.statespace import StateSpaceModel
from aeroservo.errors import ModelError
from aeroservo.nonlinear.elements import Element

__all__ = ["StateSpaceHarmonicPlant"]


@dataclass(frozen=True, eq=False)
class StateSpaceHarmonicPlant:
    """The disconnected state-space plant as a harmonic-balance plant.

    Parameters
    ----------
    plant : the disconnected plant (the element laws carry the actuator stiffness).
    elements : the elements closing it (their ``input``, ``output`` and ``command`` name
        plant signals; a command must be a plant output).
    outputs : other plant outputs to recover (default none).
    """

    plant: StateSpaceModel
    elements: tuple[Element, ...]
    outputs: tuple[str, ...] = ()
    _cs: np.ndarray = field(init=False, repr=False)
    _be: np.ndarray = field(init=False, repr=False)
    _dse: np.ndarray = field(init=False, repr=False)
    _co: np.ndarray = field(init=False, repr=False)
    _doe: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        p = self.plant
        if not isinstance(p, StateSpaceModel):
            raise ModelError(f"StateSpaceHarmonicPlant: plant must be a StateSpaceModel, got "
                             f"{type(p).__name__}")
        els = tuple(self.elements)
        if not els:
            raise ModelError("StateSpaceHarmonicPlant: at least one element is needed")
        outs = tuple(self.outputs)
        rows, cols = [], []
        for e in els:
            row = np.zeros(len(p.outputs))
            row[p.output_index(e.output)] += 1.0
            if e.command is not None:
                if e.command not in p.outputs:
                    raise ModelError(f"StateSpaceHarmonicPlant: element {e.label}: command "
                                     f"{e.command!r} is not an output of {p.name} (external "
                                     "commands are not part of a harmonic balance)")
                row[p.output_index(e.command)] -= 1.0
            rows.append(row)
            cols.append(p.input_index(e.input))
        sel = np.array(rows)
        oi = [p.output_index(o) for o in outs]
        object.__setattr__(self, "elements", els)
        object.__setattr__(self, "outputs", outs)
        object.__setattr__(self, "_cs", sel @ p.C)
        object.__setattr__(self, "_be", p.B[:, cols])
        object.__setattr__(self, "_dse", sel @ p.D[:, cols])
        object.__setattr__(self, "_co", p.C[oi].reshape(len(oi), p.n_states))
        object.__setattr__(self, "_doe", p.D[np.ix_(oi, cols)].reshape(len(oi), len(cols)))

    def _resolvent_b(self, omega: float) -> np.ndarray:
        w = float(omega)
        if not np.isfinite(w) or w <= 0.0:
            raise ModelError(f"{self.plant.name}: omega must be finite and > 0 rad/s, got {w}")
        n = self.plant.n_states
        return np.linalg.solve(1j * w * np.eye(n) - self.plant.A, self._be)

    def harmonic(self, omega: float) -> np.ndarray:
        """H(omega) = C_s (i omega I - A)^-1 B_e + D_se, complex (n, n)."""
        return self._cs @ self._resolvent_b(omega) + self._dse

    def harmonic_derivative(self, omega: float) -> np.ndarray:
        """dH/domega = -i C_s (i omega I - A)^-2 B_e."""
        x = self._resolvent_b(omega)
        n = self.plant.n_states
        x2 = np.linalg.solve(1j * float(omega) * np.eye(n) - self.plant.A, x)
        return -1j * (self._cs @ x2)

    def mean(self) -> tuple[np.ndarray, np.ndarray]:
        """(H0 = D_se - C_s A^-1 B_e, zeros): ModelError if A is singular."""
        x = self._static()
        return self._dse - self._cs @ x, np.zeros(len(self.elements))

    def output_harmonic(self, omega: float) -> np.ndarray:
        """G(omega) = C_o (i omega I - A)^-1 B_e + D_oe, complex (m, n)."""
        return self._co @ self._resolvent_b(omega) + self._doe

    def output_harmonic_derivative(self, omega: float) -> np.ndarray:
        """dG/domega = -i C_o (i omega I - A)^-2 B_e."""
        x = self._resolvent_b(omega)
        n = self.plant.n_states
        x2 = np.linalg.solve(1j * float(omega) * np.eye(n) - self.plant.A, x)
        return -1j * (self._co @ x2)

    def output_mean(self) -> tuple[np.ndarray, np.ndarray]:
        """(G0 = D_oe - C_o A^-1 B_e, zeros)."""
        return self._doe - self._co @ self._static(), np.zeros(len(self.outputs))

    def _static(self) -> np.ndarray:
        try:
            return np.linalg.solve(self.plant.A, self._be)
        except np.linalg.LinAlgError:
            raise ModelError(f"{self.plant.name}: A is singular, the static gain H0 of the "
                             "harmonic balance does not exist") from None

    # -- the state of a harmonic solution (for time simulations started on the cycle)
    def cycle_state(self, omega: float, forces_mean: Sequence[float] | np.ndarray,
                    forces_first: Sequence[complex] | np.ndarray, phase: float = 0.0
                    ) -> np.ndarray:
        """The plant state on the harmonic cycle at phase ``phase`` (rad):
        :math:`x = -A^{-1}B_e U_0 + \\operatorname{Re}[(i\\omega I - A)^{-1} B_e U_1
        e^{i\\,\\mathrm{phase}}]`, with the element forces' mean U_0 and first harmonic U_1
        (all states, the aerodynamic lag states included)."""
        u0 = np.asarray(forces_mean, dtype=float)
        u1 = np.asarray(forces_first, dtype=complex)
        x1 = self._resolvent_b(omega) @ u1
        return -(self._static() @ u0) + np.real(x1 * np.exp(1j * float(phase)))
