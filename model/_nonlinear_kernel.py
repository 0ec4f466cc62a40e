"""Compiled time stepping of the nonlinear model (numba).

Each step is the exact step of the linear part with the nonlinear element
forces f as extra inputs:

    x[k+1] = Φ x[k] + Γ0 u[k] + Γ1 u[k+1] + H0 f[k] + H1 f[k+1] (+ H2 κ),

f linear over the step, or quadratic through f[k−1], f[k], f[k+1] (the
curvature κ; third order) where an element's force is smooth.  f[k+1]
depends on x[k+1] only through each element's deflection s = R q and rate
v = R q̇, so the implicit equation is solved by Newton's method in the space
of the few element forces.  The friction force follows the exact solution
of the Dahl law along the step's deflection (split at a reversal found from
the cubic Hermite deflection).  A step in which a stop engages or releases
or a tire leaves or meets the road (an impact), a friction element reverses,
or a force bends more than its hold follows is redone in sub-steps:
``level_parts[IMPACT]`` of them for an impact, ``level_parts[REVERSAL]`` for
the rest.

Newton's method runs over a working set: the friction elements and the
elements loaded at the step start.  A stop inside its gap or a tire on the
road has zero force and slope; it is checked at the step end against a bound
on the drift of its deflection and rate since they were last formed, and
joins the set only if it may have crossed its kink.

Element kinds (``kind``): 0 friction (par = F, β, 1/β, β/(2F)), 1 stop (k, gap_c, gap_r),
2 tire contact (k, c; ``road`` = its axle, ``static`` = its static load).
"""

from __future__ import annotations

import math

import numba
import numpy as np

FRICTION, STOP, CONTACT = 0, 1, 2
MAX_NEWTON = 50
REVERSAL, IMPACT = 1, 2  # the sub-step levels: a friction reversal or bend; an impact
# A step is redone in sub-steps where its hold misses too much of an element's force: the
# straight hold (after a sub-stepped step) its second difference, the quadratic hold its third,
# per (1 ms)² or (1 ms)³, as fractions of the element's force scale (F_f or T_piv, k_bs·1 mm,
# the static tire load).  Chosen on the reference cases of tests/test_nonlinear.py at 1 ms.
BEND_LIMIT, CURVE_LIMIT = 0.001, 0.002  # stops and tires
BEND_LIMIT_FRICTION, CURVE_LIMIT_FRICTION = 0.002, 0.005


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


# reassociation lets LLVM vectorize the dot products; NaN and inf keep their meaning
@numba.njit(cache=True, nogil=True, fastmath={"reassoc", "contract"})
def nonlinear_recursion(u, dt, level_parts, z0, s0, v0, rot, Phi, G0, G1, H0, H1, H2, Sp, Sv, Su, Pp, Pv, Qp, Qv,
                        kind, par, road, static, z_out, f_out, e_out):  # pragma: no cover - compiled
    """Run the implicit nonlinear recursion over the whole record.

    Every step matrix is stacked over the levels L: [l] for the sub-step
    dt/level_parts[l] (level_parts[0] = 1).  ``rot`` (L, 2, m) is the real
    modal rotation (a, b) of the linear part, or has m = 0 and then the full
    Φ (L, n, n) is used.  G0, G1 (L, 3, n) and H0, H1 (L, nc, n) are the
    input matrices of u and f, transposed (a row per input); Sp, Sv (nc, n)
    and Su (nc, 3) give the element deflections s and rates v, and Pp, Pv
    (L, nc, nc) their sensitivity to f[k+1].  H2 (L, nc, n) and Qp, Qv carry
    the curvature of the three-point hold used for a smooth element force.
    s0, v0 are s and v at t0.

    Fills z_out (N, n), f_out (N, nc) and e_out (N, nc, zeroed on entry: the
    cumulative friction dissipation, J); returns (sub-stepped steps, Newton iterations).
    """
    N = u.shape[0]
    n = z0.size
    nc = kind.size
    m = rot.shape[2]
    z = z0.copy()
    s = s0.copy()
    v = v0.copy()
    f = np.zeros(nc)
    for c in range(nc):
        if kind[c] != FRICTION:  # stops and tires act from t0; friction starts at zero
            f[c], _, _ = _element(kind[c], par[c, 0], par[c, 1], par[c, 2], static[c], u[0, max(road[c], 0)], 0.0,
                                  s[c], v[c], 0.0, s[c], v[c], dt)
    energy = np.zeros(nc)
    e_start = np.zeros(nc)
    f_prev = f.copy()
    f_prev2 = f.copy()
    force_scale = np.empty(nc)
    bend_scale = (1e-3 / dt) ** 2  # per (1 ms)², so that the same motions are resolved at every dt
    curve_scale = (1e-3 / dt) ** 3
    accept_gain = np.zeros(nc)  # F/(2β²): a Dahl element's error bound per squared deflection change
    for c in range(nc):
        if kind[c] == FRICTION and par[c, 0] != 0.0:
            accept_gain[c] = 0.5 * par[c, 0] / (par[c, 1] * par[c, 1])
    for c in range(nc):
        force_scale[c] = par[c, 0] if kind[c] == FRICTION else (par[c, 0] * 1e-3 if kind[c] == STOP else static[c])
    zs, fs, ss, vs = np.empty(n), np.empty(nc), np.empty(nc), np.empty(nc)
    z_new, f_new, s_new, v_new = np.empty(n), np.empty(nc), np.empty(nc), np.empty(nc)
    sp, vp, phi, ds, dv, rhs, fixed = np.empty(nc), np.empty(nc), np.empty(nc), np.empty(nc), np.empty(nc), np.empty(nc), np.empty(nc)
    step_of = np.empty(nc)
    smooth = np.zeros(nc)
    Pe, Ve, He = np.empty((nc, nc)), np.empty((nc, nc)), np.empty((nc, n))
    was_substepped = True
    pattern_level = -1
    jac = np.empty((nc, nc))
    active = np.empty(nc, dtype=np.int64)
    work = np.empty(nc, dtype=np.int64)
    in_work = np.zeros(nc, dtype=np.bool_)
    z_pred = np.empty(n)
    # the drift bounds of the elements outside the working set, and their rows' 1-norms
    drift_s, drift_v, drift_s_new, drift_v_new = np.zeros(nc), np.zeros(nc), np.zeros(nc), np.zeros(nc)
    drift_s0, drift_v0 = np.zeros(nc), np.zeros(nc)
    norm_s, norm_v, norm_u = np.zeros(nc), np.zeros(nc), np.zeros(nc)
    for c in range(nc):
        for i in range(n):
            norm_s[c] += abs(Sp[c, i])
            norm_v[c] += abs(Sv[c, i])
        for j in range(3):
            norm_u[c] += abs(Su[c, j])
    u_a, u_b, rate = np.empty(3), np.empty(3), np.empty(3)
    substepped = 0
    iterations = 0
    z_out[0, :] = z
    f_out[0, :] = f
    for k in range(N - 1):
        for c in range(nc):
            e_start[c] = energy[c]
        # a damped tire's force depends on the road rate, which jumps at the samples:
        # the step starts from the force with this step's rate (its right limit)
        for c in range(nc):
            if kind[c] == CONTACT and par[c, 1] != 0.0:
                r = road[c]
                road_rate = (u[k + 1, r] - u[k, r]) / dt
                if drift_s0[c] != 0.0 or drift_v0[c] != 0.0:
                    if static[c] + par[c, 0] * (u[k, r] + s[c] - drift_s0[c]) + par[c, 1] * (road_rate + v[c] - drift_v0[c]) >= 0.0:
                        f[c] = 0.0  # clear of lift-off whatever the drift
                        continue
                    a_s, a_v = 0.0, 0.0  # s, v exactly, from the coordinates at t[k]
                    for i in range(n):
                        a_s += Sp[c, i] * z[i]
                        a_v += Sv[c, i] * z[i]
                    for j in range(3):
                        a_v += Su[c, j] * u[k, j]
                    s[c], v[c] = a_s, a_v
                    drift_s0[c], drift_v0[c] = 0.0, 0.0
                f[c], _, _ = _element(CONTACT, par[c, 0], par[c, 1], 0.0, static[c], u[k, r],
                                      road_rate, s[c], v[c], 0.0, s[c], v[c], dt)
        level = 0
        while True:
            # the whole step first; if an event fell in it, again in level_parts[level] parts
            parts = level_parts[level]
            inv_parts = 1.0 / parts
            h = dt * inv_parts
            for i in range(n):
                zs[i] = z[i]
            for c in range(nc):
                fs[c], ss[c], vs[c], energy[c] = f[c], s[c], v[c], e_start[c]
                drift_s[c], drift_v[c] = drift_s0[c], drift_v0[c]
            # The three-point hold: where an element's force is smooth over the last two steps and
            # this one, it is taken quadratic through f[k-1], f[k], f[k+1] (third order) instead of
            # straight; never across an event, a sub-stepped step or in sub-steps.
            pattern_changed = level != pattern_level
            for c in range(nc):
                flag = 0.0
                if level == 0 and k > 0 and not was_substepped:
                    if kind[c] == FRICTION or (f[c] != 0.0 and f_prev[c] != 0.0):
                        flag = 1.0
                if flag != smooth[c]:
                    pattern_changed = True
                smooth[c] = flag
            if pattern_changed:  # the effective sensitivities change only with the pattern
                pattern_level = level
                for c in range(nc):
                    for d in range(nc):
                        Pe[c, d] = Pp[level, c, d] + 0.5 * smooth[d] * Qp[level, c, d]
                        Ve[c, d] = Pv[level, c, d] + 0.5 * smooth[d] * Qv[level, c, d]
                    for i in range(n):  # z's sensitivity to f[k+1] through both holds
                        He[c, i] = H1[level, c, i] + 0.5 * smooth[c] * H2[level, c, i]
            for part in range(parts):
                for j in range(3):
                    du = u[k + 1, j] - u[k, j]
                    u_a[j] = u[k, j] + du * (part * inv_parts)
                    u_b[j] = u[k, j] + du * ((part + 1) * inv_parts)
                    rate[j] = du / dt
                # the part of z at the step end that does not depend on the forces there, as
                # axpys over contiguous rows (vectorized), skipping unloaded elements
                if m > 0:
                    for i in range(m):
                        z_new[i] = rot[level, 0, i] * zs[i] - rot[level, 1, i] * zs[m + i]
                        z_new[m + i] = rot[level, 1, i] * zs[i] + rot[level, 0, i] * zs[m + i]
                else:
                    for i in range(n):
                        acc = 0.0
                        for j in range(n):
                            acc += Phi[level, i, j] * zs[j]
                        z_new[i] = acc
                for j in range(3):
                    wa, wb = u_a[j], u_b[j]
                    for i in range(n):
                        z_new[i] += G0[level, j, i] * wa + G1[level, j, i] * wb
                for c in range(nc):
                    w0 = fs[c]
                    w2 = 0.5 * (f_prev[c] - 2.0 * fs[c]) * smooth[c]
                    if w0 != 0.0 or w2 != 0.0:
                        for i in range(n):
                            z_new[i] += H0[level, c, i] * w0 + H2[level, c, i] * w2
                # Newton on the element forces at the step end, from those at its start, over the
                # working set: friction and the elements loaded at the start.  The others (a stop
                # inside its gap, a tire on the road) have zero force and slope until they cross a
                # kink: each is checked once, at the step end, and joins the set if it crossed.
                nw = 0
                for c in range(nc):
                    f_new[c] = fs[c]
                    phi[c] = 0.0
                    in_work[c] = (kind[c] == FRICTION and par[c, 0] != 0.0) or fs[c] != 0.0
                    if in_work[c]:
                        work[nw] = c
                        nw += 1
                        # s, v of element c: written out at each of its four uses, since an inlined helper
                        # taking the coordinate array made the whole kernel 40 % slower
                        a_s, a_v = 0.0, 0.0
                        if kind[c] == STOP:
                            for i in range(n):
                                a_s += Sp[c, i] * z_new[i]
                        else:
                            for i in range(n):
                                a_s += Sp[c, i] * z_new[i]
                                a_v += Sv[c, i] * z_new[i]
                            for j in range(3):
                                a_v += Su[c, j] * u_b[j]
                        sp[c], vp[c] = a_s, a_v
                has_outside = nw < nc
                if has_outside:  # kept in case one joins the set and the solve is redone
                    for i in range(n):
                        z_pred[i] = z_new[i]
                while True:
                    tolerance = 1e-6
                    its = MAX_NEWTON
                    for it in range(MAX_NEWTON):
                        residual = 0.0
                        scale = 0.0
                        reversal = False
                        for a in range(nw):
                            c = work[a]
                            sc, vc = sp[c], vp[c]
                            for b in range(nw):
                                d = work[b]
                                sc += Pe[c, d] * f_new[d]
                                vc += Ve[c, d] * f_new[d]
                            s_new[c], v_new[c] = sc, vc
                            r = max(road[c], 0)
                            phi[c], ds[c], dv[c] = _element(kind[c], par[c, 0], par[c, 1], par[c, 2], static[c], u_b[r],
                                                            rate[r], sc, vc, fs[c], ss[c], vs[c], h)
                            if kind[c] == FRICTION and vs[c] * vc < 0.0:
                                reversal = True
                            residual = max(residual, abs(f_new[c] - phi[c]))
                            scale = max(scale, abs(phi[c]))
                        tolerance = 1e-9 * scale + 1e-6
                        if residual <= tolerance:
                            for a in range(nw):
                                f_new[work[a]] = phi[work[a]]
                            its = it + 1
                            break
                        # elements with zero slope take their value; the others are coupled through Pe, Ve
                        na = 0
                        for a in range(nw):
                            c = work[a]
                            fixed[c] = phi[c] - f_new[c]
                            if ds[c] != 0.0 or dv[c] != 0.0:
                                active[na] = c
                                na += 1
                        for a in range(na):
                            c = active[a]
                            acc = fixed[c]
                            for b in range(nw):
                                d = work[b]
                                if ds[d] == 0.0 and dv[d] == 0.0:
                                    acc += (ds[c] * Pe[c, d] + dv[c] * Ve[c, d]) * fixed[d]
                            rhs[a] = acc
                            for b in range(na):
                                d = active[b]
                                jac[a, b] = (1.0 if c == d else 0.0) - ds[c] * Pe[c, d] - dv[c] * Ve[c, d]
                        for a in range(nw):
                            c = work[a]
                            step_of[c] = 0.0
                            if ds[c] == 0.0 and dv[c] == 0.0:
                                step_of[c] = phi[c] - f_new[c]
                                f_new[c] = phi[c]
                        if na > 0 and _solve_small(jac, rhs, na):
                            for a in range(na):
                                f_new[active[a]] += rhs[a]
                                step_of[active[a]] = rhs[a]
                        else:
                            for a in range(na):
                                step_of[active[a]] = phi[active[a]] - f_new[active[a]]
                                f_new[active[a]] = phi[active[a]]
                        if reversal:
                            continue
                        # The Newton step is exact for the piecewise-linear stops and tires while none
                        # crosses a kink, and leaves a Dahl element an error below F/(2β²)·δs², δs its
                        # deflection change in the step: accept without a new (exp-costly) evaluation
                        # when that bound is below the tolerance and a cheap re-check finds no kink crossed.
                        accepted = True
                        for a in range(nw):
                            c = work[a]
                            sc, vc = sp[c], vp[c]
                            moved = 0.0
                            for b in range(nw):
                                d = work[b]
                                sc += Pe[c, d] * f_new[d]
                                vc += Ve[c, d] * f_new[d]
                                moved += Pe[c, d] * step_of[d]
                            s_new[c], v_new[c] = sc, vc
                            if kind[c] == FRICTION:
                                if accept_gain[c] * moved * moved > tolerance:
                                    accepted = False
                            else:
                                r = max(road[c], 0)
                                phi_c, _, _ = _element(kind[c], par[c, 0], par[c, 1], par[c, 2], static[c], u_b[r],
                                                       rate[r], sc, vc, fs[c], ss[c], vs[c], h)
                                if abs(phi_c - f_new[c]) > tolerance:
                                    accepted = False
                        if accepted:
                            its = it + 1
                            break
                    else:  # out of iterations: the element laws at the last iterate
                        for a in range(nw):
                            f_new[work[a]] = phi[work[a]]
                    iterations += its
                    if has_outside:
                        for i in range(n):
                            z_new[i] = z_pred[i]
                    for b in range(nw):
                        c = work[b]
                        w1 = f_new[c]
                        if w1 != 0.0:
                            for i in range(n):
                                z_new[i] += He[c, i] * w1
                    if not has_outside:
                        break
                    # An element outside the set keeps its last exact s, v (ss, vs) and a bound on
                    # their drift since: from the largest change of a coordinate and of the road,
                    # through the 1-norms of its rows.  While the bound keeps it clear of its kink,
                    # its force is exactly zero and its s, v need not be formed.
                    z_moved, u_moved = 0.0, 0.0
                    for i in range(n):
                        z_moved = max(z_moved, abs(z_new[i] - zs[i]))
                    for j in range(3):
                        u_moved = max(u_moved, abs(u_b[j] - u_a[j]))
                    joined = False
                    for c in range(nc):
                        if not in_work[c]:
                            bound_s = drift_s[c] + norm_s[c] * z_moved
                            bound_v = drift_v[c] + norm_v[c] * z_moved + norm_u[c] * u_moved
                            r = max(road[c], 0)
                            if kind[c] == FRICTION:  # F = 0: no force at all
                                clear = True
                            elif kind[c] == STOP:
                                clear = ss[c] + bound_s <= par[c, 1] and ss[c] - bound_s >= -par[c, 2]
                            else:
                                clear = (static[c] + par[c, 0] * (u_b[r] + ss[c] - bound_s)
                                         + par[c, 1] * (rate[r] + vs[c] - bound_v)) >= 0.0
                            if clear:
                                s_new[c], v_new[c] = ss[c], vs[c]
                                drift_s_new[c], drift_v_new[c] = bound_s, bound_v
                                continue
                            a_s, a_v = 0.0, 0.0
                            if kind[c] == STOP:
                                for i in range(n):
                                    a_s += Sp[c, i] * z_new[i]
                            else:
                                for i in range(n):
                                    a_s += Sp[c, i] * z_new[i]
                                    a_v += Sv[c, i] * z_new[i]
                                for j in range(3):
                                    a_v += Su[c, j] * u_b[j]
                            sc, vc = a_s, a_v
                            s_new[c], v_new[c] = sc, vc
                            drift_s_new[c], drift_v_new[c] = 0.0, 0.0
                            phi_c, _, _ = _element(kind[c], par[c, 0], par[c, 1], par[c, 2], static[c], u_b[r],
                                                   rate[r], sc, vc, fs[c], ss[c], vs[c], h)
                            if abs(phi_c) > tolerance:
                                in_work[c] = True
                                work[nw] = c
                                nw += 1
                                joined = True
                                a_s, a_v = 0.0, 0.0
                                if kind[c] == STOP:
                                    for i in range(n):
                                        a_s += Sp[c, i] * z_pred[i]
                                else:
                                    for i in range(n):
                                        a_s += Sp[c, i] * z_pred[i]
                                        a_v += Sv[c, i] * z_pred[i]
                                    for j in range(3):
                                        a_v += Su[c, j] * u_b[j]
                                sp[c], vp[c] = a_s, a_v
                    if not joined:
                        break
                for b in range(nw):
                    c = work[b]
                    if kind[c] == FRICTION:
                        energy[c] += _dissipated(fs[c], ss[c], vs[c], f_new[c], s_new[c], v_new[c], par[c, 0], par[c, 1],
                                                 par[c, 2], par[c, 3], h)
                for i in range(n):
                    # a decayed mode would otherwise sink into slow subnormal numbers
                    zs[i] = z_new[i] if abs(z_new[i]) >= 1e-200 else 0.0
                for c in range(nc):
                    fs[c], ss[c], vs[c] = f_new[c], s_new[c], v_new[c]
                    if in_work[c]:
                        drift_s[c], drift_v[c] = 0.0, 0.0
                    else:
                        drift_s[c], drift_v[c] = drift_s_new[c], drift_v_new[c]
            # The level the step needs: a stop or tire changing state (an impact, a lift-off or
            # landing) the finest; a friction reversal, at the element's stiffest (slope up to
            # 2F/β), the middle one.  A force that bends sharply within the step is far from the
            # straight line the step assumes: its second difference over the last steps says so.
            need = 0
            for c in range(nc):
                if kind[c] != FRICTION and (f[c] == 0.0) != (fs[c] == 0.0):
                    need = IMPACT
                if kind[c] == FRICTION and par[c, 0] != 0.0 and v[c] * vs[c] < 0.0:
                    need = max(need, REVERSAL)
                if level == 0 and k > 0 and (fs[c] != 0.0 or f[c] != 0.0 or f_prev[c] != 0.0 or f_prev2[c] != 0.0):
                    fr = kind[c] == FRICTION
                    if smooth[c] != 0.0 and k > 1:  # the quadratic hold misses the third difference
                        bend = (abs(fs[c] - 3.0 * f[c] + 3.0 * f_prev[c] - f_prev2[c]) * curve_scale
                                > (CURVE_LIMIT_FRICTION if fr else CURVE_LIMIT) * force_scale[c])
                    else:  # the straight hold misses the second
                        bend = (abs(fs[c] - 2.0 * f[c] + f_prev[c]) * bend_scale
                                > (BEND_LIMIT_FRICTION if fr else BEND_LIMIT) * force_scale[c])
                    if bend:
                        need = max(need, REVERSAL if kind[c] == FRICTION else IMPACT)
            if need > level:
                if level == 0:
                    substepped += 1
                level = need
                continue
            was_substepped = level > 0
            break
        for i in range(n):
            z[i] = zs[i]
            z_out[k + 1, i] = zs[i]
        for c in range(nc):
            f_prev2[c] = f_prev[c]
            f_prev[c] = f[c]
            f[c], s[c], v[c] = fs[c], ss[c], vs[c]
            drift_s0[c], drift_v0[c] = drift_s[c], drift_v[c]
            f_out[k + 1, c] = fs[c]
            if kind[c] == FRICTION:  # e_out comes zeroed: the others dissipate nothing
                e_out[k + 1, c] = energy[c]
    return substepped, iterations
