"""Compiled statistics of the friction closure (:mod:`model.closure`), one call per iteration for many designs.

At every grid point f of design d, with s = j2πf and the Maxwell elements
D_j = c_j·s/(s − k_j), it solves the 3×3 system (I − P·diag(D))·δ = δ₀
(Cramer's rule) and accumulates, with the quadrature weights w (which
carry the road PSD; 0 outside the band),

    σ_δ̇² = Σ w·|s δ|²,   E[G·δ̇] = Σ w·Re(G·conj(s δ)),   σ_G² = Σ w·|G|²,   G = D·δ.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True, fastmath=True, error_model="numpy")
def closure_statistics(omega, weights, P, d0, c_e, k_e, rate_var, cross, force_var):  # pragma: no cover - compiled
    """Fill rate_var, cross and force_var (N, 3) for the coefficients c_e, k_e (N, 3).

    Three elements always: a variant with fewer pads with elements of no
    friction (c_e = 0, P = 0), whose δ and G are then 0.  The grid is the
    innermost axis and the body is scalar code, so the compiler vectorizes it.

    Parameters
    ----------
    omega, weights : (N, L) float
        2πf of each design's grid (padded) and the quadrature weights (0 on padding).
    P : (N, 3, 3, L) complex
        Friction force → deflection, linear model.
    d0 : (N, 3, L) complex
        Road → deflection, linear model, combined profile.
    """
    n_designs, n_points = omega.shape
    for d in range(n_designs):
        c0, c1, c2 = c_e[d, 0], c_e[d, 1], c_e[d, 2]
        k0, k1, k2 = k_e[d, 0], k_e[d, 1], k_e[d, 2]
        v0 = v1 = v2 = x0 = x1 = x2 = g0 = g1 = g2 = 0.0
        for f in range(n_points):
            om = omega[d, f]
            w = weights[d, f]
            o2 = om * om
            # D_j = c·jω/(jω − k) = c·(ω² − jωk)/(ω² + k²): no complex division
            s0, s1, s2 = c0 / (o2 + k0 * k0), c1 / (o2 + k1 * k1), c2 / (o2 + k2 * k2)
            D0 = complex(s0 * o2, -s0 * om * k0)
            D1 = complex(s1 * o2, -s1 * om * k1)
            D2 = complex(s2 * o2, -s2 * om * k2)
            a00 = 1.0 - P[d, 0, 0, f] * D0
            a01 = -P[d, 0, 1, f] * D1
            a02 = -P[d, 0, 2, f] * D2
            a10 = -P[d, 1, 0, f] * D0
            a11 = 1.0 - P[d, 1, 1, f] * D1
            a12 = -P[d, 1, 2, f] * D2
            a20 = -P[d, 2, 0, f] * D0
            a21 = -P[d, 2, 1, f] * D1
            a22 = 1.0 - P[d, 2, 2, f] * D2
            b0, b1, b2 = d0[d, 0, f], d0[d, 1, f], d0[d, 2, f]
            # Cramer's rule: I − P·D is never near singular for a damped system
            m00 = a11 * a22 - a12 * a21
            m01 = a12 * a20 - a10 * a22
            m02 = a10 * a21 - a11 * a20
            inv = 1.0 / (a00 * m00 + a01 * m01 + a02 * m02)
            y0 = (m00 * b0 + (a02 * a21 - a01 * a22) * b1 + (a01 * a12 - a02 * a11) * b2) * inv
            y1 = (m01 * b0 + (a00 * a22 - a02 * a20) * b1 + (a02 * a10 - a00 * a12) * b2) * inv
            y2 = (m02 * b0 + (a01 * a20 - a00 * a21) * b1 + (a00 * a11 - a01 * a10) * b2) * inv
            # δ̇ = jω·δ and G = D·δ, so |δ̇|² = ω²|δ|² and Re(G·conj(δ̇)) = ω·Im(G·conj(δ))
            G0, G1, G2 = D0 * y0, D1 * y1, D2 * y2
            v0 += w * o2 * (y0.real * y0.real + y0.imag * y0.imag)
            v1 += w * o2 * (y1.real * y1.real + y1.imag * y1.imag)
            v2 += w * o2 * (y2.real * y2.real + y2.imag * y2.imag)
            x0 += w * om * (G0.imag * y0.real - G0.real * y0.imag)
            x1 += w * om * (G1.imag * y1.real - G1.real * y1.imag)
            x2 += w * om * (G2.imag * y2.real - G2.real * y2.imag)
            g0 += w * (G0.real * G0.real + G0.imag * G0.imag)
            g1 += w * (G1.real * G1.real + G1.imag * G1.imag)
            g2 += w * (G2.real * G2.real + G2.imag * G2.imag)
        rate_var[d, 0], rate_var[d, 1], rate_var[d, 2] = v0, v1, v2
        cross[d, 0], cross[d, 1], cross[d, 2] = x0, x1, x2
        force_var[d, 0], force_var[d, 1], force_var[d, 2] = g0, g1, g2
