"""Element laws of the nonlinear kernel (_nonlinear_kernel.py), compiled with numba.

The friction element follows the exact solution of the Dahl law along a
step's deflection (split at a reversal found from the cubic Hermite
deflection), the bump stop is a spring past its gap, and the tire contact
is the correction that keeps the tire from pulling.  Also the small dense
solve of the Newton steps and the element constants the kernel derives once
per run.

Element kinds (``kind``): 0 friction (par = F, β, 1/β, β/(2F)), 1 stop (k, gap_c, gap_r),
2 tire contact (k, c; ``road`` = its axle, ``static`` = its static load).

These laws are inlined into the kernel, and numba's on-disk cache keys the kernel on
_nonlinear_kernel.py's own time stamp only: after editing a law, touch that file (or clear
its ``__pycache__``), or the old compiled law is served.
"""

from __future__ import annotations

import math

import numba
import numpy as np

FRICTION, STOP, CONTACT = 0, 1, 2


@numba.njit(cache=True, inline="always")
def _dahl(G, d, F, inv_beta):  # pragma: no cover - compiled
    """Exact Dahl update along a monotone deflection change d: (G_new, dG/dd)."""
    if F == 0.0:
        return 0.0, 0.0
    if d == 0.0:
        return G, 0.0
    sg = 1.0 if d > 0.0 else -1.0
    target = F * sg
    e = math.exp(-abs(d) * inv_beta)
    return target + (G - target) * e, (target - G) * sg * e * inv_beta


@numba.njit(cache=True, inline="always")
def _stored_loss(G0, G1, d, F, beta, store):  # pragma: no cover - compiled
    """Energy lost along a monotone deflection change d from force G0 to G1.

    ∫G dδ = F·|d| + sgn(d)·β·(G0 − G1) (the Dahl law integrated), less the
    change of the stored G²·store, store = β/(2F): the element stores that
    like a pre-sliding spring.
    """
    work = F * abs(d) + (beta if d > 0.0 else -beta) * (G0 - G1)
    return max(work - store * (G1 * G1 - G0 * G0), 0.0)


@numba.njit(cache=True, inline="always")
def _turning_point(s0, v0, s1, v1, h):  # pragma: no cover - compiled
    """Deflection at the reversal inside a step, from the cubic Hermite through (s, v) at both ends."""
    m0, m1 = h * v0, h * v1
    a = 6.0 * s0 + 3.0 * m0 - 6.0 * s1 + 3.0 * m1
    b = -6.0 * s0 - 4.0 * m0 + 6.0 * s1 - 2.0 * m1
    c = m0
    tau = v0 / (v0 - v1)  # linear rate: the fallback
    if abs(a) > 1e-12 * (abs(b) + abs(c)):
        disc = max(b * b - 4.0 * a * c, 0.0)
        q = -0.5 * (b + math.copysign(math.sqrt(disc), b))
        for root in (q / a, c / q if q != 0.0 else -1.0):
            if 0.0 <= root <= 1.0:
                tau = root
                break
    elif b != 0.0 and 0.0 <= -c / b <= 1.0:
        tau = -c / b
    t2, t3 = tau * tau, tau * tau * tau
    return (2 * t3 - 3 * t2 + 1) * s0 + (t3 - 2 * t2 + tau) * m0 + (-2 * t3 + 3 * t2) * s1 + (t3 - t2) * m1


@numba.njit(cache=True, inline="always")
def _friction(G0, s0, v0, s1, v1, F, inv_beta, h):  # pragma: no cover - compiled
    """Friction force at the step end and its slope dG/ds1 (split at a reversal)."""
    if v0 * v1 < 0.0:
        s_turn = _turning_point(s0, v0, s1, v1, h)
        G_mid, _ = _dahl(G0, s_turn - s0, F, inv_beta)
        return _dahl(G_mid, s1 - s_turn, F, inv_beta)
    return _dahl(G0, s1 - s0, F, inv_beta)


@numba.njit(cache=True, inline="always")
def _dissipated(G0, s0, v0, G1, s1, v1, F, beta, inv_beta, store, h):  # pragma: no cover - compiled
    """Energy a Dahl element dissipates in a step from (G0, s0) to (G1, s1); it follows
    from the end values alone, with no exp, but for a reversal's turning point."""
    if F == 0.0:
        return 0.0
    if v0 * v1 < 0.0:
        s_turn = _turning_point(s0, v0, s1, v1, h)
        G_mid, _ = _dahl(G0, s_turn - s0, F, inv_beta)
        return _stored_loss(G0, G_mid, s_turn - s0, F, beta, store) + _stored_loss(G_mid, G1, s1 - s_turn, F, beta, store)
    return _stored_loss(G0, G1, s1 - s0, F, beta, store)


@numba.njit(cache=True, inline="always")
def _element(kind, p0, p1, p2, static, road_height, road_rate, s, v, G0, s0, v0, h):  # pragma: no cover - compiled
    """Force of one element at the step end and its slopes (∂f/∂s, ∂f/∂v).

    Scalars only: array arguments would be reference-counted at every call.
    """
    if kind == FRICTION:  # p2 = 1/β
        G, dG = _friction(G0, s0, v0, s, v, p0, p2, h)
        return G, dG, 0.0
    if kind == STOP:
        if s > p1:
            return p0 * (s - p1), p0, 0.0
        if s < -p2:
            return p0 * (s + p2), p0, 0.0
        return 0.0, 0.0, 0.0
    # tire: s = −z_w, so the linear tire force is k(u + s) + c(u̇ + v); the correction stops it pulling
    total = static + p0 * (road_height + s) + p1 * (road_rate + v)
    if total < 0.0:
        return -total, -p0, -p1
    return 0.0, 0.0, 0.0


@numba.njit(cache=True, inline="always")
def _solve_small(A, b, n):  # pragma: no cover - compiled
    """Solve A[:n,:n] x = b[:n] in place; returns False if singular.

    Up to 3 unknowns (the usual case: the friction elements) by Cramer's rule
    while the determinant is well away from zero, else by partial pivoting.
    """
    if n == 1:
        if A[0, 0] == 0.0:
            return False
        b[0] /= A[0, 0]
        return True
    if n == 2:
        det = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
        size = max(abs(A[0, 0]) + abs(A[0, 1]), abs(A[1, 0]) + abs(A[1, 1]))
        if abs(det) > 1e-6 * size * size:
            b0, b1 = b[0], b[1]
            b[0], b[1] = (A[1, 1] * b0 - A[0, 1] * b1) / det, (A[0, 0] * b1 - A[1, 0] * b0) / det
            return True
    if n == 3:
        c00 = A[1, 1] * A[2, 2] - A[1, 2] * A[2, 1]
        c01 = A[1, 2] * A[2, 0] - A[1, 0] * A[2, 2]
        c02 = A[1, 0] * A[2, 1] - A[1, 1] * A[2, 0]
        det = A[0, 0] * c00 + A[0, 1] * c01 + A[0, 2] * c02
        size = 0.0
        for i in range(3):
            row = abs(A[i, 0]) + abs(A[i, 1]) + abs(A[i, 2])
            size = max(size, row)
        if abs(det) > 1e-6 * size * size * size:
            b0, b1, b2 = b[0], b[1], b[2]
            x0 = b0 * c00 + b1 * (A[0, 2] * A[2, 1] - A[0, 1] * A[2, 2]) + b2 * (A[0, 1] * A[1, 2] - A[0, 2] * A[1, 1])
            x1 = b0 * c01 + b1 * (A[0, 0] * A[2, 2] - A[0, 2] * A[2, 0]) + b2 * (A[0, 2] * A[1, 0] - A[0, 0] * A[1, 2])
            x2 = b0 * c02 + b1 * (A[0, 1] * A[2, 0] - A[0, 0] * A[2, 1]) + b2 * (A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0])
            b[0], b[1], b[2] = x0 / det, x1 / det, x2 / det
            return True
    for col in range(n):
        piv = col
        for r in range(col + 1, n):
            if abs(A[r, col]) > abs(A[piv, col]):
                piv = r
        if A[piv, col] == 0.0:
            return False
        if piv != col:
            for j in range(n):
                A[col, j], A[piv, j] = A[piv, j], A[col, j]
            b[col], b[piv] = b[piv], b[col]
        for r in range(col + 1, n):
            factor = A[r, col] / A[col, col]
            if factor != 0.0:
                for j in range(col, n):
                    A[r, j] -= factor * A[col, j]
                b[r] -= factor * b[col]
    for r in range(n - 1, -1, -1):
        acc = b[r]
        for j in range(r + 1, n):
            acc -= A[r, j] * b[j]
        b[r] = acc / A[r, r]
    return True


@numba.njit(cache=True)
def element_constants(kind, par, static, Sp, Sv, Su):  # pragma: no cover - compiled
    """What the kernel derives from the elements once per run.

    Returns ``always`` (friction with F > 0: always in the working set), the
    acceptance gain F/(2β²) of a Dahl element (its error bound per squared
    deflection change), each element's force scale (F_f or T_piv, k_bs·1 mm,
    the static tire load), the 1-norm of each deflection row, the gains of a
    tire's drift bound (k·|S_p| + c·|S_v| and c·|S_u|) and the column of each
    friction element in the energy output (-1 for the others).
    """
    nc, n = Sp.shape
    always = np.zeros(nc, dtype=np.bool_)
    accept_gain, force_scale = np.zeros(nc), np.empty(nc)
    norm_s, gain_z, gain_u = np.zeros(nc), np.zeros(nc), np.zeros(nc)
    e_column = np.full(nc, -1)
    n_energy = 0
    for c in range(nc):
        if kind[c] == FRICTION:
            e_column[c] = n_energy
            n_energy += 1
            if par[c, 0] != 0.0:
                accept_gain[c] = 0.5 * par[c, 0] / (par[c, 1] * par[c, 1])
                always[c] = True
        force_scale[c] = par[c, 0] if kind[c] == FRICTION else (par[c, 0] * 1e-3 if kind[c] == STOP else static[c])
        norm_v, norm_u = 0.0, 0.0
        for i in range(n):
            norm_s[c] += abs(Sp[c, i])
            norm_v += abs(Sv[c, i])
        for j in range(3):
            norm_u += abs(Su[c, j])
        if kind[c] == CONTACT:
            gain_z[c] = par[c, 0] * norm_s[c] + par[c, 1] * norm_v
            gain_u[c] = par[c, 1] * norm_u
    return always, accept_gain, force_scale, norm_s, gain_z, gain_u, e_column


@numba.njit(cache=True)
def quiet_matrices(always, Pp, Pv, Qp, Qv, H1, H2):  # pragma: no cover - compiled
    """The friction elements' indices, the others', and the friction rows of the full
    step's sensitivities with every friction force on the three-point hold."""
    nc, n = always.size, H1.shape[2]
    n_fr = int(always.sum())
    fric = np.empty(n_fr, dtype=np.int64)
    idle = np.empty(nc - n_fr, dtype=np.int64)
    a, b = 0, 0
    for c in range(nc):
        if always[c]:
            fric[a] = c
            a += 1
        else:
            idle[b] = c
            b += 1
    Pf, Vf, Hf = np.empty((n_fr, n_fr)), np.empty((n_fr, n_fr)), np.empty((n_fr, n))
    for a in range(n_fr):
        for b in range(n_fr):
            Pf[a, b] = Pp[0, fric[a], fric[b]] + 0.5 * Qp[0, fric[a], fric[b]]
            Vf[a, b] = Pv[0, fric[a], fric[b]] + 0.5 * Qv[0, fric[a], fric[b]]
        for i in range(n):
            Hf[a, i] = H1[0, fric[a], i] + 0.5 * H2[0, fric[a], i]
    return fric, idle, Pf, Vf, Hf
