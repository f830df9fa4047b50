"""Ride comfort by ISO 2631-1:1997: the W_k frequency weighting of vertical vibration and the comfort bands.

The weighting (ISO 2631-1, Annex A, Table A.2 and the formulae of A.2) is the product of four transfer functions
of s = i·2πf, with ω_j = 2π f_j:

* band limiting, high pass:   H_h(s) = s² / (s² + ω1 s/Q1 + ω1²),               f1 = 0.4 Hz, Q1 = 1/√2;
* band limiting, low pass:    H_l(s) = ω2² / (s² + ω2 s/Q2 + ω2²),              f2 = 100 Hz, Q2 = 1/√2;
* acceleration-velocity transition:
                              H_t(s) = (1 + s/ω3) / (1 + s/(Q4 ω4) + s²/ω4²),   f3 = f4 = 12.5 Hz, Q4 = 0.63;
* upward step:                H_s(s) = (1 + s/(Q5 ω5) + s²/ω5²) / (1 + s/(Q6 ω6) + s²/ω6²) · (ω5/ω6)²,
                                                                                f5 = 2.37 Hz, Q5 = 0.91,
                                                                                f6 = 3.35 Hz, Q6 = 0.91.

W_k = H_h·H_l·H_t·H_s.  Its magnitude is the standard's Table 3 (checked in tests/qcar/test_road.py against the
tabulated factors, e.g. 0.482 at 1 Hz, 1.054 at 6.3 Hz, 0.405 at 31.5 Hz).

The weighted RMS acceleration a_w of a sampled signal is computed in the frequency domain: the signal's discrete
Fourier transform times W_k at each bin, summed by Parseval's theorem (an exact application of the analogue
weighting at the bins, no discretised filter).

The comfort bands are those of ISO 2631-1, Annex C (C.2.3, public transport): less than 0.315 m/s² not
uncomfortable, 0.315-0.63 a little uncomfortable, 0.5-1 fairly uncomfortable, 0.8-1.6 uncomfortable, 1.25-2.5 very
uncomfortable, greater than 2 extremely uncomfortable.  They overlap; :func:`comfort_band` names a value by the
most severe band whose lower bound it reaches (0.55 m/s² is "fairly uncomfortable", though it is also inside "a
little uncomfortable"); :func:`comfort_bands` lists every band that contains it.
"""

from __future__ import annotations

import math

import numpy as np

from qcar import validation as check

__all__ = ["WK_PARAMETERS", "COMFORT_BANDS", "wk", "weighted_rms", "comfort_band", "comfort_bands"]

WK_PARAMETERS = {"f1": 0.4, "Q1": 1 / math.sqrt(2), "f2": 100.0, "Q2": 1 / math.sqrt(2), "f3": 12.5, "f4": 12.5,
                 "Q4": 0.63, "f5": 2.37, "Q5": 0.91, "f6": 3.35, "Q6": 0.91}
"""ISO 2631-1 Table A.2, weighting W_k (vertical whole-body vibration, seated): frequencies in Hz."""

COMFORT_BANDS = (
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, math.inf, "extremely uncomfortable"),
)
"""ISO 2631-1 Annex C: (lower, upper, name) of each comfort band of the weighted RMS acceleration, m/s²."""


def wk(f) -> np.ndarray:
    """The complex W_k weighting at frequencies ``f`` (Hz, any shape, f >= 0); see the module docstring."""
    p = WK_PARAMETERS
    s = 2j * np.pi * np.asarray(f, dtype=float)
    w1, w2, w3, w4, w5, w6 = (2 * np.pi * p[k] for k in ("f1", "f2", "f3", "f4", "f5", "f6"))
    hh = s**2 / (s**2 + w1 * s / p["Q1"] + w1**2)
    hl = w2**2 / (s**2 + w2 * s / p["Q2"] + w2**2)
    ht = (1 + s / w3) / (1 + s / (p["Q4"] * w4) + s**2 / w4**2)
    hs = (1 + s / (p["Q5"] * w5) + s**2 / w5**2) / (1 + s / (p["Q6"] * w6) + s**2 / w6**2) * (w5 / w6) ** 2
    return hh * hl * ht * hs


def weighted_rms(signal, dt: float, axis: int = -1) -> np.ndarray:
    """The W_k-weighted RMS of sampled accelerations (m/s²) along ``axis``, sample interval ``dt`` (s).

    The mean is removed first (W_k(0) = 0); the weighting is applied to each bin of the real DFT and the mean
    square summed by Parseval's theorem.
    """
    dt = check.positive("dt", dt)
    x = np.asarray(signal, dtype=float)
    x = np.moveaxis(x, axis, -1)
    n = x.shape[-1]
    if n < 2:
        raise ValueError("weighted_rms needs at least 2 samples")
    from scipy import fft

    spec = fft.rfft(x - x.mean(axis=-1, keepdims=True), axis=-1, workers=-1)
    gain = np.abs(wk(np.fft.rfftfreq(n, dt))) ** 2
    power = np.abs(spec) ** 2 * gain
    # a real signal's DFT: every bin but 0 (and n/2 for even n) stands for itself and its mirror image
    twice = np.full(power.shape[-1], 2.0)
    twice[0] = 1.0
    if n % 2 == 0:
        twice[-1] = 1.0
    return np.sqrt(np.sum(power * twice, axis=-1) / n**2)


def comfort_band(a_w: float) -> str:
    """The ISO 2631-1 Annex C name of a weighted RMS acceleration (m/s²): the most severe band whose lower bound
    it reaches (the bands overlap)."""
    a_w = float(a_w)
    if not math.isfinite(a_w) or a_w < 0:
        raise ValueError(f"a weighted RMS acceleration is finite and >= 0, got {a_w!r}")
    return [name for lo, _, name in COMFORT_BANDS if a_w >= lo][-1]


def comfort_bands(a_w: float) -> list[str]:
    """Every ISO 2631-1 Annex C band that contains ``a_w`` (m/s²): one or, in an overlap, two names."""
    a_w = float(a_w)
    return [name for lo, hi, name in COMFORT_BANDS if lo <= a_w < hi]
