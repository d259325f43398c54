"""Winter's residual analysis (avianid.kinematics.residual_analysis) on signals of known
content plus white noise of known RMS, and where it breaks."""

import numpy as np
import pytest

from avianid.errors import InputError
from avianid.kinematics import JointMotion
from avianid.kinematics.residual_analysis import residual_analysis, smooth_samples

FS_HZ = 500.0
T = np.arange(0.0, 0.4, 1 / FS_HZ)
HIGHEST_COMPONENT_HZ = 7.0
SIGNAL = np.column_stack([0.3 * np.sin(2 * np.pi * 3 * T) + 0.1 * np.sin(2 * np.pi * 7 * T + 1),
                          0.2 * np.cos(2 * np.pi * 5 * T)])
INTERIOR = slice(25, -25)  # 50 ms from each end, where a smoother has one-sided data


def test_smooth_samples_is_the_dense_file_smoother():
    x = SIGNAL + 0.01 * np.random.default_rng(0).standard_normal(SIGNAL.shape)
    m = JointMotion.smoothing(T, x, ("a", "b"), cutoff_hz=12.0)
    np.testing.assert_allclose(smooth_samples(T, x, 12.0), m.sample(T).q, atol=1e-10)


@pytest.mark.parametrize("noise_rms", [0.002, 0.01])
@pytest.mark.parametrize("seed", [0, 1])
def test_cutoff_recovers_a_known_signal_from_white_noise(noise_rms, seed):
    """Stated band: the cut-off lies above the highest component (7 Hz) and below 30 Hz;
    stated recovery: in the interior the smoothed signal is within 0.85 x the noise RMS of the
    true one; the noise intercept estimates the noise RMS within [0.9, 1.4] x (the line fit
    overestimates it, as Winter notes).  Measured (seeds 0-5): 0.42-0.77 x the noise RMS on
    the 3 + 7 Hz channel, where smoothing at ~10 Hz also attenuates the 7 Hz component;
    0.17-0.30 x on the 5 Hz channel.

    Against the best cut-off found by hindsight (a scan of the true error, which only a
    synthetic test can do) the method smooths too much: each channel's cut-off is 0.5-1.0 x
    the best one (measured 0.6-0.95) and its error up to 4 x the best (measured 1.0-3.3)."""
    rng = np.random.default_rng(seed)
    x = SIGNAL + noise_rms * rng.standard_normal(SIGNAL.shape)
    ra = residual_analysis(T, x, ("a", "b"))
    assert ra.sampling_hz == pytest.approx(FS_HZ)
    assert ra.cutoff_hz == pytest.approx(ra.channel_cutoff_hz.max())
    assert np.all(ra.channel_cutoff_hz > HIGHEST_COMPONENT_HZ), ra.channel_cutoff_hz
    assert ra.cutoff_hz < 30.0
    assert np.all((ra.noise_rms > 0.9 * noise_rms) & (ra.noise_rms < 1.4 * noise_rms)), \
        ra.noise_rms / noise_rms
    err = smooth_samples(T, x, ra.cutoff_hz) - SIGNAL
    rms = np.sqrt(np.mean(err[INTERIOR] ** 2, axis=0))
    assert np.all(rms < 0.85 * noise_rms), rms / noise_rms
    scan = np.arange(4.0, 40.0, 1.0)
    errors = np.array([np.sqrt(np.mean((smooth_samples(T, x, fc) - SIGNAL)[INTERIOR] ** 2,
                                       axis=0)) for fc in scan])
    best_hz = scan[errors.argmin(axis=0)]
    ratio = ra.channel_cutoff_hz / best_hz
    assert np.all((ratio > 0.5) & (ratio < 1.0)), ratio
    own = np.array([np.sqrt(np.mean((smooth_samples(T, x[:, [j]], ra.channel_cutoff_hz[j])[:, 0]
                                     - SIGNAL[:, j])[INTERIOR] ** 2)) for j in range(2)])
    assert np.all(own < 4.0 * errors.min(axis=0)), own / errors.min(axis=0)
    # the residual at the chosen cut-off equals the intercept (by construction, to grid
    # interpolation), checked against a fresh smoothing at that cut-off
    for j in range(2):
        fc = ra.channel_cutoff_hz[j]
        r = np.sqrt(np.mean((x[:, j] - smooth_samples(T, x[:, [j]], fc)[:, 0]) ** 2))
        assert r == pytest.approx(ra.noise_rms[j], rel=0.02)


def test_correlated_noise_fools_it():
    """The method assumes white noise.  A random-walk drift (correlated noise) leaves the
    residual's high end flat, so the intercept is small and the cut-off far too high: the
    result lands outside the band above and removes nothing of the drift."""
    rng = np.random.default_rng(3)
    drift = np.cumsum(0.002 * rng.standard_normal(SIGNAL.shape), axis=0)
    x = SIGNAL + drift
    ra = residual_analysis(T, x, ("a", "b"))
    assert ra.cutoff_hz > 30.0
    drift_rms = np.sqrt(np.mean((drift - drift.mean(axis=0)) ** 2))
    assert np.all(ra.noise_rms < 0.2 * drift_rms)
    err = smooth_samples(T, x, ra.cutoff_hz) - SIGNAL
    assert np.sqrt(np.mean(err**2)) > 0.5 * drift_rms


def test_no_signal_or_too_few_samples_is_an_error():
    rng = np.random.default_rng(4)
    with pytest.raises(InputError, match="no cut-off|no noise line") as err:
        residual_analysis(T, 0.01 * rng.standard_normal((T.size, 1)), ("knee",),
                          source="pure_noise.csv")
    assert err.value.field == "knee" and err.value.source == "pure_noise.csv"
    assert "--cutoff-hz" in str(err.value)
    with pytest.raises(InputError, match="at least 20"):
        residual_analysis(T[:10], SIGNAL[:10], ("a", "b"))
    with pytest.raises(InputError, match="shapes"):
        residual_analysis(T, SIGNAL, ("a",))
