"""Compiled inner loops of the solver (numba).

Kept tiny on purpose: everything else is numpy/scipy.  Chosen over a Python
loop (lsim's approach) because the recurrence is sequential: ~1 ms instead
of ~90 ms for 25,001 steps of the 9-DOF model.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, nogil=True)
def modal_recursion(a, b, u, F, p0, q0, out):  # pragma: no cover - compiled
    """Run decoupled 2x2 real modal recursions driven by first-order-hold input.

    For each mode j, with ξ = p + i·q and λ = a + i·b::

        ξ[k+1] = λ·ξ[k] + g[k],
        [Re g; Im g] = F[:2m] @ u[k] + F[2m:] @ u[k+1]

    Modal coordinates below 1e-200 (SI units: far below any physical motion)
    are set to 0 rather than left to decay into slow subnormal numbers.

    u is (N, 3) and F (4m, 3).  The forcing is formed inside the loop so no
    (N, 4m) temporary is allocated.  Fills and returns ``out`` (N, 2m):
    [p_0..p_{m-1}, q_0..q_{m-1}] (allocated by numpy, which reuses freed
    memory better than numba's allocator).
    """
    n_samples = u.shape[0]
    m = a.size
    p = p0.copy()
    q = q0.copy()
    for j in range(m):
        out[0, j] = p[j]
        out[0, m + j] = q[j]
    for k in range(n_samples - 1):
        u0, u1, u2 = u[k, 0], u[k, 1], u[k, 2]
        v0, v1, v2 = u[k + 1, 0], u[k + 1, 1], u[k + 1, 2]
        for j in range(m):
            jq, jp1, jq1 = m + j, 2 * m + j, 3 * m + j
            gp = F[j, 0] * u0 + F[j, 1] * u1 + F[j, 2] * u2 + F[jp1, 0] * v0 + F[jp1, 1] * v1 + F[jp1, 2] * v2
            gq = F[jq, 0] * u0 + F[jq, 1] * u1 + F[jq, 2] * u2 + F[jq1, 0] * v0 + F[jq1, 1] * v1 + F[jq1, 2] * v2
            pj = a[j] * p[j] - b[j] * q[j] + gp
            qj = b[j] * p[j] + a[j] * q[j] + gq
            # a decayed mode would otherwise sink into subnormal numbers, ~100x slower in every later product
            if abs(pj) < 1e-200:
                pj = 0.0
            if abs(qj) < 1e-200:
                qj = 0.0
            p[j] = pj
            q[j] = qj
            out[k + 1, j] = pj
            out[k + 1, jq] = qj
    return out


@numba.njit(cache=True, nogil=True)
def matrix_recursion(Phi, forcing, x0, out):  # pragma: no cover - compiled
    """x[k+1] = Φ x[k] + forcing[k]; fills and returns ``out`` (N+1, n)."""
    n_steps, n = forcing.shape
    for i in range(n):
        out[0, i] = x0[i]
    for k in range(n_steps):
        for i in range(n):
            acc = forcing[k, i]
            for j in range(n):
                acc += Phi[i, j] * out[k, j]
            out[k + 1, i] = acc if abs(acc) >= 1e-200 else 0.0
    return out


@numba.njit(cache=True, nogil=True)
def pole_clusters(base, extra, f_modes, gammas, min_gamma_ratio, max_gamma_ratio, step, rel_step):  # pragma: no cover - compiled
    """The sorted union of a log grid, extra points and a cluster f_d + γ·sinh(u) on each lightly damped pole.

    The clusters of :func:`model.spectral.pole_grid`: u runs over ±asinh(reach)
    in steps of about ``step``, with reach = max(2, rel_step·f_d/(step·γ)), for
    every pole with min_gamma_ratio·f_d <= γ < max_gamma_ratio·f_d.  Points
    outside [base[0], base[-1]] are dropped, and points closer than a relative
    1e-10 to the next are merged (the last of them is kept).
    """
    f_lo, f_top = base[0], base[-1]
    sizes = np.zeros(f_modes.size, dtype=np.int64)
    u_maxes = np.zeros(f_modes.size)
    for j in range(f_modes.size):
        fd, gamma = f_modes[j], gammas[j]
        if min_gamma_ratio * fd <= gamma < max_gamma_ratio * fd:
            u_maxes[j] = np.arcsinh(max(2.0, rel_step * fd / (step * gamma)))
            sizes[j] = 2 * int(np.ceil(u_maxes[j] / step)) + 1
    # the extra and cluster points, sorted, then merged into the (sorted) log grid
    added = np.empty(extra.size + sizes.sum())
    added[: extra.size] = extra
    at = extra.size
    for j in range(f_modes.size):
        n = sizes[j]
        for i in range(n):  # as np.linspace(-u_max, u_max, n)
            u = -u_maxes[j] + (2.0 * u_maxes[j]) * i / (n - 1)
            added[at + i] = f_modes[j] + gammas[j] * np.sinh(u)
        at += n
    added = np.sort(added[(added >= f_lo) & (added <= f_top)])
    merged = np.empty(base.size + added.size)
    i = j = 0
    for k in range(merged.size):
        if j >= added.size or (i < base.size and base[i] <= added[j]):
            merged[k] = base[i]
            i += 1
        else:
            merged[k] = added[j]
            j += 1
    # keep a point only if the next is more than a relative 1e-10 above it (ln ratio > 1e-10)
    out = np.empty(merged.size)
    n_out = 0
    for k in range(merged.size - 1):
        if merged[k + 1] - merged[k] > 1e-10 * merged[k]:
            out[n_out] = merged[k]
            n_out += 1
    out[n_out] = merged[-1]
    return out[: n_out + 1]
