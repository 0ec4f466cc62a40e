"""Frequency response of the named outputs to the three road inputs.

    Y(jω) = [C_y (jωI − A)⁻¹ B + D_y + jω E_y] U(jω)

Vectorized over the frequency grid through the model's cached
eigen-decomposition of A (1,000 frequencies in about a millisecond); a
defective A (the rigid mode of ``9dof-paper``) falls back to one batched
linear solve.  For a truck at speed v over a single road profile, axle i sees
the profile delayed by s_i/v, so the combined response is
Σ_i H_i(jω)·exp(−jω s_i/v).

:func:`transfer` is the one evaluation of the transfer matrix, at any complex
s: :func:`frequency_response` uses s = j2πf, the bump speed sweep
(:mod:`model.sweep`) s = σ + j2πf.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from . import _checks
from ._blas import single_blas_thread

__all__ = ["FrequencyResponse", "frequency_response", "transfer", "state_transfer", "delayed_sum", "axle_delays"]


def axle_delays(model, speed: float) -> np.ndarray:
    """Time for the road to travel from axle 1 to axles 1, 2, 3 at ``speed`` (s).

    Parameters
    ----------
    model : TruckModel
        Where ``s_2`` and ``s_3`` (m) are read from (``model.values``).
    speed : float
        Driving speed, m/s, in (0, 100].
    """
    speed = _checks.speed(speed)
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


@single_blas_thread
def transfer(model, s, outputs: Sequence[str]) -> np.ndarray:
    """Transfer matrix H(s) = C_y (sI − A)⁻¹ B + D_y + s E_y at complex ``s``.

    Parameters
    ----------
    model : TruckModel
    s : array_like (n_s,), complex
        Laplace variable, 1/s (s = j2πf for the frequency response); must not
        be an eigenvalue of A.
    outputs : sequence of str
        Output names (see ``model.outputs.names``).

    Returns
    -------
    ndarray (n_s, n_out, 3), complex
        Response of each output to each road input.
    """
    s = np.atleast_1d(np.asarray(s, dtype=complex))
    out = model.outputs
    idx = out.index(outputs)
    H = state_transfer(model.eigen, model.A, model.B, out.C[idx], s)
    return H + out.D[idx][None] + s[:, None, None] * out.E[idx][None]


def state_transfer(eigen, A: np.ndarray, B: np.ndarray, C: np.ndarray, s: np.ndarray, modal_inputs=None) -> np.ndarray:
    """C (sI − A)⁻¹ B at every s, (n_s, n_out, n_in): the strictly proper part of any state-space model.

    Parameters
    ----------
    eigen : EigenDecomposition (or one design's values, vectors, defective)
        Of A.
    A, B, C : ndarray
        State, input and output matrices of one model.
    s : ndarray (n_s,), complex
    modal_inputs : ndarray, optional
        V⁻¹B, when B is not the one ``eigen.modal_inputs`` was made of.
    """
    if not eigen.defective:
        # (C V) · diag(1/(s − λ)) · (V⁻¹ B)
        inputs = eigen.modal_inputs if modal_inputs is None else modal_inputs
        return np.einsum("on,fn,nr->for", C @ eigen.vectors, 1.0 / (s[:, None] - eigen.values[None, :]), inputs, optimize=True)
    # V is not invertible (Jordan block): solve (sI − A) X = B at every s
    X = np.linalg.solve(s[:, None, None] * np.eye(A.shape[-1]) - A, np.broadcast_to(B, (s.size,) + B.shape))
    return np.einsum("on,fnr->for", C, X)


def delayed_sum(H: np.ndarray, s: np.ndarray, delays: np.ndarray) -> np.ndarray:
    """Single-profile response Σ_i H_i(s)·exp(−s τ_i): axle i sees the road τ_i after axle 1.

    Parameters
    ----------
    H : ndarray (n_f, n_out, 3)
        Transfer matrix at ``s`` (:func:`transfer`).
    s : ndarray (n_f,), complex
        Laplace variable, 1/s.
    delays : ndarray (..., 3)
        Axle delays τ_i, s (e.g. :func:`axle_delays`, or one row per speed).

    Returns
    -------
    ndarray (..., n_f, n_out), complex
    """
    phase = np.exp(-s[:, None] * delays[..., None, :])  # (..., n_f, 3)
    return np.einsum("for,...fr->...fo", H, phase, optimize=True)


def _shared_transfer(model, f: np.ndarray, s: np.ndarray, names: tuple[str, ...]) -> np.ndarray:
    # H(s) depends on the model alone (the speed only delays the axles' inputs): a model keeps its last few,
    # read-only, so a speed change (a dashboard's most frequent) does not re-form them
    cache = getattr(model, "_transfer_cache", None)
    if cache is None:
        return transfer(model, s, names)
    key = (f.tobytes(), names)
    H = cache.get(key)
    if H is None:
        H = transfer(model, s, names)
        H.setflags(write=False)
        while len(cache) >= 4:
            cache.pop(next(iter(cache)))
        cache[key] = H
    return H


@single_blas_thread
def frequency_response(model, f_hz, outputs=None, speed: float | None = None) -> FrequencyResponse:
    """Frequency response of ``outputs`` (default: all) on the grid ``f_hz``.

    Parameters
    ----------
    model : TruckModel
    f_hz : array_like
        Frequencies in Hz, > 0 (a rigid-body mode makes 0 Hz singular).
    outputs : sequence of str, optional
        Output names (see ``model.outputs.names``).
    speed : float, optional
        Vehicle speed in m/s; adds the combined single-profile response.

    Returns
    -------
    FrequencyResponse
    """
    f = _checks.frequencies(f_hz)
    names = tuple(model.outputs.names if outputs is None else outputs)
    s = 2j * np.pi * f
    H = _shared_transfer(model, f, s, names)

    combined = None if speed is None else delayed_sum(H, s, axle_delays(model, speed))
    units = model.outputs.units
    return FrequencyResponse(f, names, H, combined, None if speed is None else float(speed), {n: units[n] for n in names})
