"""A car's resonance from Eq. (5) itself: the periodic orbits against simulation of the car on its road."""

from pathlib import Path

import numpy as np
import pytest

from qcar.orbits import solve_orbit
from qcar.studies import vehicle as vs
from qcar.vehicle import load

VEHICLES = Path(__file__).resolve().parents[3] / "examples" / "vehicles"


@pytest.mark.parametrize("car", ["hardening", "softening"])
def test_the_orbit_at_the_road_frequency_is_where_the_simulated_car_settles(car):
    v = load(VEHICLES / f"{car}.toml")
    m = v.model()
    ex = vs.exact_response(v, m, 0.5 * m.Omega, 1.5 * m.Omega)
    assert ex["residual_max"] < 1e-8
    # the stable points nearest the road frequency, re-solved at exactly the car's coefficients
    near = [min(br.points, key=lambda bp: abs(bp.parameter - m.Omega)) for br in ex["response"].branches]
    orbits = [solve_orbit(m, bp.orbit) for bp in near if bp.stable and abs(bp.parameter - m.Omega) < 0.05]
    assert orbits, "no stable branch passes the road frequency"
    sim = vs.road_response(v, m, radius=1e3, periods=150)
    assert not sim["escaped"]
    # the car driven from rest settles on one of them: over the last ten road periods it is the orbit itself
    # (the orbit's time is the forcing's, so no phase is fitted)
    t, y = sim["t"], sim["y"]
    tail = t >= t[-1] - 10 * 2 * np.pi / m.Omega
    scale = np.max(np.abs(y[tail]))
    assert min(np.max(np.abs(o.evaluate(t[tail])[0] - y[tail])) for o in orbits) < 1e-4 * scale


def test_second_order_puts_the_hardening_cars_peak_nearer_its_periodic_orbits():
    # qcar report --order 2: the car's primary resonance to second order against Eq. (5)'s own periodic orbits over
    # the same frequencies; first order is 27 % high (48.7 mm against 38.4 mm), second order within 5 %
    v = load(VEHICLES / "hardening.toml")
    m = v.model()
    one, two = (vs.primary_response(v, m, order=o) for o in (1, 2))
    ex = vs.exact_response(v, m, float(np.min(two["Omega"])), float(np.max(two["Omega"])))
    e1, e2 = (abs(r["peak_amplitude_m"] / ex["peak_amplitude_m"] - 1) for r in (one, two))
    assert e2 < 0.05 < e1 and e2 < e1 / 4, (e1, e2)
    assert two["order"] == 2 and one["order"] == 1 and set(two["ordering"]) >= {"lam", "b1", "F0"}
