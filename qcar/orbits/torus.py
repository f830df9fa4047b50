"""Torus (Neimark–Sacker) points of a branch of periodic orbits, and the response past them.

At a torus point a complex pair of Floquet multipliers μ = e^{±2πiρ} crosses the unit circle; ρ (in (0, ½)) is
its rotation number.  Past the point, where the periodic orbit is unstable, a supercritical crossing leaves an
invariant torus: a quasi-periodic response with the forcing frequency Ω and a second one ω₂ ≡ ±ρΩ modulo Ω (the
pair's angle is ω₂'s phase advance over one forcing period).  Here the response past the point is *measured* by
simulation, independently of the multipliers:

* its spectrum (a long run after a transient, Hann window, peaks refined by parabolic interpolation of the
  log-amplitude): Ω and the strongest peak that is not a multiple of Ω, ω₂;
* the stroboscopic section (y, y′) at t = kT, T = 2π/Ω: a quasi-periodic response fills a closed curve (the
  invariant circle), a periodic one — locked, ω₂/Ω = p/q — a finite set of q points. ``distinct`` counts the
  section's points that differ from every earlier one (by more than 1e-4 of its spread) and ``coverage`` is the
  share of angles around its centre that they reach (1 − the largest gap / 2π); the response is called
  quasi-periodic where the section has more distinct points than any locking of denominator ≤ ``MAX_DENOMINATOR``
  could give, fills ≥ 90 % of the angles, and the spectrum has a second frequency. The ratio's nearest fraction
  of denominator ≤ ``MAX_DENOMINATOR`` is reported beside it (a spectrum alone cannot tell 1.2218 from 11/9).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from qcar.model import as_model

MAX_DENOMINATOR = 12
_LEAKAGE_BINS = 8          # Hann-window leakage of a harmonic of Ω is left out this many bins either side
_PEAK_FLOOR = 1e-4         # a second frequency is a peak at least this fraction of the largest
SECTION_POINTS = 400
SPECTRUM_SAMPLES = 16384
SAMPLES_PER_PERIOD = 32
TRANSIENT_PERIODS = 300


def critical_pair(floquet) -> complex:
    """The complex multiplier (Im > 0) nearest the unit circle."""
    m = floquet.leading(12)
    cplx = m[m.imag > 0]
    return complex(cplx[np.argmin(np.abs(np.abs(cplx) - 1))])


def rotation_number(floquet) -> float:
    """ρ = arg μ / 2π of the critical complex pair, in (0, ½)."""
    return float(np.angle(critical_pair(floquet)) / (2 * math.pi))


@dataclass(frozen=True)
class QuasiPeriodic:
    """The measured response of a forced model (see the module docstring)."""

    Omega: float
    secondary: float          # ω₂, rad per unit time; nan if the spectrum has no peak off the multiples of Ω
    ratio: float              # ω₂ / Ω
    nearest_fraction: tuple | None   # (p, q, |ω₂/Ω − p/q|) over q ≤ MAX_DENOMINATOR
    section: np.ndarray       # (K, 2): (y, y′) at t = t0 + kT
    distinct: int
    coverage: float
    escaped: bool

    @property
    def quasi_periodic(self) -> bool:
        """A second frequency, and a section that fills a closed curve with more distinct points than a locking of
        denominator ≤ ``MAX_DENOMINATOR`` has."""
        return bool(not self.escaped and math.isfinite(self.secondary) and self.distinct > 2 * MAX_DENOMINATOR
                    and self.coverage > 0.9)

    def matches_rotation(self, rho: float) -> float:
        """min over n of |ω₂ − Ω(n ± ρ)| / Ω: how far the measured ω₂ is from what rotation number ρ predicts."""
        r = self.ratio % 1.0
        return float(min(abs(r - rho), abs(r - (1 - rho)), abs(r - rho - 1), abs(r + rho - 1)))


def _refined_peak(f, A, i):
    """The peak frequency by a parabola through log A at i − 1, i, i + 1."""
    if 0 < i < len(A) - 1 and A[i - 1] > 0 and A[i + 1] > 0:
        a, b, c = np.log(A[i - 1]), np.log(A[i]), np.log(A[i + 1])
        d = a - 2 * b + c
        if d < 0:
            return float(f[i] + 0.5 * (a - c) / d * (f[1] - f[0]))
    return float(f[i])


def _nearest_fraction(ratio):
    best = min(((round(ratio * q), q) for q in range(1, MAX_DENOMINATOR + 1)), key=lambda pq: abs(ratio - pq[0] / pq[1]))
    return (int(best[0]), best[1], float(abs(ratio - best[0] / best[1])))


def _distinct(section) -> int:
    # 1e-4 of the section's spread, and never below 1e-9 of the state's size (a periodic section's rounding)
    tol = max(1e-4 * max(float(np.ptp(section[:, 0])), float(np.ptp(section[:, 1]))),
              1e-9 * max(1.0, float(np.max(np.abs(section)))))
    kept = []
    for p in section:
        if all(np.max(np.abs(p - k)) > tol for k in kept):
            kept.append(p)
            if len(kept) > 4 * MAX_DENOMINATOR:
                break
    return len(kept)


def _coverage(section):
    c = section - section.mean(axis=0)
    if not np.any(c):
        return 0.0
    ang = np.sort(np.arctan2(c[:, 1], c[:, 0]))
    gaps = np.diff(np.concatenate([ang, [ang[0] + 2 * math.pi]]))
    return float(1.0 - gaps.max() / (2 * math.pi))


def measure(model, *, start=(0.1, 0.0), transient: int = TRANSIENT_PERIODS, samples: int = SPECTRUM_SAMPLES,
            section_points: int = SECTION_POINTS, escape_radius: float = 1e3) -> QuasiPeriodic:
    """The forced response of ``model`` from ``start`` after ``transient`` forcing periods: its spectrum's
    second frequency and its stroboscopic section (module docstring)."""
    from qcar import dde

    model = as_model(model, declared=True)
    T = 2 * math.pi / model.Omega
    dt = T / SAMPLES_PER_PERIOD
    span = max(samples * dt, section_points * T)
    t_end = transient * T + span
    fine = t_end - dt * np.arange(samples)[::-1]
    strob = t_end - T * np.arange(section_points)[::-1]
    times = np.union1d(fine, strob)
    sol = dde.solve(model, start[0], start[1], t_end, sample_times=times, escape_radius=escape_radius, quiet=True)
    if sol.escaped[0]:
        return QuasiPeriodic(model.Omega, math.nan, math.nan, None, np.empty((0, 2)), 0, 0.0, True)
    y = np.interp(fine, times, sol.samples[:, 0, 0])
    sec = np.stack([np.interp(strob, times, sol.samples[:, 0, k]) for k in (0, 1)], axis=1)
    w = 2 * math.pi * np.fft.rfftfreq(samples, dt)
    A = np.abs(np.fft.rfft((y - y.mean()) * np.hanning(samples)))
    res = w[1] - w[0]
    off = np.ones_like(A, dtype=bool)
    for k in range(int(w[-1] / model.Omega) + 2):          # leave out the multiples of Ω and their leakage
        off &= np.abs(w - k * model.Omega) > _LEAKAGE_BINS * res
    off[:_LEAKAGE_BINS] = False
    if not np.any(off) or A[off].max() < _PEAK_FLOOR * A.max():
        secondary = math.nan
    else:
        i = int(np.flatnonzero(off)[np.argmax(A[off])])
        secondary = _refined_peak(w, A, i)
    ratio = secondary / model.Omega
    near = _nearest_fraction(ratio) if math.isfinite(ratio) else None
    return QuasiPeriodic(model.Omega, secondary, ratio, near, sec, _distinct(sec), _coverage(sec), False)


def past(branch, bp, fraction: float = 0.5):
    """The parameter past the torus point ``bp`` of ``branch``, on the side where the orbit is unstable: a
    ``fraction`` of the way to the neighbouring point of the branch on that side (its multipliers say which side);
    None if neither neighbour is unstable."""
    pts = branch.points
    i = next(k for k, q in enumerate(pts) if q is bp)
    sides = [q for q in (pts[i - 1] if i > 0 else None, pts[i + 1] if i + 1 < len(pts) else None)
             if q is not None and q.floquet is not None]
    unstable = [q for q in sides if not q.floquet.stable]
    if not unstable:
        return None
    q = unstable[0]
    return bp.parameter + fraction * (q.parameter - bp.parameter)
