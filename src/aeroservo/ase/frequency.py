r"""Linear systems in the frequency domain with named signals, and steady states with rigid-body
rates.

A :class:`FrequencyModel` is a complex frequency response :math:`G(\omega)` (outputs per unit
input, :math:`Y_1 = G(\omega)\,U_1` for :math:`u = \mathrm{Re}(U_1 e^{i\omega t})`) with its
derivative :math:`dG/d\omega`, named inputs and outputs, and the operations the plants of an
aircraft need: selection of signals, static output feedback (an actuator connected by its
spring) and linear maps of inputs and outputs (the symmetric + antisymmetric assembly of
Eq. 9, :func:`aeroservo.ase.asymmetric.asymmetric_response`). Sources: a state-space model
(:func:`state_space_response`, :math:`G = C(i\omega I - A)^{-1}B + D`) or the tabulated
generalized aerodynamic forces (:mod:`aeroservo.ase.gaf_plant`, Eq. 6 in the frequency
domain).

Steady state with rigid-body rates (:func:`steady_gain`). A free aircraft has no static gain
in the ordinary sense: a constant rolling moment gives a steady roll *rate*, so the roll angle
grows without bound while the elastic deformations, the hinge rotations and the roll rate
itself settle. For :math:`\dot x = A x + B u` with a constant u the steady motion is

.. math::

    x(t) = x_0 + x_1 t, \qquad A x_1 = 0, \qquad A x_0 + B u = x_1 ,

(substituting gives :math:`\dot x = x_1 = A x_0 + B u + A x_1 t`): the states move at constant
rates :math:`x_1` along the null space :math:`\mathcal N(A)` (the rigid-body displacements
without aerodynamic stiffness: surge, plunge, sway, roll; the integrator of a controller
whose error is zero) and :math:`x_0` is fixed up to :math:`\mathcal N(A)` (the arbitrary
rigid position), which the gauge :math:`N^T x_0 = 0` removes. With an orthonormal basis N of
:math:`\mathcal N(A)` and :math:`x_1 = N\rho`,

.. math::

    \begin{bmatrix} A & -N \\ N^T & 0 \end{bmatrix}
    \begin{Bmatrix} x_0 \\ \rho \end{Bmatrix} =
    \begin{Bmatrix} -B u \\ 0 \end{Bmatrix},

or, better conditioned and with the rigid-body modes' small numerical stiffness taken as
zero, in the real Schur form of A with the neutral roots first (:func:`steady_gain`). An
output y = C x + D u is steady when :math:`C x_1 = 0` (hinge rotations, deformations,
rates); its steady value is :math:`C x_0 + D u`. This is the limit :math:`\omega \to 0` of
the frequency response for such outputs, and the time average of the response over a cycle
of a periodic motion about a constant input (when the other roots of A are stable).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from aeroservo.ase.statespace import StateSpaceModel
from aeroservo.errors import ModelError

__all__ = ["FrequencyModel", "state_space_response", "steady_gain", "steady_state"]

#: omega -> (G(omega), dG/domega), complex (n_outputs, n_inputs) each
Evaluator = Callable[[float], tuple[np.ndarray, np.ndarray]]


def _omega(owner: str, omega: object) -> float:
    try:
        w = float(omega)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ModelError(f"{owner}: omega must be a real number (rad/s), got {omega!r}"
                         ) from None
    if not math.isfinite(w) or w <= 0.0:
        raise ModelError(f"{owner}: omega must be a finite frequency > 0 (rad/s), got {omega!r}")
    return w


def _index(names: tuple[str, ...], name: str, what: str, owner: str) -> int:
    try:
        return names.index(name)
    except ValueError:
        raise ModelError(f"{owner}: no {what} named {name!r} (known: {list(names)})") from None


@dataclass(frozen=True, eq=False)
class FrequencyModel:
    """A linear system's frequency response with named signals.

    Attributes
    ----------
    inputs, outputs : signal names (columns and rows of the response).
    evaluate : ``omega -> (G, dG/domega)``, complex ``(len(outputs), len(inputs))`` arrays
        at the circular frequency omega > 0 (rad/s).
    name : for messages.
    info : flight condition and provenance.
    """

    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    evaluate: Evaluator
    name: str = "frequency model"
    info: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        for what in ("inputs", "outputs"):
            names = tuple(str(v) for v in getattr(self, what))
            if len(set(names)) != len(names):
                dup = sorted({x for x in names if names.count(x) > 1})
                raise ModelError(f"{self.name}: duplicate {what[:-1]} names {dup}")
            object.__setattr__(self, what, names)

    def input_index(self, name: str) -> int:
        return _index(self.inputs, name, "input", self.name)

    def output_index(self, name: str) -> int:
        return _index(self.outputs, name, "output", self.name)

    def response(self, omega: float) -> np.ndarray:
        """G(omega), complex (n_outputs, n_inputs): Y1 = G U1."""
        return self.evaluate(_omega(self.name, omega))[0]

    def derivative(self, omega: float) -> np.ndarray:
        """dG/domega (per rad/s), complex (n_outputs, n_inputs)."""
        return self.evaluate(_omega(self.name, omega))[1]

    def select(self, *, inputs: Sequence[str] | None = None,
               outputs: Sequence[str] | None = None) -> FrequencyModel:
        """The response from some inputs to some outputs."""
        ii = [self.input_index(n) for n in (self.inputs if inputs is None else inputs)]
        oo = [self.output_index(n) for n in (self.outputs if outputs is None else outputs)]
        ev = self.evaluate

        def evaluate(omega: float) -> tuple[np.ndarray, np.ndarray]:
            g, dg = ev(omega)
            return g[np.ix_(oo, ii)], dg[np.ix_(oo, ii)]

        return FrequencyModel(tuple(self.inputs[i] for i in ii),
                              tuple(self.outputs[i] for i in oo), evaluate, self.name,
                              dict(self.info))

    def feedback(self, gains: Mapping[tuple[str, str], float], *, name: str | None = None
                 ) -> FrequencyModel:
        """Static output feedback ``u_i = sum K_ij y_j`` (+ the external input), given as
        ``{(input, output): gain}``, as :meth:`StateSpaceModel.feedback`:
        :math:`G_{cl} = (I - G K)^{-1} G`, :math:`dG_{cl} = (I - GK)^{-1}\\,dG\\,(I + K G_{cl})`.
        All inputs and outputs are kept."""
        k = np.zeros((len(self.inputs), len(self.outputs)))
        for (inp, out), g in gains.items():
            k[self.input_index(inp), self.output_index(out)] += float(g)
        ev = self.evaluate
        owner = name or f"{self.name} closed"
        eye = np.eye(len(self.outputs))

        def evaluate(omega: float) -> tuple[np.ndarray, np.ndarray]:
            g, dg = ev(omega)
            try:
                lu = scipy.linalg.lu_factor(eye - g @ k)
            except (np.linalg.LinAlgError, ValueError):
                raise ModelError(f"{owner}: I - G K is singular at {omega:g} rad/s") from None
            gc = scipy.linalg.lu_solve(lu, g)
            dgc = scipy.linalg.lu_solve(lu, dg @ (np.eye(k.shape[0]) + k @ gc))
            return gc, dgc

        return FrequencyModel(self.inputs, self.outputs, evaluate, owner, dict(self.info))

    def mapped(self, inputs: Sequence[str], outputs: Sequence[str], weights: np.ndarray,
               combination: np.ndarray, *, name: str | None = None) -> FrequencyModel:
        """New signals by linear maps: inputs u = W v (``weights``, ``(n_inputs, len(inputs))``)
        and outputs z = K y (``combination``, ``(len(outputs), n_outputs)``): K G W."""
        return combined([(self, np.asarray(weights, float), np.asarray(combination, float))],
                        inputs, outputs, name=name or self.name, info=dict(self.info))


def combined(parts: Sequence[tuple[FrequencyModel, np.ndarray, np.ndarray]],
             inputs: Sequence[str], outputs: Sequence[str], *, name: str,
             info: dict | None = None) -> FrequencyModel:
    """The sum :math:`\\sum_h K_h G_h W_h` of responses with input weights :math:`W_h` and
    output combinations :math:`K_h` (e.g. Eq. 9)."""
    for model, w, kk in parts:
        if w.shape != (len(model.inputs), len(inputs)) or kk.shape != (len(outputs),
                                                                        len(model.outputs)):
            raise ModelError(f"{name}: maps of shapes {w.shape}, {kk.shape} do not fit "
                             f"{model.name!r} ({len(model.outputs)} x {len(model.inputs)})")

    def evaluate(omega: float) -> tuple[np.ndarray, np.ndarray]:
        g = np.zeros((len(outputs), len(inputs)), complex)
        dg = np.zeros_like(g)
        for model, w, kk in parts:
            gh, dgh = model.evaluate(omega)
            g += kk @ gh @ w
            dg += kk @ dgh @ w
        return g, dg

    return FrequencyModel(tuple(inputs), tuple(outputs), evaluate, name, dict(info or {}))


def state_space_response(system: StateSpaceModel) -> FrequencyModel:
    """The frequency response of a state-space model,
    :math:`G(\\omega) = C (i\\omega I - A)^{-1} B + D`,
    :math:`dG/d\\omega = -i\\,C (i\\omega I - A)^{-2} B`."""
    if not isinstance(system, StateSpaceModel):
        raise ModelError(f"state_space_response: expected a StateSpaceModel, got "
                         f"{type(system).__name__}")
    a, b, c, d = system.A, system.B, system.C, system.D
    n = a.shape[0]
    eye = np.eye(n)

    def evaluate(omega: float) -> tuple[np.ndarray, np.ndarray]:
        if n == 0:
            return d.astype(complex), np.zeros(d.shape, complex)
        try:
            lu = scipy.linalg.lu_factor(1j * omega * eye - a)
        except (np.linalg.LinAlgError, ValueError):
            raise ModelError(f"{system.name}: i omega I - A is singular at {omega:g} rad/s "
                             "(a root on the imaginary axis)") from None
        x = scipy.linalg.lu_solve(lu, b)
        return c @ x + d, -1j * (c @ scipy.linalg.lu_solve(lu, x))

    return FrequencyModel(system.inputs, system.outputs, evaluate, system.name,
                          dict(system.info))


def _schur_steady(system: StateSpaceModel, a: np.ndarray, b: np.ndarray, neutral: float
                  ) -> tuple[np.ndarray, int, np.ndarray, np.ndarray]:
    """(Z, n1, z2, rate): Schur basis with the n1 neutral roots first, the settled fast
    coordinates and the neutral rates per column of b (see :func:`steady_gain`)."""
    lim = float(neutral)
    t, z, n1 = scipy.linalg.schur(a, output="real",
                                  sort=lambda re, im: math.hypot(re, im) <= lim)
    bz = z.T @ b
    try:
        z2 = -np.linalg.solve(t[n1:, n1:], bz[n1:])
    except np.linalg.LinAlgError:
        raise ModelError(f"{system.name}: singular fast dynamics (no steady state)") from None
    return z, n1, z2, t[:n1, n1:] @ z2 + bz[:n1]


def steady_state(system: StateSpaceModel, inputs: Mapping[str, float], *,
                 neutral: float = 1e-3) -> np.ndarray:
    """The state of the steady motion under constant ``inputs`` (name -> value) at t = 0,
    the neutral coordinates (rigid positions) at 0 (:func:`steady_gain`): :math:`Z_2 z_2`."""
    names = list(inputs)
    b = np.asarray(system.B, float)[:, [system.input_index(u) for u in names]]
    if system.n_states == 0:
        return np.zeros(0)
    z, n1, z2, _ = _schur_steady(system, np.asarray(system.A, float), b, neutral)
    return z[:, n1:] @ z2 @ np.array([float(inputs[u]) for u in names])


#: largest drift of a steady output per second, relative to its scale (:func:`steady_gain`):
#: on the built-in UAV's finer mesh the open-loop step's neutral roots (six within 1e-4 1/s:
#: rigid-body roots and slow flight-mechanics roots) leave the aileron deformations a drift
#: of 1.3e-6 per second, 1.3e-4 over a 100-s run
GROWTH_TOLERANCE = 1e-5


def steady_gain(system: StateSpaceModel, *, inputs: Sequence[str], outputs: Sequence[str],
                neutral: float = 1e-3) -> np.ndarray:
    """The steady outputs per unit constant input, rigid-body rates allowed (module notes).

    The roots of A with :math:`|\\lambda| \\le` ``neutral`` (1/s) are taken as neutral:
    the rigid-body modes (whose numerical stiffness leaves roots of about 1e-4 1/s) and any
    motion slower than that (time constants above 1000 s by default, beyond any simulated
    maneuver). With the real Schur form :math:`A = Z T Z^T` ordered neutral roots first,
    :math:`z = Z^T x`, the fast part settles at :math:`z_2 = -T_{22}^{-1} b_2 u` and the
    neutral part moves at the constant rate :math:`\\dot z_1 = T_{12} z_2 + b_1 u`
    (:math:`T_{11}` taken as 0, its position arbitrary: 0).

    Parameters
    ----------
    system : the linear system.
    inputs, outputs : the constant inputs and the outputs (names).
    neutral : largest modulus of a neutral root (1/s).

    Returns
    -------
    ndarray
        Real ``(len(outputs), len(inputs))``: the steady value :math:`C Z_2 z_2 + D u` of
        each output per unit of each input.

    Raises
    ------
    ModelError
        When an output grows with time (:math:`C Z_1 \\dot z_1 \\neq 0`, by more than
        :data:`GROWTH_TOLERANCE` of its scale per second: a rigid-body
        displacement such as a roll angle, or a signal driven by an integrator that no
        feedback holds, e.g. a PI controller acting on a disconnected actuator).
    """
    ii = [system.input_index(u) for u in inputs]
    oo = [system.output_index(y) for y in outputs]
    a = np.asarray(system.A, float)
    b = np.asarray(system.B, float)[:, ii]
    c = np.asarray(system.C, float)[oo]
    d = np.asarray(system.D, float)[np.ix_(oo, ii)]
    n = a.shape[0]
    if n == 0:
        return d.copy()
    z, n1, z2, rate = _schur_steady(system, a, b, neutral)
    y = c @ z[:, n1:] @ z2 + d
    growth = c @ z[:, :n1] @ rate
    # per output: relative to its largest steady value or state contribution over the inputs
    scale = np.max(np.abs(y) + np.abs(c) @ np.abs(z[:, n1:] @ z2), axis=1, keepdims=True)
    # a drift slower than GROWTH_TOLERANCE of the output's scale per second (0.1 % over a
    # 100-s maneuver) is the neutral roots' numerical residue, not a growing signal
    bad = np.abs(growth) > GROWTH_TOLERANCE * scale + 1e-300
    if not np.all(np.isfinite(y)):
        raise ModelError(f"{system.name}: no finite steady state for constant {list(inputs)}")
    if np.any(bad):
        i = int(np.argwhere(bad)[0][0])
        raise ModelError(f"{system.name}: output {outputs[i]!r} grows steadily under constant "
                         f"{list(inputs)} (a rigid-body displacement, or an integrator that no "
                         "feedback holds); it has no steady value")
    return y
