"""Solving the trim (T1) of a :class:`~aeroservo.analysis.trim.statics.StaticModel`: the
piecewise-linear equilibrium over the actuators' free-play regions; its result types."""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from aeroservo.analysis.trim.statics import (
    RANK_TOL,
    REGION_TOL,
    RESIDUAL_TOL,
    StaticModel,
)
from aeroservo.ase.plant import dynamic_pressure
from aeroservo.errors import ModelError, SolverError

__all__ = ["ActuatorTrim", "TrimResult", "trim"]

@dataclass(frozen=True)
class ActuatorTrim:
    """Trim state of one actuator (angles in rad, moments in N m)."""

    name: str
    region: str  #: "linear", or the free-play region "below", "inside", "above"
    command: float  #: delta_cmd (+ sign * delta_diff), commanded actuator output
    gap: float | None  #: half-gap delta_f
    delta_t: float  #: total surface position delta_a = delta_cmd + delta_s (hinge rotation)
    delta_s: float  #: elastic rotation relative to the command, s = delta_a - delta_cmd
    moment: float  #: hinge moment of the actuator on the surface (its preload included)
    aero_hinge_moment: float | None  #: steady aerodynamic hinge moment on the surface

    def as_dict(self) -> dict:
        deg = math.degrees
        return {"name": self.name, "region": self.region, "command_deg": deg(self.command),
                "gap_deg": None if self.gap is None else deg(self.gap),
                "delta_t_deg": deg(self.delta_t), "delta_s_deg": deg(self.delta_s),
                "delta_t_rad": self.delta_t, "delta_s_rad": self.delta_s,
                "actuator_hinge_moment": self.moment,
                "aero_hinge_moment": self.aero_hinge_moment}


@dataclass(frozen=True, eq=False)
class TrimResult:
    """A trimmed equilibrium (SI units, angles in rad).

    Attributes
    ----------
    velocity, density, q : flight condition (m/s, kg/m^3, Pa).
    xi : modal displacements.
    controls : trim control deflections (rad), by name.
    rigid : rigid amplitudes (m, rad) by name (fixed ones are zero).
    attitude : name of the rigid rotation reported as ``alpha`` (e.g. "ry": nose-up pitch).
    alpha : the angle of attack, rad (level flight: the pitch attitude of the mean axes).
    actuators : the actuators' trim states.
    lift, weight : resultant aerodynamic force and weight along the lift direction (N).
    pitching_moment : resultant moment (aerodynamic + gravity + actuators) about the pitch
        axis through the reference point (N m); the equilibrium makes it zero.
    aero_pitching_moment : its aerodynamic part (N m).
    residual : largest relative residual of the modal equations (T1).
    regions_tried : (regions, outcome) of every combination of free-play regions.
    differential : the antisymmetric command unknown delta_diff (rad; actuator ``a`` is
        commanded ``command + sign_a * differential``), None without one.
    rolling_moment : resultant moment about the roll axis through the reference point
        (N m), None where the model has no roll motion.
    """

    velocity: float
    density: float
    q: float
    xi: np.ndarray
    controls: dict[str, float]
    rigid: dict[str, float]
    attitude: str
    alpha: float
    actuators: tuple[ActuatorTrim, ...]
    lift: float
    weight: float
    pitching_moment: float
    aero_pitching_moment: float
    reference_length: float
    residual: float
    regions_tried: tuple[tuple[tuple[str, ...], str], ...]
    differential: float | None = None
    rolling_moment: float | None = None

    @property
    def alpha_deg(self) -> float:
        return math.degrees(self.alpha)

    @property
    def load_factor(self) -> float:
        """lift / weight."""
        return self.lift / self.weight

    @property
    def pitching_moment_residual(self) -> float:
        """pitching_moment / (weight L), dimensionless."""
        return self.pitching_moment / (self.weight * self.reference_length)

    def actuator(self, name: str) -> ActuatorTrim:
        for a in self.actuators:
            if a.name == name:
                return a
        raise ModelError(f"trim: no actuator {name!r} (known: "
                         f"{[a.name for a in self.actuators]})")

    def as_dict(self) -> dict:
        return {
            "velocity": self.velocity, "density": self.density, "q": self.q,
            "alpha_rad": self.alpha, "alpha_deg": self.alpha_deg,
            "controls_rad": dict(self.controls),
            "controls_deg": {k: math.degrees(v) for k, v in self.controls.items()},
            "rigid": dict(self.rigid),
            "actuators": [a.as_dict() for a in self.actuators],
            "lift": self.lift, "weight": self.weight, "load_factor": self.load_factor,
            "lift_weight_residual": self.load_factor - 1.0,
            "pitching_moment": self.pitching_moment,
            "aero_pitching_moment": self.aero_pitching_moment,
            "pitching_moment_residual": self.pitching_moment_residual,
            "modal_residual": self.residual,
            "xi": [float(v) for v in self.xi],
            "regions_tried": [{"regions": list(r), "outcome": o}
                              for r, o in self.regions_tried],
            "differential_rad": self.differential,
            "differential_deg": None if self.differential is None
            else math.degrees(self.differential),
            "rolling_moment": self.rolling_moment,
        }


def _solve(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray | None, str]:
    """Exact solution of the consistent, full-column-rank system a z = b, or None and why."""
    norms = np.linalg.norm(a, axis=1)
    # rows normalized to unit norm, except (near-)null rows (an identically satisfied
    # equation at round-off, e.g. surge), which keep the overall scale
    scale = np.maximum(norms, 1e-10 * max(float(norms.max()), 1e-300))
    an = a / scale[:, None]
    bn = b / scale
    sv = np.linalg.svd(an, compute_uv=False)
    rank = int(np.sum(sv > RANK_TOL * sv[0] * max(an.shape)))
    if rank < a.shape[1]:
        return None, (f"singular: rank {rank} for {a.shape[1]} unknowns (a trim unknown without "
                      "stiffness, e.g. a free surface without aerodynamic hinge stiffness)")
    z, *_ = np.linalg.lstsq(an, bn, rcond=None)
    res = an @ z - bn
    # norm-wise per row: |row| max|z| + |b|; a row whose large coefficients meet small
    # unknowns (a near-null rigid-motion equation, e.g. sway) is judged on its round-off
    ref = np.abs(an).sum(axis=1) * float(np.abs(z).max()) + np.abs(bn)
    rel = float(np.max(np.abs(res) / np.maximum(ref, 1e-10 * max(float(ref.max()), 1e-300))))
    if rel > RESIDUAL_TOL:
        return None, (f"inconsistent: relative residual {rel:.3g} (a load along a rigid "
                      "motion that no trim unknown balances, e.g. the rolling moment of "
                      "unequal aileron moments, or a net surge force)")
    return z, "solved"


def trim(model: StaticModel, *, velocity: float, density: float, attitude: str = "ry",
         lift: str = "tz", fixed: Sequence[str] = ("tx", "tz")) -> TrimResult:
    r"""Static aeroelastic trim (T1) with piecewise-linear actuators (Eq. 10).

    Parameters
    ----------
    model : the modal statics (:class:`StaticModel`).
    velocity, density : true air speed (m/s) and density (kg/m^3); q = rho V^2 / 2.
    attitude : rigid rotation reported as the angle of attack (default "ry": pitch, nose up
        positive with x aft and z up).
    lift : rigid translation along which lift and weight are reported (default "tz").
    fixed : rigid motions whose amplitudes are set to zero (statics leaves them free: no
        aerodynamic or structural stiffness), default surge and plunge.

    Returns
    -------
    TrimResult

    Raises
    ------
    ModelError
        unknown rigid motions, an attitude that is also fixed.
    SolverError
        no combination of free-play regions has a consistent solution, or several distinct
        ones have (both listed); or the linear system is singular or inconsistent without
        free play.
    """
    q = dynamic_pressure(density, velocity)
    for label, nm in (("attitude", attitude), ("lift", lift)):
        if nm not in model.rigid:
            raise ModelError(f"trim: {label} {nm!r} is not a rigid motion of {model.name!r} "
                             f"(known: {list(model.rigid)})")
    fixed = tuple(fixed)
    for nm in fixed:
        if nm not in model.rigid:
            raise ModelError(f"trim: fixed rigid motion {nm!r} is not one of "
                             f"{list(model.rigid)}")
    if attitude in fixed:
        raise ModelError(f"trim: the attitude {attitude!r} cannot also be fixed")
    n, nc = model.n_modes, len(model.controls)
    acts = model.actuators
    diff = model.differential
    sigma = np.array([0.0 if diff is None else diff.get(a.name, 0.0) for a in acts])
    nd = 0 if diff is None else 1  # the differential command: last unknown
    a0 = np.zeros((n, n + nc + nd))
    a0[:, :n] = model.Khh
    a0[:, :n + nc] -= q * model.Q0
    b0 = model.gravity.copy()
    constraints = np.zeros((len(fixed), n + nc + nd))
    for i, nm in enumerate(fixed):
        constraints[i, :n] = model.amplitude_row(nm)

    tried: list[tuple[tuple[str, ...], str]] = []
    found: list[tuple[tuple[str, ...], np.ndarray, np.ndarray]] = []
    for combo in itertools.product(*(a.regions() for a in acts)):
        a = a0.copy()
        b = b0.copy()
        for act, sg, (_, _, _, k_r, c_r) in zip(acts, sigma, combo, strict=True):
            # f r M with M = -k_r (r xi - cmd - sigma delta_diff - c_r) + P moved to the left
            # side (P, the preload, stays on the right)
            a[:, :n] += act.input_factor * k_r * np.outer(act.row, act.row)
            b += act.input_factor * k_r * (act.command + c_r) * act.row
            if act.preload:  # the constant moment P of every region, a load
                b += act.input_factor * act.preload * act.row
            if nd:
                a[:, n + nc] -= act.input_factor * k_r * sg * act.row
        names = tuple(r[0] for r in combo)
        extra_a, extra_b = constraints, np.zeros(len(fixed))
        if nd and not any(r[3] != 0.0 and sg != 0.0 for r, sg in zip(combo, sigma,
                                                                     strict=True)):
            # no actuator with stiffness takes the differential command: it has no effect
            pin = np.zeros((1, n + nc + nd))
            pin[0, n + nc] = 1.0
            extra_a, extra_b = np.vstack([constraints, pin]), np.zeros(len(fixed) + 1)
        z, outcome = _solve(np.vstack([a, extra_a]), np.concatenate([b, extra_b]))
        if z is None:
            tried.append((names, outcome))
            continue
        d_diff = float(z[n + nc]) if nd else 0.0
        s = np.array([act.row @ z[:n] - act.command - sg * d_diff
                      for act, sg in zip(acts, sigma, strict=True)])
        bad = []
        for act, (nm, lo, hi, _, _), si in zip(acts, combo, s, strict=True):
            tol = REGION_TOL * max(act.gap or 0.0, abs(si), 1e-3)
            if not lo - tol <= si <= hi + tol:
                bad.append(f"{act.name}: s = {math.degrees(si):.6g} deg not {nm}")
        if bad:
            tried.append((names, "not consistent (" + "; ".join(bad) + ")"))
            continue
        tried.append((names, "consistent"))
        found.append((names, z, s))

    # a solution on a breakpoint is consistent with both neighbouring regions: the same one.
    # The same aircraft state (xi, controls) with another differential command is the same
    # equilibrium too (every actuator unloaded: the command moves nothing within the zones);
    # the smallest |delta_diff| is kept
    distinct: list[tuple[tuple[str, ...], np.ndarray, np.ndarray]] = []
    m = n + nc
    for f in found:
        for i, d in enumerate(distinct):
            if np.allclose(f[1][:m], d[1][:m], rtol=1e-8,
                           atol=1e-12 * max(1.0, np.abs(d[1][:m]).max())):
                if nd and abs(f[1][m]) < abs(d[1][m]):
                    distinct[i] = f
                break
        else:
            distinct.append(f)
    label = f"trim of {model.name!r} at {velocity:g} m/s"
    if not distinct:
        detail = "; ".join(f"{'/'.join(r) or 'linear'}: {o}" for r, o in tried)
        raise SolverError(f"{label}: no consistent equilibrium ({detail})")
    if len(distinct) > 1:
        detail = "; ".join(
            f"{'/'.join(r)}: s = {[round(math.degrees(v), 6) for v in s]} deg"
            for r, _, s in distinct)
        raise SolverError(f"{label}: {len(distinct)} distinct consistent equilibria "
                          f"(multiple static solutions with free play): {detail}")
    names, z, s = distinct[0]
    xi = z[:n].copy()
    xi.setflags(write=False)
    controls = {c: float(z[n + i]) for i, c in enumerate(model.controls)}
    d_diff = float(z[n + nc]) if nd else None
    zc = z[:n + nc]

    aero = q * (model.Q0 @ zc)
    act_force = np.zeros(n)
    states = []
    for act, sg, region, si in zip(acts, sigma, names, s, strict=True):
        m_act = act.moment(float(si))
        act_force += act.input_factor * m_act * act.row
        hm = None if act.hinge_row is None else float(q * (act.hinge_row @ zc))
        cmd = act.command + sg * d_diff if nd else act.command
        states.append(ActuatorTrim(act.name, region, float(cmd), act.gap,
                                   float(act.row @ xi), float(si), m_act, hm))
    # residual of (T1) with the actuator moments from the law itself (not the region's)
    res = model.Khh @ xi - aero - model.gravity - act_force
    # norm-wise per row (see _solve): near-null rigid-motion rows judged on their round-off
    ref = ((np.abs(model.Khh).sum(axis=1) + q * np.abs(model.Q0).sum(axis=1))
           * float(np.abs(zc).max()) + np.abs(aero) + np.abs(model.gravity)
           + np.abs(act_force))
    residual = float(np.max(np.abs(res) / np.maximum(ref, 1e-10 * max(float(ref.max()),
                                                                         1e-300))))
    t_lift, t_pitch = model.rigid[lift], model.rigid[attitude]
    t_roll = model.rigid.get("rx")
    return TrimResult(
        velocity=float(velocity), density=float(density), q=q, xi=xi, controls=controls,
        rigid=model.rigid_amplitudes(xi), attitude=attitude,
        alpha=float(model.amplitude_row(attitude) @ xi), actuators=tuple(states),
        lift=float(t_lift @ aero), weight=float(-t_lift @ model.gravity),
        pitching_moment=float(t_pitch @ (aero + model.gravity + act_force)),
        aero_pitching_moment=float(t_pitch @ aero),
        reference_length=model.reference_length, residual=residual,
        regions_tried=tuple(tried), differential=d_diff,
        rolling_moment=None if t_roll is None
        else float(t_roll @ (aero + model.gravity + act_force)),
    )
