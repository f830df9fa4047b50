"""Issue 20 point 8: with ``--vehicle`` every analysis command speaks the car's units (s, Hz, mm, 1/s).

Each conversion is checked against a calculation from the vehicle file's own numbers, made here from the textbook
formulas of a quarter car in SI units, not from qcar: the natural frequency ω_n = √(k1/M), the damping ratio
ζ = C1/(2√(k1 M)), the free vibration of a damped oscillator, its base-excitation response, and the characteristic
equation M s² + C1 s + k1 = sign (Kp + Kd s) e^(−s delay) of the delayed controller.
"""

import csv
import json
import math
import tomllib
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from qcar.cli import main

VEHICLES = Path(__file__).resolve().parents[3] / "examples" / "vehicles"

LINEAR_CAR = """[vehicle]
M = 300.0
k1 = 20000.0
k2 = 0.0
C1 = 1200.0
C2 = 0.0
[road]
A = 0.01
f0 = 1.5
"""
"""The engineer's 300 kg body on a linear spring and damper (k2 = C2 = 0, no controller): every response has a
textbook closed form in SI units."""


@pytest.fixture(autouse=True)
def _default_limits(monkeypatch):
    """The limits of qcar.limits as shipped: an earlier in-process test may have configured others."""
    from qcar import limits

    monkeypatch.setattr(limits, "_OVERRIDE", {})


@pytest.fixture
def linear_car(tmp_path):
    path = tmp_path / "linear.toml"
    path.write_text(LINEAR_CAR)
    return path


def _si(path):
    """The file's numbers and the textbook quantities of its car: ω_n (rad/s), ζ, and the road."""
    data = tomllib.loads(Path(path).read_text())
    v = data["vehicle"]
    wn = math.sqrt(v["k1"] / v["M"])
    return SimpleNamespace(**v, wn=wn, zeta=v["C1"] / (2 * math.sqrt(v["k1"] * v["M"])),
                           road=data.get("road"), control=data.get("control"))


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


# ------------------------------------------------------------------ simulate

def test_simulate_in_seconds_and_mm_is_the_free_vibration_of_the_car(linear_car, capsys, tmp_path):
    """From y = 10 mm at rest, a damped oscillator is y(T) = y0 e^(−ζω_n T)(cos ω_d T + ζω_n/ω_d sin ω_d T),
    ω_d = ω_n √(1 − ζ²); after --t-end-s 0.8 s the reported y_mm and y_dot_mm_per_s are that, and the model's
    time and velocity convert by t = ω_n T and dy/dT = ω_n y2."""
    car = _si(linear_car)
    out_csv = tmp_path / "run.csv"
    d = _json(capsys, ["simulate", "--vehicle", str(linear_car), "--F0", "0", "--y1", "0.01", "--y2", "0",
                       "--t-end-s", "0.8", "--csv", str(out_csv), "--json"])
    T, y0, wn, z = 0.8, 10.0, car.wn, car.zeta
    wd = wn * math.sqrt(1 - z * z)
    y = y0 * math.exp(-z * wn * T) * (math.cos(wd * T) + z * wn / wd * math.sin(wd * T))
    ydot = -y0 * wn / math.sqrt(1 - z * z) * math.exp(-z * wn * T) * math.sin(wd * T)
    assert d["time_s"] == pytest.approx(T, rel=1e-12) and d["t"] == pytest.approx(wn * T, rel=1e-12)
    # RK4 at the default step (1.25 ms of the car's time): far below the 1e-6 mm asked here
    assert d["y_mm"] == pytest.approx(y, abs=1e-6) and d["y_dot_mm_per_s"] == pytest.approx(ydot, abs=1e-5)
    assert d["y_mm"] == pytest.approx(1000 * d["y1"]) and d["y_dot_mm_per_s"] == pytest.approx(1000 * wn * d["y2"])
    assert d["step_s"] == pytest.approx(d["step"] / wn) and d["escape_time_s"] is None
    with open(out_csv) as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == ["t", "y1", "y2", "time_s", "y_mm", "y_dot_mm_per_s"]
    assert float(rows[-1]["time_s"]) == pytest.approx(T) and float(rows[-1]["y_mm"]) == pytest.approx(y, abs=1e-6)
    assert main(["simulate", "--vehicle", str(linear_car), "--F0", "0", "--y1", "0.01", "--y2", "0",
                 "--t-end-s", "0.8"]) == 0
    text = capsys.readouterr().out
    assert "(model units)" in text and f"y = {d['y_mm']:.8g} mm" in text and "(the car's units)" in text


def test_simulate_time_options_are_refused_in_one_sentence(linear_car, capsys):
    assert main(["simulate", "--y1", "0", "--y2", "0", "--t-end-s", "1"]) == 2          # seconds without a car
    assert "--vehicle" in capsys.readouterr().err
    assert main(["simulate", "--vehicle", str(linear_car), "--y1", "0", "--y2", "0", "--t-end", "1",
                 "--t-end-s", "1"]) == 2
    assert main(["simulate", "--vehicle", str(linear_car), "--y1", "0", "--y2", "0"]) == 2
    assert main(["simulate", "--vehicle", str(linear_car), "--y1", "0", "--y2", "0", "--t-end-s", "-1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 3 and all("Traceback" not in ln for ln in err)


# ------------------------------------------------------------------ lyapunov

def test_lyapunov_exponent_per_second_is_the_cars_decay_rate(capsys):
    """Without road and controller the rest state's exponent is the real part of its roots, −ζω_n = −C1/(2M)
    in 1/s (−1.875 1/s for the hardening example car), and the model's −α/2 per unit of t."""
    path = VEHICLES / "hardening.toml"
    car = _si(path)
    d = _json(capsys, ["lyapunov", "--vehicle", str(path), "--F0", "0", "--b1", "0", "--b2", "0", "--y1", "1e-4",
                       "--y2", "0", "--t-end", "100", "--json"])
    # Benettin over a finite run of a decaying oscillation: the norm's oscillation biases it by ~1 % (measured
    # 0.6-1 % for runs of 60-200); 2 % still tells a unit slip (a factor ω_n = 7.9) or a sign apart
    assert d["exponent_per_s"] == pytest.approx(-car.C1 / (2 * car.M), rel=0.02)
    assert d["exponent_per_s"] == pytest.approx(car.wn * d["lyapunov_max"], rel=1e-12)
    assert d["ci_per_s"] == pytest.approx([car.wn * v for v in d["ci"]], rel=1e-12)
    assert d["time_s"] == pytest.approx(d["t_end"] / car.wn)
    assert d["transient_s"] == pytest.approx(d["transient"] / car.wn)
    assert main(["lyapunov", "--vehicle", str(path), "--F0", "0", "--b1", "0", "--b2", "0", "--y1", "1e-4",
                 "--y2", "0", "--t-end-s", "5"]) == 0
    text = capsys.readouterr().out.splitlines()
    assert len(text) == 2 and "(model units)" in text[0] and "1/s" in text[1] and "(the car's units)" in text[1]
    assert ", 5] s (the car's units)" in text[1]                   # 5 s of the car's time: t = 5 ω_n
    assert f", {5 * car.wn:g}]" in text[0] or f", {5 * car.wn:.6g}]" in text[0]


# ------------------------------------------------------------------ continuation

def _base_excitation_mm(car, A_mm, f_hz):
    """|Z| of M z'' + C1 z' + k1 z = M A Ω0² sin Ω0 T (the relative motion under a road A sin Ω0 T), in mm."""
    w = 2 * math.pi * f_hz
    return car.M * A_mm * w * w / math.hypot(car.k1 - car.M * w * w, car.C1 * w)


def test_frequency_response_in_hz_and_mm_is_the_base_excitation_response(linear_car, capsys, tmp_path):
    """--f-range in Hz: the points span it, each in Hz (Ω ω_n/2π), its amplitude in mm the textbook response of the
    linear car to the road amplitude the point's forcing is; the file's F0 = A Ω0² is held along the range, so
    that road amplitude is A (f0/f)²."""
    car = _si(linear_car)
    png = tmp_path / "fr.png"
    d = _json(capsys, ["continuation", "frequency-response", "--vehicle", str(linear_car), "--f-range", "0.8", "2.2",
                       "--density", "8", "--seeds", "3", "--simulate", "0", "--png", str(png), "--json"])
    pts = d["points"]
    f = np.array([q["frequency_hz"] for q in pts])
    assert f.min() == pytest.approx(0.8, rel=1e-9) and f.max() == pytest.approx(2.2, rel=1e-9) and len(pts) > 8
    for q in pts:
        assert q["frequency_hz"] == pytest.approx(q["omega"] * car.wn / (2 * math.pi), rel=1e-12)
        A_mm = 1000 * car.road["A"] * (car.road["f0"] / q["frequency_hz"]) ** 2
        assert q["road_amplitude_mm"] == pytest.approx(A_mm, rel=1e-9)
        # collocation holds Eq. (5) to 1e-8 between its nodes: the harmonic amplitude to far better than 1e-6
        assert q["amplitude_mm"] == pytest.approx(_base_excitation_mm(car, A_mm, q["frequency_hz"]), rel=1e-6)
        assert q["amplitude_mm"] == pytest.approx(1000 * q["amplitude"]) and q["stable"]
    assert png.stat().st_size > 10_000


def test_frequency_response_following_the_road(linear_car, capsys):
    """--road: F0 = A Ω² along the range with the file's A = 10 mm, so every point is the textbook response to that
    one road (the transmissibility of relative motion, rising to A itself well above resonance)."""
    car = _si(linear_car)
    d = _json(capsys, ["continuation", "frequency-response", "--vehicle", str(linear_car), "--f-range", "0.8", "4",
                       "--road", "--density", "8", "--seeds", "3", "--simulate", "0", "--json"])
    A_mm = 1000 * car.road["A"]
    for q in d["points"]:
        assert q["road_amplitude_mm"] == pytest.approx(A_mm, rel=1e-12)
        assert q["F0"] == pytest.approx(car.road["A"] * (2 * math.pi * q["frequency_hz"] / car.wn) ** 2, rel=1e-12)
        assert q["amplitude_mm"] == pytest.approx(_base_excitation_mm(car, A_mm, q["frequency_hz"]), rel=1e-6)


def test_force_response_over_road_amplitudes_in_mm(linear_car, capsys):
    """--A-range in mm at --frequency-hz: the points span the road amplitudes, all at that frequency, and the
    linear car's amplitude is the textbook response to each."""
    car = _si(linear_car)
    d = _json(capsys, ["continuation", "force-response", "--vehicle", str(linear_car), "--A-range", "2", "40",
                       "--frequency-hz", "1.1", "--density", "6", "--seeds", "3", "--simulate", "0", "--json"])
    pts = d["points"]
    a = [q["road_amplitude_mm"] for q in pts]
    assert min(a) == pytest.approx(2, rel=1e-9) and max(a) == pytest.approx(40, rel=1e-9)
    for q in pts:
        assert q["frequency_hz"] == pytest.approx(1.1, rel=1e-12)
        assert q["amplitude_mm"] == pytest.approx(_base_excitation_mm(car, q["road_amplitude_mm"], 1.1), rel=1e-6)
        # F0 = A Ω² with Ω = 2π f/ω_n
        assert q["F0"] == pytest.approx(q["road_amplitude_mm"] / 1000 * (2 * math.pi * 1.1 / car.wn) ** 2, rel=1e-12)


def test_continuation_text_says_which_units(linear_car, capsys):
    assert main(["continuation", "frequency-response", "--vehicle", str(linear_car), "--f-range", "1", "1.5",
                 "--density", "4", "--seeds", "0", "--simulate", "0"]) == 0
    res = capsys.readouterr()
    assert "model units: omega, amplitude and max|y1| (m); the car's units: Hz, mm" in res.out
    assert "f (Hz)" in res.out and "road A (mm)" in res.out and "(1-1.5 Hz)" in res.err


@pytest.mark.parametrize("argv, words", [
    ("frequency-response --f-range 1 2", "--vehicle"),                        # Hz without a car
    ("frequency-response --omega-range 0.5 1 --f-range 1 2 --vehicle CAR", "one of"),
    ("frequency-response --vehicle CAR", "one of"),
    ("frequency-response --f-range 0 2 --vehicle CAR", "f > 0 Hz"),
    ("force-response --A-range 1 2 --omega 1", "--vehicle"),
    ("force-response --A-range 1 2 --frequency-hz 1 --omega 1 --vehicle CAR", "one of"),
    ("force-response --A-range 1 2 --frequency-hz -1 --vehicle CAR", "> 0"),
    ("critical-force --f-range 1 2", "--vehicle"),
    ("frequency-response --omega-range 0.5 1 --road", "--vehicle"),
    ("frequency-response --f-range 1 2 --road --F0 0.1 --vehicle CAR", "one of --F0"),
    ("frequency-response --f-range 1 2 --road-amplitude-mm -1 --vehicle CAR", "> 0"),
    ("frequency-response --f-range 1 2 --road --vehicle NOROAD", "[road]"),
])
def test_continuation_car_ranges_are_refused_before_any_work(argv, words, linear_car, capsys, tmp_path):
    no_road = tmp_path / "no_road.toml"
    no_road.write_text(LINEAR_CAR.split("[road]")[0])
    argv = [{"CAR": str(linear_car), "NOROAD": str(no_road)}.get(a, a) for a in argv.split()]
    assert main(["continuation", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0], err


def test_critical_force_as_a_road_amplitude_at_its_frequency(linear_car, capsys, monkeypatch):
    """The search itself (tens of seconds, and the linear car has no cusp) is replaced by a fixed fold at Ω = 1.2,
    F0 = 0.1, amplitude 0.05 m: what is tested is the car's side, the --f-range it searched (2π f/ω_n) and the fold
    in Hz, mm and the road amplitude F0/Ω² it is."""
    from qcar.orbits import responses

    car = _si(linear_car)
    seen = {}

    def fold(model, kind, omega_range=None, **kw):
        seen["omega_range"] = omega_range
        return SimpleNamespace(F_critical=0.1, omega=1.2, amplitude=0.05, type="cusp")

    monkeypatch.setattr(responses, "critical_force", fold)
    d = _json(capsys, ["continuation", "critical-force", "--vehicle", str(linear_car), "--f-range", "1", "2",
                       "--json"])
    assert seen["omega_range"] == pytest.approx([2 * math.pi * f / car.wn for f in (1, 2)], rel=1e-12)
    assert d["frequency_hz"] == pytest.approx(1.2 * car.wn / (2 * math.pi), rel=1e-12)
    assert d["road_amplitude_mm"] == pytest.approx(1000 * 0.1 / 1.2**2, rel=1e-12)
    assert d["amplitude_mm"] == pytest.approx(50.0) and d["F_critical"] == 0.1


# ------------------------------------------------------------------ stability

def _characteristic(car, s):
    """M s² + C1 s + k1 − sign (Kp + Kd s) e^(−s delay), in SI units (N/m), of the file's car."""
    c = car.control
    return car.M * s * s + car.C1 * s + car.k1 - c["sign"] * (c["Kp"] + c["Kd"] * s) * np.exp(-s * c["delay"])


def test_roots_in_per_second_and_hz(capsys, tmp_path):
    """Without the controller the roots are −ζω_n ± iω_d: −C1/(2M) 1/s at √(k1/M − (C1/2M)²)/2π Hz. With it, every
    root solves the car's own characteristic equation in SI units."""
    path = VEHICLES / "hardening.toml"
    car = _si(path)
    d = _json(capsys, ["stability", "roots", "--vehicle", str(path), "--b1", "0", "--b2", "0", "--json"])
    assert d["growth_rates_per_s"][0] == pytest.approx(-car.C1 / (2 * car.M), rel=1e-12)
    fd = math.sqrt(car.k1 / car.M - (car.C1 / (2 * car.M)) ** 2) / (2 * math.pi)
    assert abs(d["frequencies_hz"][0]) == pytest.approx(fd, rel=1e-12)
    out_csv = tmp_path / "roots.csv"
    d = _json(capsys, ["stability", "roots", "--vehicle", str(path), "--json", "--csv", str(out_csv)])
    assert d["delay_ms"] == pytest.approx(1000 * car.control["delay"], rel=1e-12)
    assert d["spectral_abscissa_per_s"] == pytest.approx(max(d["growth_rates_per_s"]))
    for g, f in zip(d["growth_rates_per_s"], d["frequencies_hz"]):
        s = g + 2j * math.pi * f
        assert abs(_characteristic(car, s)) < 1e-9 * (car.k1 + car.M * abs(s) ** 2)
    with open(out_csv) as fh:
        assert next(csv.reader(fh)) == ["re", "im", "residual", "growth_rate_per_s", "frequency_hz"]
    assert main(["stability", "roots", "--vehicle", str(path)]) == 0
    text = capsys.readouterr().out
    assert "1/s" in text and "Hz" in text and "delay 30 ms" in text


def test_hopf_points_in_hz_and_newtons_mark_the_car(capsys, tmp_path):
    """On a Hopf curve s = i 2π f is a root: with each point's frequency_hz, Kp_N_per_m, Kd_N_s_per_m and the file's
    delay the car's characteristic equation vanishes. The car's own controller is marked: its gains from the
    file, its delay in ms, stable (the hardening example car is: its rightmost root's real part is < 0)."""
    path = VEHICLES / "hardening.toml"
    car = _si(path)
    png = tmp_path / "hopf.png"
    d = _json(capsys, ["stability", "hopf", "--vehicle", str(path), "--json", "--png", str(png), "--grid", "21"])
    assert d["points"] and d["delay_ms"] == pytest.approx(1000 * car.control["delay"], rel=1e-12)
    for q in d["points"][:: max(1, len(d["points"]) // 40)]:
        c = dict(car.control, Kp=q["Kp_N_per_m"], Kd=q["Kd_N_s_per_m"])
        s = 2j * math.pi * q["frequency_hz"]
        scale = car.k1 + car.M * abs(s) ** 2 + abs(c["Kp"]) + abs(c["Kd"] * s)
        assert abs(_characteristic(SimpleNamespace(**vars(car) | {"control": c}), s)) < 1e-9 * scale
    own = d["vehicle"]
    assert own["Kp_N_per_m"] == car.control["Kp"] and own["Kd_N_s_per_m"] == car.control["Kd"]
    assert own["b1"] == pytest.approx(car.control["Kp"] / car.k1, rel=1e-12)
    assert own["b2"] == pytest.approx(car.control["Kd"] / math.sqrt(car.k1 * car.M), rel=1e-12)
    assert own["delay_ms"] == pytest.approx(30.0) and own["stable"] and own["spectral_abscissa_per_s"] < 0
    assert png.stat().st_size > 10_000
    assert main(["stability", "hopf", "--vehicle", str(path)]) == 0
    text = capsys.readouterr().out
    assert "Hz)" in text and "the car: Kp = 5000 N/m, Kd = 600 N s/m" in text and "delay 30 ms" in text


def test_chart_delay_in_ms_and_gains_in_newtons(capsys, tmp_path):
    """The chart's delay in ms; its figure's top and right axes read Kp = b1 k1 and Kd = b2 √(k1 M)."""
    import matplotlib

    matplotlib.use("Agg")
    from qcar.figures import fig_stability

    path = VEHICLES / "softening.toml"
    car = _si(path)
    drawn = []
    real = fig_stability.draw_charts
    with pytest.MonkeyPatch.context() as mp:      # keep the figure the command draws, to read its axes
        mp.setattr(fig_stability, "draw_charts", lambda *a, **kw: drawn.append(real(*a, **kw)) or drawn[-1])
        d = _json(capsys, ["stability", "chart", "--vehicle", str(path), "--grid", "11", "--spectral-grid", "0",
                           "--json", "--png", str(tmp_path / "chart.png")])
    assert d["charts"][0]["delay_ms"] == pytest.approx(1000 * car.control["delay"], rel=1e-12)
    ax = drawn[0].axes[0]
    top, right = ax.child_axes                     # the secondary axes span the gains' range in N/m and N s/m
    assert "Kp (N/m" in top.get_xlabel() and "Kd (N s/m" in right.get_ylabel()
    assert top.get_xlim() == pytest.approx([b1 * car.k1 for b1 in ax.get_xlim()], rel=1e-12)
    assert right.get_ylim() == pytest.approx([b2 * math.sqrt(car.k1 * car.M) for b2 in ax.get_ylim()], rel=1e-12)


# ------------------------------------------------------------------ the basin's legend

def test_basin_legend_names_each_colour():
    """The legend's patches are the colours the image gives safe and escaped cells, and name the radius."""
    from matplotlib.image import AxesImage

    from qcar import basins
    from qcar.figures.fig_basins import draw_basin

    n = 32
    safe = np.add.outer(np.arange(n), np.arange(n)) < n      # a triangle of safe states
    res = SimpleNamespace(safe=safe, window=(-1.0, 1.0, -1.0, 1.0), escape=0.75, periods=5.0)
    fig = draw_basin(res, basins.basin_measures(safe))
    ax = fig.axes[0]
    im = next(a for a in ax.get_children() if isinstance(a, AxesImage))
    legend = ax.get_legend()
    names = [t.get_text() for t in legend.get_texts()]
    assert names[0].startswith("safe: |y1| ≤ 0.75 for 5 forcing periods") and names[1].startswith("escaped")
    shown = im.to_rgba(np.asarray(im.get_array()))        # the colour each cell is drawn in
    for patch, cell in zip(legend.get_patches(), (safe, ~safe)):
        colour = patch.get_facecolor()
        assert np.allclose(shown[cell], colour), names


# ------------------------------------------------------------------ basin-dimension: entropy and k outcomes

def _entropy(p):
    p = np.asarray(p, float)
    p = p[p > 0]
    return float(-(p * np.log(p)).sum())


def test_basin_dimension_three_outcomes_has_the_closed_form_entropy(tmp_path, capsys):
    """Labels (i + j) mod 3: every 5 × 5 box holds 8, 9 and 8 pixels of the three outcomes (the sums i + j of a box
    fall 1, 2, 3, 4, 5, 4, 3, 2, 1 times on 0..8), so S_b = S_bb = H(8/25, 9/25, 8/25) > log 2: the sufficient test
    of a fractal boundary fires."""
    i, j = np.mgrid[:30, :30]
    npy = tmp_path / "three.npy"
    np.save(npy, ((i + j) % 3).astype(np.int8))
    d = _json(capsys, ["basin-dimension", "--npy", str(npy), "--json"])
    s = _entropy([8 / 25, 9 / 25, 8 / 25])
    be = d["basin_entropy"]
    assert be["S_b"] == pytest.approx(s, rel=1e-12) and be["S_bb"] == pytest.approx(s, rel=1e-12)
    assert be["outcomes"] == 3 and be["log2_exceeded"] and be["box_pixels"] == 5
    assert d["outcomes"] == 3 and d["labels"] == [0, 1, 2]
    assert [b["fraction"] for b in d["basins"]] == pytest.approx([1 / 3] * 3)


def test_basin_dimension_three_stripes(tmp_path, capsys):
    """Three outcomes in vertical stripes from columns 12 and 23 of 30: two of the six box columns are cut, each at
    2 of 5 pixels, so S_bb = H(2/5) < log 2 and S_b = (2/6) H(2/5); the fractions are 12/30, 11/30 and 7/30."""
    lab = np.zeros((30, 30), dtype=np.int64)
    lab[:, 12:] = 1
    lab[:, 23:] = 2
    npy = tmp_path / "stripes.npy"
    np.save(npy, lab)
    d = _json(capsys, ["basin-dimension", "--npy", str(npy), "--json"])
    h = _entropy([0.4, 0.6])
    be = d["basin_entropy"]
    assert be["S_bb"] == pytest.approx(h, rel=1e-12) and be["S_b"] == pytest.approx(h / 3, rel=1e-12)
    assert not be["log2_exceeded"] and be["boundary_boxes"] == 2 * 6
    assert [b["fraction"] for b in d["basins"]] == pytest.approx([12 / 30, 11 / 30, 7 / 30])
    assert main(["basin-dimension", "--npy", str(npy)]) == 0
    text = capsys.readouterr().out
    assert text.startswith("3 outcomes on a 30 x 30 grid") and "sufficient test does not fire" in text


def test_basin_dimension_of_a_boolean_basin_keeps_its_keys_and_adds_the_entropy(tmp_path, capsys):
    """A straight boundary 2 pixels into a column of 5 × 5 boxes: S_bb = H(2/5) exactly (two outcomes)."""
    safe = np.zeros((40, 40), dtype=bool)
    safe[:, 17:] = True
    npy = tmp_path / "safe.npy"
    np.save(npy, safe)
    d = _json(capsys, ["basin-dimension", "--npy", str(npy), "--json"])
    for key in ("safe_fraction", "dimension_safe_set", "dimension_boundary", "uncertainty_exponent", "grid"):
        assert key in d
    assert d["basin_entropy"]["S_bb"] == pytest.approx(_entropy([0.4, 0.6]), rel=1e-12)
    assert d["basin_entropy"]["outcomes"] == 2


def test_basin_dimension_refuses_fractional_labels(tmp_path, capsys):
    npy = tmp_path / "f.npy"
    np.save(npy, np.full((16, 16), 1.5))
    assert main(["basin-dimension", "--npy", str(npy)]) == 2
    assert "integer outcome labels" in capsys.readouterr().err
