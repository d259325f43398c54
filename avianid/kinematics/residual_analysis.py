"""Winter's residual analysis: a low-pass cut-off for noisy, densely sampled signals.

For each trial cut-off f_c the signal is smoothed with the smoother avianid itself applies to
``sampling: dense`` files (:meth:`JointMotion.smoothing`, gain ``1 / (1 + (f / f_c)^6)``) and
the residual ``R(f_c) = RMS(x - x_smoothed)`` is recorded.  Above the signal's bandwidth the
residual is nearly all noise and falls almost linearly with f_c; a straight line fitted over
that high-frequency end meets f_c = 0 at the *noise intercept* a (an estimate of the noise
RMS).  The cut-off is where the residual curve comes down to a: below it the residual also
contains signal, above it more noise passes than signal is kept (Winter, Biomechanics and
Motor Control of Human Movement, 4th ed. 2009, sec. 3.4.4.3).

On a synthetic test (3-7 Hz content, white noise, 500 Hz) the cut-off came out at 0.6-0.95
times the one that would have been best in hindsight: the method errs towards smoothing
too much.  It assumes white (frame-to-frame independent) noise on a signal whose content lies
well below the fitted band.  Correlated noise (drift, a wobbling marker) makes the residual
line flat at the high end and the intercept too small, so the chosen cut-off is far too high
(tests/test_residual_analysis.py shows such a failure); check the result on a plot of
:attr:`ResidualAnalysis.residual_rms` when in doubt, or give the cut-off yourself.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .splines import _smoothing_quintic

__all__ = ["FIT_BAND_NYQUIST", "ResidualAnalysis", "residual_analysis"]

FIT_BAND_NYQUIST = (0.5, 0.9)
"""Default band of trial cut-offs [fractions of the Nyquist frequency] over which the noise
line is fitted."""


@dataclass(frozen=True)
class ResidualAnalysis:
    """Residual RMS against cut-off and the cut-off chosen from it.

    Attributes:
        cutoffs_hz: (m,) trial cut-offs [Hz], increasing.
        residual_rms: (m, n_channels) RMS of signal minus smoothed signal [signal unit].
        channels: (n_channels,) channel names.
        sampling_hz: mean sampling rate [Hz].
        fit_band_hz: (lo, hi) cut-offs [Hz] over which the noise line was fitted.
        noise_rms: (n_channels,) intercept of the noise line at 0 Hz [signal unit].
        noise_slope: (n_channels,) slope of the noise line [signal unit / Hz].
        channel_cutoff_hz: (n_channels,) where each channel's residual equals its intercept.
        cutoff_hz: the cut-off for all channels: the highest channel cut-off (no channel is
            smoothed more than its own analysis asks).
    """

    cutoffs_hz: np.ndarray
    residual_rms: np.ndarray
    channels: tuple[str, ...]
    sampling_hz: float
    fit_band_hz: tuple[float, float]
    noise_rms: np.ndarray
    noise_slope: np.ndarray
    channel_cutoff_hz: np.ndarray
    cutoff_hz: float

    def to_dict(self) -> dict:
        """JSON-ready summary (no per-cut-off table)."""
        return {"method": "residual analysis (Winter)", "cutoff_hz": self.cutoff_hz,
                "sampling_hz": self.sampling_hz, "fit_band_hz": list(self.fit_band_hz),
                "channels": {c: {"cutoff_hz": float(self.channel_cutoff_hz[i]),
                                 "noise_rms": float(self.noise_rms[i])}
                             for i, c in enumerate(self.channels)}}


def smooth_samples(t: np.ndarray, x: np.ndarray, cutoff_hz: float) -> np.ndarray:
    """(n, k) values at the samples of avianid's dense-data smoother with cut-off ``cutoff_hz``
    (:meth:`JointMotion.smoothing`, here without building the motion)."""
    dt = (t[-1] - t[0]) / (t.size - 1)
    tau = (t - t[0]) / dt
    return _smoothing_quintic(tau, x, (2 * math.pi * cutoff_hz * dt) ** -6)(tau)


def residual_analysis(t: np.ndarray, x: np.ndarray, channels: Sequence[str], *,
                      fit_band: tuple[float, float] = FIT_BAND_NYQUIST, n_cutoffs: int = 200,
                      source: str | None = None) -> ResidualAnalysis:
    """Pick a cut-off for every column of ``x`` (n, k) sampled at times ``t`` (n,) [s].

    Trial cut-offs run evenly from Nyquist / ``n_cutoffs`` to the top of ``fit_band``
    (fractions of the Nyquist frequency).  Raises :class:`InputError` (naming ``source`` and
    the channel) when a channel has no noise line (slope not negative, intercept not positive)
    or when its residual is already below the intercept at the lowest trial cut-off: then the
    data do not look like signal plus white noise and a cut-off must be given by hand.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if x.ndim == 1:
        x = x[:, None]
    channels = tuple(channels)
    if t.ndim != 1 or x.shape != (t.size, len(channels)):
        raise InputError(f"shapes disagree: t {t.shape}, x {x.shape}, {len(channels)} channels",
                         source=source, field="x")
    if t.size < 20:
        raise InputError(f"residual analysis needs at least 20 samples, got {t.size}; give the "
                         "cut-off (--cutoff-hz NUMBER)", source=source, field="cutoff_hz")
    lo_f, hi_f = fit_band
    if not (0 < lo_f < hi_f < 1):
        raise InputError("fit band must satisfy 0 < lo < hi < 1 (fractions of Nyquist)",
                         source=source, field="fit_band", value=fit_band)
    dt = (t[-1] - t[0]) / (t.size - 1)
    nyquist = 0.5 / dt
    cutoffs = np.linspace(nyquist / n_cutoffs, hi_f * nyquist, n_cutoffs)
    res = np.empty((cutoffs.size, x.shape[1]))
    for i, fc in enumerate(cutoffs):
        res[i] = np.sqrt(np.mean((x - smooth_samples(t, x, fc)) ** 2, axis=0))
    band = cutoffs >= lo_f * nyquist
    slope, intercept = np.polyfit(cutoffs[band], res[band], 1)
    slope, intercept = np.atleast_1d(slope), np.atleast_1d(intercept)
    chosen = np.empty(x.shape[1])
    for j, name in enumerate(channels):
        if not (slope[j] < 0 and intercept[j] > 0):
            raise InputError(f"no noise line in the residual (slope {slope[j]:.3g} per Hz, "
                             f"intercept {intercept[j]:.3g}): the data do not look like signal "
                             "plus white noise; give the cut-off (--cutoff-hz NUMBER)",
                             source=source, field=name)
        below = np.flatnonzero(res[:, j] <= intercept[j])
        if below.size == 0 or below[0] == 0:
            where = "never comes down to" if below.size == 0 else "starts below"
            raise InputError(f"the residual {where} the noise intercept {intercept[j]:.3g} "
                             f"over {cutoffs[0]:.3g}..{cutoffs[-1]:.3g} Hz: residual analysis "
                             "finds no cut-off; give one (--cutoff-hz NUMBER)", source=source,
                             field=name)
        k = below[0]
        r0, r1 = res[k - 1, j], res[k, j]
        chosen[j] = cutoffs[k - 1] + (r0 - intercept[j]) / (r0 - r1) * (cutoffs[k] - cutoffs[k - 1])
    return ResidualAnalysis(cutoffs, res, channels, float(1 / dt),
                            (float(lo_f * nyquist), float(hi_f * nyquist)), intercept, slope,
                            chosen, float(chosen.max()))
