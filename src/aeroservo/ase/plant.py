"""The aeroelastic plant of Eq. (6) with direct-force (hinge-moment) inputs.

.. math::

    \\dot x_{ae} = A_{ae} x_{ae} + B_{ae} M_{inp}, \\qquad
    x_{ae} = \\{\\xi, \\dot\\xi, x_a\\}

    A_{ae} = \\begin{bmatrix} 0 & I & 0 \\\\
        -\\bar M^{-1}(K_{hh} + q A_0) & -\\bar M^{-1}(B_{hh} + \\frac{qL}{V} A_1) &
        -q \\bar M^{-1} D \\\\
        0 & E & \\frac{V}{L} R \\end{bmatrix},\\quad
    \\bar M = M_{hh} + \\frac{q L^2}{V^2} A_2 .

Sign convention. The paper's :math:`A_i, D` approximate the aerodynamic matrix that appears on
the *left* side of the equations of motion. aeroservo's generalized aerodynamic forces
(:mod:`aeroservo.aero.gaf`) are the physical forces per unit dynamic pressure,
:math:`M\\ddot\\xi + B\\dot\\xi + K\\xi = q\\,Q(ik)\\,\\xi + \\ldots`, so the paper's coefficients
are the negatives of the fitted ones: :math:`A_i^{paper} = -A_i`, :math:`D^{paper} = -D`
(E and R unchanged). The code below writes Eq. (6) with the fitted (physical) coefficients.

Inputs. Each actuator is a named scalar spring of the modal basis (its modal row
:math:`\\phi_{sh}` gives the hinge rotation :math:`\\delta_a = \\phi_{sh}\\xi`); the input
``M_<actuator>`` is the hinge moment (N m) that the actuator exerts on the surface, with the
opposite moment on the wing, so it enters as :math:`\\phi_{sh}^T M`. For a half model the input
is the moment of the actuator of the modelled side with the mirrored actuator acting alike
(symmetric) or opposite (antisymmetric); with half-model generalized matrices this is exactly
:math:`\\phi_{sh}^T M` (the asymmetric assembly, :mod:`aeroservo.ase.asymmetric`, carries the
factor 1/2 of Eq. 10 instead). Control-mode inputs ``<surface>``, ``<surface>_rate``,
``<surface>_acc`` (rad, rad/s, rad/s^2) drive a surface kinematically through the GAF's
control columns (aerodynamic forces only, unless ``control_inertia`` is given).

Control-mode inertia (the control-mode approach of the paper's Section III, its Refs. 1-2).
With the physical displacement :math:`u_g = \\Phi_{gh}\\xi + \\phi_{gc}\\,\\delta_c` (a control
mode :math:`\\phi_{gc}` of unit surface rotation, see :mod:`aeroservo.ase.control_mode`), the
kinetic energy couples the modes to the commanded rotation through
:math:`M_{hc} = \\Phi_{gh}^T M_{gg}\\,\\phi_{gc}` and the equations of motion read

.. math::

    M_{hh}\\ddot\\xi + B_{hh}\\dot\\xi + K_{hh}\\xi
        = q\\,Q_{hh}\\,\\xi + q\\,Q_{hc}\\,\\delta_c - M_{hc}\\,\\ddot\\delta_c ,

(no stiffness coupling: a control mode deforms nothing, :math:`K_{gg}\\phi_{gc} = 0` about the
actuator's output), so the ``<surface>_acc`` column of :math:`\\ddot\\xi` gains
:math:`-\\bar M^{-1} M_{hc}`.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from aeroservo._checks import finite_result, real_array, real_number
from aeroservo.ase.statespace import StateSpaceModel
from aeroservo.errors import ExtrapolationWarning, ModelError
from aeroservo.rfa import RFA
from aeroservo.structure.modes import ModalBasis

__all__ = ["NodeOutput", "aeroelastic_plant", "dynamic_pressure", "modal_damping"]

COMPONENTS = ("tx", "ty", "tz", "rx", "ry", "rz")


@dataclass(frozen=True)
class NodeOutput:
    """A structural output: ``kind`` of ``component`` (1..6) at ``node``."""

    node: int
    component: int
    kind: Literal["displacement", "velocity", "acceleration"] = "displacement"
    name: str | None = None

    @property
    def label(self) -> str:
        if self.name:
            return self.name
        suffix = {"displacement": "", "velocity": "_dot", "acceleration": "_ddot"}[self.kind]
        return f"{COMPONENTS[self.component - 1]}{suffix}_{self.node}"


def dynamic_pressure(density: float, velocity: float) -> float:
    """q = rho V^2 / 2 (Pa), checking the flight condition."""
    if not np.isfinite(velocity) or velocity <= 0.0:
        raise ModelError(f"velocity {velocity!r} m/s: must be positive")
    if not np.isfinite(density) or density <= 0.0:
        raise ModelError(f"density {density!r} kg/m^3: must be positive")
    try:
        q = 0.5 * float(density) * float(velocity) ** 2
    except OverflowError:
        q = math.inf
    return finite_result(f"dynamic pressure of {density!r} kg/m^3 at {velocity!r} m/s", q)


def actuator_signals(actuators: Sequence[str], actuator_labels: Sequence[str] | None,
                     name: str) -> tuple[list[str], list[str]]:
    """The hinge-moment inputs and hinge-rotation outputs of Eq. (6)'s actuators:
    ``M_<spring>`` / ``delta_<spring>``, or with ``actuator_labels`` (one per actuator)
    ``M_<label>`` / ``delta_a_<label>``; ModelError (naming the plant ``name``) when the
    counts differ."""
    if actuator_labels is None:
        return [f"M_{s}" for s in actuators], [f"delta_{s}" for s in actuators]
    if len(actuator_labels) != len(actuators):
        raise ModelError(f"{name}: {len(actuator_labels)} actuator labels for "
                         f"{len(actuators)} actuators")
    return ([f"M_{s}" for s in actuator_labels], [f"delta_a_{s}" for s in actuator_labels])


def modal_damping(basis: ModalBasis, damping: float | Sequence[float] = 0.0,
                  Bhh: np.ndarray | None = None, *, name: str = "plant") -> np.ndarray:
    """The generalized damping matrix of a modal basis (N s/m per unit modal coordinate):
    modal structural damping ratios :math:`\\zeta` (one, or one per mode) as
    :math:`B = \\mathrm{diag}(2\\zeta\\omega M)` with :math:`\\omega^2 = K_{ii}/M_{ii}`
    (rigid-body modes: none), plus an explicit ``Bhh`` when given."""
    n = basis.n_modes
    zeta_in = real_array(f"{name}: damping", damping)
    if zeta_in.ndim > 1 or (zeta_in.ndim == 1 and zeta_in.shape != (n,)):
        raise ModelError(f"{name}: damping: expected one ratio or {n} (one per mode), got "
                         f"shape {zeta_in.shape}")
    zeta = np.broadcast_to(zeta_in, (n,))
    if np.any(zeta < 0):
        raise ModelError(f"{name}: damping ratios must be finite and >= 0")
    omega = np.sqrt(np.clip(np.diag(basis.Khh) / np.diag(basis.Mhh), 0.0, None))
    bhh = np.diag(2.0 * zeta * omega * np.diag(basis.Mhh))
    if Bhh is not None:
        bhh = bhh + real_array(f"{name}: Bhh", Bhh, (n, n))
    return bhh


def aeroelastic_plant(
    basis: ModalBasis,
    rfa: RFA,
    *,
    velocity: float,
    density: float,
    actuators: Sequence[str] = (),
    control_inputs: Sequence[str] = (),
    damping: float | Sequence[float] = 0.0,
    Bhh: np.ndarray | None = None,
    node_outputs: Sequence[NodeOutput] = (),
    hinge_moment_names: Sequence[str] | None = None,
    name: str = "plant",
    k_max: float | None = None,
    control_inertia: Mapping[str, np.ndarray] | None = None,
    actuator_labels: Sequence[str] | None = None,
) -> StateSpaceModel:
    """Build Eq. (6) for a modal basis and a rational approximation of its GAFs.

    Parameters
    ----------
    basis : the modal basis (``Mhh``, ``Khh``, spring rows).
    rfa : RFA of the GAF with the basis' modes as its leading rows and columns, followed by
        control columns (``control_inputs``, in order) and hinge-moment rows.
    velocity, density : true air speed (m/s) and air density (kg/m^3).
    actuators : named springs of the basis that become hinge-moment inputs ``M_<name>`` and
        hinge-rotation outputs ``delta_<name>`` (rad).
    control_inputs : names of the RFA's control columns (kinematic surface rotations).
    damping : modal structural damping ratio (scalar or per mode), B = 2 zeta omega M.
    Bhh : explicit generalized damping matrix (added to the modal damping).
    node_outputs : structural displacements/velocities/accelerations to output.
    hinge_moment_names : names of the RFA's rows beyond the modes (aerodynamic hinge moments,
        output as ``HM_<name>`` in N m); default ``1, 2, ...``.
    k_max : the largest reduced frequency the RFA is valid to (default: the largest fitted
        k). An :class:`~aeroservo.errors.ExtrapolationWarning` is issued when the basis'
        highest mode exceeds it at this speed; a :class:`ModelError` is raised when even the
        lowest elastic mode does (the speed is outside the RFA's range).
    control_inertia : modal inertial coupling :math:`M_{hc} = \\Phi_{gh}^T M_{gg}\\phi_{gc}`
        (generalized mass per rad, shape ``(n_modes,)``) of some ``control_inputs``, by name
        (see :func:`aeroservo.ase.control_mode.modal_inertia_coupling`). It enters the equations
        as :math:`-M_{hc}\\ddot\\delta_c` on the right side (the control-mode approach);
        default None: aerodynamic control forces only.
    actuator_labels : signal names of the actuators (default: the spring names); with
        labels, the inputs are ``M_<label>`` and the outputs ``delta_a_<label>`` (the hinge
        rotation of Eq. 8), without them ``M_<spring>`` and ``delta_<spring>``.
    """
    n = basis.n_modes
    velocity = real_number(f"{name}: velocity", velocity)
    density = real_number(f"{name}: density", density)
    q = dynamic_pressure(density, velocity)
    L = rfa.reference_length
    n_c = len(control_inputs)
    if rfa.n_cols != n + n_c:
        raise ModelError(
            f"{name}: the RFA has {rfa.n_cols} columns but the basis has {n} modes and "
            f"{n_c} control inputs (mismatched modal bases?)"
        )
    if rfa.n_rows < n:
        raise ModelError(f"{name}: the RFA has {rfa.n_rows} rows, fewer than the {n} modes")
    k_fit = float(np.max(rfa.k)) if k_max is None else float(k_max)
    omega = np.sort(2 * np.pi * np.abs(basis.frequencies))
    elastic = omega[omega > 2 * np.pi * 1e-3]
    with np.errstate(over="ignore"):  # a speed near 0 gives k = inf: beyond any range
        k_low = elastic[0] * L / velocity if elastic.size else 0.0
        k_high = omega[-1] * L / velocity
    if elastic.size and k_low > k_fit * (1 + 1e-9):
        raise ModelError(
            f"{name}: at {velocity:g} m/s even the lowest elastic mode "
            f"({elastic[0] / 2 / np.pi:.3g} Hz) has k = {k_low:.3g}, beyond "
            "the rational approximation's "
            f"range k <= {k_fit:.3g}: the speed is outside the RFA's reduced-frequency range"
        )
    if k_high > k_fit * (1 + 1e-9):
        warnings.warn(
            f"{name}: at {velocity:g} m/s the highest mode ({omega[-1] / 2 / np.pi:.3g} Hz) has "
            f"k = {k_high:.3g}, beyond the fitted k <= {k_fit:.3g} "
            "(extrapolated aerodynamics)", ExtrapolationWarning, stacklevel=2)

    a0, a1, a2 = rfa.A0, rfa.A1, rfa.A2
    dmat, emat, rmat = rfa.D, rfa.E, rfa.R
    n_lag = rfa.n_states
    bhh = modal_damping(basis, damping, Bhh, name=name)
    hh = slice(0, n)
    mbar = basis.Mhh - q * (L / velocity) ** 2 * a2[hh, hh]
    try:
        minv = np.linalg.inv(mbar)
    except np.linalg.LinAlgError:
        raise ModelError(f"{name}: M_bar = M + q L^2/V^2 A2 is singular") from None
    kbar = basis.Khh - q * a0[hh, hh]
    cbar = bhh - q * (L / velocity) * a1[hh, hh]

    ns = 2 * n + n_lag
    a = np.zeros((ns, ns))
    a[0:n, n : 2 * n] = np.eye(n)
    a[n : 2 * n, 0:n] = -minv @ kbar
    a[n : 2 * n, n : 2 * n] = -minv @ cbar
    a[n : 2 * n, 2 * n :] = q * minv @ dmat[hh]
    a[2 * n :, n : 2 * n] = emat[:, hh]
    a[2 * n :, 2 * n :] = (velocity / L) * rmat

    # inputs: actuator moments, then control positions, rates, accelerations
    rows = [basis.spring(s).row for s in actuators]
    n_act = len(rows)
    m = n_act + 3 * n_c
    b = np.zeros((ns, m))
    for j, r in enumerate(rows):
        b[n : 2 * n, j] = minv @ r
    for j in range(n_c):
        col = n + j
        b[n : 2 * n, n_act + j] = q * minv @ a0[hh, col]
        b[n : 2 * n, n_act + n_c + j] = q * (L / velocity) * minv @ a1[hh, col]
        b[n : 2 * n, n_act + 2 * n_c + j] = q * (L / velocity) ** 2 * minv @ a2[hh, col]
        b[2 * n :, n_act + n_c + j] = emat[:, col]
    for c_name, m_hc in (control_inertia or {}).items():
        if c_name not in control_inputs:
            raise ModelError(f"{name}: control_inertia for {c_name!r}, which is not one of the "
                             f"control inputs {list(control_inputs)}")
        m_hc = np.asarray(m_hc, dtype=float)
        if m_hc.shape != (n,) or not np.all(np.isfinite(m_hc)):
            raise ModelError(f"{name}: control_inertia[{c_name!r}] must be {n} finite values, "
                             f"got shape {m_hc.shape}")
        # M xi'' + ... = q Q xi + q Q_hc c - M_hc c''
        b[n : 2 * n, n_act + 2 * n_c + list(control_inputs).index(c_name)] -= minv @ m_hc
    in_names, out_names = actuator_signals(actuators, actuator_labels, name)
    inputs = list(in_names)
    inputs += list(control_inputs)
    inputs += [f"{c}_rate" for c in control_inputs]
    inputs += [f"{c}_acc" for c in control_inputs]

    # outputs
    c_rows: list[np.ndarray] = []
    d_rows: list[np.ndarray] = []
    names: list[str] = []
    acc_x = a[n : 2 * n]  # xi_ddot = acc_x @ x + acc_u @ u
    acc_u = b[n : 2 * n]

    def add(name_: str, cx: np.ndarray, du: np.ndarray | None = None) -> None:
        names.append(name_)
        c_rows.append(cx)
        d_rows.append(np.zeros(m) if du is None else du)

    for i in range(n):
        e = np.zeros(ns)
        e[i] = 1.0
        add(f"xi_{i + 1}", e)
    for i in range(n):
        e = np.zeros(ns)
        e[n + i] = 1.0
        add(f"xi_dot_{i + 1}", e)
    for s, r in zip(out_names, rows, strict=True):
        e = np.zeros(ns)
        e[0:n] = r
        add(s, e)
    for no in node_outputs:
        r = basis.dof_row(no.node, no.component)
        e = np.zeros(ns)
        if no.kind == "displacement":
            e[0:n] = r
            add(no.label, e)
        elif no.kind == "velocity":
            e[n : 2 * n] = r
            add(no.label, e)
        elif no.kind == "acceleration":
            add(no.label, r @ acc_x, r @ acc_u)
        else:
            raise ModelError(f"node output {no!r}: kind must be displacement, velocity or "
                             "acceleration")
    extra = rfa.n_rows - n
    hm_names = [str(i + 1) for i in range(extra)] if hinge_moment_names is None else list(
        hinge_moment_names)
    if len(hm_names) != extra:
        raise ModelError(f"{name}: {len(hm_names)} hinge-moment names for {extra} extra RFA rows")
    if extra:
        # aerodynamic hinge moment q [A0 xi + A1 (L/V) xi' + A2 (L/V)^2 xi'' + D x_a + ...]
        for j in range(n, rfa.n_rows):
            cx = np.zeros(ns)
            cx[0:n] = q * a0[j, hh]
            cx[n : 2 * n] = q * (L / velocity) * a1[j, hh]
            cx[2 * n :] = q * dmat[j]
            cx = cx + q * (L / velocity) ** 2 * a2[j, hh] @ acc_x
            du = q * (L / velocity) ** 2 * a2[j, hh] @ acc_u
            for jc in range(n_c):
                col = n + jc
                du[n_act + jc] += q * a0[j, col]
                du[n_act + n_c + jc] += q * (L / velocity) * a1[j, col]
                du[n_act + 2 * n_c + jc] += q * (L / velocity) ** 2 * a2[j, col]
            add(f"HM_{hm_names[j - n]}", cx, du)

    states = [f"xi_{i + 1}" for i in range(n)] + [f"xi_dot_{i + 1}" for i in range(n)]
    states += [f"x_a_{i + 1}" for i in range(n_lag)]
    return StateSpaceModel(
        A=a, B=b, C=np.array(c_rows).reshape(len(names), ns),
        D=np.array(d_rows).reshape(len(names), m), states=states, inputs=inputs,
        outputs=names, name=name,
        info={"velocity": float(velocity), "density": float(density), "q": q,
              "n_modes": n, "n_lag": n_lag, "reference_length": L,
              "actuators": tuple(actuators if actuator_labels is None else actuator_labels),
              "control_inputs": tuple(control_inputs)},
    )
