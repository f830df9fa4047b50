"""The car on random roads: ISO 8608 profiles, an ensemble of realisations integrated as one batch, ride comfort
(ISO 2631-1, ``qcar.comfort``), suspension travel, and the linear theory that checks them.

Road profiles (ISO 8608:2016)
-----------------------------
A road's displacement spectral density in the spatial frequency n (cycle/m) is

    G_d(n) = G_d(n0) · (n / n0)^(−w),        n0 = 0.1 cycle/m, waviness w = 2,

one-sided, in m³ (m² per cycle/m).  The classes A-H have the geometric mean values G_d(n0) = 16, 64, 256, 1024,
4096, 16384, 65536, 262144 × 10⁻⁶ m³ (``ISO8608_CLASSES``: each class four times the previous).  The profile is
synthesised over the standard's band of spatial frequencies 0.011 ≤ n ≤ 2.83 cycle/m (``ISO8608_BAND``).

Driven over at speed v (m/s), the road is a time signal x0(T) at the wheel with the one-sided spectral density
G_x0(f) = G_d(f/v)/v (m²/Hz) at f = v n.  It is synthesised by harmonic superposition with random phases,

    x0(T) = Σ_k a_k cos(2π f_k T + φ_k),     a_k = √(2 G_x0(f_k) Δf),   f_k = k Δf inside the band,

with Δf = 1/P (P at least the simulated time, a length the FFT takes fast: the signal is P-periodic and the sum
is one inverse real FFT) and the
phases φ_k uniform on [0, 2π), drawn by ``numpy.random.default_rng([seed, r])`` for realisation r: the same seed
gives the same bytes, and realisation r is the same however many are asked for.

The car on the road
-------------------
The model's time is t = ω T (ω = √(k1/M)) and its displacement y = x − x0 stays in metres (``qcar.vehicle``); its
base excitation is −d²x0/dt², which Eq. (5) writes F0 sin Ωt for x0 = A sin(Ω0 T) (F0 = A Ω², Ω = Ω0/ω).  A road's
is the same term, −d²x0/dt² = −ẍ0(T)/ω², sampled at every RK4 stage time (every half step) of the integrator
(``qcar._road_kernels``, ``qcar.dde``'s scheme with the field ``generated.model.rhs`` at F0 = 0 plus the sampled
forcing; the forcing's additivity is checked on the generated field at import).  The body's acceleration is
ẍ = ω² (d²y/dt² + d²x0/dt²): the field's dy2/dt without the forcing, in m/s² after the factor ω².

Each realisation starts at rest (y = y' = 0, constant history) and is integrated for a warm-up (``warmup_s``) and
then the analysed ``duration``; the statistics are over the analysed part only:

* the W_k-weighted RMS body acceleration a_w (``qcar.comfort``) and the unweighted RMS body acceleration;
* the RMS suspension travel (RMS of y);
* the fraction of the analysed time with |y| > the travel limit, and the rate (1/s) of up-crossings of |y|
  through it;
* escape: |y| beyond ``escape_radius`` (the safe region: ``ESCAPE_FACTOR`` × the saddle distance of a softening
  spring, else ``ESCAPE_TRAVELS`` × the travel limit); an escaped realisation is stopped and counted in the
  escaped fraction, and left out of the other statistics.

Ensemble statistics are the mean over realisations with a two-sided 95 % Student-t interval (n − 1 degrees of
freedom); RMS values are the square root of the mean of the realisations' mean squares, their interval the square
root of the t-interval of the mean square.

Linear theory
-------------
For a small road the car is linear: y = H F with H(iΩ) = 1/p(iΩ), p the characteristic quasi-polynomial of
Eq. (9) (``qcar.stability.characteristic``; delay exact), Ω = 2πf/ω, and F = k(Ω) x0 the forcing of a road of
amplitude x0, k its gain from Eq. (4)'s generated forcing map (:func:`forcing_gain`; Ω² for Eq. (5)):

    G_y(f) = |H(iΩ)|² k(Ω)² G_x0(f),    G_ẍ(f) = |1 + k(Ω) H(iΩ)|² (2πf)⁴ G_x0(f)

(the body's absolute acceleration is the relative one plus the road's, −(2πf)²(y + x0) for each harmonic), and
the RMS values are the square roots of their
integrals over the road's band (weighted by |W_k|² for a_w), by the composite Simpson rule on
``LINEAR_POINTS`` log-spaced frequencies.  Only a car whose equilibrium is stable has them (else None).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from generated import model as _gen_model
from qcar import _road_kernels, comfort, limits
from qcar import validation as check
from qcar.conventions import DEFAULT_STEP
from qcar.errors import InputError
from qcar.model import Model, _argnames, as_model

__all__ = ["ISO8608_N0", "ISO8608_CLASSES", "ISO8608_BAND", "Road", "iso8608", "harmonics", "synthesise",
           "simulate", "Ensemble", "linear_rms", "car_step", "cost"]

ISO8608_N0 = 0.1
"""The reference spatial frequency n0 of ISO 8608, cycle/m."""

ISO8608_CLASSES = {c: 16e-6 * 4**i for i, c in enumerate("ABCDEFGH")}
"""ISO 8608 road classes: the geometric mean G_d(n0) of each class, m³ (A = 16e-6, each class four times the
previous)."""

ISO8608_BAND = (0.011, 2.83)
"""The spatial frequencies (cycle/m) over which ISO 8608 classifies a road, and over which it is synthesised."""

DEFAULT_WAVINESS = 2.0
"""ISO 8608's waviness w of the fitted spectrum."""

ESCAPE_FACTOR = 2.0
"""A softening car escapes at this many saddle distances √(−1/λ) (``qcar.basins``' rule)."""

ESCAPE_TRAVELS = 10.0
"""A car without saddles escapes at this many travel limits (the motion has left anything physical)."""

STEP_RADIANS = 1.0
"""The integrator's step is at most this many radians of the road's highest frequency (h·Ω_max ≤ 1; RK4 with the
forcing exact at its stages then integrates the fastest harmonic with a relative error of about (hΩ)⁴/2880)."""

WARMUP_DECAYS = 10.0
"""The warm-up lasts this many decay times 1/(−Re μ ω) of the slowest mode of the linearised car ..."""

WARMUP_RANGE_S = (2.0, 60.0)
"""... bounded to this range of seconds (an unstable equilibrium: the upper end)."""

LINEAR_POINTS = 8001
"""Frequencies of the Simpson rule of the linear-theory integrals (odd)."""

ROAD_NS_PER_STEP = 100.0
"""Conservative cost of one trajectory-step of an ensemble, its synthesis, kernel and statistics together, ns of
wall time (measured 62 ns on the shared 2-core machine at a load of 4, benchmarks/results/bench_road.md)."""

KERNEL_BLOCK = 128
"""Trajectories per block of the road kernel (its lanes; a block's ring buffer stays in cache)."""

GROUP_BYTES = 1 << 26
"""Bytes of one array (forcing, travel or acceleration) of the realisations integrated together."""

CONFIDENCE = 0.95
"""The level of every confidence interval (Student-t over realisations)."""


_STATE_ARGS = ("y1", "y2", "y1_delayed", "y2_delayed", "t")


def _check_additive_forcing(rhs, what: str = "generated.model.rhs"):
    """The kernel adds the sampled forcing to a field at F0 = 0: check on the field that F0 sin Ωt enters dy2/dt,
    and only it, additively with coefficient 1 (so that the road's −ẍ0 can take its place).

    Raises
    ------
    InputError
        Naming the field, if its forcing is not that (a declared model with another forcing).
    """
    names = _argnames(rhs)
    if tuple(names[:5]) != _STATE_ARGS or "F0" not in names or "Omega" not in names:
        raise InputError(f"{what} takes {', '.join(names)}; a road needs a field of (y1, y2, y1_delayed, "
                         "y2_delayed, t, ...) forced by F0 sin(Omega t)")
    rng = np.random.default_rng(24)
    base = {n: float(v) for n, v in zip(names, rng.uniform(-0.5, 0.5, len(names)))}
    base.update(F0=0.0, Omega=1.3)
    if "feedback_sign" in base:
        base["feedback_sign"] = 1.0
    for F0, Om, t in ((1.0, 1.0, math.pi / 2), (2.5, 0.8, 0.3)):
        d0 = rhs(**base)
        d1 = rhs(**{**base, "F0": F0, "Omega": Om, "t": t})
        want = F0 * math.sin(Om * t)
        if abs(d1[0] - d0[0]) > 1e-15 or abs((d1[1] - d0[1]) - want) > 1e-12 * max(1.0, abs(want)):
            raise InputError(f"{what}'s forcing is not the additive F0 sin(Omega t) in dy2/dt that a road "
                             "replaces by its own")


_check_additive_forcing(_gen_model.rhs)

_VARIANTS: dict = {}


def kernels_for(field):
    """The compiled road kernel of a model's field module: ``qcar._road_kernels`` for the paper's, or an instance of
    it built on a declared model's ``rhs`` (compiled once per process, cached on disk under its own key)."""
    import importlib.util
    import sys

    from qcar import kernel_cache

    if field is _gen_model:
        return _road_kernels
    key = kernel_cache.sources_sha256(field.rhs)[:20]
    if key not in _VARIANTS:
        _check_additive_forcing(field.rhs, "the declared model's field")
        name = f"qcar._road_kernels_{key}"
        spec = importlib.util.spec_from_file_location(name, _road_kernels.__file__)
        mod = importlib.util.module_from_spec(spec)
        mod.FIELD = field.rhs
        sys.modules[name] = mod        # numba's cache finds a kernel's module by name when it loads the kernel
        spec.loader.exec_module(mod)
        _VARIANTS[key] = mod
    return _VARIANTS[key]


# ---------------------------------------------------------------------------------------------- road profiles

@dataclass(frozen=True)
class Road:
    """A road's displacement spectral density G_d(n) = Gd_n0 (n/n0)^(−waviness) over ``band`` (cycle/m)."""

    Gd_n0: float
    waviness: float = DEFAULT_WAVINESS
    band: tuple = ISO8608_BAND
    name: str | None = None

    def __post_init__(self):
        check.positive("G_d(n0)", self.Gd_n0)
        check.within("the waviness", self.waviness, 0.0, 10.0)
        lo, hi = check.interval("the road's band of spatial frequencies", *self.band)
        if lo <= 0:
            raise InputError(f"the road's band of spatial frequencies must start above 0 cycle/m, got {lo:g}")
        object.__setattr__(self, "band", (float(lo), float(hi)))

    def G_d(self, n) -> np.ndarray:
        """The displacement spectral density at spatial frequencies ``n`` (cycle/m), m³ (0 outside the band)."""
        n = np.asarray(n, dtype=float)
        inside = (n >= self.band[0]) & (n <= self.band[1])
        with np.errstate(divide="ignore"):
            return np.where(inside, self.Gd_n0 * (np.where(inside, n, 1.0) / ISO8608_N0) ** (-self.waviness), 0.0)

    def G_x0(self, f, speed: float) -> np.ndarray:
        """The one-sided spectral density of x0(T) at time frequencies ``f`` (Hz) driven at ``speed`` m/s, m²/Hz."""
        return self.G_d(np.asarray(f, dtype=float) / speed) / speed

    def frequency_band(self, speed: float) -> tuple[float, float]:
        """The road's band of time frequencies at ``speed``, Hz."""
        return self.band[0] * speed, self.band[1] * speed

    def to_json(self) -> dict:
        return {"class": self.name, "Gd_n0_m3": self.Gd_n0, "waviness": self.waviness,
                "band_cycles_per_m": list(self.band)}


THIRD_OCTAVE = 2.0 ** (1.0 / 6.0)
"""Half a one-third octave as a ratio: a band [f/THIRD_OCTAVE, f·THIRD_OCTAVE] around f."""


def band_amplitude(road: Road, f, speed: float) -> np.ndarray:
    """The amplitude (m) of the sine with the road's variance in the one-third octave band around time frequency
    ``f`` (Hz) at ``speed`` (m/s): √(2 ∫ G_x0 df over the band), integrated in closed form for G_d ∝ n^−w inside
    the road's band. What "the road's amplitude at f" means for a random road, to set beside a sine's."""
    speed = check.positive("the speed", speed)
    f = np.asarray(f, dtype=float)
    n_lo = np.maximum(f / THIRD_OCTAVE / speed, road.band[0])
    n_hi = np.minimum(f * THIRD_OCTAVE / speed, road.band[1])
    w = road.waviness
    c = road.Gd_n0 * ISO8608_N0**w
    with np.errstate(invalid="ignore", divide="ignore"):
        if w == 1.0:
            var = c * np.log(n_hi / n_lo)
        else:
            var = c * (n_hi ** (1 - w) - n_lo ** (1 - w)) / (1 - w)
    return np.sqrt(2.0 * np.where(n_hi > n_lo, var, 0.0))


def iso8608(road_class: str, waviness: float = DEFAULT_WAVINESS) -> Road:
    """The ISO 8608 road of class ``road_class`` (A-H; its geometric mean G_d(n0))."""
    key = str(road_class).strip().upper()
    if key not in ISO8608_CLASSES:
        raise InputError(f"the road class must be one of {', '.join(ISO8608_CLASSES)} (ISO 8608), got "
                         f"{road_class!r}")
    return Road(Gd_n0=ISO8608_CLASSES[key], waviness=waviness, name=key)


def harmonics(road: Road, speed: float, period: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(k, f_k, a_k): the harmonics k/period (Hz) of the road inside its band at ``speed`` and their amplitudes (m)."""
    speed = check.positive("the speed", speed)
    period = check.positive("the period", period)
    lo, hi = road.frequency_band(speed)
    k = np.arange(max(1, math.ceil(lo * period * (1 - 1e-12))), math.floor(hi * period * (1 + 1e-12)) + 1)
    f = k / period
    return k, f, np.sqrt(2.0 * road.G_x0(f, speed) / period)


def _phases(seed: int, r: int, count: int) -> np.ndarray:
    return np.random.default_rng([int(seed), int(r)]).uniform(0.0, 2 * math.pi, count)


def synthesise(road: Road, speed: float, period: float, samples: int, realisations=1, seed: int = 0,
               derivative: int = 0) -> np.ndarray:
    """Realisations of the road at the wheel, x0(T) (m) or its ``derivative``-th time derivative (m/s^d).

    Sampled at T_j = j·period/samples, j = 0 … samples − 1 (one period of the P-periodic synthesis; see the module
    docstring).  ``realisations`` is a count (0 … n − 1) or a sequence of realisation indices.

    Returns
    -------
    ndarray, shape (len(realisations), samples)
    """
    return _columns(road, speed, period, samples, realisations, seed, derivative).T


def _columns(road, speed, period, samples, realisations, seed, derivative):
    """:func:`synthesise` with one column per realisation (shape (samples, n), C-contiguous)."""
    from scipy import fft

    samples = check.integer_at_least("samples", samples, 4)
    derivative = check.integer_at_least("derivative", derivative, 0)
    seed = check.integer_at_least("the seed", seed, 0)
    idx = np.arange(realisations) if np.isscalar(realisations) else np.asarray(realisations, dtype=int)
    k, f, a = harmonics(road, speed, period)
    if k.size and k[-1] >= samples // 2:
        raise InputError(f"{samples} samples over {period:g} s do not resolve the road's highest frequency "
                         f"{f[-1]:.4g} Hz; give more samples")
    coef = np.zeros((idx.size, samples // 2 + 1), dtype=complex)
    scale = 0.5 * samples * a * (2j * math.pi * f) ** derivative
    for row, r in enumerate(idx):
        coef[row, k] = scale * np.exp(1j * _phases(seed, r, k.size))
    rows = fft.irfft(coef, n=samples, axis=1, workers=-1)       # contiguous transforms, then one transposing copy
    del coef
    return np.ascontiguousarray(rows.T)


# ---------------------------------------------------------------------------------------------- the ensemble

def _car(model, omega):
    model = as_model(model, declared=True, what="qcar.road")
    omega = check.positive("the natural frequency omega (rad/s)", omega)
    return model, omega


def car_step(model: Model, omega: float, road: Road, speed: float) -> tuple[float, int]:
    """(h, m): the integrator's step (model time) for this road and speed, and the steps per delay.

    At most ``DEFAULT_STEP`` and ``STEP_RADIANS`` over the road's highest frequency in model time, then shortened so
    that τ is a whole number of steps (``qcar.dde.grid_step``).
    """
    from qcar.dde import grid_step

    top = 2 * math.pi * road.frequency_band(speed)[1] / omega
    return grid_step(model.tau, min(DEFAULT_STEP, STEP_RADIANS / top))


def warmup_seconds(model: Model, omega: float) -> float:
    """The default warm-up (s): ``WARMUP_DECAYS`` decay times of the slowest mode of the linearised car, within
    ``WARMUP_RANGE_S`` (the upper end for an unstable equilibrium)."""
    from qcar.stability.roots import rightmost_roots

    lo, hi = WARMUP_RANGE_S
    rate = -rightmost_roots(model, count=2).spectral_abscissa * omega
    return hi if rate <= 0 else float(min(hi, max(lo, WARMUP_DECAYS / rate)))


def escape_radius(model: Model, travel: float) -> float:
    """|y| (m) beyond which a realisation has left the safe region (see the module docstring; a declared model:
    ``ESCAPE_TRAVELS`` × the travel limit)."""
    if not model.declared and model.has_saddles:
        return ESCAPE_FACTOR * float(model.saddle_distance)
    return ESCAPE_TRAVELS * travel


def cost(realisations: int, duration: float, warmup: float, omega: float, h: float) -> tuple[float, float]:
    """(bytes, minutes) of an ensemble: ``realisations`` × (warm-up + duration) seconds at the model step h."""
    nsteps = math.ceil((warmup + duration) * omega / h)
    group = max(1, min(realisations, GROUP_BYTES // (8 * (2 * nsteps + 1))))
    nbytes = 8.0 * group * (2 * nsteps + 1) * 4 + 8.0 * realisations * 16     # forcing, its FFT, ẍ, stats
    return nbytes, realisations * nsteps * ROAD_NS_PER_STEP * 1e-9 / 60.0


def _interval(values: np.ndarray) -> tuple[float, float, float]:
    """(mean, lo, hi): the mean of ``values`` and its two-sided Student-t interval at ``CONFIDENCE``."""
    from scipy.stats import t as student

    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return math.nan, math.nan, math.nan
    mean = float(v.mean())
    if v.size == 1:
        return mean, math.nan, math.nan
    half = float(student.ppf(0.5 + CONFIDENCE / 2, v.size - 1) * v.std(ddof=1) / math.sqrt(v.size))
    return mean, mean - half, mean + half


def _rms_interval(mean_squares) -> tuple[float, list]:
    m, lo, hi = _interval(mean_squares)
    root = lambda x: math.sqrt(max(x, 0.0)) if math.isfinite(x) else math.nan  # noqa: E731
    return root(m), [root(lo), root(hi)]


@dataclass(frozen=True)
class Ensemble:
    """An ensemble of realisations of one road at one speed (:func:`simulate`); per-realisation arrays, SI units."""

    speed: float
    duration: float
    warmup: float
    travel_limit: float
    escape_radius: float
    step_s: float
    a_w_ms: np.ndarray            # mean square of the W_k-weighted body acceleration, (m/s²)²
    accel_ms: np.ndarray          # mean square of the body acceleration, (m/s²)²
    travel_ms: np.ndarray         # mean square of y, m²
    exceedance: np.ndarray        # fraction of the analysed time with |y| > travel_limit
    upcrossings: np.ndarray       # up-crossings of |y| through travel_limit per second
    escaped: np.ndarray           # bool
    linear: dict | None = field(default=None)

    @property
    def realisations(self) -> int:
        return int(self.escaped.size)

    def summary(self) -> dict:
        """Ensemble statistics (the ``speeds`` entries of ``qcar road --json``)."""
        aw, aw_ci = _rms_interval(self.a_w_ms)
        acc, acc_ci = _rms_interval(self.accel_ms)
        tr, tr_ci = _rms_interval(self.travel_ms)
        ex, ex_lo, ex_hi = _interval(self.exceedance)
        up, up_lo, up_hi = _interval(self.upcrossings)
        return {"speed_m_s": self.speed, "a_w_rms_m_s2": aw, "a_w_rms_ci": aw_ci,
                "comfort_band": comfort.comfort_band(aw) if math.isfinite(aw) else None,
                "accel_rms_m_s2": acc, "accel_rms_ci": acc_ci, "travel_rms_m": tr, "travel_rms_ci": tr_ci,
                "exceedance_fraction": ex, "exceedance_ci": [ex_lo, ex_hi],
                "upcrossing_rate_per_s": up, "upcrossing_ci": [up_lo, up_hi],
                "escaped_fraction": float(np.mean(self.escaped)),
                "linear": self.linear}


def simulate(model: Model, omega: float, road: Road, speed: float, *, realisations: int = 20,
             duration: float = 30.0, seed: int = 0, travel: float = 0.1, warmup: float | None = None,
             first_realisation: int = 0, linear: bool = True, max_memory=None, max_minutes=None,
             quiet: bool = False, progress=None) -> Ensemble:
    """An ensemble of the car on ``road`` at ``speed``: every realisation one trajectory of one batch.

    Parameters
    ----------
    model : Model
        The car's Eq. (5) (its F0 and Ω are not used: the road is the forcing).
    omega : float
        Its natural frequency ω = √(k1/M), rad/s (the unit of model time).
    road : Road
    speed : float
        m/s.
    realisations, duration, seed :
        How many realisations (indices ``first_realisation`` …), the analysed seconds of each, the seed.
    travel : float
        The travel limit |y| (m) of the exceedance statistics.
    warmup : float, optional
        Seconds integrated before the analysed part; default :func:`warmup_seconds`.
    linear : bool
        Attach the frequency-domain values of :func:`linear_rms` (``Ensemble.linear``).
    progress : callable, optional
        Called with the number of realisations done after each group.
    """
    model, omega = _car(model, omega)
    speed = check.positive("the speed", speed)
    realisations = check.integer_at_least("the number of realisations", realisations, 1)
    duration = check.positive("the duration", duration)
    travel = check.positive("the travel limit", travel)
    first_realisation = check.integer_at_least("the first realisation", first_realisation, 0)
    seed = check.integer_at_least("the seed", seed, 0)
    warmup = warmup_seconds(model, omega) if warmup is None else check.nonnegative("the warm-up", warmup)
    h, m = car_step(model, omega, road, speed)
    nbytes, minutes = cost(realisations, duration, warmup, omega, h)
    limits.check(f"{realisations} road realisations of {warmup + duration:g} s at {speed:g} m/s "
                 f"(step {h / omega * 1e3:.3g} ms)", nbytes=nbytes, minutes=minutes, max_memory=max_memory,
                 max_time=max_minutes, quiet=quiet)
    from scipy.fft import next_fast_len

    first = int(round(warmup * omega / h))
    # the analysed samples and the synthesis are FFTs: both lengths are made products of small primes (the
    # analysed part a little longer than asked, the road's period a little longer than the run)
    nout = next_fast_len(max(3, math.ceil(duration * omega / h) + 1), real=True)
    nsteps = first + nout - 1
    n_fft = next_fast_len(2 * nsteps + 2, real=True)
    n_fft += n_fft % 2
    period_s = n_fft * h / (2 * omega)
    dt = h / omega
    radius = escape_radius(model, travel)
    kernels = kernels_for(model.field)
    names = _argnames(model.field.rhs)[5:]
    params = tuple(0.0 if n in ("F0", "Omega") else float(v) for n, v in zip(names, model.rhs_args()))
    group = max(1, min(realisations, GROUP_BYTES // (8 * (2 * nsteps + 1))))
    out = {k: np.empty(realisations) for k in ("a_w", "acc", "y", "ex", "up")}
    escaped = np.zeros(realisations, dtype=bool)
    span = (nout - 1) * dt
    block = max(1, min(KERNEL_BLOCK, -(-group // 2)))       # at least two blocks: both threads have work
    for s in range(0, realisations, group):
        e = min(realisations, s + group)
        idx = np.arange(first_realisation + s, first_realisation + e)
        # the forcing −d²x0/dt² = −ẍ0/ω² at every half step of the run, one column per realisation
        forcing = _columns(road, speed, period_s, n_fft, idx, seed, 2)[:2 * nsteps + 1]
        forcing *= -1.0 / omega**2
        acc = np.empty((nout, e - s))
        stats = np.empty((3, e - s))
        esc = np.zeros(e - s, dtype=np.bool_)
        tesc = np.empty(e - s)
        kernels.road_run(forcing, h, m, nsteps, params, radius, travel, first, block, acc, stats, esc, tesc)
        del forcing
        acc *= omega**2
        escaped[s:e] = esc
        ok = ~esc
        for key, val in (("y", stats[0] / nout), ("ex", stats[1] / nout), ("up", stats[2] / span),
                         ("acc", np.einsum("ij,ij->j", acc, acc) / nout),
                         ("a_w", comfort.weighted_rms(acc, dt, axis=0) ** 2)):
            out[key][s:e] = np.where(ok, val, np.nan)
        if progress is not None:
            progress(e - s)
    lin = linear_rms(model, omega, road, speed) if linear else None
    return Ensemble(speed=speed, duration=span, warmup=first * dt, travel_limit=travel, escape_radius=radius,
                    step_s=dt, a_w_ms=out["a_w"], accel_ms=out["acc"], travel_ms=out["y"], exceedance=out["ex"],
                    upcrossings=out["up"], escaped=escaped, linear=lin)


# ---------------------------------------------------------------------------------------------- linear theory

def transfer(model: Model, Omega) -> np.ndarray:
    """H(iΩ) = 1/p(iΩ) of the linearised car, from the forcing to y (model units; Ω in model frequency)."""
    from qcar.stability.characteristic import _p

    return 1.0 / _p(1j * np.asarray(Omega, dtype=float), as_model(model, declared=True))


def forcing_gain(Omega) -> np.ndarray:
    """F0 per metre of road amplitude at the model frequency Ω: Eq. (4)'s forcing map (generated), evaluated for a
    car of ω = 1 rad/s so that its Ω0 is the model's Ω."""
    return np.asarray(_gen_model.dimensionless_forcing(1.0, 1.0, 1.0, np.asarray(Omega, dtype=float))[1])


def linear_rms(model: Model, omega: float, road: Road, speed: float) -> dict | None:
    """The linear theory's RMS values on ``road`` at ``speed`` (see the module docstring), or None when the car's
    equilibrium is unstable (no stationary linear response).

    Returns
    -------
    dict
        ``accel_rms_m_s2``, ``a_w_rms_m_s2``, ``travel_rms_m``.
    """
    from scipy.integrate import simpson

    from qcar.stability.counts import unstable_root_count

    model, omega = _car(model, omega)
    if int(unstable_root_count(model)) > 0:
        return None
    lo, hi = road.frequency_band(check.positive("the speed", speed))
    f = np.geomspace(lo, hi, LINEAR_POINTS)
    Om = 2 * math.pi * f / omega
    H = transfer(model, Om)
    g = road.G_x0(f, speed)
    k = forcing_gain(Om)
    gy = np.abs(H) ** 2 * k**2 * g
    ga = np.abs(1.0 + k * H) ** 2 * (2 * math.pi * f) ** 4 * g
    gw = ga * np.abs(comfort.wk(f)) ** 2
    # in log f: ∫ G df = ∫ G f d(ln f)
    lnf = np.log(f)
    rms = lambda G: math.sqrt(float(simpson(G * f, x=lnf)))  # noqa: E731
    return {"accel_rms_m_s2": rms(ga), "a_w_rms_m_s2": rms(gw), "travel_rms_m": rms(gy)}
