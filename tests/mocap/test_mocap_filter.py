"""The zero-lag Butterworth filter and Winter's residual analysis."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import sosfreqz

from dmpbank.errors import InputError
from dmpbank.mocap import design_cutoff_hz, lowpass, lowpass_sos, residual_analysis

HALF_POWER_DB = 20 * np.log10(2**-0.5)  # -3.0103 dB


@pytest.mark.parametrize("rate_hz", [60.0, 100.0, 200.0])
@pytest.mark.parametrize("cutoff_hz", [3.0, 6.0])
def test_combined_response_is_minus_3db_at_cutoff(rate_hz, cutoff_hz):
    sos = lowpass_sos(cutoff_hz, rate_hz)
    assert sos.shape == (1, 6)  # one second-order section per pass: order 4 overall
    _, h = sosfreqz(sos, worN=[cutoff_hz], fs=rate_hz)
    combined_db = 20 * np.log10(np.abs(h[0]) ** 2)  # forward + backward = |H|^2
    assert combined_db == pytest.approx(HALF_POWER_DB, abs=0.1)
    assert combined_db == pytest.approx(HALF_POWER_DB, abs=1e-9)  # exact by construction


def test_filtering_sinusoids_measures_the_response_and_zero_phase():
    rate_hz = 60.0
    t = np.arange(0, 40, 1 / rate_hz)
    mid = slice(600, 1800)  # away from the ends
    for f, expected_db in [(3.0, HALF_POWER_DB), (0.5, 0.0)]:
        x = np.sin(2 * np.pi * f * t + 0.3)
        y = lowpass(x, rate_hz, 3.0)
        gain_db = 20 * np.log10(np.std(y[mid]) / np.std(x[mid]))
        assert gain_db == pytest.approx(expected_db, abs=0.1)
        # Zero phase: y is x scaled, with no lag (correlation peak at zero shift).
        scaled = x[mid] * np.std(y[mid]) / np.std(x[mid])
        np.testing.assert_allclose(y[mid], scaled, atol=1e-6)
    # Winter's correction: each pass is designed above the wanted cutoff.
    assert design_cutoff_hz(3.0, 60.0) == pytest.approx(3.72, abs=0.01)
    assert lowpass(np.sin(2 * np.pi * 10 * t), rate_hz)[mid].std() < 0.01


def test_lowpass_multichannel_axis_and_constant_preserved():
    x = np.ones((200, 3)) * [1.0, -2.0, 3.0]
    np.testing.assert_allclose(lowpass(x, 60.0), x, atol=1e-12)
    np.testing.assert_allclose(lowpass(x.T, 60.0, axis=1), x.T, atol=1e-12)


def test_lowpass_errors():
    with pytest.raises(InputError, match="too short"):
        lowpass(np.zeros(9), 60.0)
    lowpass(np.zeros(10), 60.0)  # the shortest accepted
    with pytest.raises(InputError, match="NaN"):
        lowpass(np.array([0.0, np.nan] * 20), 60.0)
    with pytest.raises(InputError, match="Nyquist"):
        lowpass(np.zeros(100), 60.0, cutoff_hz=30.0)
    with pytest.raises(InputError, match="even"):
        lowpass(np.zeros(100), 60.0, order=3)


def test_residual_analysis_finds_noise_level_and_a_sensible_cutoff():
    rng = np.random.default_rng(5)
    rate_hz = 60.0
    t = np.arange(0, 30, 1 / rate_hz)
    signal = 0.2 * np.sin(2 * np.pi * 0.4 * t) + 0.05 * np.sin(2 * np.pi * 1.1 * t + 1)
    noise_m = 0.5e-3
    x = signal[:, None] + rng.normal(0, noise_m, (t.size, 3))
    res = residual_analysis(x, rate_hz, np.arange(0.5, 15.01, 0.5))
    assert res.residual_rms.shape == (30,)
    assert np.all(np.diff(res.residual_rms) < 0)  # more passes, less residual
    # The tail intercept estimates the noise RMS (Winter's line lies a little above it).
    assert noise_m * 0.9 < res.intercept < noise_m * 1.3
    assert 1.0 < res.chosen_cutoff_hz < 5.0
    assert res.residual_at(res.chosen_cutoff_hz) == pytest.approx(res.intercept, rel=0.05)
    with pytest.raises(InputError):
        residual_analysis(x, rate_hz, [1.0, 2.0])
