"""The profile speed sweep: one crossing of a road defined in distance at every speed, by FFT.

The feature under axle 1 is sampled at dt for every speed and transformed by
one FFT; multiplied by the delayed sum Σ_i H_i e^{−sτ_i} of the exponentially
damped domain (s = σ + j2πf) it comes back to time by an inverse FFT, all
speeds at once.  :func:`model.sweep.speed_sweep` documents the record and the
metrics; this module computes them.

Pure numerics: numpy and scipy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.fft

from .frequency import delayed_sum, transfer
from .loads import StaticLoads, static_axle_loads
from .modal import light_band, light_modes
from .road import axle_positions
from .spectral import CORE_OUTPUTS
from .weighting import weighting_gain, weighting_response

__all__ = ["Crossings", "profile_crossings", "MAX_RECORD_TIME"]

# Profile sweep: an exponential window e^{−σt} (σ from e^{−σT} = 1e-6 over the FFT
# period T) keeps the periodic FFT from wrapping lightly damped ringing back onto
# the start; the padding lets the slow Wf weighting (0.08 Hz high pass, decay
# rate 0.36 1/s) die out within the period.
_WRAP_ATTENUATION = 1e-6
_WEIGHTING_PAD = 20.0  # s
# Speeds are crossed in chunks of at most this many samples (speeds × FFT length),
# so a long profile at many speeds stays within a few hundred MB.
_CHUNK_SAMPLES = 2**21
_MAX_FFT_SAMPLES = 2**24
#: Longest fixed record (``record_time``) of a profile sweep, s (as model.road.time_grid).
MAX_RECORD_TIME = 3600.0


@dataclass(frozen=True, eq=False)
class Crossings:
    """Per-speed metrics of the crossings (see :class:`model.sweep.VariantSweep` for their meaning)."""

    a_w: np.ndarray
    a_wf: np.ndarray
    vdv: np.ndarray
    msdv: np.ndarray
    dlc: np.ndarray
    imbalance: np.ndarray
    min_total_load: np.ndarray
    static: StaticLoads
    record: np.ndarray
    light_share: dict
    light_modes: tuple


def _energy_weights(n: int) -> np.ndarray:
    """Parseval weights of an rfft of length n: Σ x² ∝ Σ w·|X|² (the one-sided bins count twice)."""
    w = np.full(n // 2 + 1, 2.0)
    w[0] = 1.0
    if n % 2 == 0:
        w[-1] = 1.0
    return w


def _light_energy_share(X: np.ndarray, f: np.ndarray, weights: np.ndarray, light, rec: np.ndarray) -> np.ndarray:
    """Share (n_v, ...) of the energy of the rfft's X (n_v, ..., n_f) inside the light modes' bands.

    A band is f_d·(1 ± 3ζ), at least ±1/T_rec wide: a record of T_rec cannot
    resolve a narrower peak (a tone truncated to T_rec keeps 90 % of its energy
    within ±1/T_rec).
    """
    f_d = np.array([m[1] for m in light])
    half = np.array([light_band(fd, z)[1] - fd for _, fd, z in light])
    half = np.maximum(half[None, :], 1.0 / rec[:, None])  # (n_v, n_modes)
    inside = np.any(np.abs(f[None, None, :] - f_d[None, :, None]) <= half[:, :, None], axis=1)  # (n_v, n_f)
    E = np.abs(X) ** 2 * weights
    inside = inside.reshape(inside.shape[0], *([1] * (X.ndim - 2)), inside.shape[1])
    total = E.sum(axis=-1)
    part = np.where(inside, E, 0.0).sum(axis=-1)
    return np.divide(part, total, out=np.zeros_like(part), where=total > 0)


def profile_crossings(model, road, speeds, dt, lead_time, settle_time, phase, record_time=None) -> Crossings:
    """One crossing of a distance road at every speed, by FFT, from rest.

    Arguments are expected validated (see :func:`model.sweep.speed_sweep`,
    whose docstring defines the record and the metrics).

    Parameters
    ----------
    model : TruckModel
    road : DistanceRoad
        Anything with ``height_at`` and ``extent``.
    speeds : ndarray (n_v,)
        m/s, increasing.
    dt : float
        Sampling step, s.
    lead_time, settle_time : float
        s.
    phase : {"zero", "causal"}
        How the ISO weightings are applied.
    record_time : float, optional
        Fixed record length, s (default: lead_time + crossing + settle_time).

    Returns
    -------
    Crossings
    """
    positions = axle_positions(model.values)
    x_start, x_end = road.extent
    fixed = record_time is not None
    if fixed:
        record = np.full(speeds.shape, float(record_time))
    else:
        record = lead_time + (x_end - x_start + positions[-1]) / speeds + settle_time
    n = scipy.fft.next_fast_len(int(math.ceil((record.max() + _WEIGHTING_PAD) / dt)), real=True)
    if n > _MAX_FFT_SAMPLES:
        what = (f"a record of {record_time:g} s" if fixed
                else f"the crossing of this road ({x_end - x_start:g} m) at {speeds[0]:g} m/s")
        cure = "shorten record_time or raise dt" if fixed else "raise the lowest speed or dt, or shorten the road"
        raise ValueError(f"{what} needs {n} samples of dt = {dt:g} s; at most {_MAX_FFT_SAMPLES} allowed: {cure}")
    t = np.arange(n) * dt
    sigma = -math.log(_WRAP_ATTENUATION) / (n * dt)
    window = np.exp(-sigma * t)
    f = scipy.fft.rfftfreq(n, dt)
    s = sigma + 2j * np.pi * f
    H = transfer(model, s, CORE_OUTPUTS)  # speed independent, in the exponentially damped domain
    # ISO weightings of the seat acceleration in the frequency domain
    if phase == "zero":
        Wk, Wf = weighting_gain("Wk", f), weighting_gain("Wf", f)
    else:
        Wk, Wf = weighting_response("Wk", f), weighting_response("Wf", f)
    # the truck approaches at rest on level road at the height where the feature starts
    level = float(road.height_at(x_start))
    static = static_axle_loads(model)
    S = static.forces
    light = tuple(m for m in light_modes(model) if m[1] < f[-1])  # below Nyquist
    weights = _energy_weights(n)

    def cross(v: np.ndarray, rec: np.ndarray) -> tuple[np.ndarray, ...]:
        # axle 1 meets x_start at lead_time at every speed
        u1 = road.height_at(x_start + v[:, None] * (t[None, :] - lead_time)) - level
        Y = np.swapaxes(delayed_sum(H, s, positions[None, :] / v[:, None]), 1, 2)  # (n_v, 4, n_f)
        y = scipy.fft.irfft(Y * scipy.fft.rfft(u1 * window, axis=1)[:, None, :], n=n, axis=-1) / window  # from rest
        A = scipy.fft.rfft(y[:, 0], axis=1)
        awk = scipy.fft.irfft(A * Wk, n=n, axis=1)
        awf = scipy.fft.irfft(A * Wf, n=n, axis=1)
        in_record = t[None, :] <= rec[:, None] + 1e-9  # the samples of time_grid(rec, dt)
        count = in_record.sum(axis=1)
        F = np.where(in_record[:, None], y[:, 1:4], 0.0)  # (n_v, 3, n), zero after the record
        if fixed:
            # every seat metric over the record, as ride_comfort of a run of that duration
            awk, awf = np.where(in_record, awk, 0.0), np.where(in_record, awf, 0.0)
            a_w = np.sqrt(np.sum(awk**2, axis=1) / count)
            a_wf = np.sqrt(np.sum(awf**2, axis=1) / count)
        else:
            a_w = np.sqrt(np.sum(awk**2, axis=1) * dt / rec)
            a_wf = np.sqrt(np.sum(awf**2, axis=1) * dt / rec)
        if light:
            seat = _light_energy_share(scipy.fft.rfft(awk, axis=1) if fixed else A * Wk, f, weights, light, rec)
            tire = _light_energy_share(scipy.fft.rfft(F, axis=-1), f, weights, light, rec).max(axis=1)
        else:
            seat = tire = np.zeros(v.size)
        return (
            a_w,
            a_wf,
            (np.sum(awk**4, axis=1) * dt) ** 0.25,  # vdv
            np.sqrt(np.sum(awf**2, axis=1) * dt),  # msdv
            np.sqrt(np.sum(F**2, axis=2) / count[:, None]) / S[None, :],  # dlc
            np.sqrt(np.sum((F[:, 1] - F[:, 2]) ** 2, axis=1) / count) / static.mean_rear,  # imbalance
            S[None, :] + np.min(np.where(in_record[:, None], y[:, 1:4], np.inf), axis=2),  # min total load
            seat,
            tire,
        )

    chunk = max(1, _CHUNK_SAMPLES // n)
    parts = [cross(speeds[i : i + chunk], record[i : i + chunk]) for i in range(0, speeds.size, chunk)]
    a_w, a_wf, vdv, msdv, dlc, imb, min_total, seat, tire = (np.concatenate(p) for p in zip(*parts))
    return Crossings(a_w, a_wf, vdv, msdv, dlc, imb, min_total, static, record, {"a_w": seat, "dlc": tire}, light)
