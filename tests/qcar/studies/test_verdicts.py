"""The verdicts the reports used to decide, now stated by the studies (issue 21 item 6), on hand-made cases whose
answer is known: sequences that are or are not monotone, onsets in a known order, a loop of known area."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from qcar import paper
from qcar.studies import basins as sb
from qcar.studies import chaos as sc
from qcar.studies import compare as scmp
from qcar.studies import melnikov as sm
from qcar.studies import model as smod
from qcar.studies import orbits as so
from qcar.studies import resonance as sr
from qcar.studies import stability as sst
from qcar.studies import vehicle as sv


# ---------------------------------------------------------------- monotone or not

@pytest.mark.parametrize("values, expected", [([3.0, 2.0, 1.0], True), ([3.0, 3.0, 1.0], False),
                                              ([1.0, 2.0], False), ([2.0, 1.0, 1.5], False), ([5.0], True),
                                              ([], True)])
def test_basins_decreasing(values, expected):
    assert sb.decreasing(values) is expected


@pytest.mark.parametrize("values, expected", [([2.0, 1.0, 0.5], True), ([2.0, math.nan, 0.5], False),
                                              ([1.0, 1.0], False), ([1.0, 2.0], False)])
def test_resonance_decreasing_needs_every_value_finite(values, expected):
    assert sr.decreasing(values) is expected


def test_peak_rises_only_up_to_the_claimed_delay():
    peaks = [(0.01, 0.1, 0.0), (0.1, 0.2, 0.0), (0.4, 0.3, 0.0), (0.6, 0.05, 0.0)]
    assert sr.peak_rises(peaks)                        # the fall at τ = 0.6 lies beyond the claim
    assert not sr.peak_rises(peaks, up_to=0.6)
    assert not sr.peak_rises([(0.01, 0.3, 0.0), (0.4, 0.2, 0.0)])


def test_optimum_inside_and_at_the_edge():
    edge = sr.TAU_RANGES["fig15"][0]
    at_edge = {0.425: {"tau_min": edge}, 0.03: {"tau_min": edge + 1e-12}}
    assert sr.optimum_at_edge(at_edge, edge) and sr.optimum_inside(at_edge, window=(0.0, 0.4))
    later = {0.425: {"tau_min": 0.3}, 0.03: {"tau_min": 0.7}}
    assert not sr.optimum_at_edge(later, edge) and not sr.optimum_inside(later, window=(0.0, 0.4))
    assert not sr.optimum_inside({0.1: {"tau_min": 0.0}}, window=(0.0, 0.4))   # the window is open at 0


def test_forcing_trend_reads_each_group_in_order(monkeypatch):
    """qcar's safe-set dimension made to fall along the τ = 0.1 panels and not along the τ = 0.4 ones."""
    dims = {"8a": 1.9, "8b": 1.8, "9a": 1.7, "9b": 1.6, "10a": 1.6, "10b": 1.7, "11a": 1.5, "11b": 1.4}
    monkeypatch.setattr(sb, "panel_measures",
                        lambda grid: {p: {"dimension_safe_set": {"value": v}} for p, v in dims.items()})
    t01, t04 = sb.forcing_trend(8)
    assert t01["qcar_decreasing"] and not t04["qcar_decreasing"]
    assert t01["qcar"] == [1.9, 1.8, 1.7, 1.6]
    for t in (t01, t04):   # the groups go up in F0, as the paper's trend is stated
        assert all(a < b for a, b in zip(t["F0"], t["F0"][1:]))
        assert t["printed_decreasing"] == all(a > b for a, b in zip(t["printed"], t["printed"][1:]))


# ---------------------------------------------------------------- Section 4: tables, shares, claims

def _t1(d1, d2, p1=0.5, p2=0.25, trunc=(True, False), rnd=(False, True)):
    return {"D1": d1, "D2": d2, "D1_printed": p1, "D2_printed": p2, "D1_truncated": trunc[0],
            "D2_truncated": trunc[1], "D1_rounded": rnd[0], "D2_rounded": rnd[1]}


def test_table1_verdict_and_summary():
    close, off = _t1(0.5004, 0.2502), _t1(0.5, 0.2525)
    assert sm.table1_reproduced(close) and not sm.table1_reproduced(off)
    s = sm.table1_summary([close, off])
    assert s["worst"] == pytest.approx(0.0025) and s["values"] == 4
    assert s["truncated"] == 2 and s["rounded"] == 2


def test_table1_rows_are_reproduced_within_a_digit():
    """The paper's Table 1 is reproduced to its third decimal (the report says so for every row)."""
    rows = sm.table1()
    assert all(sm.table1_reproduced(r) for r in rows)
    assert sm.table1_summary(rows)["values"] == 2 * len(paper.TABLE1)


def test_fig6_like_drops_the_case_without_feedback():
    rows = [{"b1": 0.0, "b2": 0.0, "decreasing": True, "in_window": True},
            {"b1": 0.3, "b2": 0.0, "decreasing": True, "in_window": True},
            {"b1": 0.0, "b2": 0.3, "decreasing": True, "in_window": False},
            {"b1": 0.3, "b2": 0.8, "decreasing": False, "in_window": True}]
    assert sm.fig6_like(rows) == [rows[1]]


def test_claim2_shares_count_by_the_sign_of_b1():
    """Four b1 by one b2: delay lowers F0c at b1 = −2, −1 under U = + and at b1 = 1 under U = −."""
    plus = np.array([[True], [True], [False], [False]])
    minus = np.array([[False], [False], [True], [False]])
    res = {"b1": np.array([-2.0, -1.0, 1.0, 2.0]),
           "cases": [{"formula": "re-derived", "feedback_sign": 1, "decreasing": plus},
                     {"formula": "re-derived", "feedback_sign": -1, "decreasing": minus}]}
    sh = sm.claim2_shares(res)
    assert sh == {"plus": 50.0, "minus": 25.0, "plus_b1_negative": 100.0, "plus_b1_positive": 0.0}


def test_the_origin_of_fig5_lies_where_its_threshold_says():
    o = sm.fig5_origin()
    assert o["area_ii"] == (o["F0c"] < paper.FIG5["F0"]) and o["F0"] == paper.FIG5["F0"]


def test_choices_exceed_the_printed_spread_only_above_it():
    level = max(v[4] for p, v in paper.BASIN_PANELS.items() if v[0] or v[1]) - min(
        v[4] for p, v in paper.BASIN_PANELS.items() if v[0] or v[1])
    assert sb.choices_exceed_printed({"D set": level + 0.01})
    assert not sb.choices_exceed_printed({"D set": level - 0.01})


def test_claim_fig12_holds_everywhere_only_when_state_feedback_keeps_more_at_every_delay(monkeypatch):
    """Safe fractions made up: state feedback keeps more at τ = 0.1 only."""
    keep = {0.1: (0.4, 0.2), 0.4: (0.1, 0.3)}

    def fake(b1, b2, tau, F0, grid, sign):
        return None, {"safe_fraction": keep[tau][0] if b1 else keep[tau][1]}

    monkeypatch.setattr(sb, "basin_at", fake)
    c = sb.claim_fig12(8, -1)
    assert c["held"] == [0.1] and not c["held_everywhere"]
    keep[0.4] = (0.5, 0.3)
    assert sb.claim_fig12(8, -1)["held_everywhere"]


# ---------------------------------------------------------------- the chaos section

def _row(F0, chaotic=0, lyap=(-0.1,), ci=((-0.12, -0.08),)):
    nan = math.nan
    return sc.ChaosRow(F0=F0, safe_fraction=nan, S_b=nan, S_bb=nan, log2_exceeded=False, entropy_exponent=nan,
                       entropy_exponent_ci=(nan, nan), outcomes=0, starts=1, late_escapes=0, lyapunov=lyap, ci=ci,
                       chaotic=chaotic, neutral=0)


def _case(rows, fine=(), fractal_onset=math.nan, safe=(0.9, 0.5, 0.005, 0.0), F0c=0.2):
    sweep = SimpleNamespace(F0=np.array([0.0, 0.1, 0.2, 0.3]), safe_fraction=np.array(safe),
                            fractal_onset=fractal_onset, F0c=F0c)
    return sc.ChaosCase(label="x", model=None, sweep=sweep, rows=tuple(rows), fine=tuple(fine), resolution={})


def test_chaotic_window_and_where_chaos_lies():
    case = _case([_row(0.0), _row(0.1)], fine=[_row(0.15, chaotic=1, lyap=(0.05,), ci=((0.03, 0.07),)),
                                                 _row(0.17, chaotic=1, lyap=(0.04,), ci=((0.02, 0.06),))])
    assert case.chaotic_window() == (0.15, 0.17)
    assert case.in_chaotic_window(0.16) and not case.in_chaotic_window(0.1)
    assert not case.chaos_outside_window and sc.chaos_confined([case])
    quiet = _case([_row(0.0)])
    assert not quiet.in_chaotic_window(0.0) and sc.chaos_confined([quiet, case])
    assert case.relative(0.1) == pytest.approx(0.5)


def test_a_cascade_accumulates_before_the_chaos_or_not():
    """p∞ ≈ p3 + (p3 − p2)/(δ − 1) from the last interval; the chaos is the cascade's end when p∞ ≤ its onset."""
    route = sc.RouteToChaos(cascades=((0.10, 0.12, 0.12 + 0.02 / sc.FEIGENBAUM),), ratios=((sc.FEIGENBAUM,),),
                            levels=2)
    p3 = 0.12 + 0.02 / sc.FEIGENBAUM
    assert route.accumulation == pytest.approx(p3 + (p3 - 0.12) / (sc.FEIGENBAUM - 1))
    chaotic = [_row(0.15, chaotic=1, lyap=(0.05,), ci=((0.03, 0.07),))]
    import dataclasses

    case = dataclasses.replace(_case([_row(0.0), _row(0.1)], fine=chaotic), resolution={"fine_step": 0.001},
                               route=route)
    assert case.cascade_before_chaos
    late = sc.RouteToChaos(cascades=((0.16, 0.17),), ratios=((),), levels=1)
    assert not dataclasses.replace(case, route=late).cascade_before_chaos
    assert math.isnan(sc.RouteToChaos(cascades=((0.1,),), ratios=((),), levels=1).accumulation)
    assert not dataclasses.replace(case, route=None).cascade_before_chaos


@pytest.mark.parametrize("onset, safe, gone", [(0.2, 0.005, True), (0.2, 0.02, False), (math.nan, 0.0, False)])
def test_a_fractal_onset_after_the_basin_is_gone(onset, safe, gone):
    case = _case([_row(0.0)], fractal_onset=onset, safe=(0.9, 0.5, safe, 0.0))
    assert case.fractal_after_basin_gone is gone


def test_the_largest_exponent_and_its_interval():
    r = _row(0.1, lyap=(-0.2, 0.3, 0.3, 0.1), ci=((-0.3, -0.1), (0.2, 0.4), (0.25, 0.35), (0.0, 0.2)))
    assert r.largest == (0.3, 0.2, 0.4)          # the first of two equal largest
    assert _row(0.1, lyap=(), ci=()).largest is None


def test_criticality_summary_counts_and_locates():
    curve = SimpleNamespace(points=np.array([[0.1, 0.2], [0.3, 0.4]]), located=np.array([False, True]))
    charts = [SimpleNamespace(counts=lambda: {"supercritical": 3, "subcritical": 1}, model=SimpleNamespace(tau=0.4),
                              curves=[curve]),
              SimpleNamespace(counts=lambda: {"supercritical": 0, "subcritical": 2}, model=SimpleNamespace(tau=1.2),
                              curves=[])]
    s = sc.criticality_summary(charts)
    assert (s["supercritical"], s["subcritical"], s["total"]) == (3, 3, 6)
    assert len(s["located"]) == 1 and s["located"][0][0] == 0.4 and list(s["located"][0][1]) == [0.3, 0.4]


def test_supercritical_ratio():
    v = sc.HopfValidation(rayleigh=(), supercritical={"rows": ((0.04, 0.2, 0.1), (0.02, 0.1, 0.11))},
                          subcritical={})
    assert v.supercritical_ratio == pytest.approx(1.1)
    assert math.isnan(sc.HopfValidation((), {"rows": ()}, {}).supercritical_ratio)


# ---------------------------------------------------------------- the orbit from rest against F0c and the basins

def _orbit_case(loss_F0, F0c, fold_F0=None, erosion=None, step=0.05):
    ev = [so.Event("symmetry-breaking", loss_F0, 1.0, 1.0, "symmetric")]
    if fold_F0 is not None:
        ev.append(so.Event("fold", fold_F0, 1.2, 1.0, "asymmetric"))
    return so.Section4Case(label="x", model=None, symmetric=None, asymmetric=None,
                           events=sorted(ev, key=lambda e: e.F0), stable_from=0.0, stable_to=loss_F0, F0c=F0c,
                           F0c_printed=F0c, saddle=2.0, erosion_onset=erosion, fractal_onset=None,
                           sweep_step=None if erosion is None else step, F0_max=0.8)


def test_the_loss_of_the_orbit_against_the_melnikov_threshold():
    c = _orbit_case(loss_F0=0.5, F0c=0.4, fold_F0=0.45, erosion=0.3)
    assert c.loss.F0 == 0.5 and c.loss_lag == pytest.approx(0.25) and c.loss_distance == pytest.approx(0.25)
    assert c.melnikov_first and c.hysteresis and c.erosion_first
    assert c.loss_share_of_saddle == pytest.approx(0.5)
    assert c.bracket(0.3) == pytest.approx((0.25, 0.3))
    late = _orbit_case(loss_F0=0.3, F0c=0.4, fold_F0=0.35, erosion=0.35)
    assert late.loss_lag == pytest.approx(-0.25) and not late.melnikov_first and not late.hysteresis
    assert not late.erosion_first                    # erodes after the loss, before F0c
    assert _orbit_case(0.5, 0.4).hysteresis is None and _orbit_case(0.5, 0.4).erosion_first is None


def test_the_order_over_the_cases():
    first = _orbit_case(loss_F0=0.5, F0c=0.4, erosion=0.3)
    second = _orbit_case(loss_F0=0.6, F0c=0.4, erosion=math.nan)      # swept, no onset: not counted
    s = so.loss_summary([first, second])
    assert s["melnikov_first"] and s["erosion_first"]
    assert s["lag_range"] == pytest.approx((0.25, 0.5))
    s = so.loss_summary([first, _orbit_case(loss_F0=0.3, F0c=0.4)])
    assert not s["melnikov_first"] and s["lag_range"][0] == pytest.approx(-0.25)
    assert not so.loss_summary([second])["erosion_first"]              # no erosion onset at all
    assert so.loss_summary([]) is None


# ---------------------------------------------------------------- the basin onsets against F0c

F0 = np.round(np.arange(0.0, 0.2 + 1e-9, 0.05), 6)


def test_an_onset_bracket_and_its_judgement():
    assert scmp.onset_bracket(F0, 0.15) == (0.1, 0.15) and scmp.onset_bracket(F0, 0.0) == (None, 0.0)
    j = scmp.judge_onset(F0, 0.15, 0.06)            # bracket (0.1, 0.15] widened by a step: [0.05, 0.2]
    assert j["agrees"] and j["difference"] == pytest.approx(0.09) and j["ratio"] == pytest.approx(2.5)
    assert not scmp.judge_onset(F0, 0.15, 0.21)["agrees"] and not scmp.judge_onset(F0, 0.15, 0.04)["agrees"]
    assert scmp.judge_onset(F0, 0.0, -0.04)["agrees"]   # the first F0: open below
    assert scmp.judge_onset(F0, math.nan, 0.1) is None


def test_fractal_agreement_counts_the_cases():
    s = [("a", SimpleNamespace(F0=F0, fractal_onset=0.1, F0c=0.1)),
         ("b", SimpleNamespace(F0=F0, fractal_onset=0.2, F0c=0.01)),
         ("c", SimpleNamespace(F0=F0, fractal_onset=math.nan, F0c=0.1))]
    assert scmp.fractal_agreement(s) == (1, 3)
    assert scmp.sweep_step(s[0][1]) == pytest.approx(0.05)


def test_the_thresholds_as_the_reports_state_them():
    from qcar.compare import EROSION_DROP, FRACTAL_MARGIN

    assert scmp.EROSION_SHARE + EROSION_DROP == pytest.approx(1.0)
    assert scmp.FRACTAL_LEVEL - FRACTAL_MARGIN == pytest.approx(1.0)


# ---------------------------------------------------------------- Section 2, Section 3, Section 5, a vehicle

def test_the_damper_loop_area_is_the_energy_of_eq_1():
    """∮ Fh dy over y = Y sin(w t), Fh = k2 y³ + C1 ẏ + C2 ẏ³: the spring encloses nothing, C1 gives π C1 w Y² and
    C2 gives (3π/4) C2 w³ Y⁴ (∫ cos⁴ over a period is 3π/4); without damping the peak force is |k2| Y³."""
    phys = {"M": 240.0, "k1": 160_000.0, "k2": -300_000.0, "C1": -250.0, "C2": 25.0}
    w = 0.8 * math.sqrt(phys["k1"] / phys["M"])
    amps = (0.02, 0.05)
    s = smod.loop_summary(amps, physical=phys)
    for Y, a in zip(amps, s["areas"]):
        # the trapezoidal rule in y is second order in the step 2π/720: h² ≈ 8e-5, so 1e-4 relative
        assert a == pytest.approx(abs(math.pi * phys["C1"] * w * Y ** 2 + 0.75 * math.pi * phys["C2"] * w ** 3 * Y ** 4),
                                  rel=1e-4)
    # almost no damping (C1 = 0 is refused by the nondimensionalisation, which divides by it): the spring's
    # k2 Y⁴ ~ 1 J would swamp the viscous 1e-7 J if the cubic spring enclosed any area
    spring = smod.loop_summary(amps, physical={**phys, "C1": 1e-6, "C2": 0.0})
    for Y, a in zip(amps, spring["areas"]):
        assert a == pytest.approx(math.pi * 1e-6 * w * Y ** 2, rel=1e-3)
    assert spring["peak"] == pytest.approx(abs(phys["k2"]) * 0.05 ** 3, rel=1e-4)


def test_verdict_summary():
    rows = [{"id": "E1", "status": "match"}, {"id": "E2", "status": "differs"}, {"id": "E3", "status": "unclear"}]
    assert smod.verdict_summary(rows) == {"total": 3, "matching": 2, "differ": ["E2"]}


def test_spectral_check_summary(monkeypatch):
    charts = (SimpleNamespace(spectral_check={"points": 10, "disagreements": []}),
              SimpleNamespace(spectral_check={"points": 5, "disagreements": [(0, 1)]}))
    monkeypatch.setattr(sst, "fig3_charts", lambda full=False: charts)
    assert sst.spectral_check_summary() == {"points": 15, "disagreements": 1}


def test_subharmonic_claim_and_exact_summary():
    rows = [("no feedback", (-1.0, 1.0), None, 0.3, True), ("gains, sign −1", None, None, None, True),
            ("gains, sign +1 (printed)", (2.0, 3.0), None, 0.2, False)]
    assert sr.subharmonic_claim(rows) == {"removed": ["gains, sign −1"], "isola": ["gains, sign +1 (printed)"]}
    d = {("primary", 0.01, sr.MARKER_EPS): {"worst": 0.02, "peak": 0.1},
         ("superharmonic", 0.01, sr.MARKER_EPS): {"worst": math.nan, "peak": 0.1},
         ("primary", 0.4, sr.MARKER_EPS): {"worst": 0.03, "peak": 0.2},
         ("primary", 0.01, 1.0): {"worst": 0.5, "peak": 0.4}, ("primary", 0.4, 1.0): {"worst": 0.6, "peak": 0.3}}
    s = sr.exact_summary(d)
    assert s["small"] == 0.03 and not s["rises"] and len(s["paper"]) == 2


def test_cusp_convergence_ratios(monkeypatch):
    """Differences from the theory that halve with ε: ratios 2, then none for the last ε."""
    monkeypatch.setattr(sr, "exact_cusp_against_eps",
                        lambda kind, tau, epss: ([(0.04, 1.04, 0, 0, None), (0.02, 1.02, 0, 0, None),
                                                  (0.01, 1.01, 0, 0, None)], (1.0, 0.0, 0.0)))
    rows, fms = sr.cusp_convergence("primary")
    assert fms == 1.0 and [r[0] for r in rows] == [0.04, 0.02, 0.01]
    assert rows[0][2] == pytest.approx(0.04) and rows[0][3] == pytest.approx(2.0)
    assert rows[1][3] == pytest.approx(2.0) and math.isnan(rows[2][3])


def test_vehicle_study_units():
    roots = SimpleNamespace(roots=[complex(-0.1, -2.0)], residuals=[1e-12], spectral_abscissa=-0.1)
    res = sv.VehicleStudy(vehicle=SimpleNamespace(omega=10.0, A=-0.02), model=None, roots=roots, chart=None,
                          melnikov={})
    assert res.stable and res.margin == pytest.approx(0.1) and res.growth_rate_per_s == pytest.approx(-1.0)
    re, im, e, re_si, hz = res.roots_si[0]
    assert (re, im, e, re_si) == (-0.1, -2.0, 1e-12, pytest.approx(-1.0))
    assert hz == pytest.approx(20.0 / (2 * math.pi))    # |Im μ| ω / 2π
    assert res.road_amplitude_m == 0.02
