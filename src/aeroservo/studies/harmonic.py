r"""The linear part of a maneuver scenario in the frequency domain, seen by its free-play
elements: a :class:`~aeroservo.analysis.harmonic.HarmonicPlant` of an aircraft.

A scenario (:mod:`aeroservo.studies.scenarios`) simulates a loop: the asymmetric plant (Eq. 9,
the roll actuator disconnected, the other actuators connected), the third-order actuators,
for the closed-loop cases the reference model and the PI roll-rate controller, and the
free-play elements :math:`M_j = f_j(\delta_{s_j})` on the spring deformations
:math:`\delta_{s_j} = \delta_{a_j} - \delta_{c_j}` (Eq. 8) about the trimmed state (Eq. 11).
Harmonic balance needs the map from the element forces u to the controlling signals s.

Loop assembly (:class:`LoopHarmonicPlant`). The scenario's own loop builder is applied to a
*stub* plant: a plant without states whose outputs are new inputs ``y__<output>`` and whose
inputs are passed to new outputs ``u__<input>``. The result R is the state-space rest of the
loop (actuators, controller, reference model, the mixing and Eq. 8) with the plant cut out;
with the plant's frequency response :math:`P(\omega)` from the plant inputs u_p to the
plant outputs v the loop closes as a linear fractional transformation,

.. math::

    u_p = R_{uw} w + R_{uv} v,\quad v = P u_p \;\Rightarrow\;
    H(\omega) = R_{zw} + R_{zv} P (I - R_{uv} P)^{-1} R_{uw},

with w the element forces and z the controlling signals (or any other loop output). The
plant is either the tabulated-GAF plant (:class:`TabulatedAero`, Eq. 6 in the frequency domain,
:meth:`~aeroservo.ase.plants.AircraftPlants.asymmetric_response`) or the scenario's own
rational-approximation plant (:class:`RationalAero`, its exact frequency response, so that
:math:`H = C (i\omega I - A)^{-1} B + D` of the simulated linear loop). The derivative
:math:`dH/d\omega` follows from those of R and P by the product rule.

Mean part. With constant inputs (the step commands of the scenarios; the trim is in the
elements' laws, Eq. 11, so the deviation inputs are the commands alone) the steady state of
the loop has constant rigid-body rates (the roll rate of a rolling moment, the plunge rate of
a lift increment) and constant elastic deformations, hinge rotations and controller signals
(the PI integrator holds the roll rate at the reference). :math:`H_0` and
:math:`\bar s` are the steady gains (:func:`~aeroservo.ase.frequency.steady_gain`) of the
same loop built around the plant's steady model: for :class:`RationalAero` the simulated loop
itself, for :class:`TabulatedAero` the quasi-steady plant
(:meth:`~aeroservo.ase.plants.AircraftPlants.quasi_steady`), whose aerodynamics
:math:`Q(0) + p\,Q_I'(0)` are the k -> 0 limit of the interpolated GAFs
(:mod:`aeroservo.ase.gaf_plant`): the steady response with rates depends on nothing else.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from aeroservo.ase.frequency import (
    FrequencyModel,
    state_space_response,
    steady_gain,
    steady_state,
)
from aeroservo.ase.gaf_plant import GafInterpolation
from aeroservo.ase.statespace import StateSpaceModel
from aeroservo.errors import ExtrapolationWarning, ModelError
from aeroservo.nonlinear.elements import Element, FreePlay, PiecewiseLinear

__all__ = ["LoopHarmonicPlant", "RationalAero", "TabulatedAero", "connected", "cycle_state",
           "loop_harmonic_plant", "scenario_harmonic_plant", "spring_gains"]

_Y, _U = "y__", "u__"


def _stub(plant_inputs: Sequence[str], plant_outputs: Sequence[str]) -> StateSpaceModel:
    """A plant without states: outputs ``<y>`` = inputs ``y__<y>``, outputs ``u__<u>`` =
    inputs ``<u>``."""
    m, p = len(plant_inputs), len(plant_outputs)
    d = np.zeros((p + m, m + p))
    d[:p, m:] = np.eye(p)
    d[p:, :m] = np.eye(m)
    return StateSpaceModel(np.zeros((0, 0)), np.zeros((0, m + p)), np.zeros((p + m, 0)), d,
                           (), [*plant_inputs, *(_Y + y for y in plant_outputs)],
                           [*plant_outputs, *(_U + u for u in plant_inputs)], name="plant")


def _signal_rows(system: StateSpaceModel, elements: Sequence, names: Sequence[str]
                 ) -> np.ndarray:
    """Rows selecting s_j = output_j - command_j (elements) and then the named outputs."""
    rows = []
    for e in elements:
        r = np.zeros(len(system.outputs))
        r[system.output_index(e.output)] = 1.0
        if e.command is not None:
            r[system.output_index(e.command)] -= 1.0
        rows.append(r)
    for y in names:
        r = np.zeros(len(system.outputs))
        r[system.output_index(y)] = 1.0
        rows.append(r)
    return np.array(rows).reshape(len(rows), len(system.outputs))


@dataclass(frozen=True, eq=False)
class LoopHarmonicPlant:
    """A linear loop around a frequency-domain plant, seen by its elements (module notes);
    implements :class:`~aeroservo.analysis.harmonic.HarmonicPlant`.

    Attributes
    ----------
    elements : the elements (rows/columns of :meth:`harmonic`).
    outputs : other recovered loop outputs (rows of :meth:`output_harmonic`).
    rest : R, the loop with the plant cut out (state space).
    plant : P, the plant's frequency response (inputs the plant inputs R drives, outputs
        the plant outputs R reads).
    mean_gain : steady gains of the loop (rows: the elements' s, then ``outputs``; columns:
        the element inputs, then the constant loop inputs).
    constants : the constant loop inputs (name -> value).
    info : provenance (speed, scenario, aerodynamics).
    """

    elements: tuple
    outputs: tuple[str, ...]
    rest: StateSpaceModel
    plant: FrequencyModel
    mean_gain: np.ndarray
    constants: Mapping[str, float]
    info: dict = field(default_factory=dict)
    steady_loop: StateSpaceModel | None = None  #: the loop around the steady plant

    def __post_init__(self) -> None:
        r = self.rest
        n = len(self.elements)
        p_in, p_out = self.plant.inputs, self.plant.outputs
        cols = [r.input_index(e.input) for e in self.elements] + [
            r.input_index(_Y + y) for y in p_out]
        sel = _signal_rows(r, self.elements, self.outputs)
        u_rows = np.array([np.eye(len(r.outputs))[r.output_index(_U + u)] for u in p_in]
                          ).reshape(len(p_in), len(r.outputs))
        c = np.vstack([sel @ r.C, u_rows @ r.C])
        d = np.vstack([sel @ r.D, u_rows @ r.D])[:, cols]
        object.__setattr__(self, "_abcd", (r.A, r.B[:, cols], c, d, n + len(self.outputs), n))

    # -- the LFT -------------------------------------------------------------------------
    def _closed(self, omega: float) -> tuple[np.ndarray, np.ndarray]:
        """(T, dT/domega): the loop's response from the element forces to the element signals
        and the outputs, complex ``(n + m, n)``."""
        a, b, c, d, nz, nw = self._abcd
        ns = a.shape[0]
        if ns:
            lu = scipy.linalg.lu_factor(1j * omega * np.eye(ns) - a)
            x = scipy.linalg.lu_solve(lu, b)
            g = c @ x + d
            dg = -1j * (c @ scipy.linalg.lu_solve(lu, x))
        else:
            g, dg = d.astype(complex), np.zeros(d.shape, complex)
        rzw, rzv, ruw, ruv = g[:nz, :nw], g[:nz, nw:], g[nz:, :nw], g[nz:, nw:]
        drzw, drzv, druw, druv = dg[:nz, :nw], dg[:nz, nw:], dg[nz:, :nw], dg[nz:, nw:]
        p, dp = self.plant.evaluate(omega)
        m_u = p.shape[1]
        try:
            lu_t = scipy.linalg.lu_factor(np.eye(m_u) - ruv @ p)
        except (np.linalg.LinAlgError, ValueError):
            raise ModelError(f"{self.info.get('name', 'loop')}: I - R P is singular at "
                             f"{omega:g} rad/s") from None
        u = scipy.linalg.lu_solve(lu_t, ruw)  # (I - Ruv P)^-1 Ruw
        h = rzw + rzv @ p @ u
        du = scipy.linalg.lu_solve(lu_t, druw + (druv @ p + ruv @ dp) @ u)
        dh = drzw + drzv @ p @ u + rzv @ dp @ u + rzv @ p @ du
        return h, dh

    def _check(self, omega: float) -> float:
        try:
            w = float(omega)
        except (TypeError, ValueError):
            raise ModelError(f"omega must be a real number (rad/s), got {omega!r}") from None
        if not math.isfinite(w) or w <= 0.0:
            raise ModelError(f"omega must be a finite frequency > 0 (rad/s), got {omega!r}")
        return w

    def harmonic(self, omega: float) -> np.ndarray:
        """H(omega), complex (n, n): S1 = H U1 (rad per N m for the free play)."""
        return self._closed(self._check(omega))[0][: len(self.elements)]

    def harmonic_derivative(self, omega: float) -> np.ndarray:
        """dH/domega, complex (n, n) (per rad/s)."""
        return self._closed(self._check(omega))[1][: len(self.elements)]

    def output_harmonic(self, omega: float) -> np.ndarray:
        """G(omega), complex (m, n): Y1 = G U1 for :attr:`outputs`."""
        return self._closed(self._check(omega))[0][len(self.elements):]

    def output_harmonic_derivative(self, omega: float) -> np.ndarray:
        """dG/domega, complex (m, n)."""
        return self._closed(self._check(omega))[1][len(self.elements):]

    def _mean(self, rows: slice) -> tuple[np.ndarray, np.ndarray]:
        n = len(self.elements)
        g = self.mean_gain[rows]
        vals = np.array([self.constants[c] for c in self.constants], float)
        return g[:, :n].copy(), g[:, n:] @ vals if vals.size else np.zeros(g.shape[0])

    def mean(self) -> tuple[np.ndarray, np.ndarray]:
        """(H0, s_bar): steady gain (n, n) and the steady s (n,) under the constant inputs
        with zero element forces, rigid-body rates included (module notes)."""
        return self._mean(slice(0, len(self.elements)))

    def output_mean(self) -> tuple[np.ndarray, np.ndarray]:
        """(G0, y_bar): the same for :attr:`outputs`, (m, n) and (m,)."""
        return self._mean(slice(len(self.elements), None))


def _used(rest: StateSpaceModel, elements: Sequence, outputs: Sequence[str],
          plant_inputs: Sequence[str], plant_outputs: Sequence[str]
          ) -> tuple[list[str], list[str]]:
    """The plant inputs that the rest drives from the element forces and the plant outputs
    (nonzero ``u__`` rows), and the plant outputs that reach those inputs, the elements'
    signals or ``outputs``."""
    cols = [rest.input_index(e.input) for e in elements] + [
        rest.input_index(_Y + y) for y in plant_outputs]
    u_rows = {u: rest.output_index(_U + u) for u in plant_inputs}
    ins = [u for u, i in u_rows.items()
           if np.any(rest.C[i]) or np.any(rest.D[i, cols])]
    sel = _signal_rows(rest, elements, outputs)
    reach = np.vstack([sel, np.eye(len(rest.outputs))[[u_rows[u] for u in ins]]])
    d = reach @ rest.D
    outs = [y for y in plant_outputs
            if np.any(rest.B[:, rest.input_index(_Y + y)])
            or np.any(d[:, rest.input_index(_Y + y)])]
    return ins, outs


def connected(element: Element) -> tuple[float, PiecewiseLinear]:
    """Split an element as :math:`f(s) = K s + \\tilde f(s)` with K its outer slope (the first
    region's; for a free play :math:`-k_\\theta`, the connected spring): (K, the element of
    :math:`\\tilde f`, same signals and breakpoints, slopes reduced by K)."""
    law = element.as_piecewise() if isinstance(element, FreePlay) else element
    if not isinstance(law, PiecewiseLinear):
        raise ModelError(f"harmonic balance: expected a FreePlay or PiecewiseLinear element, "
                         f"got {type(element).__name__}")
    k = float(law.slopes[0])
    return k, PiecewiseLinear(law.output, law.input, law.breakpoints,
                              tuple(v - k for v in law.slopes), law.values, law.command)


def spring_gains(pairs: Sequence[tuple[float, Element]]) -> dict:
    """``StateSpaceModel.feedback`` gains closing each element of the (K, element) pairs as
    the linear spring u = K (y - command) (K its outer slope, :func:`connected`)."""
    gains: dict = {}
    for k, e in pairs:
        gains[(e.input, e.output)] = gains.get((e.input, e.output), 0.0) + k
        if e.command is not None:
            gains[(e.input, e.command)] = gains.get((e.input, e.command), 0.0) - k
    return gains


def loop_harmonic_plant(build_loop: Callable[[StateSpaceModel], StateSpaceModel], *,
                        plant_inputs: Sequence[str], plant_outputs: Sequence[str],
                        response: FrequencyModel, steady_plant: StateSpaceModel,
                        elements: Sequence, constants: Mapping[str, float] | None = None,
                        outputs: Sequence[str] = (), connect: bool = True,
                        info: dict | None = None) -> LoopHarmonicPlant:
    """A :class:`LoopHarmonicPlant` from a loop builder (module notes).

    Parameters
    ----------
    build_loop : plant -> the linear loop (StateSpaceModel) around it, e.g. the scenario's.
    plant_inputs, plant_outputs : the signal names of the plant the loop is built on.
    response : the plant's frequency response (at least those signals that the loop uses).
    steady_plant : a state-space plant with the same signals and the steady states of
        ``response`` (the mean part).
    elements : the elements (each reads a loop output, minus its command, and drives a loop
        input).
    constants : constant loop inputs (e.g. ``{"p_cmd": 0.13}``).
    outputs : other loop outputs to recover.
    connect : close each element's outer slope K as a linear spring in the loop and leave
        the elements the rest, :math:`\\tilde f(s) = f(s) - K s` (:func:`connected`; for a
        free play a saturation-like law, constant outside the gap). The harmonic balance is the
        same; the loop then has a static gain where a controller's integrator acts through
        the element only (a PI loop on a free actuator has none: its integrator winds up at
        zero element force). False: the elements as given, the loop without them.
    """
    constants = dict(constants or {})
    for name, v in constants.items():
        if not isinstance(v, int | float | np.floating | np.integer) or not math.isfinite(
                float(v)):
            raise ModelError(f"harmonic balance: input {name!r} must be a constant (a finite "
                             f"number) for a periodic steady state, got {v!r}")
    elements = tuple(elements)
    gains: dict = {}
    if connect:
        split = [connected(e) for e in elements]
        gains = spring_gains([(k, e) for (k, _), e in zip(split, elements, strict=True)])
        elements = tuple(e for _, e in split)

    def build(plant: StateSpaceModel) -> StateSpaceModel:
        loop = build_loop(plant)
        return loop.feedback(gains, name=f"{loop.name} (connected)") if gains else loop

    rest = build(_stub(plant_inputs, plant_outputs))
    ins, outs = _used(rest, elements, outputs, plant_inputs, plant_outputs)
    missing = [s for s in (*ins, *outs) if s not in (*response.inputs, *response.outputs)]
    if missing:
        raise ModelError(f"harmonic balance: the plant response {response.name!r} lacks the "
                         f"signals {missing} that the loop uses")
    plant = response.select(inputs=ins, outputs=outs)
    steady = build(steady_plant)
    sig = _signal_rows(steady, elements, outputs)
    used = np.flatnonzero(np.any(sig != 0.0, axis=0))
    gain = steady_gain(steady, inputs=[e.input for e in elements] + list(constants),
                       outputs=[steady.outputs[j] for j in used])
    return LoopHarmonicPlant(elements=elements, outputs=tuple(outputs), rest=rest, plant=plant,
                             mean_gain=sig[:, used] @ gain, constants=constants,
                             info={**(info or {}), "connected": gains}, steady_loop=steady)


def cycle_state(plant: LoopHarmonicPlant, solution) -> np.ndarray:
    """The loop's state at t = 0 on a one-harmonic cycle of ``plant`` (a
    :class:`~aeroservo.analysis.harmonic.HarmonicSolution`), to start a time simulation of
    the scenario's system (same states) on it: :math:`x = X_0 + \\mathrm{Re}\\,X_1` with
    :math:`X_1 = (i\\omega I - A)^{-1} B\\,\\tilde U_1` (the elements' describing-function
    forces :math:`\\tilde U_1 = N(a, b) S_1`) and :math:`X_0` the steady state under the
    constant inputs and the mean forces :math:`F_0(a, b)`, in the loop whose dynamics the
    plant's steady model is: the rational approximation's (:class:`RationalAero`) only."""
    from aeroservo.nonlinear.describing import describing_function

    loop = plant.steady_loop
    if loop is None or plant.info.get("aero") != RationalAero.name:
        raise ModelError("cycle_state: needs a plant on the rational approximation "
                         "(RationalAero): the tabulated GAFs have no state-space loop")
    els = plant.elements
    dfs = [describing_function(e, a, b) for e, a, b in zip(els, solution.amplitudes,
                                                          solution.offsets, strict=True)]
    s1 = np.asarray(solution.amplitudes) * np.exp(1j * np.asarray(solution.phases))
    u1 = np.array([float(d.gain) for d in dfs]) * s1
    ii = [loop.input_index(e.input) for e in els]
    x1 = np.linalg.solve(1j * solution.omega * np.eye(loop.n_states) - loop.A,
                         loop.B[:, ii] @ u1)
    const = {**plant.constants}
    for e, d in zip(els, dfs, strict=True):
        const[e.input] = const.get(e.input, 0.0) + float(d.mean)
    return steady_state(loop, const) + x1.real


@dataclass(frozen=True)
class TabulatedAero:
    """The aircraft plant on the tabulated GAFs, interpolated in k (no rational
    approximation; :meth:`~aeroservo.ase.plants.AircraftPlants.asymmetric_response`)."""

    interpolation: GafInterpolation = field(default_factory=GafInterpolation)
    name = "tabulated GAFs"

    def plants(self, study) -> tuple[FrequencyModel, StateSpaceModel]:
        """(frequency response, steady state-space plant) of the study's plant."""
        config = _config(study)
        resp = study.plants.asymmetric_response(study.speed, config,
                                                interpolation=self.interpolation)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ExtrapolationWarning)
            steady = study.plants.quasi_steady(self.interpolation).asymmetric(study.speed,
                                                                              config)
        return resp, steady


@dataclass(frozen=True)
class RationalAero:
    """The study's own state-space plant (its rational approximation, the one the time
    simulation integrates), in the frequency domain exactly."""

    name = "rational approximation"

    def plants(self, study) -> tuple[FrequencyModel, StateSpaceModel]:
        return state_space_response(study.plant), study.plant


def _config(study) -> str:
    ac = study.plants.aircraft
    return f"{study.actuator} disconnected" if len(ac.actuators) > 1 else "disconnected"


def scenario_harmonic_plant(scenario, study, *, aero: TabulatedAero | RationalAero | None = None,
                            outputs: Sequence[str] = (), connect: bool = True
                            ) -> LoopHarmonicPlant:
    """The harmonic plant of a maneuver scenario (module notes).

    Parameters
    ----------
    scenario : a scenario name of :data:`~aeroservo.studies.scenarios.SCENARIOS` or a
        :class:`~aeroservo.studies.scenarios.Scenario` with free play and constant commands
        (``open-loop-step``, ``roll-step-freeplay``).
    study : the :class:`~aeroservo.studies.scenarios.ManeuverStudy` (speed, trim, design).
    aero : :class:`TabulatedAero` (default) or :class:`RationalAero`.
    outputs : loop outputs to recover besides the elements' signals (e.g. the roll rate,
        ``delta_a_<actuator>_right``).
    connect : see :func:`loop_harmonic_plant` (needed for the closed-loop scenarios).
    """
    from aeroservo.studies.scenarios import _loop, _scenario

    sc = _scenario(scenario)
    if not sc.free_play:
        raise ModelError(f"scenario {sc.name!r}: no free play, nothing for harmonic balance")
    aero = TabulatedAero() if aero is None else aero
    if not isinstance(aero, TabulatedAero | RationalAero):
        raise ModelError(f"aero: expected TabulatedAero() or RationalAero(), got {aero!r}")
    setup = sc.setup(study)

    def build(plant: StateSpaceModel) -> StateSpaceModel:
        return _loop(dataclasses.replace(study, plant=plant), free_play=True,
                     closed=sc.closed_loop)

    resp, steady = aero.plants(study)
    return loop_harmonic_plant(
        build, plant_inputs=study.plant.inputs, plant_outputs=study.plant.outputs,
        response=resp, steady_plant=steady, elements=setup.elements,
        constants=setup.inputs, outputs=outputs, connect=connect,
        info={"scenario": sc.name, "speed": study.speed, "aero": aero.name,
              "command": setup.command, "name": f"{sc.name} at {study.speed:g} m/s"})
