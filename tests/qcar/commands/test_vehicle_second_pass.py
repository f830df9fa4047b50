"""Issue 20, second pass with the engineer's own cars: each point as the invocation that failed.

* point 1: ``qcar figures --vehicle`` with the docs' example cars (positive damping: no self-excited cycle);
* point 2: the report's resonance headline is the exact orbits' peak, inside a range widened to contain it;
* point 4: ``qcar basin --vehicle`` judges the car by the report's window and escape radius;
* point 6: the Melnikov threshold and ``qcar resonance primary`` carry the resonance's validity warning;
* point 7 and unit sanity: ``delay = 40`` (seconds, meant ms) warned about, refused fast in the car's units;
* point 8: no carriage returns on stderr when it is not a terminal.
"""

import json
import math
import time
from pathlib import Path

import pytest

from qcar.cli import main

VEHICLES = Path(__file__).resolve().parents[3] / "examples" / "vehicles"


@pytest.fixture(autouse=True)
def _default_limits(monkeypatch):
    """The limits of qcar.limits as shipped: an earlier in-process test may have configured others."""
    from qcar import limits

    monkeypatch.setattr(limits, "_OVERRIDE", {})


def _with_delay(tmp_path, delay: str) -> Path:
    """The hardening example car with its delay line replaced (what a user edits by hand)."""
    lines = [f"delay = {delay}" if ln.startswith("delay") else ln
             for ln in (VEHICLES / "hardening.toml").read_text().splitlines()]
    path = tmp_path / "car.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


# ------------------------------------------------------------------ point 1: the Hopf checks of any car

@pytest.mark.parametrize("car", ["hardening", "softening"])
def test_figures_of_the_hopf_checks_run_for_the_example_cars(car, tmp_path, capsys, monkeypatch):
    """fig3_hopf is the figure that calls hopf_validation; it crashed (math domain error) for both cars.
    The Fig. 3 charts under it are drawn at a coarse grid here (their resolution is not what is tested)."""
    from qcar.studies import stability

    monkeypatch.setattr(stability, "chart_resolution", lambda full: (41, 0))
    out = tmp_path / "figs"
    assert main(["figures", "--vehicle", str(VEHICLES / f"{car}.toml"), "--only", "fig3_hopf", "--out",
                 str(out)]) == 0
    assert (out / "fig3_hopf.png").stat().st_size > 10_000


@pytest.mark.parametrize("car", ["hardening", "softening"])
def test_the_report_says_what_holds_for_a_car_with_positive_damping(car):
    """Both example cars have α, β > 0: no self-excited cycle, and the report says so and why; the Rayleigh
    cycle of their β is checked at negative α instead, by simulation."""
    from qcar.reports import chaos as report
    from qcar.studies import chaos, using
    from qcar.vehicle import load

    with using(load(VEHICLES / f"{car}.toml").model()):
        text = report._hopf_part(False)[0]
        val = chaos.hopf_validation()
    alpha, predicted, simulated, reason = val.rayleigh[-1]
    assert alpha > 0 and math.isnan(predicted) and math.isnan(simulated) and "> 0" in reason
    assert "this car has no self-excited cycle" in text and "self-excited cycle of amplitude" not in text
    assert all(row[3] == "" and math.isfinite(row[2]) for row in val.rayleigh[:-1])
    for check in (val.supercritical, val.subcritical):
        assert bool(check["reason"]) != bool(check["rows"])   # either it ran or it says why not
        if check["reason"]:
            assert f"does not apply to this car: {check['reason']}" in text


@pytest.mark.parametrize("car", ["hardening", "softening"])
@pytest.mark.parametrize("alpha", [-0.004, -0.01])
def test_the_rayleigh_cycle_from_the_generated_formula(car, alpha):
    """Without feedback Eq. (5) is ÿ + αẏ + βẏ³ + y + λy³ = 0: for α < 0 < β its cycle has the van der
    Pol/Rayleigh amplitude √(−4α/(3β)) (averaging: α + (3/4)βr² = 0), which generated.hopf.cycle gives at
    the Hopf point α = 0, ω = 1; and the DDE, started inside it, settles there."""
    from qcar import hopf
    from qcar.vehicle import load

    m = load(VEHICLES / f"{car}.toml").model().replace(alpha=alpha, b1=0.0, b2=0.0, tau=0.0, F0=0.0)
    r, c = hopf.no_feedback_cycle(m)
    assert r == pytest.approx(math.sqrt(-4 * alpha / (3 * m.beta)), rel=1e-12)
    assert c == pytest.approx(-3 * m.beta / 8, rel=1e-12)        # < 0: the cycle is stable
    amp, esc = hopf.simulated_amplitude(m, [0.5 * r], 3000.0, 50.0)
    # first order: the cubic spring shifts the frequency by (3/8)λr² and the cubic damping acts on the
    # velocity amplitude rω, so the settled amplitude differs by about that much (measured 1.4 % for the
    # hardening car, λ = 20, at α = −0.004; 0.5 % for the softening one), plus O(α)
    assert not esc[0] and abs(amp[0] / r - 1) < 3 / 8 * abs(m.lam) * r**2 + 5e-3


def test_no_cycle_where_damping_and_cubic_damping_have_one_sign():
    from qcar import hopf
    from qcar.model import Model

    assert math.isnan(hopf.no_feedback_cycle(Model(alpha=0.3, beta=1.0))[0])    # positive damping: at rest
    assert math.isnan(hopf.no_feedback_cycle(Model(alpha=-0.3, beta=-1.0))[0])  # negative: grows
    r, c = hopf.no_feedback_cycle(Model(alpha=0.03, beta=-1.0))                   # an unstable cycle
    assert r == pytest.approx(math.sqrt(0.04), rel=1e-12) and c > 0
    assert math.isnan(hopf.no_feedback_cycle(Model(alpha=-0.3, beta=0.0))[0])   # c = 0: undecided


# ------------------------------------------------------------------ point 4: basin --vehicle is the report's basin

def test_basin_of_a_vehicle_is_the_reports_basin(tmp_path, capsys):
    car = str(VEHICLES / "hardening.toml")
    assert main(["report", "--vehicle", car, "--out", str(tmp_path / "r"), "--grid", "16", "--periods", "3",
                 "--json"]) == 0
    report = json.loads(capsys.readouterr().out)["basin"]
    assert main(["basin", "--vehicle", car, "--grid", "16", "--periods", "3", "--json"]) == 0
    basin = json.loads(capsys.readouterr().out)
    assert basin["safe_fraction"] == report["safe_fraction"]
    assert basin["escape"] == report["escape_m"] and basin["escape_rule"] == report["escape_rule"]
    r = report["escape_m"]
    assert basin["window"] == [-r, r, -r, r] and basin["escape_mm"] == pytest.approx(1000 * r)
    assert basin["window_y1_mm"] == pytest.approx([-1000 * r, 1000 * r])
    assert main(["basin", "--vehicle", car, "--grid", "16", "--periods", "3"]) == 0
    text = capsys.readouterr().out
    assert f"({1000 * r:.4g} mm)" in text and "mm/s (the car's units)" in text and "model units" in text


def test_basin_of_a_vehicle_takes_its_travel(tmp_path, capsys):
    path = tmp_path / "car.toml"
    path.write_text((VEHICLES / "hardening.toml").read_text() + "[limits]\ntravel = 0.08\n")
    assert main(["basin", "--vehicle", str(path), "--grid", "12", "--periods", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["escape"] == 0.08 and out["window"] == [-0.08, 0.08, -0.08, 0.08] and "travel" in out["escape_rule"]


# ------------------------------------------------------------------ point 7 and unit sanity

def test_params_warns_about_a_delay_in_seconds(tmp_path, capsys):
    assert main(["params", "--vehicle", str(_with_delay(tmp_path, "40"))]) == 0
    warnings = [ln for ln in capsys.readouterr().err.splitlines() if "warning" in ln]
    assert len(warnings) == 1
    assert "delay = 40 s" in warnings[0] and "natural period 0.795 s" in warnings[0] and "40 ms" in warnings[0]


def test_params_of_a_plausible_car_warns_about_nothing(capsys):
    assert main(["params", "--vehicle", str(VEHICLES / "hardening.toml")]) == 0
    assert "warning" not in capsys.readouterr().err


def test_a_params_option_overriding_the_slip_is_not_warned_about(tmp_path, capsys):
    assert main(["params", "--vehicle", str(_with_delay(tmp_path, "40")), "--delay", "0.04"]) == 0
    assert "warning" not in capsys.readouterr().err


def test_report_with_a_delay_in_seconds_is_refused_fast_in_the_cars_units(tmp_path, capsys):
    out = tmp_path / "out"
    start = time.perf_counter()
    code = main(["report", "--vehicle", str(_with_delay(tmp_path, "40")), "--out", str(out)])
    seconds = time.perf_counter() - start
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and seconds < 5 and not out.exists()
    assert len(err) == 2 and err[0].startswith("warning:") and "delay = 40 s" in err[1] and "40 ms" in err[1]
    assert "tau" not in err[1] and "b1" not in err[1]


def test_a_root_finder_failure_in_the_report_names_the_cars_controller(monkeypatch):
    """The spectral roots failing (forced here by a node limit of 24) are said with Kp, Kd, delay, not b1, τ."""
    from qcar.errors import InputError
    from qcar.stability import roots
    from qcar.studies.vehicle import study
    from qcar.vehicle import load

    monkeypatch.setattr(roots, "_MAX_NODES", 24)
    with pytest.raises(InputError) as info:
        study(load(VEHICLES / "hardening.toml"), grid=8, periods=1)
    msg = str(info.value)
    assert "Kp = 5000 N/m" in msg and "Kd = 600 N·s/m" in msg and "delay = 30 ms" in msg
    assert "tau" not in msg and "b1=" not in msg and "own gains" in msg


@pytest.mark.parametrize("key, value, words", [
    ("M", "0.4", ("M = 0.4 kg", "0.4 t")),
    ("M", "400000.0", ("M = 400000 kg", "400000 g")),
    ("k1", "2.5e9", ("natural frequency", "Hz", "N/m")),
])
def test_unit_slips_of_mass_and_stiffness(key, value, words):
    import tomllib

    from qcar.vehicle import parse, unit_slips

    data = tomllib.loads((VEHICLES / "hardening.toml").read_text())
    data["vehicle"][key] = float(value)
    del data["control"]     # its 30 ms delay is longer than a 100 Hz car's period: a second warning
    slips = unit_slips(parse(data))
    assert len(slips) == 1 and all(w in slips[0] for w in words), slips


# ------------------------------------------------------------------ point 8: progress bars in log files

def test_no_carriage_returns_when_stderr_is_a_pipe(qcar_cli, tmp_path):
    """qcar basin draws a progress bar; with stderr to a pipe (a log file) it writes none of its redraws."""
    r = qcar_cli("basin", "--grid", "12", "--periods", "1", "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "\r" not in r.stderr


def test_a_progress_bar_is_drawn_on_a_terminal(monkeypatch):
    import io
    import sys

    from qcar.progress import progress_bar

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    monkeypatch.setattr(sys, "stderr", Terminal())
    bar = progress_bar(total=3, desc="t")
    drawn = not bar.disable          # (tqdm marks a closed bar disabled)
    bar.update(3)
    bar.close()
    assert drawn and "\r" in sys.stderr.getvalue()
    monkeypatch.setattr(sys, "stderr", io.StringIO())
    assert progress_bar(total=3).disable


# ------------------------------------------------------------------ point 6: validity warnings wherever printed

ENGINEERS_CAR = """[vehicle]
M = 300.0
k1 = 20000.0
k2 = -2000000.0
C1 = 1200.0
C2 = 50.0
[road]
A = 0.01
f0 = 1.5
[control]
Kp = 3000.0
Kd = 100.0
delay = 0.03
sign = -1
"""
"""The engineer's softening car of issue 20: α = C1/√(k1 M) = 0.49, far from small."""


def test_first_order_results_carry_the_same_validity_warning(tmp_path, capsys):
    """α = 0.49: the Melnikov threshold (first order in damping, feedback and forcing) came with no warning where
    the resonance did, and ``qcar resonance primary --vehicle`` warned nowhere. Both now say which scaled
    coefficient is not small, by one rule (qcar.studies.vehicle.first_order_validity)."""
    from qcar.studies import vehicle as study
    from qcar.vehicle import load

    path = tmp_path / "car.toml"
    path.write_text(ENGINEERS_CAR)
    car = load(path)
    alpha = 1200.0 / math.sqrt(20000.0 * 300.0)
    assert car.model().alpha == pytest.approx(alpha)
    mel = study._melnikov_part(car, car.model())
    assert mel["applicable"] and not mel["first_order_valid"]
    assert mel["largest_coefficient"][1] >= alpha * (1 - 1e-12) and alpha > study.SMALL
    code = main(["resonance", "primary", "--vehicle", str(path), "--sigma", "0", "--F0", "0.05", "--json"])
    res = capsys.readouterr()
    assert code == 0 and json.loads(res.out)["points"]
    assert "warning: first-order multiple scales is outside its range" in res.err and "scaled coefficient" in res.err
    assert len(res.err.strip().splitlines()) == 1
    code = main(["melnikov", "threshold", "--vehicle", str(path), "--json"])
    res = capsys.readouterr()
    assert code == 0 and json.loads(res.out)["F0c"] > 0
    assert "warning: the Melnikov threshold is first order" in res.err and len(res.err.strip().splitlines()) == 1
    # a car whose coefficients are small is not warned about
    small = ENGINEERS_CAR.replace("C1 = 1200.0", "C1 = 120.0").replace("C2 = 50.0", "C2 = 0.5")
    path.write_text(small)
    code = main(["resonance", "primary", "--vehicle", str(path), "--sigma", "0", "--F0", "0.001", "--b1", "0",
                 "--b2", "0", "--json"])
    res = capsys.readouterr()
    assert code == 0 and "warning" not in res.err
    assert main(["melnikov", "threshold", "--alpha", "0.01", "--beta", "0.01", "--b1", "0.05", "--b2", "0.05",
                 "--lam", "-1", "--json"]) == 0 and "warning" not in capsys.readouterr().err


# ------------------------------------------------------------------ point 2: the headline is the curve to trust

def test_the_resonance_headline_is_the_exact_peak_inside_its_range(tmp_path, capsys):
    """The engineer's hardening car with a 50 mm road: the first range (0.4-1.6 times the natural frequency) ended
    at 2.08 Hz with both curves still rising, and the headline was multiple scales' value at that edge. The range
    is now widened where the stable peak sits at its end; the exact orbits' peak (a fold of the hardening branch)
    lies inside it and leads the headline, and multiple scales, which keeps rising with F0 = A Ω², says so."""
    car = ENGINEERS_CAR.replace("k2 = -2000000.0", "k2 = 2000000.0").replace("A = 0.01", "A = 0.05")
    path = tmp_path / "car.toml"
    path.write_text(car)
    out = tmp_path / "rep"
    assert main(["report", "--vehicle", str(path), "--out", str(out), "--grid", "16", "--periods", "3",
                 "--json"]) == 0
    data = json.loads(capsys.readouterr().out)["resonance"]
    lo, hi = data["frequency_range_hz"]
    natural = math.sqrt(20000.0 / 300.0) / (2 * math.pi)
    assert hi > 1.6 * natural                                      # widened past the first range's end
    assert not data["exact_peak_at_range_end"] and lo < data["exact_peak_frequency_hz"] < hi
    assert any(b["kind"] == "fold" for b in data["exact_bifurcations"])   # the peak is the hardening branch's fold
    assert data["peak_at_range_end"]                                # first order keeps rising, and says so
    head = next(ln for ln in (out / "report.md").read_text().splitlines() if ln.startswith("- **Primary resonance"))
    assert head.startswith("- **Primary resonance**: the periodic orbits of Eq. (5) itself peak at")
    assert "its curve still rises there" in head


# ------------------------------------------------------------------ point 3: a statically unstable car

def test_a_statically_unstable_car_is_described_about_its_offset(tmp_path, capsys):
    """Kp = 30 kN/m with sign +1 on the hardening car: y = 0 is unstable (a real root), the body sits near +69 mm
    and oscillates about it. The report now finds the offset equilibria from the field (y*² = (Kp/k1 − 1)/(k2/k1)
    for this spring, computed here from the file's values), states them and their stability, and describes the
    simulated response as an oscillation about the offset, the travel used against a 100 mm limit."""
    car = (ENGINEERS_CAR.replace("k2 = -2000000.0", "k2 = 2000000.0").replace("Kp = 3000.0", "Kp = 30000.0")
           .replace("sign = -1", "sign = 1")) + "[limits]\ntravel = 0.1\n"
    path = tmp_path / "car.toml"
    path.write_text(car)
    out = tmp_path / "rep"
    assert main(["report", "--vehicle", str(path), "--out", str(out), "--grid", "16", "--periods", "3",
                 "--f-range", "1.0", "2.5", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    y_star = 1e3 * math.sqrt((30000.0 / 20000.0 - 1) / (2e6 / 20000.0))
    eq = data["equilibrium"]
    assert not eq["origin_stable"] and eq["stable"] and eq["offset_mm"] == pytest.approx(y_star, rel=1e-9)
    assert sorted(eq["equilibria_mm"]) == pytest.approx([-y_star, 0.0, y_star], abs=1e-6)
    sim = data["simulation"]
    # the body oscillates about the offset, not about 0: the centre of its swing lies within its half-range of y*
    assert abs(1e3 * sim["steady_offset_m"] - y_star) < 1e3 * sim["steady_half_range_m"]
    assert sim["steady_min_m"] > 0
    assert data["resonance"]["frequency_range_hz"] == pytest.approx([1.0, 2.5])       # --f-range taken as given
    tr = data["travel"]
    swing = 1e3 * sim["steady_max_m"]
    assert tr["limit_m"] == 0.1 and not tr["exceeded"] and tr["fraction_used"] == pytest.approx(swing / 100, rel=0.05)
    assert any("static offset" in w for w in data["warnings"])
    text = (out / "report.md").read_text()
    assert "- **On real roads**: On an ISO 8608 class D road" in text and set(data["road"]["classes"]) == set("ABCD")
    assert "- **Rest position**" in text and f"+{y_star:.3g} mm" in text and "settles about an offset of" in text
    # a reversed range is refused before anything is written
    assert main(["report", "--vehicle", str(path), "--out", str(tmp_path / "no"), "--f-range", "2", "1"]) == 2
    assert not (tmp_path / "no").exists() and "--f-range" in capsys.readouterr().err


# ------------------------------------------------------------------ the chaos threshold as a curve

def test_the_melnikov_threshold_curve_follows_its_frequency_law(tmp_path, capsys):
    """The softening car's threshold against road frequency: F0c ∝ sinh(πΩ/√2)/Ω at fixed damping, feedback and
    delay (the Melnikov integral's forcing part; its constant part does not depend on Ω), so A_c = F0c/Ω² times
    Ω³/sinh(πΩ/√2) is one number along the curve, and at the road's own frequency it is the report's A_c."""
    path = tmp_path / "car.toml"
    path.write_text(ENGINEERS_CAR)
    out = tmp_path / "rep"
    assert main(["report", "--vehicle", str(path), "--out", str(out), "--grid", "16", "--periods", "3",
                 "--json"]) == 0
    mel = json.loads(capsys.readouterr().out)["melnikov"]
    curve = mel["threshold_curve"]
    omega = math.sqrt(20000.0 / 300.0)
    assert len(curve) > 20
    inv = []
    for p in curve:
        Om = 2 * math.pi * p["frequency_hz"] / omega
        inv.append(p["road_amplitude_m"] * Om**3 / math.sinh(math.pi * Om / math.sqrt(2)))
    assert max(inv) == pytest.approx(min(inv), rel=1e-9)
    Om = 2 * math.pi * 1.5 / omega
    assert inv[0] * math.sinh(math.pi * Om / math.sqrt(2)) / Om**3 == pytest.approx(mel["road_amplitude_m"], rel=1e-9)
    assert (out / "melnikov_threshold.png").stat().st_size > 0
    # beside it, real roads at that frequency: each ISO 8608 class has 4 times the spectral density of the one
    # before, so twice its amplitude in any band
    amps = curve[10]["road_class_amplitudes_m"]
    assert list(amps) == ["A", "B", "C", "D"]
    assert [amps[b] / amps[a] for a, b in zip("ABC", "BCD")] == pytest.approx([2.0, 2.0, 2.0], rel=1e-12)
    # a hardening car has no threshold to draw
    path.write_text(ENGINEERS_CAR.replace("k2 = -2000000.0", "k2 = 2000000.0"))
    assert main(["report", "--vehicle", str(path), "--out", str(tmp_path / "h"), "--grid", "16", "--periods", "3",
                 "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["melnikov"]["threshold_curve"] == []


# ------------------------------------------------------------------ point 5: figures about the car

def _titles(monkeypatch):
    """Every figure saved, as (file name, its titles and texts): save_figure wrapped."""
    import qcar.figures as figs

    seen = []
    real = figs.save_figure

    def spy(fig, path, *a, **k):
        texts = [ax.get_title() for ax in fig.axes] + [fig._suptitle.get_text() if fig._suptitle else ""]
        out = real(fig, path, *a, **k)
        seen.append((Path(path).name, " ".join(texts), " ".join(t.get_text() for t in fig.texts)))
        return out

    monkeypatch.setattr(figs, "save_figure", spy)
    return seen


def test_figures_of_a_vehicle_are_about_the_car(tmp_path, capsys, monkeypatch):
    """``qcar figures --vehicle`` kept the paper's forcings and windows (an empty Fig. 7 frame for a softening car,
    a Fig. 13 title of the paper's coefficients) and refused a hardening car outright. It now draws the car's own
    figures (its gains, delay, road input, window, travel: the report's), each titled with the car's file; a paper
    figure asked for with --only that cannot apply (Fig. 7 needs saddles) is skipped with its reason, the rest
    drawn."""
    from qcar.studies import stability

    monkeypatch.setattr(stability, "chart_resolution", lambda full: (41, 0))
    seen = _titles(monkeypatch)
    out = tmp_path / "figs"
    assert main(["figures", "--vehicle", str(VEHICLES / "hardening.toml"), "--out", str(out), "--json"]) == 0
    res = capsys.readouterr()
    files = [Path(f).name for f in json.loads(res.out)["files"]]
    assert {"stability_chart.png", "primary_resonance.png", "safe_basin.png", "road_response.png",
            "delay_margin.png", "roots.png"} <= set(files)
    assert "threshold: not drawn (lam = " in res.err                 # a hardening spring: no Melnikov threshold
    for name, titles, footer in seen:
        assert "hardening.toml" in titles, name                     # each names the car ...
        assert "not the paper's vehicle" not in footer, name        # ... and none is a paper figure re-labelled
    # a paper figure that needs saddles is skipped alone, naming itself; the car's chart beside it is drawn
    out2 = tmp_path / "figs2"
    assert main(["figures", "--vehicle", str(VEHICLES / "hardening.toml"), "--only", "fig7", "chart",
                 "--out", str(out2)]) == 0
    err = capsys.readouterr().err
    assert "fig7: not drawn for" in err and "saddles" in err and (out2 / "stability_chart.png").exists()
    # nothing that applies: one sentence, exit 2, no directory
    assert main(["figures", "--vehicle", str(VEHICLES / "hardening.toml"), "--only", "fig7",
                 "--out", str(tmp_path / "none")]) == 2
    assert not (tmp_path / "none").exists()


@pytest.mark.parametrize("extra", [[], ["--vehicle", str(VEHICLES / "hardening.toml")]])
def test_figures_are_costed_before_any_is_drawn(tmp_path, capsys, extra):
    """``qcar figures`` ran 19 s under a 0.001-minute limit: the paper's figures are now costed by the reproduce
    table and the car's by the study's parts, and a request over the limit is refused at once, nothing written."""
    start = time.perf_counter()
    assert main(["figures", *extra, "--out", str(tmp_path / "f"), "--max-minutes", "0.001"]) == 2
    assert time.perf_counter() - start < 5 and not (tmp_path / "f").exists()
    assert "more than the limit of 0.001 minutes" in capsys.readouterr().err


def test_resonance_and_melnikov_speak_the_cars_units(tmp_path, capsys):
    """Point 8: ``resonance primary --vehicle`` printed σ and r only. Each point now carries its forcing frequency
    in Hz (Ω = 1 + σ times ω_n/2π, ω_n = √(k1/M) from the file), r in mm and the road amplitude F0/Ω² it stands
    for; ``melnikov threshold --vehicle`` gives the threshold as a road amplitude at the road's frequency."""
    path = tmp_path / "car.toml"
    path.write_text(ENGINEERS_CAR)
    assert main(["resonance", "primary", "--vehicle", str(path), "--sigma-range", "-0.2", "0.2", "3", "--json"]) == 0
    pts = json.loads(capsys.readouterr().out)["points"]
    wn = math.sqrt(20000.0 / 300.0)
    F0 = 0.01 * (2 * math.pi * 1.5 / wn) ** 2                    # A Ω0² / ω_n², the file's road as the model's F0
    for q in pts:
        om = 1 + q["sigma"]
        assert q["frequency_hz"] == pytest.approx(om * wn / (2 * math.pi), rel=1e-12)
        assert q["amplitude_mm"] == pytest.approx(1e3 * q["r"], rel=1e-12)
        assert q["road_amplitude_mm"] == pytest.approx(1e3 * F0 / om**2, rel=1e-9)
    assert main(["melnikov", "threshold", "--vehicle", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["frequency_hz"] == pytest.approx(1.5, rel=1e-12)
    assert out["road_amplitude_m"] == pytest.approx(out["F0c"] / (2 * math.pi * 1.5 / wn) ** 2, rel=1e-12)


def test_the_delay_sweep_and_the_hopf_cycles_speak_the_cars_units(tmp_path, capsys):
    """``resonance sweep --vehicle`` in ms and mm; ``stability cycles --vehicle`` with the controller's gains
    (Kp = b1 k1, Kd = b2 √(k1 M)), the period in s and the amplitude in mm, from the file's own numbers."""
    car = ENGINEERS_CAR.replace("k2 = -2000000.0", "k2 = 2000000.0")
    path = tmp_path / "car.toml"
    path.write_text(car)
    wn = math.sqrt(20000.0 / 300.0)
    assert main(["resonance", "sweep", "primary", "--vehicle", str(path), "--sigma", "0", "--tau-max", "1",
                 "--tau-count", "3", "--json"]) == 0
    for q in json.loads(capsys.readouterr().out)["rows"]:
        assert q["delay_ms"] == pytest.approx(1000 * q["tau"] / wn, rel=1e-12)
        assert q["amplitude_mm"] == pytest.approx(1000 * q["r"], rel=1e-12)
    assert main(["stability", "cycles", "--vehicle", str(path), "--b2", "-0.362654054033762", "--vary", "b1",
                 "--range", "0.4", "0.8", "--points", "10", "--json"]) == 0
    p = json.loads(capsys.readouterr().out)["points"][1]
    assert p["Kp_N_per_m"] == pytest.approx(p["b1"] * 20000.0, rel=1e-12)
    assert p["Kd_N_s_per_m"] == pytest.approx(p["b2"] * math.sqrt(20000.0 * 300.0), rel=1e-12)
    assert p["period_s"] == pytest.approx(p["period"] / wn, rel=1e-12)
    assert p["amplitude_mm"] == pytest.approx(1000 * p["amplitude"], rel=1e-12)
