"""The car on ISO 8608 roads against speed, with and without its controller and against its delay (issue 24).

Every number comes from ``qcar.road`` (the ensembles and the linear theory), ``qcar.comfort`` (ISO 2631-1) and
``qcar.stability.delay_margin``; this module chooses the cases, costs a whole request before any of it runs, and
converts units (t = ωT: a model delay τ is τ/ω seconds).

* :func:`car_of` — the car of a vehicle file, or the paper's car (Section 2's SI values, ``PAPER_PHYSICAL``, with
  the controller of Figs. 8-9: b1, b2 = 0.3, 0.8 at τ = 0.1, with the figures' feedback sign −1);
* :func:`speed_sweep` — the ensemble statistics at each speed (``qcar road``);
* :func:`delay_scan` — comfort against the controller's delay at one speed, and the delay margin;
* :func:`road_section` — the report's "on real roads" section: classes A-D against speed, one summary line
  (:func:`summary_line`); its figure is ``qcar.figures.road.section_figure``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from qcar import conventions, limits, road
from qcar import validation as check
from qcar.errors import InputError

__all__ = ["Car", "car_of", "car_of_declared", "speeds_of", "request_cost", "speed_sweep", "delay_scan", "road_section",
           "summary_line", "DEFAULT_TRAVEL_M"]

DEFAULT_TRAVEL_M = 0.1
"""The travel limit (m) of a car whose vehicle file has no ``[limits] travel`` (said wherever it is used)."""

PAPER_CONTROL = {"b1": conventions.FIGURE_GAINS[0], "b2": conventions.FIGURE_GAINS[1], "tau": 0.1,
                 "feedback_sign": conventions.FIGURE_FEEDBACK_SIGN}
"""The paper's car's controller here: the gains of Figs. 8-11 (``conventions.FIGURE_GAINS``) at Figs. 8-9's τ,
with the sign the figures need (``conventions.FIGURE_FEEDBACK_SIGN``; under the printed +1 the car is unstable)."""

DEFAULT_SPEEDS = (10.0, 40.0, 4)
"""The report section's speeds: LO, HI (m/s) and the count."""


@dataclass(frozen=True)
class Car:
    """A car for the road studies: its Eq. (5), natural frequency ω (rad/s), travel limit (m) and where they came
    from (``source``, ``travel_rule``)."""

    model: object
    omega: float
    travel: float
    source: str
    travel_rule: str
    controlled: bool

    @property
    def delay_s(self) -> float:
        return self.model.tau / self.omega

    def passive(self) -> "Car":
        """The same car without its controller."""
        return Car(self.model.replace(b1=0.0, b2=0.0, tau=0.0), self.omega, self.travel, self.source,
                   self.travel_rule, False)

    def with_delay(self, delay_s: float) -> "Car":
        return Car(self.model.replace(tau=delay_s * self.omega), self.omega, self.travel, self.source,
                   self.travel_rule, self.controlled)

    def to_json(self) -> dict:
        return {"source": self.source, "natural_frequency_hz": self.omega / (2 * math.pi),
                "controlled": self.controlled, "delay_ms": self.delay_s * 1e3 if self.controlled else None,
                "travel_limit_m": self.travel, "travel_rule": self.travel_rule,
                "units": "SI: m, s, m/s, m/s^2 (the model's time t = omega T converted by omega)"}


def car_of(vehicle=None, control: bool = True) -> Car:
    """The :class:`Car` of a :class:`qcar.vehicle.Vehicle` (its controller if it has one and ``control``), or of the
    paper's car (``vehicle=None``: Section 2's SI values and ``PAPER_CONTROL``)."""
    from qcar.conventions import PAPER_PHYSICAL
    from qcar.model import Model, dimensionless

    if vehicle is None:
        omega = dimensionless(**PAPER_PHYSICAL)["omega"]
        model = Model(**PAPER_CONTROL) if control else Model()
        from qcar.vehicle import SCHEMA

        phys = ", ".join(f"{k} = {v:g} {SCHEMA['vehicle'][k]}" for k, v in PAPER_PHYSICAL.items())
        source = (f"the paper's car (Section 2: {phys}; "
                  + (f"controller b1, b2 = {PAPER_CONTROL['b1']:g}, {PAPER_CONTROL['b2']:g} at "
                     f"tau = {PAPER_CONTROL['tau']:g} ({PAPER_CONTROL['tau'] / omega * 1e3:.3g} ms), feedback sign "
                     f"{PAPER_CONTROL['feedback_sign']:+d})" if control
                     else "no controller)"))
        return Car(model, omega, DEFAULT_TRAVEL_M, source,
                   "the default: the paper states no suspension travel", control)
    model = vehicle.model()
    controlled = bool(control and vehicle.has_control)
    if not controlled:
        model = model.replace(b1=0.0, b2=0.0, tau=0.0)
    if vehicle.travel is not None:
        travel, rule = vehicle.travel, "the vehicle file's [limits] travel"
    else:
        travel, rule = DEFAULT_TRAVEL_M, "the default: give [limits] travel for your suspension"
    return Car(model, vehicle.omega, float(travel), vehicle.source or "the vehicle", rule, controlled)


def car_of_declared(model, omega: float, travel: float | None = None) -> Car:
    """The :class:`Car` of a declared model (``qcar.models``): its model time is t = ω T with the natural frequency
    ``omega`` (rad/s) given, y in metres; controlled where it has feedback gains."""
    from qcar.model import as_model

    model = as_model(model, declared=True)
    omega = check.positive("the natural frequency omega (rad/s)", omega)
    controlled = bool(model.b1 != 0 or model.b2 != 0)
    rule = "--travel" if travel is not None else "the default: give --travel for your suspension"
    travel = DEFAULT_TRAVEL_M if travel is None else check.positive("the travel limit (m)", travel)
    return Car(model, omega, float(travel), f"the declared model {model.spec.name!r} at omega = {omega:g} rad/s",
               rule, controlled)


def speeds_of(lo, hi, count) -> np.ndarray:
    """The speeds LO … HI (m/s), ``count`` of them evenly spaced (one speed: LO = HI)."""
    count = check.integer_at_least("the number of speeds", count, 1)
    lo = check.positive("the lowest speed (m/s)", lo)
    hi = check.positive("the highest speed (m/s)", hi)
    if count == 1:
        if lo != hi:
            raise InputError(f"one speed needs LO = HI, got {lo:g} and {hi:g} m/s")
        return np.array([lo])
    lo, hi = check.interval("the speed range (m/s)", lo, hi)
    if count > 1000:
        raise InputError(f"at most 1000 speeds, got {count}")
    return np.linspace(lo, hi, count)


def _checked(realisations, duration, seed):
    realisations = check.integer_at_least("the number of realisations", realisations, 2)  # an interval needs two
    duration = check.positive("the duration (s)", duration)
    seed = check.integer_at_least("the seed", seed, 0)
    return realisations, duration, seed


def request_cost(cars, rd, speeds, realisations: int, duration: float) -> tuple[float, float]:
    """(bytes, minutes) of ensembles of every car in ``cars`` at every speed (the largest group's memory)."""
    nbytes = minutes = 0.0
    for car in cars:
        warm = road.warmup_seconds(car.model, car.omega)
        for v in speeds:
            h, _ = road.car_step(car.model, car.omega, rd, float(v))
            b, mnt = road.cost(realisations, duration, warm, car.omega, h)
            nbytes, minutes = max(nbytes, b), minutes + mnt
    return nbytes, minutes


def check_request(what, cars, rd, speeds, realisations, duration, max_memory=None, max_minutes=None):
    """Refuse a request above the limits before any of it runs (``qcar.limits``)."""
    nbytes, minutes = request_cost(cars, rd, speeds, realisations, duration)
    limits.check(what, nbytes=nbytes, minutes=minutes, max_memory=max_memory, max_time=max_minutes)


def speed_sweep(car: Car, rd, speeds, *, realisations=20, duration=30.0, seed=0, progress=None) -> list[dict]:
    """The ensemble summary (``qcar.road.Ensemble.summary``) of ``car`` on ``rd`` at each speed.

    The same seed is used at every speed (common random phases: a trend in speed is not sampling noise).
    """
    realisations, duration, seed = _checked(realisations, duration, seed)
    out = []
    for v in speeds:
        e = road.simulate(car.model, car.omega, rd, float(v), realisations=realisations, duration=duration,
                          seed=seed, travel=car.travel, quiet=True, progress=progress)
        out.append(e.summary())
    return out


def delay_scan(car: Car, rd, speed: float, *, points=6, realisations=20, duration=30.0, seed=0,
               progress=None) -> dict:
    """Comfort against the controller's delay at one speed, and where the delay destabilises the car.

    The delays are 0 … 1.25 × the delay margin (``qcar.stability.delay_margin``: the first delay at which the
    equilibrium loses stability), or 0 … 3 × the car's delay where no delay destabilises it.  ``a_w_per_ms`` is the
    slope of the weighted RMS acceleration against the delay at the car's own delay (the linear theory's, by a
    central difference of 1 % of the delay; None for an unstable car).
    """
    from qcar.stability import delay_margin

    if not car.controlled:
        raise InputError("a delay scan needs a car with a controller ([control] in the vehicle file)")
    points = check.integer_at_least("the number of delays", points, 2)
    realisations, duration, seed = _checked(realisations, duration, seed)
    dm = delay_margin(car.model)
    margin_s = None if dm.margin is None else dm.margin / car.omega
    top = 1.25 * margin_s if margin_s else 3.0 * max(car.delay_s, 1e-3)
    rows = []
    for d in np.linspace(0.0, top, points):
        c = car.with_delay(float(d))
        e = road.simulate(c.model, c.omega, rd, speed, realisations=realisations, duration=duration, seed=seed,
                          travel=car.travel, quiet=True, progress=progress)
        s = e.summary()
        rows.append({"delay_ms": d * 1e3, "a_w_rms_m_s2": s["a_w_rms_m_s2"], "a_w_rms_ci": s["a_w_rms_ci"],
                     "travel_rms_m": s["travel_rms_m"], "escaped_fraction": s["escaped_fraction"],
                     "linear_a_w_rms_m_s2": None if s["linear"] is None else s["linear"]["a_w_rms_m_s2"],
                     "stable": d < margin_s if margin_s is not None else True})
    slope = None
    eps = 0.01 * car.delay_s
    if eps > 0:
        hi = road.linear_rms(car.with_delay(car.delay_s + eps).model, car.omega, rd, speed)
        lo = road.linear_rms(car.with_delay(car.delay_s - eps).model, car.omega, rd, speed)
        if hi is not None and lo is not None:
            slope = (hi["a_w_rms_m_s2"] - lo["a_w_rms_m_s2"]) / (2 * eps * 1e3)
    return {"speed_m_s": float(speed), "delay_ms": car.delay_s * 1e3,
            "margin_ms": None if margin_s is None else margin_s * 1e3,
            "stable_at_zero_delay": dm.stable_at_zero, "a_w_per_ms": slope, "points": rows}


def section_cost(vehicle, classes=("A", "B", "C", "D"), speeds=DEFAULT_SPEEDS, realisations=8,
                 duration=20.0) -> tuple[float, float]:
    """(bytes, minutes) of :func:`road_section`'s request (:func:`request_cost`)."""
    realisations, duration, _ = _checked(realisations, duration, 0)
    car = car_of(vehicle)
    cars = [car] + ([car.passive()] if car.controlled else [])
    roads = [road.iso8608(c) for c in classes]
    return request_cost(cars * len(roads), roads[-1], speeds_of(*speeds), realisations, duration)


def check_section(vehicle, classes=("A", "B", "C", "D"), speeds=DEFAULT_SPEEDS, realisations=8, duration=20.0,
                  max_memory=None, max_minutes=None) -> None:
    """Refuse :func:`road_section`'s request above the limits, before any of it (or of a report holding it) runs."""
    nbytes, minutes = section_cost(vehicle, classes, speeds, realisations, duration)
    limits.check(f"the road section ({len(classes)} classes × {speeds_of(*speeds).size} speeds × {realisations} "
                 f"realisations of {duration:g} s)", nbytes=nbytes, minutes=minutes, max_memory=max_memory,
                 max_time=max_minutes)


def road_section(vehicle, classes=("A", "B", "C", "D"), speeds=DEFAULT_SPEEDS, realisations=8, duration=20.0,
                 seed=0, max_memory=None, max_minutes=None, progress=None) -> dict:
    """The report's "on real roads" section: the car (with its controller, and without it if it has one) on each
    ISO 8608 class against speed.

    Parameters
    ----------
    vehicle : qcar.vehicle.Vehicle or None
        None: the paper's car (:func:`car_of`).
    speeds : (LO, HI, N)
        m/s.

    Returns
    -------
    dict
        JSON-able: ``car``, ``realisations``, ``duration_s``, ``seed``, ``classes`` ({class: {"road",
        "controlled": [speed summaries], "passive": [...] (a car with a controller), "departure"}}: where the
        simulated a_w parts from the linear theory, :func:`departure`), ``summary`` (one line).
    """
    realisations, duration, seed = _checked(realisations, duration, seed)
    sp = speeds_of(*speeds)
    car = car_of(vehicle)
    roads = [road.iso8608(c) for c in classes]
    check_section(vehicle, classes, speeds, realisations, duration, max_memory, max_minutes)
    out = {"car": car.to_json(), "realisations": realisations, "duration_s": duration, "seed": seed,
           "classes": {}}
    for rd in roads:
        entry = {"road": {k: v for k, v in rd.to_json().items() if k != "band_cycles_per_m"},
                 "controlled" if car.controlled else "passive": speed_sweep(
                     car, rd, sp, realisations=realisations, duration=duration, seed=seed, progress=progress)}
        if car.controlled:
            entry["passive"] = speed_sweep(car.passive(), rd, sp, realisations=realisations, duration=duration,
                                           seed=seed, progress=progress)
        entry["departure"] = departure(entry["controlled" if car.controlled else "passive"])
        out["classes"][rd.name] = entry
    out["summary"] = summary_line(out)
    return out


DEPARTURE = 0.05
"""The relative difference of the simulated a_w from the linear theory's beyond which the report says they part."""


def departure(speeds: list) -> dict:
    """Where the simulated a_w departs most from the linear theory's over a speed sweep: ``speed_m_s`` and
    ``relative`` ((simulated − linear)/linear), and ``parts`` (|relative| > ``DEPARTURE``); None values where no
    speed has both (an unstable car, every realisation escaped)."""
    best = None
    for s in speeds:
        lin = (s.get("linear") or {}).get("a_w_rms_m_s2")
        sim = s.get("a_w_rms_m_s2")
        if lin and sim is not None and math.isfinite(sim):
            rel = (sim - lin) / lin
            if best is None or abs(rel) > abs(best[1]):
                best = (s["speed_m_s"], rel)
    if best is None:
        return {"speed_m_s": None, "relative": None, "parts": None}
    return {"speed_m_s": best[0], "relative": best[1], "parts": abs(best[1]) > DEPARTURE}


def summary_line(section: dict) -> str:
    """One sentence: the comfort band and a_w on the roughest class at the highest speed, with and without the
    controller, and the travel against its limit (or how many realisations escaped)."""
    name, entry = list(section["classes"].items())[-1]
    key = "controlled" if "controlled" in entry else "passive"
    top = entry[key][-1]
    where = f"on an ISO 8608 class {name} road at {top['speed_m_s']:.3g} m/s"
    if not math.isfinite(top["a_w_rms_m_s2"]):
        return f"{where} every realisation escapes (leaves the safe region, qcar.road.escape_radius)"
    text = (f"{where} the body's weighted acceleration is a_w = {top['a_w_rms_m_s2']:.3g} m/s² "
            f"({top['comfort_band']}, ISO 2631-1)")
    if key == "controlled" and entry.get("passive"):
        p = entry["passive"][-1]
        if math.isfinite(p["a_w_rms_m_s2"]):
            text += f", {p['a_w_rms_m_s2']:.3g} m/s² without the controller"
        else:
            text += ", every realisation escaping without the controller"
    dep = entry.get("departure") or {}
    if dep.get("parts"):
        text += (f"; at {dep['speed_m_s']:.3g} m/s the simulated a_w is {abs(dep['relative']) * 100:.2g} % "
                 f"{'above' if dep['relative'] > 0 else 'below'} the linear theory's (the suspension's nonlinearity)")
    limit = section["car"]["travel_limit_m"]
    text += (f"; RMS travel {top['travel_rms_m'] * 1e3:.3g} mm against a {limit * 1e3:.3g} mm limit, exceeded "
             f"{top['exceedance_fraction'] * 100:.2g} % of the time")
    if top["escaped_fraction"] > 0:
        text += f", {top['escaped_fraction'] * 100:.2g} % of the realisations escaping"
    return text
