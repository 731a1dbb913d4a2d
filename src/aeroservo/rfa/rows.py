"""Extra output rows fitted on the lag states of an existing rational approximation.

A plant's rational approximation (Eq. 7) fixes the lag dynamics :math:`E, R` (its lag states
:math:`x_a`); further outputs of the same aerodynamic inputs (a load at a structural cut,
:mod:`aeroservo.ase.loads`) then need only their own rows :math:`A_0, A_1, A_2, D` to be read
from the same states,

.. math::

    \\tilde Q_r(ik) = A_{0,r} + A_{1,r}(ik) + A_{2,r}(ik)^2 + D_r\\,(ikI - R)^{-1}E\\,(ik),

which is linear in the unknowns: one weighted least-squares problem per row over all columns
and reduced frequencies (real and imaginary parts). For Roger's approximation (E a stack of
identities, R the lag roots) this is Roger's own least-squares problem for the new rows; for
the Minimum-State one it is its "D step" with E fixed (Karpel 1982), so the new rows share the
plant's lag states exactly and the plant keeps its order.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from aeroservo.errors import ModelError
from aeroservo.rfa.core import RFA, FitInfo

__all__ = ["fit_output_rows"]


def fit_output_rows(rfa: RFA, k: ArrayLike, Q: ArrayLike, *, weights: ArrayLike | None = None,
                    steady: bool = True) -> RFA:
    """Fit new output rows on the lag states of ``rfa`` (same E, R, reference length).

    Parameters
    ----------
    rfa : the approximation whose lag states the rows share (Roger or Minimum-State).
    k : reduced frequencies :math:`\\omega L / V` of the data, ascending.
    Q : complex data, shape (n_k, n_rows, rfa.n_cols), per unit dynamic pressure.
    weights : real weights of the errors, shape of ``Q`` (default: ones).
    steady : match the steady data exactly, :math:`A_0 = \\mathrm{Re}\\,Q(0)` (needs k[0] = 0),
        as the plants' fits do (:func:`aeroservo.ase.plants.fit_rfa`).

    Returns
    -------
    RFA
        The new rows (A0, A1, A2, D) with ``rfa``'s E and R; ``info.weighted_error`` is the
        weighted relative error :math:`\\|W(\\tilde Q - Q)\\|_F / \\|W Q\\|_F`.
    """
    kk = np.asarray(k, dtype=float)
    q = np.asarray(Q, dtype=complex)
    n_cols = rfa.E.shape[1]
    if kk.ndim != 1 or kk.size < 2 or not np.all(np.isfinite(kk)) or np.any(np.diff(kk) <= 0):
        raise ModelError(f"fit_output_rows: k must be at least 2 finite increasing values, got "
                         f"{kk!r}")
    if q.ndim != 3 or q.shape[0] != kk.size or q.shape[2] != n_cols:
        raise ModelError(f"fit_output_rows: Q must have shape ({kk.size}, n_rows, {n_cols}) "
                         f"(the RFA's columns), got {q.shape}")
    if not np.all(np.isfinite(q)):
        raise ModelError("fit_output_rows: non-finite values in Q")
    w = np.ones(q.shape) if weights is None else np.asarray(weights, dtype=float)
    if w.shape != q.shape or not np.all(np.isfinite(w)) or np.any(w < 0):
        raise ModelError(f"fit_output_rows: weights must be finite, >= 0, of shape {q.shape}")
    if steady and kk[0] != 0.0:
        raise ModelError("fit_output_rows: steady=True needs k[0] = 0 in the data")
    n_rows = q.shape[1]
    n_lag = rfa.R.shape[0]
    ik = 1j * kk
    # lag response of each column: (n_k, n_lag, n_cols), (ik I - R)^-1 E ik
    lag = np.stack([np.linalg.solve(s * np.eye(n_lag) - rfa.R, rfa.E) * s for s in ik])
    a0 = np.zeros((n_rows, n_cols))
    a1 = np.zeros((n_rows, n_cols))
    a2 = np.zeros((n_rows, n_cols))
    d = np.zeros((n_rows, n_lag))
    fit_k = slice(1, None) if steady else slice(None)
    n_fit = kk[fit_k].size
    for r in range(n_rows):
        target = q[:, r, :].copy()
        if steady:
            a0[r] = target[0].real
            target = target - a0[r][None, :]
        # unknowns: [D_r (n_lag), A1_r (n_cols), A2_r (n_cols)] (+ A0_r when not steady)
        n_unk = n_lag + (3 if not steady else 2) * n_cols
        rows_c = np.zeros((n_fit, n_cols, n_unk), dtype=complex)
        rows_c[:, :, :n_lag] = lag[fit_k].transpose(0, 2, 1)
        kf = ik[fit_k]
        eye = np.eye(n_cols)
        rows_c[:, :, n_lag:n_lag + n_cols] = kf[:, None, None] * eye[None]
        rows_c[:, :, n_lag + n_cols:n_lag + 2 * n_cols] = (kf ** 2)[:, None, None] * eye[None]
        if not steady:
            rows_c[:, :, n_lag + 2 * n_cols:] = eye[None]
        ww = w[fit_k, r, :][:, :, None]
        a_c = (rows_c * ww).reshape(-1, n_unk)
        b_c = (target[fit_k] * w[fit_k, r, :]).reshape(-1)
        a_real = np.vstack([a_c.real, a_c.imag])
        b_real = np.concatenate([b_c.real, b_c.imag])
        if not np.any(b_real):
            continue
        sol = np.linalg.lstsq(a_real, b_real, rcond=None)[0]
        d[r] = sol[:n_lag]
        a1[r] = sol[n_lag:n_lag + n_cols]
        a2[r] = sol[n_lag + n_cols:n_lag + 2 * n_cols]
        if not steady:
            a0[r] = sol[n_lag + 2 * n_cols:]
    approx = (a0[None] + ik[:, None, None] * a1[None] + (ik ** 2)[:, None, None] * a2[None]
              + np.einsum("rl,klc->krc", d, lag))
    den = float(np.sum(np.abs(w * q) ** 2))
    err = float(np.sqrt(np.sum(np.abs(w * (approx - q)) ** 2) / den)) if den > 0 else 0.0
    return RFA(A0=a0, A1=a1, A2=a2, D=d, E=rfa.E, R=rfa.R, k=kk,
               reference_length=rfa.reference_length, method=f"{rfa.method} rows",
               info=FitInfo(weighted_error=err,
                            message=f"{n_rows} rows on the {n_lag} lag states of the "
                                    f"{rfa.method} fit, weighted relative error {err:.3e}"))
