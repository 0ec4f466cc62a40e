"""Frequency response of the named outputs to the three road inputs.

    Y(jω) = [C_y (jωI − A)⁻¹ B + D_y + jω E_y] U(jω)

Vectorized over the frequency grid through the eigen-decomposition of A
(1,000 frequencies in about a millisecond); a defective A (the rigid mode of
``9dof-paper``) falls back to one batched linear solve.  For a truck at
speed v over a single road profile, axle i sees the profile delayed by
s_i/v, so the combined response is Σ_i H_i(jω)·exp(−jω s_i/v).
"""

from __future__ import annotations

from dataclasses import dataclass

from ._blas import single_blas_thread
from ._checks import in_range

import numpy as np

__all__ = ["FrequencyResponse", "frequency_response", "axle_delays"]

_MAX_EIGVEC_COND = 1e8


def axle_delays(model, speed: float) -> np.ndarray:
    """Time for the road to travel from axle 1 to axles 1, 2, 3 at ``speed`` (s)."""
    speed = in_range(speed, "speed", "m/s", 100.0)
    return np.array([0.0, model.values["s_2"], model.values["s_3"]]) / speed


@dataclass(frozen=True)
class FrequencyResponse:
    """Complex frequency response.

    Attributes
    ----------
    f_hz : ndarray (n_f,)
    outputs : tuple of str
    H : ndarray (n_f, n_out, 3), complex
        Response of each output to each road input (unit: output unit per m of road).
    combined : ndarray (n_f, n_out) or None
        Response to one road profile with the axle delays at ``speed``.
    speed : float or None
    units : dict
    """

    f_hz: np.ndarray
    outputs: tuple[str, ...]
    H: np.ndarray
    combined: np.ndarray | None
    speed: float | None
    units: dict

    def response(self, output: str, road_input: int | str = "combined") -> np.ndarray:
        """Complex response of ``output`` to road input 1, 2, 3 or ``"combined"``."""
        if output not in self.outputs:
            raise ValueError(f"output {output!r} not computed; available: {', '.join(self.outputs)}")
        j = self.outputs.index(output)
        if road_input == "combined":
            if self.combined is None:
                raise ValueError("the combined response needs a speed: call frequency_response(..., speed=v)")
            return self.combined[:, j]
        if road_input not in (1, 2, 3):
            raise ValueError(f"road_input must be 1, 2, 3 or 'combined'; got {road_input!r}")
        return self.H[:, j, road_input - 1]

    def magnitude(self, output: str, road_input: int | str = "combined", db: bool = False) -> np.ndarray:
        """|H| (or 20·log10|H| with ``db``)."""
        mag = np.abs(self.response(output, road_input))
        return 20 * np.log10(np.maximum(mag, 1e-300)) if db else mag

    def phase_deg(self, output: str, road_input: int | str = "combined", unwrap: bool = True) -> np.ndarray:
        """Phase in degrees (unwrapped along frequency by default)."""
        ph = np.angle(self.response(output, road_input))
        return np.degrees(np.unwrap(ph) if unwrap else ph)


def _check_frequencies(f_hz) -> np.ndarray:
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    if f.ndim != 1 or f.size == 0:
        raise ValueError("f_hz must be a non-empty 1-D array of frequencies in Hz")
    if not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise ValueError("f_hz must be finite and > 0 Hz (a rigid-body mode makes 0 Hz singular)")
    return f


@single_blas_thread
def frequency_response(model, f_hz, outputs=None, speed: float | None = None) -> FrequencyResponse:
    """Frequency response of ``outputs`` (default: all) on the grid ``f_hz``.

    Parameters
    ----------
    model : TruckModel
    f_hz : array_like
        Frequencies in Hz, > 0.
    outputs : sequence of str, optional
        Output names (see ``model.outputs.names``).
    speed : float, optional
        Vehicle speed in m/s; adds the combined single-profile response.

    Returns
    -------
    FrequencyResponse
    """
    f = _check_frequencies(f_hz)
    out = model.outputs
    names = tuple(out.names if outputs is None else outputs)
    idx = out.index(names)
    Cy, Dy, Ey = out.C[idx], out.D[idx], out.E[idx]
    s = 2j * np.pi * f

    lam, V = np.linalg.eig(model.A)
    if np.linalg.cond(V) < _MAX_EIGVEC_COND:
        left = Cy @ V  # (n_out, n)
        right = np.linalg.solve(V, model.B)  # (n, 3)
        # H[f] = left · diag(1/(s − λ)) · right
        H = np.einsum("on,fn,nr->for", left, 1.0 / (s[:, None] - lam[None, :]), right, optimize=True)
    else:
        n = model.n_states
        X = np.linalg.solve(s[:, None, None] * np.eye(n) - model.A, np.broadcast_to(model.B, (f.size, n, 3)))
        H = np.einsum("on,fnr->for", Cy, X)
    H = H + Dy[None] + s[:, None, None] * Ey[None]

    combined = None
    if speed is not None:
        delays = axle_delays(model, speed)
        combined = np.einsum("for,fr->fo", H, np.exp(-s[:, None] * delays[None, :]))
    return FrequencyResponse(f, names, H, combined, None if speed is None else float(speed), {n: out.units[n] for n in names})
