"""Control loops around the asymmetric plant, described as data (reference paper Secs. IV-VI).

A loop (:func:`control_loop`) closes, around an asymmetric plant with every actuator
*disconnected* (inputs ``M_<actuator>[_side]`` in N m, outputs ``delta_a_<actuator>[_side]``
in rad and the sensors):

* per actuator side, actuator dynamics (:class:`ActuatorLoop`; third-order by default,
  :func:`~aeroservo.control.blocks.third_order_actuator`) from the command
  ``delta_cmd_<key>`` to the commanded rotation ``delta_c_<key>`` (``<key>`` =
  ``<actuator>_right`` / ``_left`` for a mirrored pair, ``<actuator>`` for a single surface);
* the elastic rotation of the actuator spring, Eq. (8),
  :math:`\\delta_s = \\delta_a - \\delta_c` (``delta_s_<key>``), and, unless the actuator is
  left for a free-play element, the spring :math:`M = -k_\\theta\\,\\delta_s` (Eq. 10 with
  :math:`\\delta_f = 0`);
* command channels (:class:`CommandChannel`): a channel total ``<channel>`` is the
  controller's output of that name plus an external loop input, and each actuator side's
  command is a mix of channel totals (e.g. the roll channel: right +1, left -1);
* optionally a controller (:class:`Controller`): a reference model, error signals
  ``e = r - y`` of reference outputs and plant outputs, and any LTI block (a PI, or a
  python-control system) from error signals (or plant outputs directly) to channel commands.

The paper's roll-rate loop (Fig. 5, :func:`roll_rate_loop`) is one instance:

.. math::

    p_{cmd} \\xrightarrow{\\text{reference model}} p_{ref}, \\qquad
    e = p_{ref} - p, \\qquad
    \\delta_{cmd} = k_p e + k_i \\textstyle\\int e\\,dt + \\delta_{anti},

    \\delta_{cmd,r} = +\\delta_{cmd}, \\quad \\delta_{cmd,l} = -\\delta_{cmd}
    \\quad \\text{(right and left commands of opposite sign)}.

Free play: the actuators named in ``free_play`` keep their hinge-moment inputs open for the
free-play elements ``FreePlay("delta_a_<key>", "M_<key>", k_theta, gap,
command="delta_c_<key>")`` (Eqs. 10-11), which read the loop outputs ``delta_a_<key>`` and
``delta_c_<key>``; the others are closed by the linear spring, their ``M_<key>`` staying as
additive external moments.

A plant built on a free-play fictitious-mass basis keeps its small free-play spring (to the
wing rather than to :math:`\\delta_c`); ``k_theta`` is the stiffness added on top of it
(``k_nominal - k_free_play``) when an exact match of the total stiffness matters.

Sign convention: body axes x aft, y right, z up; the roll rate is the rotation rate about x
(right wing up positive) and a positive aileron rotation is trailing edge down, so a positive
antisymmetric command (right down, left up) gives a positive roll rate.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from aeroservo._checks import positive_number, real_number
from aeroservo.ase.statespace import StateSpaceModel
from aeroservo.control.blocks import (
    ACTUATOR_OMEGA,
    ACTUATOR_TAU,
    ACTUATOR_ZETA,
    from_control,
    pi_controller,
    reference_model,
    third_order_actuator,
)
from aeroservo.errors import ModelError

__all__ = ["DEFAULT_ACTUATOR", "ActuatorLoop", "ActuatorParameters", "CommandChannel",
           "Controller", "ErrorSignal", "actuated_plant", "control_loop", "loop_transfer",
           "roll_rate_loop", "side_keys"]

SIDES = ("right", "left")
#: sign of each side's actuator command relative to delta_cmd (paper Sec. VI)
SIDE_SIGN = {"right": 1.0, "left": -1.0}


@dataclass(frozen=True)
class ActuatorParameters:
    """Parameters of the third-order actuator (:func:`third_order_actuator`); the defaults
    are justified in :mod:`aeroservo.control.blocks`.

    Attributes
    ----------
    omega : natural frequency of the second-order part (rad/s).
    zeta : damping ratio of the second-order part.
    tau : first-order lag time constant (s).
    """

    omega: float = ACTUATOR_OMEGA
    zeta: float = ACTUATOR_ZETA
    tau: float = ACTUATOR_TAU

    def __post_init__(self) -> None:
        for f in ("omega", "zeta", "tau"):
            object.__setattr__(self, f, positive_number(f"ActuatorParameters.{f}",
                                                        getattr(self, f)))

    def block(self, name: str) -> StateSpaceModel:
        """The actuator block of one side (:func:`third_order_actuator`)."""
        return third_order_actuator(name, omega=self.omega, zeta=self.zeta, tau=self.tau)


#: the documented default actuator (:mod:`aeroservo.control.blocks`)
DEFAULT_ACTUATOR = ActuatorParameters()


def side_keys(name: str, mirrored: bool = True) -> tuple[str, ...]:
    """Signal keys of an actuator's sides: ``<name>_right``, ``<name>_left`` for a mirrored
    pair, ``<name>`` for a single surface."""
    return (f"{name}_right", f"{name}_left") if mirrored else (name,)


@dataclass(frozen=True)
class ActuatorLoop:
    """One actuator of the loop: its name, whether it is a mirrored pair, the spring
    stiffness ``k_theta`` added by the linear closure (N m/rad) and its dynamics."""

    name: str
    k_theta: float
    mirrored: bool = True
    dynamics: ActuatorParameters = DEFAULT_ACTUATOR

    def __post_init__(self) -> None:
        k = real_number(f"actuator {self.name!r}: k_theta", self.k_theta)
        if k < 0.0:
            raise ModelError(f"actuator {self.name!r}: k_theta must be >= 0 (N m/rad), got {k}")
        object.__setattr__(self, "k_theta", k)
        if not isinstance(self.dynamics, ActuatorParameters):
            raise ModelError(f"actuator {self.name!r}: dynamics must be ActuatorParameters, "
                             f"got {type(self.dynamics).__name__}")

    @property
    def keys(self) -> tuple[str, ...]:
        return side_keys(self.name, self.mirrored)


@dataclass(frozen=True)
class CommandChannel:
    """A command channel: total ``name`` = the controller's output ``name`` (when it has one)
    + the external loop input ``external``; actuator side ``key`` gets ``mix[key]`` times the
    total (e.g. roll: ``{"aileron_right": 1, "aileron_left": -1}``)."""

    name: str
    mix: Mapping[str, float]
    external: str | None = None

    def __post_init__(self) -> None:
        if not self.mix:
            raise ModelError(f"command channel {self.name!r}: empty mix")
        object.__setattr__(self, "mix", {str(k): real_number(
            f"command channel {self.name!r}: mix[{k!r}]", v) for k, v in self.mix.items()})


@dataclass(frozen=True)
class ErrorSignal:
    """An error signal ``name`` = ``reference`` (an output of the controller's reference
    model) - ``measured`` (a plant output, e.g. a sensor)."""

    name: str
    reference: str
    measured: str


@dataclass(frozen=True)
class Controller:
    """A controller described as data: an LTI ``block`` (:class:`StateSpaceModel`, or a
    python-control ``StateSpace`` with named signals) whose inputs are error signals or plant
    outputs and whose outputs are command channels; an optional ``reference`` model whose
    inputs become loop inputs; the ``errors`` it needs."""

    block: object
    reference: StateSpaceModel | None = None
    errors: tuple[ErrorSignal, ...] = ()
    info: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "errors", tuple(self.errors))
        blk = self.block
        if not isinstance(blk, StateSpaceModel):
            import control

            if not isinstance(blk, control.StateSpace):
                raise ModelError("controller: block must be a StateSpaceModel or a "
                                 f"control.StateSpace, got {type(blk).__name__}")
            object.__setattr__(self, "block", from_control(blk, name=blk.name or "controller"))


def _static(name: str, inputs: Sequence[str], outputs: Sequence[str], d: np.ndarray):
    """A python-control static gain block y = D u with named signals."""
    import control

    d = np.asarray(d, dtype=float).reshape(len(outputs), len(inputs))
    return control.ss(np.zeros((0, 0)), np.zeros((0, len(inputs))),
                      np.zeros((len(outputs), 0)), d, inputs=list(inputs),
                      outputs=list(outputs), name=name)


def _ct(model: StateSpaceModel, name: str):
    import control

    return control.ss(model.A, model.B, model.C, model.D, inputs=list(model.inputs),
                      outputs=list(model.outputs), states=list(model.states), name=name)


def _free_set(free_play: bool | Collection[str], actuators: Sequence[ActuatorLoop]) -> set:
    names = [a.name for a in actuators]
    if isinstance(free_play, bool):
        return set(names) if free_play else set()
    if isinstance(free_play, str):
        free_play = (free_play,)
    chosen = set(free_play)
    unknown = sorted(chosen - set(names))
    if unknown:
        raise ModelError(f"control loop: free play on unknown actuator(s) {unknown} "
                         f"(actuators: {names})")
    return chosen


def _check(plant: object, actuators: Sequence[ActuatorLoop], channels: Sequence[CommandChannel],
           controller: Controller | None) -> StateSpaceModel:
    if not isinstance(plant, StateSpaceModel):
        raise ModelError(f"control loop: plant must be a StateSpaceModel, got "
                         f"{type(plant).__name__}")
    if not actuators:
        raise ModelError("control loop: no actuators")
    keys = [k for a in actuators for k in a.keys]
    if len(set(a.name for a in actuators)) != len(actuators):
        raise ModelError("control loop: duplicate actuator")
    for k in keys:
        plant.input_index(f"M_{k}")
        plant.output_index(f"delta_a_{k}")
    reserved = {c.external for c in channels if c.external}
    if controller is not None and controller.reference is not None:
        reserved |= set(controller.reference.inputs)
    clash = sorted(reserved & set(plant.inputs))
    if clash:
        raise ModelError(f"control loop: plant {plant.name!r} already has inputs {clash}")
    for c in channels:
        unknown = sorted(set(c.mix) - set(keys))
        if unknown:
            raise ModelError(f"command channel {c.name!r}: unknown actuator side(s) {unknown} "
                             f"(the loop's: {keys})")
    if controller is not None:
        blk = controller.block
        chan = {c.name for c in channels}
        for y in blk.outputs:
            if y not in chan:
                raise ModelError(f"controller output {y!r} is not a command channel "
                                 f"({sorted(chan)})")
        errs = {e.name for e in controller.errors}
        ref_out = set(controller.reference.outputs) if controller.reference else set()
        for e in controller.errors:
            if e.reference not in ref_out:
                raise ModelError(f"error signal {e.name!r}: {e.reference!r} is not a "
                                 f"reference-model output ({sorted(ref_out)})")
            plant.output_index(e.measured)
        for u in blk.inputs:
            if u not in errs and u not in plant.outputs:
                raise ModelError(f"controller input {u!r} is neither an error signal "
                                 f"({sorted(errs)}) nor a plant output")
    return plant


def control_loop(plant: StateSpaceModel, *, actuators: Sequence[ActuatorLoop],
                 channels: Sequence[CommandChannel], controller: Controller | None = None,
                 free_play: bool | Collection[str] = False, name: str = "control loop"
                 ) -> StateSpaceModel:
    """A control loop around an asymmetric plant as one linear system (see the module notes).

    Parameters
    ----------
    plant : asymmetric plant, actuators disconnected (``M_<key>``, ``delta_a_<key>``).
    actuators : the loop's actuators (each side gets its dynamics and Eq. 8).
    channels : command channels mixing into the actuator commands.
    controller : the feedback (None: open loop, commands from the channels' external inputs).
    free_play : actuators whose hinge-moment inputs stay open for free-play elements (True:
        all, False: none, or their names).

    Returns
    -------
    StateSpaceModel
        inputs: the reference model's inputs, the channels' external inputs, then the plant's
        inputs (``M_<key>`` of linearly closed actuators add to the spring's moment); outputs:
        the reference model's outputs, the error signals, the channel totals, per actuator
        side ``delta_c_<key>``, ``delta_c_rate_<key>``, then ``delta_s_<key>`` (Eq. 8), then
        every plant output. States: the plant's, the actuators', the reference model's and the
        controller's.
    """
    import control

    plant = _check(plant, actuators, channels, controller)
    free = _free_set(free_play, actuators)
    closed = controller is not None
    syslist = [_ct(plant, "plant")]
    states = list(plant.states)
    conn: list[list[str]] = []
    keys = [(a, k) for a in actuators for k in a.keys]
    for a, k in keys:
        act = a.dynamics.block(k)
        syslist.append(_ct(act, f"act_{k}"))
        states += list(act.states)
        conn.append([f"act_{k}.delta_cmd_{k}", f"cmd.delta_cmd_{k}"])
    # command mixer: channel totals = controller output + external input; actuator commands
    driven = [c for c in channels if closed and c.name in controller.block.outputs]
    mix_in = [f"u_{c.name}" for c in driven] + [c.external for c in channels if c.external]
    col_of = {}
    j = 0
    for c in driven:
        col_of.setdefault(c.name, []).append(j)
        j += 1
    for c in channels:
        if c.external:
            col_of.setdefault(c.name, []).append(j)
            j += 1
    mix_out = [c.name for c in channels] + [f"delta_cmd_{k}" for _, k in keys]
    mix_d = np.zeros((len(mix_out), len(mix_in)))
    for i, c in enumerate(channels):
        for jj in col_of.get(c.name, []):
            mix_d[i, jj] = 1.0
    for r, (_, k) in enumerate(keys):
        for c in channels:
            g = c.mix.get(k, 0.0)
            for jj in col_of.get(c.name, []):
                mix_d[len(channels) + r, jj] += g
    syslist.append(_static("cmd", mix_in, mix_out, mix_d))
    # elastic rotation of the actuator spring, Eq. (8): delta_s = delta_a - delta_c
    for a, k in keys:
        syslist.append(_static(f"ds_{k}", ["delta_a", "delta_c"], [f"delta_s_{k}"],
                               np.array([[1.0, -1.0]])))
        conn.append([f"ds_{k}.delta_a", f"plant.delta_a_{k}"])
        conn.append([f"ds_{k}.delta_c", f"act_{k}.delta_c_{k}"])
        if a.name not in free:  # Eq. (10) with delta_f = 0: M = -k_theta delta_s
            syslist.append(_static(f"spring_{k}", ["delta_s"], ["M"], np.array([[-a.k_theta]])))
            conn.append([f"spring_{k}.delta_s", f"ds_{k}.delta_s_{k}"])
            conn.append([f"plant.M_{k}", f"spring_{k}.M"])
    inplist: list[str] = []
    inputs: list[str] = []
    outlist: list[str] = []
    outputs: list[str] = []
    if closed:
        blk = controller.block
        ref = controller.reference
        if ref is not None:
            syslist.append(_ct(ref, "ref"))
            states += list(ref.states)
        syslist.append(_ct(blk, "ctrl"))
        states += list(blk.states)
        errors = controller.errors
        if errors:
            err_in = [f"r{i}" for i in range(len(errors))] + [f"y{i}" for i in range(len(errors))]
            d = np.zeros((len(errors), 2 * len(errors)))
            for i in range(len(errors)):
                d[i, i], d[i, len(errors) + i] = 1.0, -1.0
            if len(errors) == 1:  # the roll loop's layout: inputs (reference, measured)
                err_in = [errors[0].reference, "p"]
            syslist.append(_static("err", err_in, [e.name for e in errors], d))
            for i, e in enumerate(errors):
                conn.append([f"err.{err_in[i]}", f"ref.{e.reference}"])
                conn.append([f"err.{err_in[len(errors) + i]}", f"plant.{e.measured}"])
        err_names = {e.name for e in errors}
        for u in blk.inputs:
            conn.append([f"ctrl.{u}", f"err.{u}" if u in err_names else f"plant.{u}"])
        for c in driven:
            conn.append([f"cmd.u_{c.name}", f"ctrl.{c.name}"])
        if ref is not None:
            for u in ref.inputs:
                inplist.append(f"ref.{u}")
                inputs.append(u)
            for y in ref.outputs:
                outlist.append(f"ref.{y}")
                outputs.append(y)
        for e in errors:
            outlist.append(f"err.{e.name}")
            outputs.append(e.name)
    for c in channels:
        if c.external:
            inplist.append(f"cmd.{c.external}")
            inputs.append(c.external)
    for u in plant.inputs:
        inplist.append(f"plant.{u}")
        inputs.append(u)
    for c in channels:
        outlist.append(f"cmd.{c.name}")
        outputs.append(c.name)
    for _, k in keys:
        outlist += [f"act_{k}.delta_c_{k}", f"act_{k}.delta_c_rate_{k}"]
        outputs += [f"delta_c_{k}", f"delta_c_rate_{k}"]
    for _, k in keys:
        outlist.append(f"ds_{k}.delta_s_{k}")
        outputs.append(f"delta_s_{k}")
    for y in plant.outputs:
        if y in outputs:
            raise ModelError(f"control loop: plant output {y!r} clashes with a loop output")
        outlist.append(f"plant.{y}")
        outputs.append(y)
    sys = control.interconnect(syslist, connections=conn, inplist=inplist, outlist=outlist,
                               inputs=inputs, outputs=outputs, states=states, name="loop",
                               check_unused=False)
    info = dict(plant.info)
    info.update({"free_play": sorted(free) if not isinstance(free_play, bool) else free_play,
                 "actuator_loops": {a.name: {"k_theta": a.k_theta, "omega": a.dynamics.omega,
                                             "zeta": a.dynamics.zeta, "tau": a.dynamics.tau}
                                    for a in actuators}})
    if closed:
        info.update(controller.info)
    return from_control(sys, name=name, info=info, states=states)


def _roll_parts(plant: StateSpaceModel, k_theta: float, actuator: ActuatorParameters,
                surface: str, roll_rate: str) -> tuple[list[ActuatorLoop], list[CommandChannel]]:
    if not isinstance(plant, StateSpaceModel):
        raise ModelError(f"roll-rate loop: plant must be a StateSpaceModel, got "
                         f"{type(plant).__name__}")
    plant.output_index(roll_rate)
    if not isinstance(actuator, ActuatorParameters):
        raise ModelError(f"roll-rate loop: actuator must be ActuatorParameters, got "
                         f"{type(actuator).__name__}")
    acts = [ActuatorLoop(surface, k_theta, True, actuator)]
    chan = [CommandChannel("delta_cmd", {f"{surface}_right": SIDE_SIGN["right"],
                                         f"{surface}_left": SIDE_SIGN["left"]},
                           external="delta_cmd_anti")]
    return acts, chan


def _free_flag(free_play: object) -> bool:
    if not isinstance(free_play, bool):
        raise ModelError(f"roll-rate loop: free_play must be True or False, got {free_play!r}")
    return free_play


def roll_controller(kp: float, ki: float, *, reference_omega: float = 5.0,
                    reference_zeta: float = 0.7, roll_rate: str = "roll_rate") -> Controller:
    """The paper's roll-rate controller (Sec. VI, Fig. 5) as data: reference model
    (p_cmd -> p_ref), error p_error = p_ref - roll rate, PI to the ``delta_cmd`` channel."""
    return Controller(
        pi_controller(kp, ki, input="p_error", output="delta_cmd"),
        reference=reference_model(reference_omega, reference_zeta),
        errors=(ErrorSignal("p_error", "p_ref", roll_rate),),
        info={"kp": float(kp), "ki": float(ki), "reference_omega": float(reference_omega),
              "reference_zeta": float(reference_zeta), "roll_rate_output": roll_rate})


def roll_rate_loop(plant: StateSpaceModel, *, k_theta: float, kp: float, ki: float,
                   actuator: ActuatorParameters = DEFAULT_ACTUATOR,
                   free_play: bool = False, reference_omega: float = 5.0,
                   reference_zeta: float = 0.7, roll_rate: str = "roll_rate",
                   surface: str = "aileron") -> StateSpaceModel:
    """The closed roll-rate loop of Fig. 5 (reference paper Sec. VI) as one linear system: an
    instance of :func:`control_loop` on the mirrored actuator ``surface``.

    Parameters
    ----------
    plant : asymmetric plant, actuators disconnected (inputs ``M_<surface>_right``,
        ``M_<surface>_left``, N m; outputs ``delta_a_<surface>_right`` / ``_left``, rad, and
        the roll rate, rad/s).
    k_theta : actuator spring stiffness (N m/rad) closing M = -k_theta (delta_a - delta_c)
        when ``free_play`` is False (the free-play elements use it otherwise).
    kp, ki : PI gains (rad per rad/s, and rad per rad): :func:`pi_controller`.
    actuator : third-order actuator parameters (both sides alike).
    free_play : leave the hinge-moment inputs open for free-play elements (True) or close
        them with the linear spring (False).
    reference_omega, reference_zeta : reference model (5 rad/s, 0.7 in the paper).
    roll_rate : name of the plant's roll-rate output.
    surface : the roll actuator's name.

    Returns
    -------
    StateSpaceModel
        inputs ``p_cmd`` (rad/s), ``delta_cmd_anti`` (rad, an antisymmetric command added to
        the controller's), then the plant's inputs; outputs ``p_ref``, ``p_ref_rate``,
        ``p_error`` (= p_ref - roll rate), ``delta_cmd`` (total antisymmetric command; the
        right actuator gets +, the left -), ``delta_c_<surface>_right``,
        ``delta_c_rate_<surface>_right``, the same for the left, ``delta_s_<surface>_right``,
        ``delta_s_<surface>_left`` (Eq. 8), then every plant output.
    """
    acts, chan = _roll_parts(plant, k_theta, actuator, surface, roll_rate)
    return control_loop(plant, actuators=acts, channels=chan,
                        controller=roll_controller(kp, ki, reference_omega=reference_omega,
                                                   reference_zeta=reference_zeta,
                                                   roll_rate=roll_rate),
                        free_play=_free_flag(free_play),
                        name=f"roll-rate loop ({'free play' if free_play else 'connected'})")


def actuated_plant(plant: StateSpaceModel, *, k_theta: float,
                   actuator: ActuatorParameters = DEFAULT_ACTUATOR,
                   free_play: bool = False, roll_rate: str = "roll_rate",
                   surface: str = "aileron") -> StateSpaceModel:
    """The plant with the roll actuators and no controller (the open-loop step of Fig. 4).

    The actuators are driven by ``delta_cmd_anti`` (right +, left -). Inputs
    ``delta_cmd_anti`` and the plant's; outputs ``delta_cmd``, ``delta_c_*``,
    ``delta_c_rate_*``, ``delta_s_*`` and the plant's, as in :func:`roll_rate_loop`.
    """
    acts, chan = _roll_parts(plant, k_theta, actuator, surface, roll_rate)
    return control_loop(plant, actuators=acts, channels=chan, controller=None,
                        free_play=_free_flag(free_play),
                        name=f"actuated plant ({'free play' if free_play else 'connected'})")


def loop_transfer(plant: StateSpaceModel, *, k_theta: float,
                  actuator: ActuatorParameters = DEFAULT_ACTUATOR,
                  roll_rate: str = "roll_rate", surface: str = "aileron") -> StateSpaceModel:
    """G(s) = roll rate / delta_cmd with the loop broken at the actuator command: actuators
    connected (no free play), flexible modes included. The loop transfer of the PI loop is
    L(s) = (kp + ki/s) G(s), with the critical point -1 (negative feedback of e = p_ref - p).
    """
    sys = actuated_plant(plant, k_theta=k_theta, actuator=actuator, free_play=False,
                         roll_rate=roll_rate, surface=surface)
    return sys.select(inputs=["delta_cmd_anti"], outputs=[roll_rate])
