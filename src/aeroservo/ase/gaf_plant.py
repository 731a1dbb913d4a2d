r"""The plant of Eq. (6) in the frequency domain on the tabulated GAFs (no rational
approximation).

For harmonic motion :math:`\xi = \mathrm{Re}(\Xi e^{i\omega t})` at airspeed V, dynamic
pressure q and reduced frequency :math:`k = \omega L/V`, the modal equations of a half model
with direct-force (hinge-moment) inputs (:mod:`aeroservo.ase.plant`, physical sign of the
GAFs) read

.. math::

    Z(\omega)\,\Xi = \phi_{sh}^T M + q\,Q_{hc}(ik)\,\delta_c, \qquad
    Z(\omega) = -\omega^2 M_{hh} + i\omega B_{hh} + K_{hh} - q\,Q_{hh}(ik),

and the outputs are the hinge rotations :math:`\phi_{sh}\Xi`, node displacements
:math:`\phi_{g}\Xi` (velocities :math:`i\omega\phi_g\Xi`, accelerations
:math:`-\omega^2\phi_g\Xi`), the aerodynamic hinge moments
:math:`q\,(Q_{ch}\Xi + Q_{cc}\delta_c)` and the modal coordinates. :math:`Q(ik)` is
interpolated in k between the tabulated values (:class:`GafInterpolation`); its derivative
:math:`dQ/dk` gives the exact derivative of the response in :math:`\omega`. This is the
transfer the state-space plant of Eq. (6) approximates: with the rational approximation in
place of the interpolation the two are the same function (tests).

The static limit. At :math:`k \to 0` the interpolated GAFs behave as
:math:`Q(ik) = Q(0) + ik\,Q_I'(0) + O(k^2)` (the real part even in k, the imaginary part odd:
the end conditions of :class:`GafInterpolation` at k = 0 enforce that), i.e. in the Laplace
variable :math:`p = sL/V` the quasi-steady aerodynamics :math:`Q(0) + p\,Q_I'(0)`. The steady
response to constant inputs, with the rigid-body rates it causes (:func:`aeroservo.ase.
frequency.steady_gain`), depends on nothing else: a ramp :math:`r t` of a rigid
displacement sees the aerodynamic stiffness :math:`Q(0)` (zero for plunge and roll) and the
damping :math:`(L/V)\,Q_I'(0)\,r` (the roll damping); the higher terms of Q act only during
transients. :func:`quasi_steady_rfa` is that limit written as a rational approximation without
lag states, so that the steady state of the exact-GAF plant is that of an ordinary state-space
plant (the same Eq. 6 code and the same loops).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.linalg
from scipy.interpolate import CubicSpline, make_interp_spline

from aeroservo._checks import real_number
from aeroservo.aero.gaf import GAF
from aeroservo.ase.frequency import FrequencyModel
from aeroservo.ase.plant import NodeOutput, actuator_signals, dynamic_pressure, modal_damping
from aeroservo.errors import ModelError
from aeroservo.rfa import RFA
from aeroservo.structure.modes import ModalBasis

__all__ = ["GafInterpolation", "GafTable", "RfaTable", "gaf_plant", "quasi_steady_rfa"]


@dataclass(frozen=True)
class GafInterpolation:
    """How tabulated Q(ik) is interpolated in k: real and imaginary parts separately, as the
    p-k method does (:mod:`aeroservo.analysis.pk`).

    Attributes
    ----------
    kind : ``"cubic"`` (cubic splines) or ``"linear"`` (piecewise linear); both extrapolate
        their end pieces beyond the table.
    parity : for a table that starts at k = 0, end conditions at k = 0 from the parity of
        Q(ik) (:math:`Q(-ik) = \\overline{Q(ik)}`: real part even, imaginary part odd), i.e.
        :math:`Q_R'(0) = 0` and :math:`Q_I''(0) = 0` for cubic splines (not-a-knot at the
        other end); without it, not-a-knot at both ends as the p-k method. The static limit
        of the plant (:func:`quasi_steady_rfa`) needs the real part's slope at k = 0 to
        vanish, so that the response tends to the steady one as omega -> 0.
    """

    kind: Literal["cubic", "linear"] = "cubic"
    parity: bool = True

    def __post_init__(self) -> None:
        if self.kind not in ("cubic", "linear"):
            raise ModelError(f"GafInterpolation.kind: expected 'cubic' or 'linear', got "
                             f"{self.kind!r}")
        if not isinstance(self.parity, bool):
            raise ModelError(f"GafInterpolation.parity: expected True or False, got "
                             f"{self.parity!r}")

    def table(self, gaf: GAF) -> GafTable:
        """The interpolant of ``gaf``'s Q(ik)."""
        return GafTable(gaf, self)


class GafTable:
    """Q(ik) of a GAF interpolated in k (:class:`GafInterpolation`): :meth:`at` gives Q and
    dQ/dk at any k >= 0 (complex ``(n_rows, n_cols)``)."""

    def __init__(self, gaf: GAF, how: GafInterpolation) -> None:
        k = np.asarray(gaf.k, float)
        q = np.asarray(gaf.Q)
        if k.size < 2:
            raise ModelError("GAF interpolation: at least 2 reduced frequencies needed")
        self.k_min, self.k_max = float(k[0]), float(k[-1])
        self.gaf = gaf
        if how.kind == "linear":
            self.re = make_interp_spline(k, q.real, k=1, axis=0)
            self.im = make_interp_spline(k, q.imag, k=1, axis=0)
        else:
            at_zero = how.parity and k[0] == 0.0
            shape = q.shape[1:]
            bc_re = ((1, np.zeros(shape)), "not-a-knot") if at_zero else "not-a-knot"
            bc_im = ((2, np.zeros(shape)), "not-a-knot") if at_zero else "not-a-knot"
            self.re = CubicSpline(k, q.real, axis=0, bc_type=bc_re)
            self.im = CubicSpline(k, q.imag, axis=0, bc_type=bc_im)

    def at(self, k: float) -> tuple[np.ndarray, np.ndarray]:
        """(Q(ik), dQ/dk) at reduced frequency k."""
        return self.re(k) + 1j * self.im(k), self.re(k, 1) + 1j * self.im(k, 1)

    def steady(self) -> tuple[np.ndarray, np.ndarray]:
        """(Q(0), Q_I'(0)): the real static GAFs and the slope of the imaginary part at
        k = 0 (the quasi-steady damping-like term, per unit ik)."""
        return np.asarray(self.re(0.0), float), np.asarray(self.im(0.0, 1), float)


def quasi_steady_rfa(gaf: GAF, interpolation: GafInterpolation | None = None) -> RFA:
    """The k -> 0 limit of the interpolated GAFs as a rational approximation without lags,
    :math:`\\tilde Q(p) = Q(0) + p\\,Q_I'(0)` (A0, A1; A2 = 0), whose state-space plant
    (:func:`~aeroservo.ase.plant.aeroelastic_plant`) has the steady states of the
    exact-GAF plant (module notes). Not a model of the dynamics."""
    how = interpolation or GafInterpolation()
    q0, q1 = how.table(gaf).steady()
    n_r, n_c = q0.shape
    return RFA(A0=q0, A1=q1, A2=np.zeros((n_r, n_c)), D=np.zeros((n_r, 0)),
               E=np.zeros((0, n_c)), R=np.zeros((0, 0)), k=np.asarray(gaf.k, float),
               reference_length=gaf.reference_length, method="quasi-steady")


class RfaTable:
    """A rational approximation (Eq. 7) evaluated at p = ik, with the same :meth:`at` as
    :class:`GafTable`: :math:`\tilde Q = A_0 + A_1 p + A_2 p^2 + D (pI - R)^{-1} E p` and its
    derivative in k (for the frequency-domain form of an RFA plant)."""

    def __init__(self, rfa: RFA) -> None:
        self.rfa = rfa
        self.k_max = float(np.max(rfa.k)) if rfa.k.size else float("inf")

    def at(self, k: float) -> tuple[np.ndarray, np.ndarray]:
        r = self.rfa
        p = 1j * k
        n_lag = r.n_states
        q = r.A0 + p * r.A1 + p * p * r.A2
        dq = 1j * (r.A1 + 2.0 * p * r.A2)
        if n_lag:
            lu = scipy.linalg.lu_factor(p * np.eye(n_lag) - r.R)
            x = scipy.linalg.lu_solve(lu, r.E)  # (pI - R)^-1 E
            q = q + p * (r.D @ x)
            # d/dp [p (pI - R)^-1] = (pI - R)^-1 - p (pI - R)^-2
            dq = dq + 1j * (r.D @ (x - p * scipy.linalg.lu_solve(lu, x)))
        return q, dq


def gaf_plant(
    basis: ModalBasis,
    gaf: GAF | RFA,
    *,
    velocity: float,
    density: float,
    actuators: Sequence[str] = (),
    control_inputs: Sequence[str] = (),
    damping: float | Sequence[float] = 0.0,
    Bhh: np.ndarray | None = None,
    node_outputs: Sequence[NodeOutput] = (),
    hinge_moment_names: Sequence[str] | None = None,
    actuator_labels: Sequence[str] | None = None,
    interpolation: GafInterpolation | None = None,
    name: str = "plant",
) -> FrequencyModel:
    """Eq. (6) in the frequency domain on the interpolated tabulated GAFs (module notes).

    Parameters as :func:`~aeroservo.ase.plant.aeroelastic_plant` (same signal names), with
    ``gaf`` (the tabulated GAFs of ``basis``: its modes as leading rows and columns, then the
    control columns ``control_inputs`` and the hinge-moment rows) in place of the rational
    approximation, and ``interpolation`` (default :class:`GafInterpolation`). Given an
    :class:`~aeroservo.rfa.RFA` instead of a GAF, the approximation is evaluated exactly at
    p = ik (:class:`RfaTable`): the frequency response of the state-space plant of Eq. (6).
    A control input ``<surface>`` is the surface's kinematic rotation (rad); its rate and
    acceleration are :math:`i\\omega` and :math:`-\\omega^2` times it, so there are no
    separate ``_rate`` and ``_acc`` inputs.

    Returns
    -------
    FrequencyModel
        inputs ``M_<label>`` (N m), the control inputs (rad); outputs ``xi_<i>``,
        ``xi_dot_<i>``, ``delta_a_<label>`` (rad; ``delta_<spring>`` without labels), the node
        outputs, ``HM_<name>`` (N m).
    """
    n = basis.n_modes
    velocity = real_number(f"{name}: velocity", velocity)
    density = real_number(f"{name}: density", density)
    q = dynamic_pressure(density, velocity)
    length = float(gaf.reference_length)
    n_c = len(control_inputs)
    if isinstance(gaf, RFA):
        table: GafTable | RfaTable = RfaTable(gaf)
        n_rows, n_cols = gaf.n_rows, gaf.n_cols
    elif isinstance(gaf, GAF):
        if gaf.n_modes != n:
            raise ModelError(f"{name}: the GAF has {gaf.n_modes} modes, the basis {n}")
        table = (interpolation or GafInterpolation()).table(gaf)
        n_rows, n_cols = gaf.Q.shape[1:]
    else:
        raise ModelError(f"{name}: aerodynamics must be a GAF or an RFA, got "
                         f"{type(gaf).__name__}")
    if n_cols != n + n_c or n_rows < n:
        raise ModelError(f"{name}: the aerodynamics have {n_rows} rows and {n_cols} columns "
                         f"but the basis has {n} modes and {n_c} control inputs "
                         "(mismatched modal bases?)")
    bhh = modal_damping(basis, damping, Bhh, name=name)
    mhh, khh = np.asarray(basis.Mhh, float), np.asarray(basis.Khh, float)
    rows = np.array([basis.spring(s).row for s in actuators]).reshape(len(actuators), n)
    n_act = rows.shape[0]
    m = n_act + n_c
    in_names, rot_names = actuator_signals(actuators, actuator_labels, name)
    extra = n_rows - n
    hm_names = [str(i + 1) for i in range(extra)] if hinge_moment_names is None else list(
        hinge_moment_names)
    if len(hm_names) != extra:
        raise ModelError(f"{name}: {len(hm_names)} hinge-moment names for {extra} extra GAF "
                         "rows")
    # outputs y = (O0 + i w O1 - w^2 O2) xi + q (Oq(k) xi + Fq(k) u)
    out_names = [f"xi_{i + 1}" for i in range(n)] + [f"xi_dot_{i + 1}" for i in range(n)]
    out_names += rot_names
    o0 = [np.eye(n), np.zeros((n, n)), rows]
    o1 = [np.zeros((n, n)), np.eye(n), np.zeros((n_act, n))]
    o2 = [np.zeros((n, n)), np.zeros((n, n)), np.zeros((n_act, n))]
    for no in node_outputs:
        r = basis.dof_row(no.node, no.component)[None, :]
        z = np.zeros((1, n))
        if no.kind not in ("displacement", "velocity", "acceleration"):
            raise ModelError(f"node output {no!r}: kind must be displacement, velocity or "
                             "acceleration")
        o0.append(r if no.kind == "displacement" else z)
        o1.append(r if no.kind == "velocity" else z)
        o2.append(r if no.kind == "acceleration" else z)
        out_names.append(no.label)
    n_struct = len(out_names)
    out_names += [f"HM_{h}" for h in hm_names]
    O0, O1, O2 = (np.vstack(x) for x in (o0, o1, o2))
    hh = slice(0, n)

    def evaluate(omega: float) -> tuple[np.ndarray, np.ndarray]:
        k = omega * length / velocity
        qk, dqk = table.at(k)
        dqw = dqk * (length / velocity)
        z = -omega**2 * mhh + 1j * omega * bhh + khh - q * qk[hh, hh]
        dz = -2.0 * omega * mhh + 1j * bhh - q * dqw[hh, hh]
        rhs = np.zeros((n, m), complex)
        drhs = np.zeros((n, m), complex)
        rhs[:, :n_act] = rows.T
        rhs[:, n_act:] = q * qk[hh, n:]
        drhs[:, n_act:] = q * dqw[hh, n:]
        try:
            lu = scipy.linalg.lu_factor(z)
        except (np.linalg.LinAlgError, ValueError):
            raise ModelError(f"{name}: the flutter matrix is singular at {omega:g} rad/s "
                             "(a root on the imaginary axis)") from None
        x = scipy.linalg.lu_solve(lu, rhs)
        dx = scipy.linalg.lu_solve(lu, drhs - dz @ x)
        o = O0 + 1j * omega * O1 - omega**2 * O2
        do = 1j * O1 - 2.0 * omega * O2
        g = np.zeros((len(out_names), m), complex)
        dg = np.zeros_like(g)
        g[:n_struct] = o @ x
        dg[:n_struct] = do @ x + o @ dx
        if extra:
            ch, dch = q * qk[n:, hh], q * dqw[n:, hh]
            g[n_struct:] = ch @ x
            dg[n_struct:] = dch @ x + ch @ dx
            g[n_struct:, n_act:] += q * qk[n:, n:]
            dg[n_struct:, n_act:] += q * dqw[n:, n:]
        return g, dg

    return FrequencyModel(
        tuple(in_names) + tuple(control_inputs), tuple(out_names), evaluate, name,
        info={"velocity": float(velocity), "density": float(density), "q": q,
              "n_modes": n, "reference_length": length, "k_max": table.k_max,
              "actuators": tuple(actuators if actuator_labels is None else actuator_labels),
              "control_inputs": tuple(control_inputs)})
