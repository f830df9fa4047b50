"""Your own vehicle: a TOML file in SI units, read with the standard library, mapped to Eq. (5).

The file (every key explicit; sections ``[road]``, ``[control]`` and ``[limits]``
are optional, but a section that is given is given whole)::

    [vehicle]            # quarter car
    M = 400.0            # kg
    k1 = 25000.0         # N/m
    k2 = 5.0e5           # N/m^3  (either sign)
    C1 = 1500.0          # N s/m
    C2 = 100.0           # N s^3/m^3
    [road]
    A = 0.02             # m
    Omega0 = 9.42        # rad/s  (or f0 = 1.5 in Hz)
    [control]            # U = sign * (Kp y(t - T) + Kd y'(t - T))
    Kp = 5000.0          # N/m
    Kd = 600.0           # N s/m
    delay = 0.03         # s
    sign = -1
    [limits]
    travel = 0.08        # m: |y| beyond this counts as leaving the safe basin

Units.  The model's time is dimensionless, t = ω T with ω = √(k1/M), so
τ = ω·delay and Ω = Ω0/ω; the displacement y = x − x0 stays in metres (Eqs. (2)-(4)
scale time only), so amplitudes and the road amplitude A are in metres in the
model too, and F0 = A Ω².  The maps are the generated Section 2 evaluators
(``dimensionless_parameters``, ``dimensionless_forcing``, ``dimensionless_control``),
derived in ``derive/model.py``; nothing here retypes them.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path

from qcar.conventions import PRINTED_FEEDBACK_SIGN
from qcar.errors import InputError
from generated import model as _gen_model
from qcar.model import COEFFICIENTS, Model, _argnames, dimensionless, returned_names

SCHEMA = {
    "vehicle": {"M": "kg", "k1": "N/m", "k2": "N/m^3", "C1": "N s/m", "C2": "N s^3/m^3"},
    "road": {"A": "m", "Omega0": "rad/s", "f0": "Hz"},
    "control": {"Kp": "N/m", "Kd": "N s/m", "delay": "s", "sign": "±1"},
    "limits": {"travel": "m"},
}
"""Every key a vehicle file may hold, by section, with its unit."""

_MAPS = {"vehicle": _gen_model.dimensionless_parameters, "control": _gen_model.dimensionless_control,
         "road": _gen_model.dimensionless_forcing}
"""The generated Section 2 map each section's values go through (Eqs. (2), (4), (8) and the control's scaling)."""

_DIMENSIONLESS = tuple(dict.fromkeys(n for fn in _MAPS.values() for n in returned_names(fn)))
"""What :meth:`Vehicle.dimensionless` gives: every result of the three maps, named as they return it."""

_unmapped = {sec: sorted(set(_argnames(fn)) - set(SCHEMA["vehicle"]) - set(SCHEMA[sec])) for sec, fn in _MAPS.items()}
if any(_unmapped.values()):        # the file's keys are the maps' arguments: a new argument needs a key and unit
    raise RuntimeError(f"the vehicle file's SCHEMA lacks the arguments {_unmapped} of the generated maps")

MAX_FILE_BYTES = 1 << 20
"""A vehicle file is a few hundred bytes; anything over a megabyte is refused unread."""

MASS_RANGE_KG = (1.0, 10_000.0)
"""A quarter car's body mass outside this (kg) is accepted with a warning: likely a unit slip (t or g)."""

MAX_NATURAL_HZ = 100.0
"""A natural frequency √(k1/M)/2π above this (Hz; a car body's is 1-2 Hz) is accepted with a warning."""


def unit_slips(v: "Vehicle") -> list[str]:
    """Values of a vehicle far outside what their unit suggests, each as one warning sentence.

    A delay at least the natural period 2π/ω (the model's τ ≥ 2π: the controller reacts a whole oscillation
    late), a mass outside ``MASS_RANGE_KG``, a stiffness making the natural frequency exceed ``MAX_NATURAL_HZ``.
    Each sentence names the value, its unit and the likely slip; such a car is still analysed as given.

    Returns
    -------
    list of str
        Empty for a plausible car.
    """
    where = f"{v.source}: " if v.source else ""
    out = []
    lo, hi = MASS_RANGE_KG
    if v.M < lo:
        out.append(f"{where}M = {v.M:g} kg is under {lo:g} kg, light for a quarter car's body; was it "
                   f"{v.M:g} t ({v.M * 1000:g} kg)?")
    elif v.M > hi:
        out.append(f"{where}M = {v.M:g} kg is over {hi / 1000:g} t, heavy for a quarter car's body; was it "
                   f"{v.M:g} g ({v.M / 1000:g} kg)?")
    hz = v.omega / (2 * math.pi)
    if hz > MAX_NATURAL_HZ:
        out.append(f"{where}k1 = {v.k1:g} N/m with M = {v.M:g} kg gives a natural frequency of {hz:.4g} Hz, over "
                   f"{MAX_NATURAL_HZ:g} Hz (a car body's is 1-2 Hz); were k1 and M meant in N/m and kg?")
    period = 2 * math.pi / v.omega
    if v.delay is not None and v.delay >= period:
        out.append(f"{where}delay = {v.delay:g} s is longer than the car's natural period {period:.3g} s; was it "
                   f"{v.delay:g} ms?")
    return out


@dataclass(frozen=True)
class Vehicle:
    """A quarter car in SI units, with its road input, delayed controller and travel limit (all optional)."""

    M: float
    k1: float
    k2: float
    C1: float
    C2: float
    A: float | None = None
    Omega0: float | None = None
    Kp: float | None = None
    Kd: float | None = None
    delay: float | None = None
    sign: int = PRINTED_FEEDBACK_SIGN
    travel: float | None = None
    source: str = ""

    @property
    def omega(self) -> float:
        """Natural frequency ω = √(k1/M), rad/s (the unit of the model's time: t = ω T)."""
        return dimensionless(self.M, self.k1, self.k2, self.C1, self.C2)["omega"]

    @property
    def has_road(self) -> bool:
        return self.A is not None

    @property
    def has_control(self) -> bool:
        return self.Kp is not None

    def dimensionless(self) -> dict:
        """``omega, lam, alpha, beta, gamma, b1, b2, tau, Omega, F0`` (0 for an absent road or controller)."""
        d = dimensionless(self.M, self.k1, self.k2, self.C1, self.C2,
                          A=self.A, Omega0=self.Omega0) if self.has_road else dict(
            dimensionless(self.M, self.k1, self.k2, self.C1, self.C2), Omega=None, F0=0.0)
        if self.has_control:
            b1, b2, tau = _gen_model.dimensionless_control(self.M, self.k1, self.Kp, self.Kd, self.delay)
            d.update(b1=float(b1), b2=float(b2), tau=float(tau))
        else:
            d.update(b1=0.0, b2=0.0, tau=0.0)
        return {k: d[k] for k in _DIMENSIONLESS}

    def model(self) -> Model:
        """The :class:`qcar.model.Model` of this car (Ω = 0.8 if it has no road input, F0 = 0)."""
        d = self.dimensionless()
        kw = {k: d[k] for k in COEFFICIENTS if k in d and d[k] is not None}   # Ω is None without a road
        kw["feedback_sign"] = self.sign if self.has_control else PRINTED_FEEDBACK_SIGN
        return Model(**kw)

    # ---- the car's units.  The model's time is t = ω T and its displacement is metres (Eqs. (2)-(4) scale time
    # only), so every conversion is one of the generated Section 2 maps, which are linear in the quantity
    # converted: each factor below is a map evaluated at one unit of it, never ω retyped.

    def seconds(self, t):
        """Model time ``t`` (a duration, a delay, a step) in seconds: T = t/ω (the control map's τ per second)."""
        return t / float(_gen_model.dimensionless_control(self.M, self.k1, 0.0, 0.0, 1.0)[2])

    def model_time(self, seconds):
        """Seconds of the car's time in model time t = ω T."""
        return seconds * float(_gen_model.dimensionless_control(self.M, self.k1, 0.0, 0.0, 1.0)[2])

    def rad_per_s(self, frequency):
        """A model angular frequency (Ω, a root's Im μ, a Hopf ω) in rad/s: Ω over the forcing map's Ω per rad/s."""
        return frequency / float(_gen_model.dimensionless_forcing(self.M, self.k1, 0.0, 1.0)[0])

    def hz(self, frequency):
        """A model angular frequency in Hz: its rad/s over 2π."""
        return self.rad_per_s(frequency) / (2 * math.pi)

    def model_frequency(self, hz):
        """A frequency in Hz as the model's angular frequency Ω (what ``hz`` inverts)."""
        return 2 * math.pi * hz * float(_gen_model.dimensionless_forcing(self.M, self.k1, 0.0, 1.0)[0])

    def per_s(self, rate):
        """A model rate (a Lyapunov exponent, Re μ, a growth rate per unit of t) in 1/s: per model time × t per s."""
        return rate * float(_gen_model.dimensionless_control(self.M, self.k1, 0.0, 0.0, 1.0)[2])

    @staticmethod
    def mm(y):
        """A displacement (y is metres in the model too) in mm."""
        return 1000.0 * y

    def mm_per_s(self, velocity):
        """A model velocity y2 = dy/dt (m per unit of model time) in mm/s: dy/dT = y2 × (t per s)."""
        return self.per_s(1000.0 * velocity)

    def road_amplitude(self, F0, frequency):
        """The road amplitude A (m) of the model's forcing F0 at the model's frequency Ω: F0 = A Ω², inverted through
        the forcing map's F0 per metre of road at that frequency."""
        return F0 / _gen_model.dimensionless_forcing(self.M, self.k1, 1.0, self.rad_per_s(frequency))[1]

    def forcing(self, A, frequency):
        """The model's F0 of a road amplitude A (m) at the model's frequency Ω (the forcing map)."""
        return _gen_model.dimensionless_forcing(self.M, self.k1, A, self.rad_per_s(frequency))[1]

    def controller(self, b1, b2):
        """The model's gains (b1, b2) as the controller's (Kp in N/m, Kd in N s/m): the control map inverted."""
        per_kp, per_kd, _ = _gen_model.dimensionless_control(self.M, self.k1, 1.0, 1.0, 0.0)
        return b1 / float(per_kp), b2 / float(per_kd)

    def physical(self) -> dict:
        """The file's values by name, each as ``{"value", "unit"}`` (the road frequency in rad/s and Hz)."""
        out = {}
        for section, keys in SCHEMA.items():
            for key, unit in keys.items():
                if key == "f0":
                    val = None if self.Omega0 is None else self.Omega0 / (2 * math.pi)
                else:
                    val = getattr(self, key)
                if val is not None and not (section == "control" and not self.has_control):
                    out[key] = {"value": val, "unit": unit}
        return out


def _shown(value, width: int = 40) -> str:
    """``repr(value)``, cut to ``width`` characters: a sentence quotes a file's value, not a megabyte of it."""
    text = repr(value)
    return text if len(text) <= width else text[:width] + "…"


def _number(section, key, value, unit) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        hint = f" (write {key} = <number> in {unit})" if isinstance(value, str) else ""
        raise InputError(f"[{section}] {key} must be a number in {unit}, got {_shown(value)}{hint}")
    try:
        x = float(value)
    except OverflowError:           # an integer beyond the largest float
        raise InputError(f"[{section}] {key} is an integer of {len(str(abs(value)))} digits, beyond the "
                         f"{sys.float_info.max:.3g} {unit} floating point holds") from None
    if not math.isfinite(x):
        raise InputError(f"[{section}] {key} must be finite, got {value!r}")
    return x


def parse(data: dict, source: str = "") -> Vehicle:
    """A :class:`Vehicle` from the parsed TOML tables; every problem is one sentence."""
    where = f"{source}: " if source else ""
    if not isinstance(data, dict):
        raise InputError(f"{where}a vehicle file is a TOML document with a [vehicle] table")
    unknown = sorted(set(data) - set(SCHEMA))
    if unknown:
        raise InputError(f"{where}unknown section [{unknown[0]}]; a vehicle file has "
                         + ", ".join(f"[{s}]" for s in SCHEMA))
    if "vehicle" not in data:
        raise InputError(f"{where}the [vehicle] table (M, k1, k2, C1, C2) is missing")
    vals = {}
    for section, table in data.items():
        if not isinstance(table, dict):
            raise InputError(f"{where}[{section}] must be a table of keys, got {table!r}")
        keys = SCHEMA[section]
        extra = sorted(set(table) - set(keys))
        if extra:
            raise InputError(f"{where}[{section}] has no key {extra[0]!r}; its keys are {', '.join(keys)}")
        for key, value in table.items():
            if section == "control" and key == "sign":
                if value not in (1, -1) or isinstance(value, bool):
                    raise InputError(f"{where}[control] sign must be +1 or -1, got {value!r}")
                vals[key] = int(value)
            else:
                vals[key] = _number(section, key, value, keys[key])
    need = {section: tuple(SCHEMA[section]) for section in ("vehicle", "control", "limits")}   # all or nothing
    for section, keys in need.items():
        if section in data:
            missing = [k for k in keys if k not in data[section]]
            if missing:
                units = ", ".join(f"{k} ({SCHEMA[section][k]})" for k in missing)
                raise InputError(f"{where}[{section}] lacks {units}")
    if "road" in data:
        road = data["road"]
        if "A" not in road:
            raise InputError(f"{where}[road] lacks A (m)")
        if ("Omega0" in road) == ("f0" in road):
            raise InputError(f"{where}[road] needs exactly one of Omega0 (rad/s) and f0 (Hz)")
        if "f0" in road:
            vals["Omega0"] = 2 * math.pi * vals.pop("f0")
    for key in ("M", "k1"):
        if vals[key] <= 0:
            raise InputError(f"{where}[vehicle] {key} must be > 0, got {vals[key]:g} {SCHEMA['vehicle'][key]}")
    if vals["C1"] == 0:
        raise InputError(f"{where}[vehicle] C1 must be nonzero (the model's gamma = beta/alpha divides by it)")
    if "Omega0" in vals and vals["Omega0"] <= 0:
        raise InputError(f"{where}[road] the frequency must be > 0")
    if "delay" in vals and vals["delay"] < 0:
        raise InputError(f"{where}[control] delay must be >= 0 s, got {vals['delay']:g}")
    if "travel" in vals and vals["travel"] <= 0:
        raise InputError(f"{where}[limits] travel must be > 0 m, got {vals['travel']:g}")
    v = Vehicle(source=source, **vals)
    v.model()   # every derived coefficient validated now, not half way through an analysis
    return v


def load(path) -> Vehicle:
    """Read and validate a vehicle file (TOML, SI units).

    The file is read by :func:`qcar.io.read_toml`: at most ``MAX_FILE_BYTES``, tables and
    arrays nested a few levels, numbers of a bounded length.

    Raises
    ------
    InputError
        If the path is empty, the file cannot be read, is too large, too deeply nested or not
        TOML, or any key is missing, unknown, not a number, or out of range (one sentence naming it).
    """
    from qcar.io import read_toml

    data = read_toml(path, "--vehicle", max_bytes=MAX_FILE_BYTES)
    return parse(data, source=str(Path(path)))
