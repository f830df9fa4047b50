"""The primary resonance to second order (qcar.resonance2) against the exact periodic orbits (qcar.orbits)."""

import json

import numpy as np
import pytest

from qcar import models, resonance, resonance2 as R2
from qcar.errors import InputError
from qcar.model import Model
from qcar.orbits import solve_orbit

ASYM = "examples/models/asymmetric-spring.toml"
PAPER = dict(feedback_sign=-1, b1=0.3, b2=0.8, tau=0.4, F0=0.2624)   # the coefficients of Figs. 13-18


def _exact(model, sigma, r, theta):
    """The exact orbit at Omega = 1 + sigma, seeded with y = r sin(Omega t - theta) (theta = sigma t - Phi - pi/2)."""
    Om = 1.0 + sigma
    return solve_orbit(model.replace(Omega=Om), lambda t: (r * np.sin(Om * t - theta), r * Om * np.cos(Om * t - theta)),
                       tol=1e-11)


def test_error_falls_as_eps_squared_with_feedback_and_delay():
    # the paper's coefficients scaled by eps (lam, alpha, beta, b1, b2, F0 and the detuning O(eps)), tau = 0.4
    base = Model()
    hat = dict(lam=base.lam, alpha=base.alpha, beta=base.beta, b1=0.3, b2=0.8, F0=0.2624)
    epss = np.array([0.04, 0.02, 0.01])
    err1, err2 = [], []
    for eps in epss:
        m = Model(feedback_sign=-1, tau=0.4, **{k: eps * v for k, v in hat.items()})
        s = 0.1 * eps
        r1 = resonance.frequency_response("primary", s, m).r[0, 0]
        r2 = resonance.frequency_response("primary", s, m, order=2).r[0, 0]
        a = _exact(m, s, r2, R2.phase(r2, s, m)[()]).amplitude("primary")
        err1.append(abs(r1 - a) / a)
        err2.append(abs(r2 - a) / a)
    slope1 = np.polyfit(np.log(epss), np.log(err1), 1)[0]
    slope2 = np.polyfit(np.log(epss), np.log(err2), 1)[0]
    assert 0.9 < slope1 < 1.1          # first order: the error falls as eps
    assert 1.9 < slope2 < 2.1          # second order: as eps^2
    assert err2[-1] < 1e-5 < err1[-1]


def test_paper_coefficients_at_08_and_12():
    # where the paper draws Figs. 13-18 first order is 19 % off the exact orbit; second order a quarter of that
    m = Model(**PAPER)
    for Om in (0.8, 1.2):
        s = Om - 1
        r1 = resonance.frequency_response("primary", s, m).r[0, 0]
        r2 = resonance.frequency_response("primary", s, m, order=2).r[0, 0]
        a = _exact(m, s, r2, R2.phase(r2, s, m)[()]).amplitude("primary")
        assert abs(r1 - a) / a > 0.15
        assert abs(r2 - a) / a < 0.06


def test_quadratic_spring_agrees_with_the_exact_orbit_where_first_order_does_not():
    m = models.load(ASYM, F0=0.004, alpha=0.01)
    assert R2.ordering(m) == {"a2": 1, "a3": 2, "alpha": 2, "b1": 2, "b2": 2, "F0": 2}
    s = -0.01                      # below resonance: the asymmetric spring softens (9 a3 - 10 a2^2 < 0)
    r1 = resonance.frequency_response("primary", s, m).r[0, 0]      # first-order averaging: hardening, 3 a3/8
    fr = resonance.frequency_response("primary", s, m, order=2)
    r2 = fr.r[0, 0]
    orbit = _exact(m, s, r2, R2.phase(r2, s, m)[()])
    a = orbit.amplitude("primary")
    assert abs(r2 - a) / a < 0.01
    assert abs(r1 - a) / a > 0.5
    # the mean offset (zeroth harmonic) and the second harmonic against the exact orbit's Fourier coefficients
    h = R2.harmonics(r2, s, m)
    c = orbit.coefficients()[0]
    assert h["mean"] == pytest.approx(c[0].real, rel=0.05)
    assert h["second"] == pytest.approx(abs(2 * c[2]), rel=0.15)
    assert h["mean"] < 0           # a spring stiffer in compression shifts the mean towards extension


def test_quadratic_spring_errors_fall_as_eps_squared():
    # the asymmetric spring at its ordering scaled by k: a2 ~ k, a3, alpha, F0 and the detuning ~ k^2 (r is O(1));
    # the amplitude, the mean offset and the second harmonic against the exact orbit's Fourier coefficients
    ks = np.array([1.0, 0.5, 0.25])
    errs = []
    for k in ks:
        m = models.load(ASYM, a2=0.5 * k, a3=0.1 * k**2, alpha=0.01 * k**2, F0=0.004 * k**2)
        s = -0.02 * k**2
        r2 = resonance.frequency_response("primary", s, m, order=2).r[0, 0]
        orbit = _exact(m, s, r2, R2.phase(r2, s, m)[()])
        c = orbit.coefficients()[0]
        a = orbit.amplitude("primary")
        h = R2.harmonics(r2, s, m)
        errs.append((abs(r2 - a) / a, abs(h["mean"] - c[0].real) / abs(c[0].real),
                     abs(h["second"] - abs(2 * c[2])) / abs(2 * c[2])))
    slopes = np.polyfit(np.log(ks), np.log(np.array(errs)), 1)[0]
    assert np.all((1.8 < slopes) & (slopes < 2.2)), slopes


def test_second_order_critical_force_is_a_cusp():
    m = Model(tau=0.4, b1=0.05, b2=-0.03, lam=-6, alpha=0.2, beta=0.3)
    cf = resonance.critical_force("primary", m, order=2)
    sig = np.linspace(cf.sigma - 0.05, cf.sigma + 0.05, 401)
    above = resonance.frequency_response("primary", sig, m.replace(F0=1.05 * cf.F_critical), order=2)
    below = resonance.frequency_response("primary", sig, m.replace(F0=0.95 * cf.F_critical), order=2)
    assert np.isfinite(above.r).sum(axis=1).max() == 3
    assert np.isfinite(below.r).sum(axis=1).max() == 1


def test_quadratic_spring_critical_force_from_second_orders_own_start():
    # the asymmetric spring at its default ordering (a2 ~ eps, a3 and alpha ~ eps^2) with eps = 2, 1.5, 1 against
    # the exact cusp of the declared model (fold continuation): first order, blind to a2, stays 33 % off; second
    # order's error falls from 3.3e-3 to 4.1e-5 (measured 3.27e-3, 7.69e-4, 4.08e-5: slope 5.0 then 7.2; below
    # eps = 1 it levels at the 3e-5 the continuation's cusp is located to, 3.2e-5 at eps = 0.5)
    from qcar.orbits import responses

    base = models.load(ASYM)
    assert R2.first_order_empty(base)
    err1, err2 = [], []
    for eps in (2.0, 1.5, 1.0):
        m = base.replace(a2=base.a2 * eps, a3=base.a3 * eps**2, alpha=base.alpha * eps**2)
        exact = responses.critical_force(m, "primary").F_critical
        err1.append(abs(resonance.critical_force("primary", m, order=1).F_critical / exact - 1))
        err2.append(abs(resonance.critical_force("primary", m, order=2).F_critical / exact - 1))
    assert min(err1) > 0.3 and max(err1) - min(err1) < 0.01, err1
    assert err2[0] < 5e-3 and err2[1] < err2[0] / 3 and err2[2] < err2[1] / 10, err2


def test_quadratic_spring_critical_force_is_a_cusp():
    # three second-order steady states at some detuning just above the critical force, one just below
    m = models.load(ASYM)
    cf = resonance.critical_force("primary", m, order=2)
    sig = np.linspace(cf.sigma - 0.003, cf.sigma + 0.003, 4001)
    above = resonance.frequency_response("primary", sig, m.replace(F0=1.01 * cf.F_critical), order=2)
    below = resonance.frequency_response("primary", sig, m.replace(F0=0.99 * cf.F_critical), order=2)
    assert np.isfinite(above.r).sum(axis=1).max() == 3
    assert np.isfinite(below.r).sum(axis=1).max() == 1


def test_quadratic_spring_superharmonic_critical_force_from_second_orders_own_start():
    # the asymmetric spring's superharmonic at its default ordering (F0 at eps^0, a2 ~ eps, a3 and alpha ~ eps^2), eps
    # = 1, 0.5, 0.25, against the exact cusp (fold continuation): first order, blind to a2, stays 120 % high (0.499,
    # 0.502, 0.503 against 0.2236, 0.2272, 0.2282); second order's error falls as eps^2 (measured 2.18e-2, 5.68e-3,
    # 1.43e-3: slopes 1.94, 1.99); at eps = 1, three second-order steady states at some detuning 1 % above it, one
    # 1 % below
    from qcar.orbits import responses

    base = models.load(ASYM)
    assert R2.hard_first_order_empty("superharmonic", base)
    epss = np.array([1.0, 0.5, 0.25])
    err1, err2, cusps = [], [], []
    for eps in epss:
        m = base.replace(a2=base.a2 * eps, a3=base.a3 * eps**2, alpha=base.alpha * eps**2)
        exact = responses.critical_force(m, "superharmonic").F_critical
        cusps.append(resonance.critical_force("superharmonic", m, order=2))
        err1.append(abs(resonance.critical_force("superharmonic", m, order=1).F_critical / exact - 1))
        err2.append(abs(cusps[-1].F_critical / exact - 1))
    assert min(err1) > 1.0, err1
    slope = np.polyfit(np.log(epss), np.log(err2), 1)[0]
    assert 1.8 < slope < 2.2 and err2[-1] < 2e-3, (slope, err2)
    m, cf = base, cusps[0]
    sig = np.linspace(cf.sigma - 0.003, cf.sigma + 0.003, 401)
    above = resonance.frequency_response("superharmonic", sig, m.replace(F0=1.01 * cf.F_critical), order=2)
    below = resonance.frequency_response("superharmonic", sig, m.replace(F0=0.99 * cf.F_critical), order=2)
    assert np.isfinite(above.r).sum(axis=1).max() == 3
    assert np.isfinite(below.r).sum(axis=1).max() == 1


def test_cli_quadratic_spring_critical_force(qcar_main):
    out = qcar_main("resonance", "critical-force", "primary", "--model", ASYM, "--order", "2", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["order"] == 2 and data["ordering"]["a2"] == 1 and data["ordering"]["F0"] == 2
    assert data["F_critical"] == resonance.critical_force("primary", models.load(ASYM), order=2).F_critical


def _superharmonic_scaled(eps):
    from qcar.studies import resonance as study

    return study.scaled(study.figure_model(0.4, beta=0.0), "superharmonic", eps)


def test_superharmonic_residual_is_its_interpolant():
    # the cusp is sought on a Chebyshev interpolant in r of the theta-eliminated residual: exact for a polynomial
    m = _superharmonic_scaled(0.02).replace(F0=0.8)
    p = R2.hard_residual_polynomial("superharmonic", -0.03, m)
    r = np.random.default_rng(5).uniform(0.0, R2.R_MAX, 50)
    G = R2._hard_residual(R2._gen, "superharmonic", r, -0.03, m)[0]
    assert np.max(np.abs(p(r) - G)) < 1e-12 * np.max(np.abs(p.coef))


def test_superharmonic_second_order_critical_force_is_a_cusp():
    m = _superharmonic_scaled(0.02)
    cf = resonance.critical_force("superharmonic", m, order=2)
    sig = np.linspace(cf.sigma - 0.02, cf.sigma + 0.02, 401)
    above = resonance.frequency_response("superharmonic", sig, m.replace(F0=1.03 * cf.F_critical), order=2)
    below = resonance.frequency_response("superharmonic", sig, m.replace(F0=0.97 * cf.F_critical), order=2)
    assert np.isfinite(above.r).sum(axis=1).max() == 3
    assert np.isfinite(below.r).sum(axis=1).max() == 1


def test_superharmonic_critical_force_error_falls_faster_at_second_order():
    # against the exact cusp of Eq. (5) (fold continuation) as the small coefficients shrink from 0.04 to 0.0025
    # (beta = 0, tau = 0.4): first order's error falls as eps, second order's nearly as eps^2 (measured 0.025,
    # 0.010, 0.0034, 0.00028; local slope 1.3 at 0.04, 1.8 at 0.0025, the eps^2 regime reached only slowly as
    # the cusp's amplitude, 0.6, is not small)
    from qcar.studies import resonance as study

    rows = study.cusp_orders("superharmonic")
    s1, s2 = study.cusp_order_slopes(rows)
    assert 0.8 < s1 < 1.1 and 1.4 < s2 < 2.2, (s1, s2)
    assert all(abs(r["second_error"]) < 0.25 * abs(r["first_error"]) for r in rows)
    local = np.log(abs(rows[-2]["second_error"] / rows[-1]["second_error"])) / np.log(rows[-2]["eps"] / rows[-1]["eps"])
    assert local > 1.7


def test_order_and_ordering():
    assert R2.ordering_for("primary", 1) == {"lam": 1, "alpha": 1, "beta": 1, "b1": 1, "b2": 1, "F0": 1}
    assert R2.ordering_for("superharmonic", 1)["F0"] == 0          # hard forcing
    fr1 = resonance.frequency_response("primary", [0.1], Model(**PAPER), order=1)
    assert np.array_equal(fr1.r, resonance.frequency_response("primary", [0.1], Model(**PAPER)).r, equal_nan=True)
    for bad in (0, 3, 1.5, True, "2"):
        with pytest.raises(InputError):
            resonance.frequency_response("primary", [0.1], Model(**PAPER), order=bad)
    assert R2.ordering_for("superharmonic", 2)["F0"] == 0
    with pytest.raises(InputError):             # the paper's beta: no first-order cusp to follow to second order
        resonance.critical_force("superharmonic", Model(**PAPER), order=2)
    with pytest.raises(InputError, match="smooth terms only"):      # hard forcing, a non-smooth term: none
        resonance.frequency_response("subharmonic", [0.1], models.load("examples/models/quadratic-damper.toml",
                                                                        F0=1.0), order=2)
    with pytest.raises(InputError):                                  # a non-smooth term: no second order
        resonance.frequency_response("primary", 0.0, models.load("examples/models/quadratic-damper.toml", F0=0.01),
                                     order=2)


def test_cli_order_json(qcar_main):
    args = ["--sigma", "-0.2", "0.2", "--F0", "0.2624", "--feedback-sign", "-1", "--b1", "0.3", "--b2", "0.8",
            "--tau", "0.4", "--json"]
    out = qcar_main("resonance", "primary", *args, "--order", "2")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["order"] == 2 and data["ordering"] == {"lam": 1, "alpha": 1, "beta": 1, "b1": 1, "b2": 1, "F0": 1}
    assert all(set(q) == {"sigma", "r", "stable"} for q in data["points"])
    fr = resonance.frequency_response("primary", [-0.2, 0.2], Model(**PAPER), order=2)
    assert [q["r"] for q in data["points"]] == list(fr.r[:, 0])
    one = json.loads(qcar_main("resonance", "primary", *args).stdout)
    assert one["order"] == 1 and one["points"] != data["points"]
    bad = qcar_main("resonance", "critical-force", "superharmonic", "--order", "2", "--json")
    assert bad.returncode == 2 and bad.stdout == "" and bad.stderr.strip().count("\n") == 0
    m = _superharmonic_scaled(0.02)
    small = [f"--{k}={getattr(m, k)!r}" for k in ("lam", "alpha", "beta", "b1", "b2", "tau")]
    small += ["--feedback-sign", "-1", "--order", "2", "--json"]
    hard = json.loads(qcar_main("resonance", "critical-force", "superharmonic", *small).stdout)
    assert hard["order"] == 2 and hard["ordering"]["F0"] == 0
    assert hard["F_critical"] == resonance.critical_force("superharmonic", m, order=2).F_critical


def test_small_superharmonic_response_is_found():
    # at small forcing the superharmonic's response is as small as F0^3 (the asymmetric spring at sigma = 0:
    # 3.6e-3 at F0 = 0.05, 4.4e-4 at 0.025, below the linear grid's first amplitude 0.005): second order finds it, a
    # root of its residual, and it scales as F0^3 (measured: halving F0 divides it by 8 to 0.25 %)
    m = models.load(ASYM)
    r = [resonance.frequency_response("superharmonic", [0.0], m.replace(F0=F), order=2).r[0, 0] for F in (0.05, 0.025)]
    assert 0 < r[1] < r[0] < R2.R_MAX / R2.R_POINTS
    assert abs(r[0] / r[1] / 8 - 1) < 0.01, r
    mod = R2._hard_module("superharmonic", m)
    G, c, sn = R2._hard_residual(mod, "superharmonic", np.array([r[0]]), 0.0, m.replace(F0=0.05))
    assert abs(c[0] ** 2 + sn[0] ** 2 - 1) < 1e-9


def test_superharmonic_error_falls_as_eps_squared():
    # hard forcing: F0 = 1 is O(1), the paper's lam, alpha, beta and the gains 0.3/0.8 scaled by eps, tau = 0.4,
    # 3 Omega = 1 + sigma with sigma = 0.1 eps; the amplitude of the 3 Omega harmonic against the exact orbit's
    base = Model()
    hat = dict(lam=base.lam, alpha=base.alpha, beta=base.beta, b1=0.3, b2=0.8)
    epss = np.array([0.04, 0.02, 0.01])
    err1, err2 = [], []
    for eps in epss:
        m = Model(feedback_sign=-1, tau=0.4, F0=1.0, **{k: eps * v for k, v in hat.items()})
        s = 0.1 * eps
        r1 = resonance.frequency_response("superharmonic", s, m, omega="resonant").r[0, 0]
        r2 = resonance.frequency_response("superharmonic", s, m, order=2).r[0, 0]
        th = R2.hard_phase("superharmonic", r2, s, m)[0]
        Om = (1 + s) / 3
        lam_ = m.F0 / (2 * (1 - (1 / 3) ** 2))         # the forced response 2 Lambda sin(Omega t), as a seed only
        orbit = solve_orbit(m.replace(Omega=Om), lambda t: (
            r2 * np.cos(3 * Om * t - th) + 2 * lam_ * np.sin(Om * t),
            -3 * Om * r2 * np.sin(3 * Om * t - th) + 2 * lam_ * Om * np.cos(Om * t)), tol=1e-11)
        a = orbit.amplitude("superharmonic")
        err1.append(abs(r1 - a) / a)
        err2.append(abs(r2 - a) / a)
    slope1 = np.polyfit(np.log(epss), np.log(err1), 1)[0]
    slope2 = np.polyfit(np.log(epss), np.log(err2), 1)[0]
    assert 0.8 < slope1 < 1.2 and 1.8 < slope2 < 2.2, (slope1, slope2)
    assert err2[-1] < 0.1 * err1[-1]


def test_subharmonic_error_falls_with_eps():
    # Omega = 3 + sigma, F0 = 8 (O(1)), lam, alpha, b1 and sigma = 2.2 eps scaled; the upper nontrivial branch
    # against the exact 3-periodic orbit's Omega/3 harmonic (fitted slopes about 0.9 and 1.8)
    epss = np.array([0.04, 0.02, 0.01])
    err1, err2 = [], []
    for eps in epss:
        m = Model(feedback_sign=1, tau=0.4, F0=8.0, lam=eps, alpha=0.05 * eps, beta=0.0, b1=0.1 * eps, b2=0.0)
        s = 2.2 * eps
        r1 = resonance.frequency_response("subharmonic", s, m, omega="resonant").r[0, 2]
        r2 = resonance.frequency_response("subharmonic", s, m, order=2).r[0, 2]
        th = R2.hard_phase("subharmonic", r2, s, m)[0]
        Om, lam_ = 3 + s, m.F0 / (2 * (1 - 9))
        orbit = solve_orbit(m.replace(Omega=Om), lambda t: (
            r2 * np.cos(Om * t / 3 - th / 3) + 2 * lam_ * np.sin(Om * t),
            -Om / 3 * r2 * np.sin(Om * t / 3 - th / 3) + 2 * lam_ * Om * np.cos(Om * t)), multiple=3, tol=1e-10)
        a = orbit.amplitude("subharmonic")
        err1.append(abs(r1 - a) / a)
        err2.append(abs(r2 - a) / a)
    slope1 = np.polyfit(np.log(epss), np.log(err1), 1)[0]
    slope2 = np.polyfit(np.log(epss), np.log(err2), 1)[0]
    assert 0.7 < slope1 < 1.2 and 1.6 < slope2 < 2.2, (slope1, slope2)


@pytest.mark.slow
def test_quadratic_spring_agrees_with_simulation_where_first_order_does_not():
    # Eq. (5) of the asymmetric spring integrated by qcar.dde from the second-order steady state for 150 periods:
    # the first harmonic of its last period is second order's amplitude, not first order's
    from qcar import dde

    m = models.load(ASYM, F0=0.004, alpha=0.01)
    s, Om = -0.01, 0.99
    r1 = resonance.frequency_response("primary", s, m).r[0, 0]
    r2 = resonance.frequency_response("primary", s, m, order=2).r[0, 0]
    th = R2.phase(r2, s, m)[()]
    T = 2 * np.pi / Om
    times = 149 * T + T * np.arange(64) / 64
    sol = dde.solve(m.replace(Omega=Om), [r2 * np.sin(-th)], [r2 * Om * np.cos(-th)], 150 * T, sample_times=times)
    amplitude = 2 * abs(np.fft.fft(sol.samples[:, 0, 0])[1]) / 64
    assert abs(amplitude - r2) / r2 < 0.02
    assert abs(amplitude - r1) / amplitude > 0.5


_ALL_AT_EPS = """[model]
name = "asymmetric spring"
[terms]
a2 = "y^2"
a3 = "y^3"
alpha = "v"
[values]
a2 = 0.5
a3 = 0.1
alpha = 0.01
[ordering]
a3 = 1
alpha = 1
b1 = 1
b2 = 1
F0 = 1
"""


def test_a_model_files_ordering_is_read_and_checked_before_any_work(tmp_path, qcar_main):
    path = tmp_path / "m.toml"
    path.write_text(_ALL_AT_EPS)
    name, terms, _, ordering = models.read_model_file(path)
    assert ordering == {"a3": 1, "alpha": 1, "b1": 1, "b2": 1, "F0": 1}
    from derive import declaration

    decl = declaration.user_declaration(name, terms)
    assert dict(declaration.ordering_with(decl, ordering)) == {"a2": 1, "a3": 1, "alpha": 1, "b1": 1, "b2": 1, "F0": 1}
    assert declaration.ordering_with(decl, None) == declaration.default_ordering(decl)     # the default: unchanged
    assert models._key(name, terms) == models._key(name, terms, {})                       # and so are its cache keys
    for bad, says in (("a3 = 0", "not small"), ("a3 = 3", "0, 1 or 2"), ("a3 = true", "0, 1 or 2"),
                      ("tau = 1", "not a small coefficient"), ("a3 = 1.0", "0, 1 or 2")):
        path.write_text(_ALL_AT_EPS.replace("a3 = 1", bad))
        out = qcar_main("resonance", "primary", "--model", str(path), "--coef", "F0=0.004", "--sigma", "0",
                        "--order", "2")
        assert out.returncode == 2 and says in out.stderr and out.stderr.strip().count("\n") == 0, out.stderr


@pytest.mark.slow
def test_a_model_files_ordering_is_the_one_expanded(tmp_path, qcar_main):
    # every coefficient of the asymmetric spring at eps ([ordering]), not its default (a2 at eps, the rest at
    # eps^2): the hats a2 = a3 = 1, alpha = F0 = 0.5 and the detuning 0.1 scaled by k; r is O(1). First order
    # then misses the quadratic term's -10 a2^2 r^2/24 (order k^2), so its error against the exact orbits falls
    # as k, second order's as k^2
    path = tmp_path / "m.toml"
    path.write_text(_ALL_AT_EPS)
    ks = np.array([0.04, 0.02, 0.01])
    err1, err2 = [], []
    for k in ks:
        m = models.load(path, a2=k, a3=k, alpha=0.5 * k, F0=0.5 * k)
        s = 0.1 * k
        r1 = resonance.frequency_response("primary", s, m).r[0, 0]
        r2 = resonance.frequency_response("primary", s, m, order=2).r[0, 0]
        a = _exact(m, s, r2, float(R2.phase(r2, s, m))).amplitude("primary")
        err1.append(abs(r1 / a - 1))
        err2.append(abs(r2 / a - 1))
    s1 = np.polyfit(np.log(ks), np.log(err1), 1)[0]
    s2 = np.polyfit(np.log(ks), np.log(err2), 1)[0]
    assert 0.8 < s1 < 1.2 and 1.8 < s2 < 2.2, (s1, s2, err1, err2)
    out = qcar_main("resonance", "primary", "--model", str(path), "--coef", "a2=0.01", "--coef", "a3=0.01",
                    "--coef", "alpha=0.005", "--coef", "F0=0.005", "--sigma", "0.001", "--order", "2", "--json")
    data = json.loads(out.stdout)
    assert data["ordering"] == {"a2": 1, "a3": 1, "alpha": 1, "b1": 1, "b2": 1, "F0": 1}
    assert set(data["points"][0]) == {"sigma", "r", "stable"}


def test_report_order_two_agrees_with_simulation_where_first_order_does_not(qcar_main, tmp_path):
    # the asymmetric spring at resonance (sigma = 0): first-order averaging, blind to the quadratic term, is 14 %
    # above the simulated amplitude (0.318 against 0.279); second order is within 0.2 % (0.2783); the report's own
    # check against qcar.dde says so, and the report and its JSON say which order they used, for the superharmonic
    # and subharmonic too
    from qcar.studies.declared import HARD_SIGMA_RANGE

    got, hard = {}, {}
    for order in (1, 2):
        out = qcar_main("report", "--model", ASYM, "--coef", "F0=0.004", "--order", str(order),
                        "--out", str(tmp_path / str(order)), "--json")
        assert out.returncode == 0, out.stderr
        got[order] = json.loads(out.stdout)["resonance"]
        hard[order] = json.loads(out.stdout)["hard_resonances"]
    # the superharmonic and subharmonic at the order asked for: the API's numbers, and the report says which order
    m = models.load(ASYM, F0=0.004)
    sig = np.linspace(*HARD_SIGMA_RANGE)
    for kind in ("superharmonic", "subharmonic"):
        assert hard[1][kind] == {"points": resonance.frequency_response(kind, sig, m).points()}
        assert hard[2][kind]["points"] == resonance.frequency_response(kind, sig, m, order=2).points()
        assert hard[2][kind]["order"] == 2 and hard[2][kind]["ordering"] == R2.ordering_for(kind, 2, m)
        assert hard[2][kind]["points"] != hard[1][kind]["points"] or kind == "subharmonic"
    one, two = ((tmp_path / o / "report.md").read_text() for o in ("1", "2"))
    assert one.count("First-order averaging over the two-frequency motion (hard forcing") == 2
    assert two.count("Second-order multiple scales (hard forcing") == 2 and "two-frequency" not in two
    at0 = {o: next(c for c in got[o]["checks"] if c["sigma"] == 0.0) for o in (1, 2)}
    assert not at0[1]["agrees"] and at0[2]["agrees"]
    assert abs(at0[2]["averaged"] / at0[2]["simulated"] - 1) < 0.01
    assert got[2]["order"] == 2 and got[2]["ordering"]["a2"] == 1 and got[2]["ordering"]["a3"] == 2
    assert got[1]["method"] == "first-order averaging" and got[2]["method"] == "second-order multiple scales"
    assert "--order 2" in (tmp_path / "2" / "report.md").read_text()
    bad = qcar_main("report", "--model", "examples/models/quadratic-damper.toml", "--coef", "F0=0.01", "--order",
                    "2", "--out", str(tmp_path / "bad"))
    assert bad.returncode == 2 and not (tmp_path / "bad").exists() and bad.stderr.strip().count("\n") == 0
