"""Random roads (qcar.road) and ride comfort (qcar.comfort), each checked against something independent:

* the synthesised road's Welch spectrum (scipy.signal.welch, Hann segments not aligned with the synthesis) against
  ISO 8608's G_d(n), and its variance against the integral of G_d;
* W_k against the factors ISO 2631-1 tabulates (Table 3), and a_w of a pure tone against A/√2·|W_k(f)|;
* the sampled-forcing kernel against ``qcar.dde.solve`` driven by the same sine (the paper's forcing);
* an ensemble on a small road against the linear theory's frequency-domain integrals, within the ensemble's
  sampling error, for a passive and a controlled car.
"""

import math

import numpy as np
import pytest

from qcar import comfort, road
from qcar.errors import InputError
from qcar.vehicle import load

from pathlib import Path

VEHICLES = Path(__file__).resolve().parents[2] / "examples" / "vehicles"

ISO2631_TABLE3_WK = {0.1: 0.0312, 0.2: 0.121, 0.5: 0.418, 1.0: 0.482, 2.0: 0.531, 4.0: 0.967, 5.0: 1.039,
                     6.3: 1.054, 8.0: 1.036, 10.0: 0.988, 12.5: 0.902, 16.0: 0.768, 20.0: 0.636, 31.5: 0.405,
                     50.0: 0.246, 80.0: 0.132, 100.0: 0.0887, 200.0: 0.0152}
"""ISO 2631-1:1997 Table 3, W_k: the weighting factor at each one-third-octave frequency (Hz), as printed."""


def test_iso8608_classes_are_the_standards_geometric_means():
    want = {"A": 16, "B": 64, "C": 256, "D": 1024, "E": 4096, "F": 16384, "G": 65536, "H": 262144}
    for c, g in want.items():
        assert road.iso8608(c).Gd_n0 == pytest.approx(g * 1e-6, rel=1e-12)
    with pytest.raises(InputError, match="one of A"):
        road.iso8608("Z")


def test_synthesised_road_has_the_iso8608_spectrum():
    from scipy.signal import welch

    r, v, fs, period = road.iso8608("C"), 20.0, 128.0, 128.0
    x = road.synthesise(r, v, period, int(fs * period), realisations=8, seed=11)
    # variance: the integral of G_d over the band (G_d(n0) n0^2 (1/n_lo - 1/n_hi) for w = 2), within the
    # sampling error of the lowest harmonics (each realisation's variance is exactly its harmonics' sum)
    lo, hi = road.ISO8608_BAND
    var = r.Gd_n0 * road.ISO8608_N0**2 * (1 / lo - 1 / hi)
    assert np.var(x, axis=1).mean() == pytest.approx(var, rel=0.02)
    # Welch spectrum in the spatial frequency (Hann segments of 16 s, not aligned with the period)
    f, p = welch(x, fs=fs, nperseg=2048, axis=1)
    p = p.mean(axis=0)
    n = f / v
    for a, b in ((0.05, 0.1), (0.1, 0.2), (0.2, 0.4), (0.4, 0.8), (0.8, 1.6)):       # octave bands, cycle/m
        sel = (n >= a) & (n < b)
        est = np.mean(p[sel] * v)          # G_d(n) = G_x0(f) v
        assert est == pytest.approx(np.mean(r.G_d(n[sel])), rel=0.06), (a, b)
    # outside the band nothing
    assert np.all(p[n > 1.05 * hi] < 1e-6 * p[(n > 0.1) & (n < 0.2)].mean())


def test_same_seed_same_bytes_and_realisations_do_not_depend_on_the_count():
    r = road.iso8608("B")
    a = road.synthesise(r, 15.0, 10.0, 4096, realisations=3, seed=7)
    b = road.synthesise(r, 15.0, 10.0, 4096, realisations=3, seed=7)
    assert a.tobytes() == b.tobytes()
    assert not np.array_equal(a, road.synthesise(r, 15.0, 10.0, 4096, realisations=3, seed=8))
    np.testing.assert_array_equal(road.synthesise(r, 15.0, 10.0, 4096, realisations=[2], seed=7)[0], a[2])


def test_second_derivative_is_the_derivative_of_the_profile():
    r = road.Road(Gd_n0=1e-4, band=(0.05, 0.5))
    period, n = 20.0, 8192
    x = road.synthesise(r, 10.0, period, n, seed=1)[0]
    xdd = road.synthesise(r, 10.0, period, n, seed=1, derivative=2)[0]
    dt = period / n
    fd = (np.roll(x, -1) - 2 * x + np.roll(x, 1)) / dt**2     # periodic central difference, O(dt^2)
    assert np.max(np.abs(fd - xdd)) < 1e-3 * np.max(np.abs(xdd))


def test_wk_is_iso2631_table3():
    for f, factor in ISO2631_TABLE3_WK.items():
        assert abs(comfort.wk(f)) == pytest.approx(factor, rel=0.006, abs=2e-4), f


def test_weighted_rms_of_a_tone_and_the_comfort_bands():
    dt, n = 1 / 512, 512 * 40
    t = np.arange(n) * dt
    for f in (1.0, 5.0, 16.0):              # whole periods in the record: no leakage
        sig = 0.7 * np.sin(2 * np.pi * f * t)
        assert comfort.weighted_rms(sig, dt) == pytest.approx(0.7 / math.sqrt(2) * abs(comfort.wk(f)), rel=1e-9)
    assert comfort.comfort_band(0.2) == "not uncomfortable"
    assert comfort.comfort_band(0.4) == "a little uncomfortable"
    assert comfort.comfort_band(0.55) == "fairly uncomfortable"          # the overlap takes the more severe band
    assert comfort.comfort_bands(0.55) == ["a little uncomfortable", "fairly uncomfortable"]
    assert comfort.comfort_band(1.3) == "very uncomfortable"
    assert comfort.comfort_band(2.2) == "extremely uncomfortable"


def test_sampled_forcing_kernel_is_the_integrator_on_a_sine():
    """The road kernel fed F0 sin(Ωt) at its stage times integrates what qcar.dde does with the model's own sine:
    compared through the body acceleration (the field at F0 = 0 on dde's dense output and its delayed state)."""
    from generated.model import rhs
    from qcar import _road_kernels, dde
    from qcar.model import Model, _argnames

    model = Model(b1=0.3, b2=0.8, tau=0.4, F0=0.25, Omega=0.8, alpha=0.2, lam=0.5, beta=0.1, feedback_sign=-1)
    h, m = dde.grid_step(model.tau)
    nsteps = 3000
    tt = 0.5 * h * np.arange(2 * nsteps + 1)
    forcing = np.ascontiguousarray(np.repeat((model.F0 * np.sin(model.Omega * tt))[:, None], 3, axis=1))
    names = _argnames(rhs)[5:]
    params = tuple(0.0 if k in ("F0", "Omega") else v for k, v in zip(names, model.rhs_args()))
    acc = np.empty((nsteps + 1, 3))
    stats = np.empty((3, 3))
    esc = np.zeros(3, dtype=bool)
    tesc = np.empty(3)
    _road_kernels.road_run(forcing, h, m, nsteps, params, 10.0, 0.05, 0, 2, acc, stats, esc, tesc)
    grid = h * np.arange(nsteps + 1)
    sol = dde.solve(model, 0.0, 0.0, grid[-1], sample_times=grid)
    y = sol.samples[:, 0, :]
    yd = np.vstack([np.zeros((m, 2)), y[:-m]])          # the delayed state (the constant history before tau)
    free = model.replace(F0=0.0).rhs_args()
    want = rhs(y[:, 0], y[:, 1], yd[:, 0], yd[:, 1], grid, *free)[1]
    np.testing.assert_allclose(acc[:, 0], want, rtol=0, atol=1e-11)
    np.testing.assert_array_equal(acc[:, 0], acc[:, 2])
    assert stats[0, 0] == pytest.approx(np.sum(y[1:, 0] ** 2), rel=1e-10)


@pytest.mark.parametrize("controlled", [False, True], ids=["passive", "controlled"])
def test_ensemble_agrees_with_linear_theory_on_a_small_road(controlled):
    """On a road 10^-8 of class A's G_d the car is linear: each RMS of the ensemble is the frequency-domain integral
    within its sampling error (4 standard errors of the mean square over the realisations)."""
    v = load(VEHICLES / "hardening.toml")
    model = v.model() if controlled else v.model().replace(b1=0.0, b2=0.0, tau=0.0)
    e = road.simulate(model, v.omega, road.Road(Gd_n0=1e-12), 20.0, realisations=16, duration=20.0, seed=3)
    assert not e.escaped.any()
    for key, ms in (("travel_rms_m", e.travel_ms), ("accel_rms_m_s2", e.accel_ms), ("a_w_rms_m_s2", e.a_w_ms)):
        se = ms.std(ddof=1) / math.sqrt(ms.size)
        assert abs(ms.mean() - e.linear[key] ** 2) <= 4 * se, key
    s = e.summary()
    assert s["a_w_rms_ci"][0] < s["a_w_rms_m_s2"] < s["a_w_rms_ci"][1]
    assert s["exceedance_fraction"] == 0.0 and s["escaped_fraction"] == 0.0


def test_exceedance_counts_the_time_and_the_crossings_beyond_the_travel():
    """A travel limit at the RMS travel of a near-Gaussian response: |y| > σ about 32 % of the time (2(1 - Φ(1)))."""
    v = load(VEHICLES / "hardening.toml")
    model = v.model()
    small = road.Road(Gd_n0=1e-10)
    lin = road.linear_rms(model, v.omega, small, 20.0)
    e = road.simulate(model, v.omega, small, 20.0, realisations=8, duration=20.0, seed=5,
                      travel=lin["travel_rms_m"])
    s = e.summary()
    assert s["exceedance_fraction"] == pytest.approx(0.3173, abs=0.03)
    assert s["upcrossing_rate_per_s"] > 0


def test_bad_input_is_one_sentence():
    v = load(VEHICLES / "hardening.toml")
    with pytest.raises(InputError):
        road.simulate(v.model(), v.omega, road.iso8608("C"), -1.0)
    with pytest.raises(InputError):
        road.simulate(v.model(), v.omega, road.iso8608("C"), 10.0, realisations=0)
    with pytest.raises(InputError, match="minutes"):
        road.simulate(v.model(), v.omega, road.iso8608("C"), 10.0, realisations=10**6, duration=3600,
                      max_minutes=1.0)


def test_road_section_for_the_report(tmp_path):
    """The report's section: every class asked for, controlled and passive, comfort worse on the rougher road, one
    summary line naming the band, and its figure."""
    from qcar.figures import save_figure
    from qcar.figures.road import section_figure
    from qcar.studies.road import road_section

    v = load(VEHICLES / "softening.toml")
    sec = road_section(v, classes=("A", "C"), speeds=(10.0, 30.0, 2), realisations=3, duration=3.0)
    assert list(sec["classes"]) == ["A", "C"]
    a, c = sec["classes"]["A"], sec["classes"]["C"]
    assert len(a["controlled"]) == len(a["passive"]) == 2
    # G_d four times per class: class C's linear RMS values are sqrt(4 x 4) = 4 times class A's
    for case in ("controlled", "passive"):
        ratio = c[case][1]["linear"]["a_w_rms_m_s2"] / a[case][1]["linear"]["a_w_rms_m_s2"]
        assert ratio == pytest.approx(4.0, rel=1e-9)
    assert c["controlled"][1]["a_w_rms_m_s2"] > a["controlled"][1]["a_w_rms_m_s2"]
    assert c["departure"]["parts"] is False and abs(c["departure"]["relative"]) < 0.05   # linear on class C
    line = sec["summary"]
    assert "class C" in line and c["controlled"][1]["comfort_band"] in line
    import json

    json.dumps(sec)
    assert save_figure(section_figure(sec), tmp_path / "road.png").stat().st_size > 1000


@pytest.mark.slow
def test_a_declared_model_on_the_road():
    """(slow: it compiles the road kernel for a declared field, about 9 s with an empty numba cache.)  A declared model takes the road through its own field: the paper's declared as a model file gives what the
    paper's Model gives, and a declared asymmetric spring with a delayed controller agrees with its own linear
    theory (its quasi-polynomial) on a small road within the sampling error."""
    from qcar.model import Model
    from qcar.models import load as load_model

    models = Path(__file__).resolve().parents[2] / "examples" / "models"
    gains = dict(b1=0.3, b2=0.8, tau=0.1, feedback_sign=-1)
    rd = road.iso8608("C")
    a = road.simulate(Model(**gains), 25.8, rd, 20.0, realisations=3, duration=3.0)
    b = road.simulate(load_model(models / "paper.toml", **gains), 25.8, rd, 20.0, realisations=3, duration=3.0)
    np.testing.assert_allclose(b.a_w_ms, a.a_w_ms, rtol=1e-12)
    np.testing.assert_allclose(b.travel_ms, a.travel_ms, rtol=1e-12)
    assert b.linear == pytest.approx(a.linear, rel=1e-12)
    m = load_model(models / "asymmetric-spring.toml", alpha=0.3, b1=0.1, b2=0.2, tau=0.2, feedback_sign=-1)
    e = road.simulate(m, 7.9, road.Road(Gd_n0=1e-12), 20.0, realisations=16, duration=20.0, seed=2)
    for key, ms in (("travel_rms_m", e.travel_ms), ("accel_rms_m_s2", e.accel_ms), ("a_w_rms_m_s2", e.a_w_ms)):
        se = ms.std(ddof=1) / math.sqrt(ms.size)
        assert abs(ms.mean() - e.linear[key] ** 2) <= 4 * se, key


def test_band_amplitude_is_the_sine_of_the_bands_variance():
    """√(2 ∫ G_x0 df) over a one-third octave, by quadrature, against the closed form (also for w = 1)."""
    from scipy.integrate import quad

    for rd in (road.iso8608("C"), road.Road(Gd_n0=1e-4, waviness=1.0)):
        for f, v in ((1.5, 20.0), (0.3, 5.0)):
            var = quad(lambda x: float(rd.G_x0(x, v)), f / road.THIRD_OCTAVE, f * road.THIRD_OCTAVE)[0]
            assert float(road.band_amplitude(rd, f, v)) == pytest.approx(math.sqrt(2 * var), rel=1e-9)
