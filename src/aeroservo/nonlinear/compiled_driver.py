"""Driver of the compiled engine (:mod:`aeroservo.nonlinear._kernel`) of
:func:`aeroservo.nonlinear.simulate`: tabulates the modal regions met (:class:`_Slots`, one slot
per region combination, conjugate pairs folded, propagation ladders precomputed), the input
segments and the element breakpoints, runs the kernel and diagonalizes a region whenever the
kernel returns for one it has not met yet. Returns None where the compiled engine does not
apply (a dense region, too many region combinations); the Python engine then runs."""

from __future__ import annotations

import math

import numpy as np

from aeroservo.nonlinear.closure import _Closure, _Counters
from aeroservo.nonlinear.regions import _OMEGA_H, _ModalRegion, _phi_terms, _uniform_step
from aeroservo.nonlinear.results import Event, SimulationResult, SimulationStats

_MAX_COMPILED_COMBINATIONS = 729  # region combinations the compiled engine tabulates


class _Slots:
    """Region data of the compiled engine, one slot per region combination met."""

    def __init__(self, n: int, ne: int, ny: int, q: int, n_slots: int, dt: float | None
                 ) -> None:
        from aeroservo.nonlinear import _kernel as kr

        nl = kr.N_LEVELS
        c = np.complex128
        self.kr = kr
        self.dt = dt
        self.used = 0
        self.nm = np.zeros(n_slots, dtype=np.int64)
        self.lam = np.zeros((n_slots, n), dtype=c)
        self.ilam = np.zeros((n_slots, n), dtype=c)  # 1 / lam (0 where lam = 0)
        self.sm = np.zeros((n_slots, max(ne, 1), n), dtype=c)
        self.cm = np.zeros((n_slots, ny, n), dtype=c)
        self.gw = np.zeros((n_slots, n, q), dtype=c)
        self.gb = np.zeros((n_slots, n), dtype=c)
        self.vf = np.zeros((n_slots, n, n), dtype=c)
        self.vt_re = np.zeros((n_slots, n, n))  # (V folded)^T, real and imaginary parts
        self.vt_im = np.zeros((n_slots, n, n))
        self.wt_re = np.zeros((n_slots, n, n))  # (V^-1 folded)^T
        self.wt_im = np.zeros((n_slots, n, n))
        self.dy = np.zeros((n_slots, ny, q))
        self.ey = np.zeros((n_slots, ny))
        self.kk = np.zeros((n_slots, max(ne, 1)))
        self.u0 = np.zeros((n_slots, max(ne, 1)))
        self.h0 = np.ones(n_slots)
        self.sig = np.zeros(n_slots)
        self.el = np.zeros((n_slots, nl, n), dtype=c)
        self.p1 = np.zeros((n_slots, nl, n), dtype=c)
        self.p2 = np.zeros((n_slots, nl, n), dtype=c)
        self.gr = np.ones((n_slots, nl, n))
        self.es = np.zeros((n_slots, n), dtype=c)
        self.p1s = np.zeros((n_slots, n), dtype=c)
        self.p2s = np.zeros((n_slots, n), dtype=c)
        self.vmax = np.zeros((n_slots, n))
        self.ny, self.ne = ny, ne
        self.soa = np.zeros((n_slots, kr.SOA_ROWS + 2 * (ny + ne), n))
        self.ladders: dict[int, tuple] = {}  # id(eigenvalues) -> (eigenvalues, slot)

    def regions(self) -> tuple:
        """The slots as the kernel's :class:`~aeroservo.nonlinear._kernel.Regions` group
        (``asm`` and ``alam`` recomputed from the slots filled so far)."""
        ne1 = max(self.ne, 1)
        return self.kr.Regions(
            nm=self.nm, lam=self.lam, ilam=self.ilam, sm=self.sm[:, :ne1], cm=self.cm,
            gw=self.gw, gb=self.gb, vf=self.vf, vt_re=self.vt_re, vt_im=self.vt_im,
            wt_re=self.wt_re, wt_im=self.wt_im, dy=self.dy, ey=self.ey, kk=self.kk,
            u0=self.u0, h0=self.h0, sig=self.sig, el=self.el, p1=self.p1, p2=self.p2,
            gr=self.gr, es=self.es, p1s=self.p1s, p2s=self.p2s, vmax=self.vmax,
            asm=np.abs(self.sm[:, :ne1]), alam=np.abs(self.lam), soa=self.soa)

    def add(self, reg: _ModalRegion, span: float) -> int:
        """Store a modal region (complex-conjugate pairs folded); returns its slot."""
        r = self.used
        self.used += 1
        lam = reg.lam
        # LAPACK returns exact conjugate pairs for a real matrix: keep Im >= 0, weight 2
        pos, neg = lam.imag > 0, lam.imag < 0
        paired = (pos.sum() == neg.sum() and np.array_equal(
            np.sort_complex(lam[pos]), np.sort_complex(np.conj(lam[neg]))))
        keep = ~neg if paired else np.ones(lam.size, dtype=bool)
        w = np.where(pos, 2.0, 1.0)[keep] if paired else np.ones(lam.size)
        m = int(keep.sum())
        lk = lam[keep]
        self.nm[r] = m
        self.lam[r, :m] = lk
        self.ilam[r, :m] = np.divide(1.0, lk, out=np.zeros_like(lk), where=lk != 0)
        self.sm[r, : reg.sm.shape[0], :m] = reg.sm[:, keep] * w
        self.cm[r, :, :m] = reg.cm[:, keep] * w
        self.gw[r, :m] = reg.gw[keep]
        self.gb[r, :m] = reg.gb[keep]
        vf = reg.v[:, keep] * w
        self.vf[r, :, :m] = vf
        self.vt_re[r, :m] = vf.T.real
        self.vt_im[r, :m] = vf.T.imag
        self.wt_re[r, :, :m] = reg.vinv[keep].T.real
        self.wt_im[r, :, :m] = reg.vinv[keep].T.imag
        self.dy[r] = reg.dy
        self.ey[r] = reg.ey
        self.kk[r, : reg.k.size] = reg.k
        self.u0[r, : reg.u0.size] = reg.u0
        h0 = reg.h0
        if not math.isfinite(h0):
            big = float(np.max(np.abs(lk), initial=0.0))
            h0 = _OMEGA_H / big if big > 0 else max(span, 1e-300) / 64
        self.h0[r] = h0
        self.sig[r] = reg.sigma
        prev = self.ladders.get(id(lam))
        if prev is not None and prev[0] is lam and self.h0[prev[1]] == h0:
            # same eigenvalues as an earlier slot (shared decomposition): same ladder
            q = prev[1]
            for arr in (self.el, self.p1, self.p2, self.gr):
                arr[r] = arr[q]
            for arr in (self.es, self.p1s, self.p2s):
                arr[r] = arr[q]
        else:
            self.ladders[id(lam)] = (lam, r)
            hl = h0 * 2.0 ** (np.arange(self.kr.N_LEVELS) - self.kr.BASE_LEVEL)
            with np.errstate(over="ignore", invalid="ignore"):
                e, p1, p2 = _phi_terms(lk, hl, True)
                self.gr[r, :, :m] = np.maximum(1.0, np.exp(np.minimum(
                    np.outer(hl, lk.real), 700.0)))
            self.el[r, :, :m] = e.T
            self.p1[r, :, :m] = p1.T
            self.p2[r, :, :m] = p2.T
            if self.dt is not None:
                e, p1, p2 = _phi_terms(lk, np.array([self.dt]), True)
                self.es[r, :m] = e[:, 0]
                self.p1s[r, :m] = p1[:, 0]
                self.p2s[r, :m] = p2[:, 0]
        self.vmax[r, :m] = np.max(np.abs(vf), axis=0, initial=0.0)
        soa = self.soa[r]
        for row, val in ((self.kr.SOA_ES, self.es[r]), (self.kr.SOA_P1, self.p1s[r]),
                         (self.kr.SOA_P2, self.p2s[r])):
            soa[row], soa[row + 1] = val.real, val.imag
        rows = np.concatenate([self.cm[r], self.sm[r, : self.ne]])
        soa[self.kr.SOA_ROWS::2] = rows.real
        soa[self.kr.SOA_ROWS + 1::2] = rows.imag
        return r


def _run_compiled(system, tt, x, els, signals, q, ext_cols, out_names, out_idx,
                  return_states, max_events, max_state, max_condition, rtol_s
                  ) -> SimulationResult | None:
    """The compiled event loop (modal regions only); None when it does not apply (numba
    missing, a region with ill-conditioned eigenvectors, too many region combinations)."""
    try:
        from aeroservo.nonlinear import _kernel as kr
    except ImportError:  # pragma: no cover - numba is a dependency
        return None
    ne = len(els)
    nreg = np.array([len(el.breakpoints) + 1 for el in els], dtype=np.int64)
    n_comb = int(np.prod(nreg)) if ne else 1
    if n_comb > _MAX_COMPILED_COMBINATIONS:
        return None
    counters = _Counters()
    closure = _Closure(system, els, q, ext_cols, out_idx, max_condition, counters)
    n = system.n_states
    nt = tt.size
    ny = len(out_idx)
    t0, tf = float(tt[0]), float(tt[-1])
    knots = sorted({float(k) for _, sig in signals for k in sig.times if t0 < k < tf})
    seg_t = np.array([t0, *knots, tf])
    seg_w0 = np.zeros((seg_t.size - 1, q))
    seg_w1 = np.zeros((seg_t.size - 1, q))
    for i_s, ts in enumerate(seg_t[:-1]):
        for col, sig in signals:
            v, sl = sig.at(float(ts))
            seg_w0[i_s, col] += v
            seg_w1[i_s, col] += sl
    dt = _uniform_step(tt - t0, abs(t0)) if nt > 2 else None
    stride = np.ones(max(ne, 1), dtype=np.int64)
    for e in range(1, ne):
        stride[e] = stride[e - 1] * nreg[e - 1]
    slot_of_code = -np.ones(n_comb, dtype=np.int64)
    slots = _Slots(n, ne, ny, q, n_comb, dt)
    width = int(nreg.max(initial=1)) + 1
    bps = np.full((max(ne, 1), width), np.inf)
    for e, el in enumerate(els):
        bps[e, 0] = -np.inf
        bps[e, 1 : len(el.breakpoints) + 1] = el.breakpoints
    bp_scale = np.array([max((abs(b) for b in el.breakpoints), default=0.0) for el in els]
                        or [0.0])

    def ensure(code: int) -> bool:
        if slot_of_code[code] >= 0:
            return True
        regs = tuple(int(code // stride[e] % nreg[e]) for e in range(ne))
        reg = closure.region(regs)
        if reg.dense:
            return False
        slot_of_code[code] = slots.add(reg, tf - t0)
        return True

    # initial regions from s(t0) (on a breakpoint: the side s moves to)
    w0 = seg_w0[0]
    reg_idx = np.zeros(max(ne, 1), dtype=np.int64)[:ne]
    if ne:
        s0 = closure.c_s @ x + closure.d_s @ w0
        reg_idx = np.array([els[e].region_index(float(s0[e])) for e in range(ne)],
                           dtype=np.int64)
    code = int(np.dot(reg_idx, stride[:ne])) if ne else 0
    if not ensure(code):
        return None
    y_out = np.zeros((nt, ny))
    f_out = np.zeros((nt, ne))
    r_out = np.zeros((nt, ne), dtype=np.int64)
    x_out = np.zeros((nt if return_states else 1, n))
    cap = max_events + 16
    ev_t = np.zeros(cap)
    ev_e = np.zeros(cap, dtype=np.int64)
    ev_from = np.zeros(cap, dtype=np.int64)
    ev_to = np.zeros(cap, dtype=np.int64)
    istate = np.zeros(kr.N_ISTATE, dtype=np.int64)
    istate[kr.I_JUST] = -1
    istate[kr.I_LEVEL] = kr.BASE_LEVEL
    fstate = np.array([t0])
    xs = np.array(x, dtype=float)
    d_s = closure.d_s if ne else np.zeros((1, q))
    elements = kr.Elements(
        d_s=np.ascontiguousarray(d_s, dtype=float), bps=bps, nreg=nreg, stride=stride,
        slot_of_code=slot_of_code, bp_scale=bp_scale)
    segments = kr.Signals(seg_t=seg_t, seg_w0=seg_w0, seg_w1=seg_w1, tt=tt,
                          uniform_dt=float(dt or 0.0))
    outputs = kr.Outputs(y=y_out, f=f_out, r=r_out, x=x_out, want_x=bool(return_states),
                         ev_t=ev_t, ev_e=ev_e, ev_from=ev_from, ev_to=ev_to)
    state = kr.State(istate=istate, fstate=fstate, x=xs, reg_idx=reg_idx)
    options = kr.Options(max_events=max_events, max_state=max_state, rtol_s=rtol_s)
    while True:
        status = kr.run(slots.regions(), elements, segments, outputs, state, options)
        if status != kr.NEED_REGION:
            break
        if not ensure(int(istate[kr.I_NEED])):
            return None
    nev = int(istate[kr.I_NEV])
    i_out = int(istate[kr.I_OUT])
    st, st_time = "ok", None
    if status == kr.DIVERGED:
        st, st_time = "diverged", float(fstate[0])
    elif status == kr.MAX_EVENTS:
        st, st_time = "max_events", float(fstate[0])
    events = tuple(map(Event, ev_t[:nev].tolist(), ev_e[:nev].tolist(),
                       ev_from[:nev].tolist(), ev_to[:nev].tolist()))
    stats = SimulationStats(int(istate[kr.I_STEPS]), nev, counters.eig, 0,
                            int(istate[kr.I_EVALS]))
    keep = slice(0, max(i_out, 1))
    return SimulationResult(
        t=tt[keep].copy(), y=y_out[keep], output_names=out_names,
        x=x_out[keep] if return_states else None, state_names=tuple(system.states),
        forces=f_out[keep], regions=r_out[keep].astype(int), events=events, stats=stats,
        status=st, status_time=st_time, elements=els)
