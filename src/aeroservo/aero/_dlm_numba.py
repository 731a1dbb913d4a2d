"""Compiled (numba) doublet-lattice and vortex-lattice kernels of
:mod:`aeroservo.aero.dlm_kernel`.

The formulation is PanelAero's (2025.8, ``panelaero.DLM.calc_Ajj`` + ``panelaero.VLM.calc_Ajj``),
i.e. Rodden, Giesing & Kalman (1971) for the parabolic variant (Laschka's approximation of
the kernel integrals) and Rodden, Taylor & McIntosh (1998) for the quartic one (Desmarais'
approximation), with the steady kernel removed from the doublet-lattice increment and the
steady part taken from a horseshoe vortex lattice (Katz & Plotkin 10.4.5/10.4.7, x scaled by
1/beta). Written from the equations (and PanelAero's choice among their variants: the region
boundaries 0.001, 0.3 and 0.1, the series of Rodden 1971 eq. 33 to n = 7, the reconstruction
of alpha for the far non-planar region, the d1/d2 quadrant flags of the quartic kernel, the
r1 = 0 limits K1 = -2, K2 = 4 downstream and 0 upstream of the sending point, the row zeroing
of the vortex lattice when a collocation point lies on a trailing line), not translated from
PanelAero's array code. The two agree to round-off (1e-16 to 1e-13 relative per matrix).

Organization (the speed-relevant part; see the module docstring of ``dlm_kernel``):

* one receiving box per ``prange`` iteration, the sending boxes and all reduced frequencies
  of one Mach number inside it, sequentially: a row's arithmetic does not depend on the
  thread that computes it, so the result is bit-identical for any number of threads;
* the spanwise quadrature of a pair is a fixed real linear combination of the kernel values
  at the 3 (parabolic) or 5 (quartic) points of the sending doublet line: its weights depend
  on the geometry only and are computed once per pair, not once per frequency;
* at each point the frequency-independent parts of the kernel (r1, R, u1, the exponentials
  of the integral approximation, K10, K20, the direction cosines) are computed once; per
  frequency remain the 11/12-term sums, two sine/cosine pairs and a few products;
* the non-planar kernel (K2, its J0 sums) is skipped where PanelAero's non-planar part is
  zero (|zbar| <= 0.001 e), which is every pair of coplanar surfaces;
* the loops over the frequencies vectorize (AVX-512: 8 lanes; the frequencies are padded to a
  multiple of 8): no library calls inside them, the sine and cosine are computed here
  (:func:`_sincos`, within 2 ulp of the C library), the exponentials of Desmarais'
  approximation are successive squares (two calls to exp per point instead of twelve).

No fast-math: the compiled arithmetic is IEEE, in the order written, so vectorized and scalar
lanes, and any number of threads, give the same bits.

Why one module of about 700 lines: numba's on-disk cache (``cache=True``) checks only the
source file of the function it compiles, so kernels that call helpers in other modules could
keep stale machine code after a helper changes; the compiled kernel and its helpers therefore
live in one file (as :mod:`aeroservo.nonlinear._kernel` does).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

# Desmarais' 12-term exponential approximation of 1 - u / sqrt(1 + u^2) (Rodden et al. 1998):
# sum a_n exp(-p_n u), p_n = 2^n b
_DES_A = np.array([0.000319759140, -0.000055461471, 0.002726074362, 0.005749551566,
                   0.031455895072, 0.106031126212, 0.406838011567, 0.798112357155,
                   -0.417749229098, 0.077480713894, -0.012677284771, 0.001787032960])
_DES_B = 0.009054814793
_DES_P = np.array([(2.0 ** n) * _DES_B for n in range(1, 13)])
_DES_P2 = np.array([(2.0 ** n) ** 2.0 * _DES_B ** 2.0 for n in range(1, 13)])

# Laschka's 11-term approximation (Rodden et al. 1971; Blair 1992 p. 89): p_n = n c
_LAS_A = np.array([+0.24186198, -2.7918027, +24.991079, -111.59196, +271.43549, -305.75288,
                   -41.183630, +545.98537, -644.78155, +328.72755, -64.279511])
_LAS_C = 0.372
_LAS_P = np.array([n * _LAS_C for n in range(1, 12)])
_LAS_P2 = np.array([n ** 2.0 * _LAS_C ** 2.0 for n in range(1, 12)])

#: the vortex lattice's tolerance for a point on a vortex line (PanelAero's ``epsilon``)
VLM_EPSILON = 10e-6

_PI = math.pi
_INV_4PI = 1.0 / (4.0 * math.pi)

# spanwise points of the sending doublet line, in units of the semi-width e
_POINTS_QUARTIC = np.array([-1.0, -0.5, 0.0, 0.5, 1.0])
_POINTS_PARABOLIC = np.array([-1.0, 0.0, 1.0])


# --------------------------------------------------------------------------------------------
# steady part: horseshoe vortices
# --------------------------------------------------------------------------------------------


@njit(cache=True, error_model="numpy")
def _vlm_row(i, p0, p1, p3, normal, area, chord, beta, out, d1, d2, d3):
    """Row ``i`` (collocation point ``p0[i]``) of the steady normalwash matrix into ``out``.

    ``d1, d2, d3`` are scratch rows. A collocation point within VLM_EPSILON of a vortex end
    (or of a trailing line, in the y-z plane) zeroes the matching parts of the whole row, as
    PanelAero does; one within VLM_EPSILON of a bound vortex line zeroes that entry.
    """
    n = p1.shape[0]
    x0 = p0[i, 0] / beta
    y0 = p0[i, 1]
    z0 = p0[i, 2]
    nz = normal[i, 2]
    ny = normal[i, 1]
    kill1 = False
    kill2 = False
    kill3 = False
    for j in range(n):
        ax = p1[j, 0] / beta
        ay = p1[j, 1]
        az = p1[j, 2]
        bx = p3[j, 0] / beta
        by = p3[j, 1]
        bz = p3[j, 2]
        r1x = x0 - ax
        r1y = y0 - ay
        r1z = z0 - az
        r2x = x0 - bx
        r2y = y0 - by
        r2z = z0 - bz
        cx = r1y * r2z - r1z * r2y
        cy = -r1x * r2z + r1z * r2x
        cz = r1x * r2y - r1y * r2x
        mod = math.sqrt(cx * cx + cy * cy + cz * cz)
        r1 = math.sqrt(r1x * r1x + r1y * r1y + r1z * r1z)
        r2 = math.sqrt(r2x * r2x + r2y * r2y + r2z * r2z)
        lx = bx - ax
        ly = by - ay
        lz = bz - az
        r0r1 = lx * r1x + ly * r1y + lz * r1z
        r0r2 = lx * r2x + ly * r2y + lz * r2z
        base = _INV_4PI / (mod * mod) * (r0r1 / r1 - r0r2 / r2)
        if mod < VLM_EPSILON:
            d1[j] = 0.0
        else:
            d1[j] = cz * base * nz + cy * base * ny
        if r1 < VLM_EPSILON or r2 < VLM_EPSILON:
            kill1 = True
        # inner trailing leg (from p1 to +x infinity)
        s2 = math.sqrt(r1y * r1y + r1z * r1z)
        b2 = -_INV_4PI * (1.0 + r1x / r1) / s2
        d2[j] = (r1y / s2) * b2 * nz + (-r1z / s2) * b2 * ny
        if r1 < VLM_EPSILON or s2 < VLM_EPSILON:
            kill2 = True
        # outer trailing leg (from +x infinity to p3)
        s3 = math.sqrt(r2y * r2y + r2z * r2z)
        b3 = -_INV_4PI * (r2x / r2 + 1.0) / s3
        d3[j] = (-r2y / s3) * b3 * nz + (r2z / s3) * b3 * ny
        if r2 < VLM_EPSILON or s3 < VLM_EPSILON:
            kill3 = True
    for j in range(n):
        d = 0.0
        if not kill1:
            d += d1[j]
        if not kill2:
            d += d2[j]
        if not kill3:
            d += d3[j]
        out[j] = d * 0.5 * area[j] / (area[j] / chord[j])


# --------------------------------------------------------------------------------------------
# oscillatory increment: quadrature weights of a pair
# --------------------------------------------------------------------------------------------


@njit(cache=True, error_model="numpy", inline="always")
def _region(y, z, e):
    """The geometric quantities shared by both variants; see Rodden 1971 eqs. 31-33."""
    y2 = y * y
    z2 = z * z
    e2 = e * e
    az = abs(z)
    ze = az / e
    den = y2 + z2 - e2
    ratio = 2.0 * e * az / den
    lg = math.log(((y - e) ** 2 + z2) / ((y + e) ** 2 + z2))
    i0 = ze <= 0.001
    ia = (abs(ratio) <= 0.3) and (ze > 0.001)
    ir = (abs(ratio) > 0.3) and (ze > 0.001)
    alpha = 0.0
    if ia:
        fs = 0.0
        r2 = ratio * ratio
        rp = 1.0
        sgn = 1.0
        for m in range(2, 8):
            fs += sgn / (2.0 * m - 1.0) * rp
            rp *= r2
            sgn = -sgn
        alpha = 4.0 * (e2 * e2) / (den * den) * fs
    return y2, z2, e2, az, ze, den, ratio, lg, i0, ia, ir, alpha


@njit(cache=True, error_model="numpy")
def _weights_parabolic(y, z, e, chord, w1, w2):
    """Weights of P1 and P2 at (-e, 0, e) in the normalwash of a pair (Rodden 1971 eqs. 28-41).

    Returns False when the non-planar part is zero (then ``w2`` is not set).
    """
    y2, z2, e2, az, ze, den, ratio, lg, i0, ia, ir, alpha = _region(y, z, e)
    f = 0.0
    if i0:
        f = 2.0 * e / (y2 - e2)
    elif ia:
        f = 2.0 * e / den * (1.0 - alpha * z2 / e2)
    elif ir:
        f = 1.0 / az * math.atan2(2.0 * e * az, den)
    ca0 = 1.0 / (2.0 * e2)
    cb0 = 1.0 / (2.0 * e)
    # planar part: chord/(8 pi) * [(y2 - z2) A + y B + C) F + (B/2 + y A) L + 2 e A]
    q = chord / (_PI * 8.0)
    a_a = (y2 - z2) * f + y * lg + 2.0 * e
    a_b = y * f + 0.5 * lg
    a_c = f
    w1[0] = q * (a_a * ca0 - a_b * cb0)
    w1[1] = q * (-2.0 * a_a * ca0 + a_c)
    w1[2] = q * (a_a * ca0 + a_b * cb0)
    inv_r = 1.0 / ratio
    ib = (abs(inv_r) <= 0.1) and (ze > 0.001)
    ic = (abs(inv_r) > 0.1) and (ze > 0.001)
    if ib:
        s = y2 + z2
        gp = 1.0 / ((y + e) ** 2 + z2)
        gm = 1.0 / ((y - e) ** 2 + z2)
        p = chord / (16.0 * _PI * z2)
        b_a = p * (s * f + gp * (s * y + (y2 - z2) * e) - gm * (s * y - (y2 - z2) * e))
        b_b = p * (y * f + gp * (s + y * e) - gm * (s - y * e))
        b_c = p * (f + gp * (y + e) - gm * (y - e))
    elif ic:
        if ir:
            alpha = (1.0 - f * den / (2.0 * e)) / z2 * e2
        elif not ia:
            alpha = 0.0
        s = y2 + z2
        h = 1.0 / (((y + e) ** 2 + z2) * ((y - e) ** 2 + z2))
        p = chord * e / (8.0 * _PI * den)
        g = alpha / e2
        b_a = p * (h * 2.0 * (s + e2) * e2 - g * s)
        b_b = p * (h * 4.0 * y * e2 - g * y)
        b_c = p * (h * 2.0 * (s + e2) - g)
    else:
        return False
    w2[0] = b_a * ca0 - b_b * cb0
    w2[1] = -2.0 * b_a * ca0 + b_c
    w2[2] = b_a * ca0 + b_b * cb0
    return True


@njit(cache=True, error_model="numpy")
def _weights_quartic(y, z, e, chord, w1, w2):
    """Weights of P1 and P2 at (-e, -e/2, 0, e/2, e) in the normalwash of a pair
    (Rodden 1998 eqs. 15-34). Returns False when the non-planar part is zero."""
    y2, z2, e2, az, ze, den, ratio, lg, i0, ia, ir, alpha = _region(y, z, e)
    e3 = e2 * e
    e4 = e2 * e2
    y4 = y2 * y2
    z4 = z2 * z2
    if den > 0.0:
        d1 = 1.0
        d2 = 0.0
    elif den == 0.0:
        d1 = 0.0
        d2 = 0.5
    elif den < 0.0:
        d1 = 1.0
        d2 = 1.0
    else:
        d1 = 0.0
        d2 = 0.0
    eps = 0.0
    if i0:
        eps = 2.0 * e / (y2 - e2)
    elif ia:
        eps = alpha
    elif ir:
        eps = e2 / z2 * (1.0 - 1.0 / ratio * math.atan(ratio))
    f = 0.0
    if i0:
        f = d1 * 2.0 * e / (y2 - e2)
    elif ia or ir:
        f = d1 * 2.0 * e / den * (1.0 - eps * z2 / e2) + d2 * _PI / az
    # coefficient vectors of A..E on the five points
    ca = -1.0 / (6.0 * e2)
    cb = 1.0 / (6.0 * e)
    cd = -2.0 / (3.0 * e3)
    ce = 2.0 / (3.0 * e4)
    q = chord / (_PI * 8.0)
    a_a = (y2 - z2) * f + y * lg + 2.0 * e
    a_b = y * f + 0.5 * lg
    a_c = f
    a_d = y * (y2 - 3.0 * z2) * f + 0.5 * (3.0 * y2 - z2) * lg + 2.0 * e * 2.0 * y
    a_e = ((y4 - 6.0 * y2 * z2 + z4) * f + 2.0 * y * (y2 - z2) * lg
           + 2.0 * e * (3.0 * y2 - z2 + 1.0 / 3.0 * e2))
    _combine5(q * a_a * ca, q * a_b * cb, q * a_c, q * a_d * cd, q * a_e * ce, w1)
    inv_r = 1.0 / ratio
    ib = (abs(inv_r) <= 0.1) and (ze > 0.001)
    ic = (abs(inv_r) > 0.1) and (ze > 0.001)
    if ib:
        s = y2 + z2
        gp = 1.0 / ((y + e) ** 2 + z2)
        gm = 1.0 / ((y - e) ** 2 + z2)
        p = chord / (16.0 * _PI * z2)
        t4 = y4 - 2.0 * y2 * z2 - 3.0 * z4
        t5 = y4 - 6.0 * y2 * z2 + z4
        t3 = (y2 - 3.0 * z2) * y * e
        b_a = s * f + gp * (s * y + (y2 - z2) * e) - gm * (s * y - (y2 - z2) * e)
        b_b = y * f + gp * (s + y * e) - gm * (s - y * e)
        b_c = f + gp * (y + e) - gm * (y - e)
        b_d = (y * (y2 + 3.0 * z2) * f + gp * (y4 - z4 + t3) - gm * (y4 - z4 - t3)
               + z2 * lg)
        b_e = ((y4 + 6.0 * y2 * z2 - 3.0 * z4) * f + gp * (t4 * y + t5 * e)
               - gm * (t4 * y - t5 * e) + 4.0 * z2 * (e + y * lg))
        _combine5(p * b_a * ca, p * b_b * cb, p * b_c, p * b_d * cd, p * b_e * ce, w2)
        return True
    if ic:
        s = y2 + z2
        h = 1.0 / (((y + e) ** 2 + z2) * ((y - e) ** 2 + z2))
        g = (d1 * eps + e2 / z2 * (1.0 - d1 - d2 * _PI / ratio)) / e2
        p = chord * e / (8.0 * _PI * den)
        y6 = y4 * y2
        z6 = z4 * z2
        b_a = p * (h * 2.0 * (s + e2) * e2 - g * s)
        b_b = p * (h * 4.0 * y * e2 - g * y)
        b_c = p * (h * 2.0 * (s + e2) - g)
        b_d = (p * (h * 2.0 * y * (y4 - 2.0 * e2 * y2 + 2.0 * y2 * z2 + 3.0 * e4
                                   + 2.0 * e2 * z2 + z4)
                    - g * y * (y2 + 3.0 * z2))
               + q * 0.5 * lg)
        b_e = (p * (h * 2.0 * (3.0 * y6 - 7.0 * e2 * y4 + 5.0 * y4 * z2 + 6.0 * e4 * y2
                               + 6.0 * e2 * y2 * z2 - 3.0 * e2 * z4 - z6 + y2 * z4
                               - 2.0 * e4 * z2)
                    - g * (y4 + 6.0 * y2 * z2 - 3.0 * z4))
               + q * 2.0 * (e + y * lg))
        _combine5(b_a * ca, b_b * cb, b_c, b_d * cd, b_e * ce, w2)
        return True
    return False


@njit(cache=True, error_model="numpy", inline="always")
def _combine5(a, b, c, d, e, w):
    """w = a (1,-16,30,-16,1) + b (1,-8,0,8,-1) + c (0,0,1,0,0) + d (1,-2,0,2,-1)
    + e (1,-4,6,-4,1) (the quartic coefficients' differences over the five points)."""
    w[0] = a + b + d + e
    w[1] = -16.0 * a - 8.0 * b - 2.0 * d - 4.0 * e
    w[2] = 30.0 * a + c + 6.0 * e
    w[3] = -16.0 * a + 8.0 * b + 2.0 * d - 4.0 * e
    w[4] = a - b - d + e


# --------------------------------------------------------------------------------------------
# oscillatory increment: the kernel at one point, all frequencies
# --------------------------------------------------------------------------------------------

# sine and cosine (vectorizable): Cody-Waite reduction by pi/2 in three parts (fdlibm's
# 33-bit pieces, exact products for |n| < 2^20) and fdlibm's minimax polynomials on
# [-pi/4, pi/4]; within 2 ulp of the C library for |x| < 1e6 (dlm_kernel keeps the phases
# below that)
_INVPIO2 = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e+00
_PIO2_2 = 6.07710050630396597660e-11
_PIO2_2T = 2.02226624879595063154e-21
_S1 = -1.66666666666666324348e-01
_S2 = 8.33333333332248946124e-03
_S3 = -1.98412698298579493134e-04
_S4 = 2.75573137070700676789e-06
_S5 = -2.50507602534068634195e-08
_S6 = 1.58969099521155010221e-10
_C1 = 4.16666666666666019037e-02
_C2 = -1.38888888888741095749e-03
_C3 = 2.48015872894767294178e-05
_C4 = -2.75573143513906633035e-07
_C5 = 2.08757232129817482790e-09
_C6 = -1.13596475577881948265e-11


@njit(cache=True, error_model="numpy", inline="always")
def _sincos(x):
    """(sin x, cos x) without library calls, so that loops over it vectorize."""
    fn = math.floor(x * _INVPIO2 + 0.5)
    r = ((x - fn * _PIO2_1) - fn * _PIO2_2) - fn * _PIO2_2T
    z = r * r
    s = r + r * z * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
    hz = 0.5 * z
    w = 1.0 - hz
    c = w + (((1.0 - w) - hz) + z * z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (
        _C5 + z * _C6))))))
    # quadrant n mod 4: (s, c), (c, -s), (-s, -c), (-c, s), selected without branches
    q = np.int64(fn)
    odd = np.float64(q & 1)
    even = 1.0 - odd
    sn = 1.0 - 2.0 * np.float64((q >> 1) & 1)
    cs = 1.0 - 2.0 * np.float64(((q + 1) >> 1) & 1)
    return sn * (even * s + odd * c), cs * (even * c + odd * s)


@njit(cache=True, error_model="numpy", inline="always")
def _exponentials(quartic, uu, ex):
    """ex[n] = a_n exp(-p_n u) of the integral approximation (Desmarais: p_{n+1} = 2 p_n, so
    all but two are squares; Laschka: p_n = n c, so powers of exp(-c u))."""
    if quartic:
        for n0 in range(0, 12, 6):
            x = math.exp(-_DES_P[n0] * uu)
            for n in range(n0, n0 + 6):
                ex[n] = _DES_A[n] * x
                x *= x
    else:
        x = math.exp(-_LAS_C * uu)
        xn = x
        for n in range(11):
            ex[n] = _LAS_A[n] * xn
            xn *= x


@njit(cache=True, error_model="numpy")
def _kernel_point(quartic, xbar, ybar, zbar, ebar, tanl, cg, sg, mach, beta2, ks, want2,
                  wp1, wp2, ex, acc_r, acc_i, work):
    """acc += wp1 P1 + wp2 P2 at spanwise point ``ebar`` for all frequencies ``ks``: P1, P2
    the planar and non-planar kernels times exp(-i k x0) minus their steady values (Rodden
    1971 eqs. 7-16, 27b, 36b, A.1-A.9; T2 with the 1/r1^2 taken out); P2 only if ``want2``.
    ``work`` is (7, len(ks)) scratch."""
    nk = ks.shape[0]
    yb = ybar - ebar
    r1 = math.sqrt(yb * yb + zbar * zbar)
    xp = xbar - ebar * tanl
    rr = math.sqrt(xp * xp + beta2 * (r1 * r1))
    t1 = cg
    t2 = zbar * (zbar * cg + yb * sg)
    k10 = -1.0 - xp / rr
    k20 = 2.0 + xp * (2.0 + beta2 * (r1 * r1) / (rr * rr)) / rr
    if r1 == 0.0:
        # the limits of K1, K2 on the doublet line: -2, 4 downstream, 0 upstream
        if xbar >= 0.0:
            k1c = -2.0
            k2c = 4.0
        else:
            k1c = 0.0
            k2c = 0.0
        for m in range(nk):
            sx, cx = _sincos(ks[m] * xp)
            er = cx
            ei = -sx
            dr = wp1 * (-(k1c * er - k10) * t1)
            di = wp1 * (-(k1c * ei) * t1)
            if want2:
                dr += wp2 * (-(k2c * er - k20) * t2)
                di += wp2 * (-(k2c * ei) * t2)
            acc_r[m] += dr
            acc_i[m] += di
        return
    u1 = ((mach * rr - xbar) + ebar * tanl) / (beta2 * r1)
    neg = u1 < 0.0
    uu = -u1 if neg else u1
    qq = math.sqrt(1.0 + u1 * u1)
    s1 = 1.0 - uu / qq
    s3 = uu / (qq * qq * qq)
    _exponentials(quartic, uu, ex)
    c1 = mach * r1 / rr / qq
    c2 = mach * mach * (r1 * r1) / (rr * rr) / qq
    c3 = mach * r1 * ((1.0 + u1 * u1) * beta2 * (r1 * r1) / (rr * rr) + 2.0
                      + mach * r1 * u1 / rr) / rr / (qq * qq * qq)
    # the sums of the exponential approximation at u = |u1| (I0 = sp - i k1 si,
    # J0 = sj - i k1 sjy) and, for u1 < 0, their real parts at u = 0 (s0, s0j)
    kka = work[0]
    si = work[1]
    sp = work[2]
    sj = work[3]
    sjy = work[4]
    s0 = work[5]
    s0j = work[6]
    for m in range(nk):
        k1 = ks[m] * r1
        kka[m] = k1 * k1
        si[m] = 0.0
        sp[m] = 0.0
        sj[m] = 0.0
        sjy[m] = 0.0
        s0[m] = 0.0
        s0j[m] = 0.0
    nt = 12 if quartic else 11
    for n in range(nt):
        if quartic:
            a = _DES_A[n]
            p = _DES_P[n]
            p2 = _DES_P2[n]
        else:
            a = _LAS_A[n]
            p = _LAS_P[n]
            p2 = _LAS_P2[n]
        en = ex[n]
        if want2:
            pu = p * uu
            p2x = 2.0 * p
            if neg:
                for m in range(nk):
                    kk = kka[m]
                    d = p2 + kk
                    v = 1.0 / d
                    w = en * v
                    si[m] += w
                    sp[m] += w * p
                    w2 = w * v
                    sj[m] += w2 * (p2 - kk + pu * d)
                    sjy[m] += w2 * (p2x + uu * d)
                    av = a * v
                    s0[m] += av
                    s0j[m] += av * v * (p2 - kk)
            else:
                for m in range(nk):
                    kk = kka[m]
                    d = p2 + kk
                    v = 1.0 / d
                    w = en * v
                    si[m] += w
                    sp[m] += w * p
                    w2 = w * v
                    sj[m] += w2 * (p2 - kk + pu * d)
                    sjy[m] += w2 * (p2x + uu * d)
        elif neg:
            for m in range(nk):
                v = 1.0 / (p2 + kka[m])
                w = en * v
                si[m] += w
                sp[m] += w * p
                s0[m] += a * v
        else:
            for m in range(nk):
                v = 1.0 / (p2 + kka[m])
                w = en * v
                si[m] += w
                sp[m] += w * p
    sgn = 1.0 if neg else -1.0  # sign of Im exp(-i k1 u1) / sin(k1 |u1|)
    fneg = 1.0 if neg else 0.0
    for m in range(nk):
        k = ks[m]
        k1 = k * r1
        kk = kka[m]
        i0r = sp[m]
        i0i = -k1 * si[m]
        t = k1 * uu
        st, ct = _sincos(t)
        # I1(|u1|) = (s1 - i k1 I0) exp(-i k1 |u1|); for u1 < 0: 2 Re I1(0) - conj(I1(|u1|))
        ar = s1 + k1 * i0i
        ai = -k1 * i0r
        i1r = ar * ct + ai * st
        i1i = ai * ct - ar * st
        i1r = fneg * (2.0 * (1.0 - kk * s0[m])) + (1.0 - 2.0 * fneg) * i1r
        ejr = ct
        eji = sgn * st
        sx, cx = _sincos(k * xp)
        er = cx
        ei = -sx
        k1r = -i1r - ejr * c1
        k1i = -i1i - eji * c1
        p1r = -((k1r * er - k1i * ei) - k10) * t1
        p1i = -(k1r * ei + k1i * er) * t1
        acc_r[m] += wp1 * p1r
        acc_i[m] += wp1 * p1i
        if want2:
            br = 2.0 * s1 - s3 + k1 * i0i + kk * sj[m]
            bi = t * s1 - k1 * i0r - kk * k1 * sjy[m]
            i2r = (br * ct + bi * st) / 3.0
            i2i = (bi * ct - br * st) / 3.0
            i2r = (fneg * (2.0 * (2.0 - kk * s0[m] + kk * s0j[m]) / 3.0)
                   + (1.0 - 2.0 * fneg) * i2r)
            # K2 = 3 I2 + exp(-i k1 u1) (i k1 c2 + c3)
            k2r = 3.0 * i2r + ejr * c3 - eji * k1 * c2
            k2i = 3.0 * i2i + eji * c3 + ejr * k1 * c2
            p2r = -((k2r * er - k2i * ei) - k20) * t2
            p2i = -(k2r * ei + k2i * er) * t2
            acc_r[m] += wp2 * p2r
            acc_i[m] += wp2 * p2i


# --------------------------------------------------------------------------------------------
# rows
# --------------------------------------------------------------------------------------------


@njit(cache=True, error_model="numpy")
def _dlm_row(i, pr, ps, e_s, sin_g, cos_g, tan_l, gamma, chord, mach, ks, quartic,
             out_re, out_im, ex, acc_r, acc_i, w1, w2, work):
    """Row ``i`` of the oscillatory increment, all sending boxes and frequencies (``ks`` may
    be padded beyond the ``out_re.shape[0]`` frequencies written out)."""
    n = ps.shape[0]
    nk = ks.shape[0]
    beta2 = 1.0 - mach * mach
    pts = _POINTS_QUARTIC if quartic else _POINTS_PARABOLIC
    npt = pts.shape[0]
    for j in range(n):
        xsr = pr[i, 0] - ps[j, 0]
        ysr = pr[i, 1] - ps[j, 1]
        zsr = pr[i, 2] - ps[j, 2]
        e = e_s[j]
        ybar = ysr * cos_g[j] + zsr * sin_g[j]
        zbar = zsr * cos_g[j] - ysr * sin_g[j]
        if gamma[j] == gamma[i]:
            cg = 1.0
            sg = 0.0
        else:
            gsr = gamma[j] - gamma[i]
            cg = math.cos(gsr)
            sg = math.sin(gsr)
        if quartic:
            nonplanar = _weights_quartic(ybar, zbar, e, chord[j], w1, w2)
        else:
            nonplanar = _weights_parabolic(ybar, zbar, e, chord[j], w1, w2)
        for m in range(nk):
            acc_r[m] = 0.0
            acc_i[m] = 0.0
        for p in range(npt):
            _kernel_point(quartic, xsr, ybar, zbar, pts[p] * e, tan_l[j], cg, sg, mach, beta2,
                          ks, nonplanar, w1[p], w2[p], ex, acc_r, acc_i, work)
        for m in range(out_re.shape[0]):
            out_re[m, j] = acc_r[m]
            out_im[m, j] = acc_i[m]


@njit(cache=True, parallel=True, error_model="numpy")
def aic_rows(pr, pm, pp, ps, normal, area, chord, e_s, sin_g, cos_g, tan_l, gamma, mach,
             ks, kpos, n_k, quartic, col_a, col_b, out_plus, out_minus):
    """Normalwash influence rows of the receiving boxes 0 .. out_plus.shape[1] - 1.

    Parameters (all boxes of the grid, n; PanelAero's aerogrid arrays)
    ------------------------------------------------------------------
    pr, pm, pp, ps : (n, 3) collocation points, doublet-line ends (1/4 chord, left and right
        edges) and sending points (1/4 chord mid-span).
    normal, area, chord : (n, 3), (n,), (n,).
    e_s, sin_g, cos_g, tan_l, gamma : (n,) semi-width, dihedral sine and cosine, sweep
        tangent, dihedral angle of each box (from pm, pp).
    mach : float.
    ks : (m,) the frequencies omega/V > 0; kpos : (m,) their positions in the output's first
        axis (of length n_k; the others are k = 0: steady part only).
    quartic : bool, quartic (Desmarais) or parabolic (Laschka) variant.
    col_a, col_b : (c,) column c of the output is column col_a[c] of the matrix, plus (in
        out_plus) or minus (in out_minus) column col_b[c] if col_b[c] >= 0.
    out_plus, out_minus : (n_k, r, c) complex; out_minus may have shape (0, 0, 0).

    Each output element is computed as PanelAero's A = VLM + DLM increment is summed in
    :mod:`aeroservo.aero.dlm`: (steady + oscillatory), then the pair sum or difference.
    """
    n = pr.shape[0]
    n_rows = out_plus.shape[1]
    n_out = out_plus.shape[2]
    nm = ks.shape[0]
    minus = out_minus.shape[0] > 0
    beta = (1.0 - mach ** 2.0) ** 0.5
    npt = 5 if quartic else 3
    # the frequency loops vectorize: pad them to a multiple of 8 lanes (repeating the last k)
    npad = max(8, ((nm + 7) // 8) * 8)
    ks_pad = np.empty(npad)
    for m in range(npad):
        ks_pad[m] = ks[min(m, nm - 1)] if nm > 0 else 1.0
    for i in prange(n_rows):
        vrow = np.empty(n)
        d1 = np.empty(n)
        d2 = np.empty(n)
        d3 = np.empty(n)
        dre = np.zeros((max(nm, 1), n))
        dim = np.zeros((max(nm, 1), n))
        ex = np.empty(12)
        acc_r = np.empty(npad)
        acc_i = np.empty(npad)
        work = np.empty((7, npad))
        w1 = np.empty(npt)
        w2 = np.empty(npt)
        _vlm_row(i, pr, pm, pp, normal, area, chord, beta, vrow, d1, d2, d3)
        if nm > 0:
            _dlm_row(i, pr, ps, e_s, sin_g, cos_g, tan_l, gamma, chord, mach, ks_pad, quartic,
                     dre, dim, ex, acc_r, acc_i, w1, w2, work)
        for kk in range(n_k):
            m = -1
            for q in range(nm):
                if kpos[q] == kk:
                    m = q
            for c in range(n_out):
                a = col_a[c]
                b = col_b[c]
                ar = vrow[a]
                ai = 0.0
                if m >= 0:
                    ar = vrow[a] + dre[m, a]
                    ai = dim[m, a]
                if b >= 0:
                    br = vrow[b]
                    bi = 0.0
                    if m >= 0:
                        br = vrow[b] + dre[m, b]
                        bi = dim[m, b]
                    out_plus[kk, i, c] = complex(ar + br, ai + bi)
                    if minus:
                        out_minus[kk, i, c] = complex(ar - br, ai - bi)
                else:
                    out_plus[kk, i, c] = complex(ar, ai)
                    if minus:
                        out_minus[kk, i, c] = complex(ar, ai)
