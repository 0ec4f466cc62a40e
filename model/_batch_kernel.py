"""Compiled kernel of the batched random-road variances (:mod:`model.batch_spectral`).

For each design d, on its own integration grid f (the grid of
:func:`model.spectral.integration_grid`, padded to a common length), and each
speed v, it evaluates every channel's single-profile response through the modal sum

    H_o(f) = Σ_k (C_y V)_ok · q_k(f) / (j2πf − λ_k) + Σ_i (D_oi + j2πf E_oi) p_i(f),
    q_k(f) = Σ_i (V⁻¹B)_ki p_i(f),   p_i(f) = exp(−j2πf s_i/v),

weights it (|Wk|², |Wf|² on the seat acceleration; the difference of two
channels), and integrates |H|² G_u over the speed's band with the trapezoid
in ln f clipped exactly at the band edges: the quadrature of
:func:`model.spectral.band_variance`, point for point.

Real and imaginary parts live in separate arrays and every inner loop runs
over the frequency points, so the compiler vectorizes it (SIMD).  The axle
phases p_i follow the grid by angle addition, exp(−jω_{k+1}τ) =
exp(−jω_kτ)·exp(−jΔω τ), restarted exactly every 128 points: a cosine and a
sine per point would cost more than the modal sum.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_RESTART = 128  # exact phases every this many points (rounding grows like √n in between)
_BLOCK = 256  # grid points per block of the modal sum (its arrays stay in the L1 cache)


@njit(cache=True, fastmath=True, nogil=True, error_model="numpy")
def _gain2(coefficients, orders, omega, out):
    """|W(jω)|² of a weighting given as polynomial sections, for every ω."""
    for k in range(omega.size):
        out[k] = 1.0
    for m in range(coefficients.shape[0]):
        for part in range(2):
            n = orders[m, part]
            for k in range(omega.size):
                w = omega[k]
                re, im = 0.0, 0.0
                for j in range(n):  # Horner at s = jω
                    re, im = re * 0.0 - im * w + coefficients[m, part, j], re * w + im * 0.0
                mag2 = re * re + im * im
                out[k] = out[k] * mag2 if part == 0 else out[k] / mag2


@njit(cache=True, nogil=True, error_model="numpy")
def _phases(omega, tau, p_re, p_im):
    """exp(−jωτ) along an increasing ω by angle addition, restarted exactly every _RESTART points."""
    c, s = 1.0, 0.0
    for k in range(omega.size):
        if k % _RESTART == 0:
            c, s = math.cos(omega[k] * tau), -math.sin(omega[k] * tau)
        else:
            a = (omega[k] - omega[k - 1]) * tau
            if a < 0.5:  # Taylor to a^14: below 1e-17
                a2 = a * a
                ca = 1.0 - a2 / 2 * (1 - a2 / 12 * (1 - a2 / 30 * (1 - a2 / 56 * (1 - a2 / 90 * (1 - a2 / 132 * (1 - a2 / 182))))))
                sa = a * (1 - a2 / 6 * (1 - a2 / 20 * (1 - a2 / 42 * (1 - a2 / 72 * (1 - a2 / 110 * (1 - a2 / 156))))))
            else:
                ca, sa = math.cos(a), math.sin(a)
            c, s = c * ca + s * sa, s * ca - c * sa  # × exp(−ja)
        p_re[k], p_im[k] = c, s


@njit(cache=True, fastmath=True, nogil=True, error_model="numpy")
def band_variances(f, x, starts, lengths, poles, CV, MI, D, E, positions, speeds, band_lo, band_hi, psd_scale,
                   seat, wk_coefficients, wk_orders, wf_coefficients, wf_orders, differences, out):
    """Accumulate σ² (N, S, n_ch) into ``out``.

    Parameters
    ----------
    f, x : (sum of lengths,) float
        Every design's grid and its ln f, one after the other: design d's are
        ``starts[d] : starts[d] + lengths[d]`` (no padding: one design with a
        long pole cluster does not lengthen the others).
    poles : (N, K) complex
    CV : (N, O, K) complex
        C_y V for the O base outputs.
    MI : (N, K, 3) complex
        V⁻¹ B.
    D, E : (N, O, 3) float
    positions : (N, 3) float
        Axle positions s_i, m (s_1 = 0).
    speeds, band_lo, band_hi, psd_scale : (S,) float
        Speed (m/s), its temporal band (Hz, within the grid) and the road PSD
        G_u(f) = psd_scale / f² (ISO 8608, waviness 2: Gd(n0)·n0²·v).
    seat : int
        Base output that gets the Wk and the Wf channel (the seat acceleration).
    wk_*, wf_* :
        Polynomial sections of Wk and Wf.
    differences : (P, 2) int
        Pairs (a, b) of base outputs whose difference is a channel.
    out : (N, S, O + 2 + P) float
        Channels: the O base outputs, Wk and Wf of the seat, then the differences.
    """
    n_designs, n_out, n_modes = CV.shape
    n_pairs = differences.shape[0]
    F = lengths.max() if n_designs else 0
    omega = np.empty(F)
    wk2, wf2, w = np.empty(F), np.empty(F), np.empty(F)
    p_re, p_im = np.empty((3, F)), np.empty((3, F))
    # the modal sum runs over blocks of the grid that stay in the L1 cache
    t_re, t_im = np.empty(_BLOCK), np.empty(_BLOCK)
    y_re, y_im = np.empty((n_out, _BLOCK)), np.empty((n_out, _BLOCK))
    for d in range(n_designs):
        L, k0_d = lengths[d], starts[d]
        if L == 0:
            continue
        for k in range(L):
            omega[k] = 2.0 * math.pi * f[k0_d + k]
        _gain2(wk_coefficients, wk_orders, omega[:L], wk2[:L])
        _gain2(wf_coefficients, wf_orders, omega[:L], wf2[:L])
        for s in range(speeds.size):
            p_re[0, :L], p_im[0, :L] = 1.0, 0.0
            for i in range(1, 3):
                _phases(omega[:L], positions[d, i] / speeds[s], p_re[i, :L], p_im[i, :L])
            # trapezoid weights in ln f, each cell clipped to the band (spectral.trapezoid_weights),
            # times the ln-f integrand factor f·G_u = psd_scale/f
            a, b = math.log(band_lo[s]), math.log(band_hi[s])
            for k in range(L):
                w[k] = 0.0
            for k in range(L - 1):
                xl, xr = x[k0_d + k], x[k0_d + k + 1]
                p, q = min(max(a, xl), xr), min(max(b, xl), xr)
                if q > p:
                    h = xr - xl
                    w[k] += ((xr - p) ** 2 - (xr - q) ** 2) / (2.0 * h)
                    w[k + 1] += ((q - xl) ** 2 - (p - xl) ** 2) / (2.0 * h)
            for k in range(L):
                w[k] *= psd_scale[s] / f[k0_d + k]
            for k0 in range(0, L, _BLOCK):
                n = min(_BLOCK, L - k0)
                # feedthrough Σ_i (D + jωE) p_i
                for o in range(n_out):
                    for j in range(n):
                        k = k0 + j
                        re, im = 0.0, 0.0
                        for i in range(3):
                            a_, b_ = D[d, o, i], omega[k] * E[d, o, i]
                            re += a_ * p_re[i, k] - b_ * p_im[i, k]
                            im += a_ * p_im[i, k] + b_ * p_re[i, k]
                        y_re[o, j], y_im[o, j] = re, im
                for m in range(n_modes):
                    lr, li = poles[d, m].real, poles[d, m].imag
                    m0, m1, m2 = MI[d, m, 0], MI[d, m, 1], MI[d, m, 2]
                    for j in range(n):
                        k = k0 + j
                        qr = m0.real + m1.real * p_re[1, k] - m1.imag * p_im[1, k] + m2.real * p_re[2, k] - m2.imag * p_im[2, k]
                        qi = m0.imag + m1.real * p_im[1, k] + m1.imag * p_re[1, k] + m2.real * p_im[2, k] + m2.imag * p_re[2, k]
                        dr, di = -lr, omega[k] - li  # jω − λ
                        r = 1.0 / (dr * dr + di * di)
                        gr, gi = dr * r, -di * r
                        t_re[j], t_im[j] = qr * gr - qi * gi, qr * gi + qi * gr
                    for o in range(n_out):
                        cr, ci = CV[d, o, m].real, CV[d, o, m].imag
                        for j in range(n):
                            y_re[o, j] += cr * t_re[j] - ci * t_im[j]
                            y_im[o, j] += cr * t_im[j] + ci * t_re[j]
                for o in range(n_out):
                    acc = 0.0
                    for j in range(n):
                        acc += w[k0 + j] * (y_re[o, j] ** 2 + y_im[o, j] ** 2)
                    out[d, s, o] += acc
                acc_k, acc_f = 0.0, 0.0
                for j in range(n):
                    mag2 = w[k0 + j] * (y_re[seat, j] ** 2 + y_im[seat, j] ** 2)
                    acc_k += mag2 * wk2[k0 + j]
                    acc_f += mag2 * wf2[k0 + j]
                out[d, s, n_out] += acc_k
                out[d, s, n_out + 1] += acc_f
                for p in range(n_pairs):
                    i0, i1 = differences[p, 0], differences[p, 1]
                    acc = 0.0
                    for j in range(n):
                        acc += w[k0 + j] * ((y_re[i0, j] - y_re[i1, j]) ** 2 + (y_im[i0, j] - y_im[i1, j]) ** 2)
                    out[d, s, n_out + 2 + p] += acc


@njit(cache=True, nogil=True, error_model="numpy")
def response_extremes(Phi, G0, G1, u, u_rate, C, D, E, y_max, y_min):
    """Largest and smallest value of every output y = C x + D u + E u̇ along the exact recursion.

    x[k+1] = Φ x[k] + Γ0 u[k] + Γ1 u[k+1] from rest (x = 0), as :func:`model.simulate`
    (first-order hold); no history is kept.  Shapes: Φ (N, n, n), Γ (N, n, 3),
    u and u̇ (N, T, 3), C (N, O, n), D and E (N, O, 3), y_max and y_min (N, O).
    """
    n_designs, n_states = Phi.shape[0], Phi.shape[1]
    n_out, T = C.shape[1], u.shape[1]
    x = np.empty(n_states)
    x_new = np.empty(n_states)
    for d in range(n_designs):
        x[:] = 0.0
        for o in range(n_out):
            y_max[d, o], y_min[d, o] = -np.inf, np.inf
        for k in range(T):
            for o in range(n_out):
                y = 0.0
                for i in range(n_states):
                    y += C[d, o, i] * x[i]
                for i in range(3):
                    y += D[d, o, i] * u[d, k, i] + E[d, o, i] * u_rate[d, k, i]
                y_max[d, o] = max(y_max[d, o], y)
                y_min[d, o] = min(y_min[d, o], y)
            if k + 1 < T:
                for i in range(n_states):
                    s = 0.0
                    for j in range(n_states):
                        s += Phi[d, i, j] * x[j]
                    for r in range(3):
                        s += G0[d, i, r] * u[d, k, r] + G1[d, i, r] * u[d, k + 1, r]
                    x_new[i] = s
                x[:] = x_new
