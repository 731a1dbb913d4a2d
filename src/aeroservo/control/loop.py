"""The roll-rate control loop around the asymmetric plant (reference paper Secs. IV-VI, Fig. 5).

Signal flow (Fig. 5 of the paper; the direct-force actuator of Sec. II):

.. math::

    p_{cmd} \\xrightarrow{\\text{reference model}} p_{ref}, \\qquad
    e = p_{ref} - p, \\qquad
    \\delta_{cmd} = k_p e + k_i \\textstyle\\int e\\,dt + \\delta_{anti},

    \\delta_{cmd,r} = +\\delta_{cmd}, \\quad \\delta_{cmd,l} = -\\delta_{cmd}
    \\quad \\text{(right and left commands of opposite sign)},

    \\delta_{c,r} = G_{act}(s)\\,\\delta_{cmd,r}, \\quad
    \\delta_{c,l} = G_{act}(s)\\,\\delta_{cmd,l} \\quad \\text{(third-order actuators)},

    \\delta_{s} = \\delta_a - \\delta_c \\quad \\text{(Eq. 8)}, \\qquad
    M = -k_\\theta\\,\\delta_s \\quad \\text{(Eq. 10 with } \\delta_f = 0 \\text{)}.

With ``free_play=True`` the last relation is left out: the hinge-moment inputs ``M_right``,
``M_left`` stay open for the free-play elements
``FreePlay("delta_a_right", "M_right", k_theta, gap, command="delta_c_right")`` (Eqs. 10-11),
which read the loop outputs ``delta_a_*`` and ``delta_c_*``. With ``free_play=False`` they
are closed by the linear spring and remain as additive external moments.

The plant is an asymmetric plant of :func:`aeroservo.ase.asymmetric_plant` with the actuator
*disconnected* (inputs ``M_right``, ``M_left`` in N m; outputs ``delta_a_right``,
``delta_a_left`` in rad and the roll rate in rad/s). A plant built on a soft-actuator
fictitious-mass basis keeps its soft spring (0.001 N m/rad for the UAV, to the wing rather
than to :math:`\\delta_c`); ``k_theta`` is the stiffness added on top of it, as in
:meth:`aeroservo.studies.flutter.UAVPlants.asymmetric` (``k_nominal - k_soft``) when an exact
match of the total stiffness matters.

Sign convention: body axes x aft, y right, z up; the roll rate is the rotation rate about x
(right wing up positive) and a positive aileron rotation is trailing edge down, so a positive
antisymmetric command (right down, left up) gives a positive roll rate.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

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

__all__ = ["DEFAULT_ACTUATOR", "ActuatorParameters", "actuated_plant", "loop_transfer",
           "roll_rate_loop"]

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


def _check_plant(plant: object, roll_rate: str) -> StateSpaceModel:
    if not isinstance(plant, StateSpaceModel):
        raise ModelError(f"roll-rate loop: plant must be a StateSpaceModel, got "
                         f"{type(plant).__name__}")
    for s in SIDES:
        plant.input_index(f"M_{s}")
        plant.output_index(f"delta_a_{s}")
    plant.output_index(roll_rate)
    reserved = {"p_cmd", "delta_cmd_anti"}
    clash = sorted(reserved & set(plant.inputs))
    if clash:
        raise ModelError(f"roll-rate loop: plant {plant.name!r} already has inputs {clash}")
    return plant


def _build(plant: StateSpaceModel, *, k_theta: float, actuator: ActuatorParameters,
           free_play: bool, controller: StateSpaceModel | None,
           reference: StateSpaceModel | None, roll_rate: str, name: str) -> StateSpaceModel:
    import control

    if not isinstance(actuator, ActuatorParameters):
        raise ModelError(f"roll-rate loop: actuator must be ActuatorParameters, got "
                         f"{type(actuator).__name__}")
    if not isinstance(free_play, bool):
        raise ModelError(f"roll-rate loop: free_play must be True or False, got {free_play!r}")
    k = real_number("roll-rate loop: k_theta", k_theta)
    if k < 0.0:
        raise ModelError(f"roll-rate loop: k_theta must be >= 0 (N m/rad), got {k}")
    closed = controller is not None
    syslist = [_ct(plant, "plant")]
    states = list(plant.states)
    conn: list[list[str]] = []
    for s in SIDES:
        act = actuator.block(s)
        syslist.append(_ct(act, f"act_{s}"))
        states += list(act.states)
        conn.append([f"act_{s}.delta_cmd_{s}", f"cmd.delta_cmd_{s}"])
    # command mixer: delta_cmd = (PI output) + delta_cmd_anti; right +, left - (Sec. VI)
    mix_in = ["u_pi", "delta_cmd_anti"] if closed else ["delta_cmd_anti"]
    mix_d = np.array([[1.0] * len(mix_in)] + [[SIDE_SIGN[s]] * len(mix_in) for s in SIDES])
    syslist.append(_static("cmd", mix_in, ["delta_cmd"] + [f"delta_cmd_{s}" for s in SIDES],
                           mix_d))
    # elastic rotation of the actuator spring, Eq. (8): delta_s = delta_a - delta_c
    for s in SIDES:
        syslist.append(_static(f"ds_{s}", ["delta_a", "delta_c"], [f"delta_s_{s}"],
                               np.array([[1.0, -1.0]])))
        conn.append([f"ds_{s}.delta_a", f"plant.delta_a_{s}"])
        conn.append([f"ds_{s}.delta_c", f"act_{s}.delta_c_{s}"])
        if not free_play:  # Eq. (10) with delta_f = 0: M = -k_theta delta_s
            syslist.append(_static(f"spring_{s}", ["delta_s"], ["M"], np.array([[-k]])))
            conn.append([f"spring_{s}.delta_s", f"ds_{s}.delta_s_{s}"])
            conn.append([f"plant.M_{s}", f"spring_{s}.M"])
    inplist: list[str] = []
    inputs: list[str] = []
    outlist: list[str] = []
    outputs: list[str] = []
    if closed:
        assert reference is not None
        syslist.append(_ct(reference, "ref"))
        states += list(reference.states)
        syslist.append(_ct(controller, "pi"))
        states += list(controller.states)
        syslist.append(_static("err", ["p_ref", "p"], ["p_error"], np.array([[1.0, -1.0]])))
        conn += [["err.p_ref", "ref.p_ref"], ["err.p", f"plant.{roll_rate}"],
                 [f"pi.{controller.inputs[0]}", "err.p_error"],
                 ["cmd.u_pi", f"pi.{controller.outputs[0]}"]]
        inplist.append("ref.p_cmd")
        inputs.append("p_cmd")
        outlist += ["ref.p_ref", "ref.p_ref_rate", "err.p_error"]
        outputs += ["p_ref", "p_ref_rate", "p_error"]
    inplist.append("cmd.delta_cmd_anti")
    inputs.append("delta_cmd_anti")
    for u in plant.inputs:
        inplist.append(f"plant.{u}")
        inputs.append(u)
    outlist.append("cmd.delta_cmd")
    outputs.append("delta_cmd")
    for s in SIDES:
        outlist += [f"act_{s}.delta_c_{s}", f"act_{s}.delta_c_rate_{s}"]
        outputs += [f"delta_c_{s}", f"delta_c_rate_{s}"]
    for s in SIDES:
        outlist.append(f"ds_{s}.delta_s_{s}")
        outputs.append(f"delta_s_{s}")
    for y in plant.outputs:
        if y in outputs:
            raise ModelError(f"roll-rate loop: plant output {y!r} clashes with a loop output")
        outlist.append(f"plant.{y}")
        outputs.append(y)
    sys = control.interconnect(syslist, connections=conn, inplist=inplist, outlist=outlist,
                               inputs=inputs, outputs=outputs, states=states, name="loop",
                               check_unused=False)
    info = dict(plant.info)
    info.update({"k_theta": k, "free_play": free_play, "actuator_omega": actuator.omega,
                 "actuator_zeta": actuator.zeta, "actuator_tau": actuator.tau,
                 "roll_rate_output": roll_rate})
    if closed:
        info.update({"kp": controller.info["kp"], "ki": controller.info["ki"],
                     "reference_omega": reference.info["omega"],
                     "reference_zeta": reference.info["zeta"]})
    return from_control(sys, name=name, info=info, states=states)


def roll_rate_loop(plant: StateSpaceModel, *, k_theta: float, kp: float, ki: float,
                   actuator: ActuatorParameters = DEFAULT_ACTUATOR,
                   free_play: bool = False, reference_omega: float = 5.0,
                   reference_zeta: float = 0.7, roll_rate: str = "roll_rate"
                   ) -> StateSpaceModel:
    """The closed roll-rate loop of Fig. 5 (reference paper Sec. VI) as one linear system.

    Parameters
    ----------
    plant : asymmetric plant, actuators disconnected (inputs ``M_right``, ``M_left``, N m;
        outputs ``delta_a_right``, ``delta_a_left``, rad, and ``roll_rate``, rad/s).
    k_theta : actuator spring stiffness (N m/rad) closing M = -k_theta (delta_a - delta_c)
        when ``free_play`` is False (the free-play elements use it otherwise).
    kp, ki : PI gains (rad per rad/s, and rad per rad): :func:`pi_controller`.
    actuator : third-order actuator parameters (both sides alike).
    free_play : leave ``M_right``/``M_left`` open for free-play elements (True) or close
        them with the linear spring (False).
    reference_omega, reference_zeta : reference model (5 rad/s, 0.7 in the paper).
    roll_rate : name of the plant's roll-rate output.

    Returns
    -------
    StateSpaceModel
        inputs ``p_cmd`` (rad/s), ``delta_cmd_anti`` (rad, an antisymmetric command added to
        the controller's), then the plant's inputs (``M_right``, ``M_left`` -- external
        moments added to the spring's when connected -- stabilizer, ...); outputs ``p_ref``,
        ``p_ref_rate``, ``p_error`` (= p_ref - roll rate), ``delta_cmd`` (total
        antisymmetric command; the right actuator gets +, the left -), ``delta_c_right``,
        ``delta_c_rate_right``, ``delta_c_left``, ``delta_c_rate_left``, ``delta_s_right``,
        ``delta_s_left`` (Eq. 8), then every plant output (``roll_rate``, ``delta_a_*``,
        hinge moments, modal coordinates). States: the plant's, the actuators', the
        reference model's, the PI integral.
    """
    plant = _check_plant(plant, roll_rate)
    return _build(plant, k_theta=k_theta, actuator=actuator, free_play=free_play,
                  controller=pi_controller(kp, ki, input="p_error", output="delta_cmd"),
                  reference=reference_model(reference_omega, reference_zeta),
                  roll_rate=roll_rate,
                  name=f"roll-rate loop ({'free play' if free_play else 'connected'})")


def actuated_plant(plant: StateSpaceModel, *, k_theta: float,
                   actuator: ActuatorParameters = DEFAULT_ACTUATOR,
                   free_play: bool = False, roll_rate: str = "roll_rate") -> StateSpaceModel:
    """The plant with both actuators and no controller (the open-loop step of Fig. 4).

    The actuators are driven by ``delta_cmd_anti`` (right +, left -). Inputs
    ``delta_cmd_anti`` and the plant's; outputs ``delta_cmd``, ``delta_c_*``,
    ``delta_c_rate_*``, ``delta_s_*`` and the plant's, as in :func:`roll_rate_loop`.
    """
    plant = _check_plant(plant, roll_rate)
    return _build(plant, k_theta=k_theta, actuator=actuator, free_play=free_play,
                  controller=None, reference=None, roll_rate=roll_rate,
                  name=f"actuated plant ({'free play' if free_play else 'connected'})")


def loop_transfer(plant: StateSpaceModel, *, k_theta: float,
                  actuator: ActuatorParameters = DEFAULT_ACTUATOR,
                  roll_rate: str = "roll_rate") -> StateSpaceModel:
    """G(s) = roll rate / delta_cmd with the loop broken at the actuator command: actuators
    connected (no free play), flexible modes included. The loop transfer of the PI loop is
    L(s) = (kp + ki/s) G(s), with the critical point -1 (negative feedback of e = p_ref - p).
    """
    sys = actuated_plant(plant, k_theta=k_theta, actuator=actuator, free_play=False,
                         roll_rate=roll_rate)
    return sys.select(inputs=["delta_cmd_anti"], outputs=[roll_rate])
