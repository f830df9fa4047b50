"""qcar.stability and ``qcar stability``: roots, counts, charts, refusals.

Independent references used here: the live SymPy quasi-polynomial (lambdify),
the eigenvalues of the τ = 0 ODE Jacobian taken from the model's vector
field, an argument-principle count written in this file on a shifted
contour, and the Routh–Hurwitz conditions of the τ = 0 quadratic.
"""

import json

import numpy as np
import pytest
import sympy as sp

from derive.model import field
from derive.stability import characteristic
from derive.symbols import alpha as a_sym, b1 as b1_sym, b2 as b2_sym, mu, sfb, tau as tau_sym
from derive.symbols import y1, y1d, y2, y2d
from qcar import stability as st
from qcar.cli import main
from qcar.errors import InputError
from qcar.model import Model

ALPHA = Model().alpha
_ARGS = (mu, b1_sym, b2_sym, tau_sym, a_sym, sfb)
P = sp.lambdify(_ARGS, characteristic(), modules="numpy")
DP = sp.lambdify(_ARGS, sp.diff(characteristic(), mu), modules="numpy")

RNG = np.random.default_rng(7)
CASES = [(RNG.uniform(-5, 5), RNG.uniform(-5, 5), RNG.uniform(0.05, 5), int(RNG.choice([1, -1])))
         for _ in range(25)] + [(5.0, 5.0, 5.0, 1), (-5.0, -5.0, 5.0, 1), (0.3, 0.8, 0.1, 1), (0.3, 0.8, 0.4, 1)]


def _scale(z, b1, b2, tau):
    """Size of the terms of p(μ): the residual is judged relative to it."""
    return 1 + abs(z) ** 2 + abs(ALPHA * z) + (abs(b1) + abs(b2 * z)) * np.exp(-z.real * tau)


def _count_right_of(sigma, b1, b2, tau, sign, step=2e-3):
    """Roots with Re μ > σ: argument principle for q(z) = p(σ + z) on the imaginary axis.

    q is retarded with leading term z² and real coefficients, so Z = 1 − Δ arg q(i s)|_0^∞ / π.
    The tail is closed where Re q(i s) < 0 holds for good (|e^{−(σ+is)τ}| = e^{−στ}).
    """
    e = np.exp(-sigma * tau)
    S = (abs(2 * sigma + ALPHA) + abs(b2) * e
         + np.sqrt((abs(2 * sigma + ALPHA) + abs(b2) * e) ** 2
                   + 4 * (abs(sigma**2 + ALPHA * sigma + 1) + (abs(b1) + abs(b2 * sigma)) * e))) / 2 + 1
    sv = np.linspace(0, S, int(S / step) + 2)
    q = P(sigma + 1j * sv, b1, b2, tau, ALPHA, sign)
    total = np.sum(np.angle(q[1:] / q[:-1])) - np.angle(-q[-1])
    return int(np.rint(1 - total / np.pi))


@pytest.mark.parametrize("b1, b2, tau, sign", CASES)
def test_roots_are_roots_and_none_is_missed(b1, b2, tau, sign):
    r = st.rightmost_roots(Model(b1=b1, b2=b2, tau=tau, feedback_sign=sign), count=6)
    z = r.roots
    assert z.size >= 6
    assert np.all(np.diff(z.real) <= 1e-12), "not sorted by decreasing real part"
    # conjugates both listed
    for w in z[np.abs(z.imag) > 0]:
        assert np.min(np.abs(z - w.conjugate())) < 1e-12 * max(1, abs(w))
    # residuals: reported = live |p| (up to rounding), and tiny relative to the size of p's terms
    live = np.abs(P(z, b1, b2, tau, ALPHA, sign))
    scale = _scale(z, b1, b2, tau)
    assert np.all(np.abs(r.residuals - live) <= 1e-14 * scale)
    assert np.all(live <= 1e-13 * scale)
    # converged to 1e-10: one more Newton step (live p, p') moves each root less than that
    assert np.all(np.abs(live / np.abs(DP(z, b1, b2, tau, ALPHA, sign))) <= 1e-10 * np.maximum(1, np.abs(z)))
    # complete: no root to the right of the cut is missing (independent count)
    re = np.unique(np.round(z.real, 9))[::-1]
    if re.size >= 2 and tau >= 0.3:
        sigma = 0.5 * (re[-1] + re[-2])
        assert _count_right_of(sigma, b1, b2, tau, sign) == np.count_nonzero(z.real > sigma)


def test_tau_zero_is_the_ode():
    """τ = 0: the eigenvalues of the Jacobian of the ODE obtained from the model's field."""
    f = sp.Matrix(field(feedback_sign=1)).subs(sp.Symbol("F_0"), 0).subs({y1d: y1, y2d: y2})
    J = f.jacobian((y1, y2)).subs({y1: 0, y2: 0})
    for b1, b2 in [(0.3, 0.8), (-2.0, -1.0), (0.9, 0.04), (4.0, 0.0)]:
        Jn = np.array(J.subs({a_sym: ALPHA, b1_sym: b1, b2_sym: b2}), dtype=float)
        ev = np.linalg.eigvals(Jn)
        exact = ev[np.lexsort((-ev.imag, -ev.real))]
        r0 = st.rightmost_roots(Model(b1=b1, b2=b2))
        assert r0.nodes == 0 and r0.roots.size == 2
        assert np.allclose(r0.roots, exact, rtol=1e-12, atol=1e-12)
        # τ → 0: the two slow roots tend to the ODE's, |μ(τ) − μ(0)| = O(τ)
        for t in (1e-3, 1e-5):
            rt = st.rightmost_roots(Model(b1=b1, b2=b2, tau=t), count=2)
            assert np.all(np.abs(rt.roots[:2] - exact) <= 50 * t * (1 + abs(b1) + abs(b2)))


def test_no_feedback_has_only_the_quadratic_roots():
    r = st.rightmost_roots(Model(tau=2.0))
    assert r.roots.size == 2
    # the paper's α < 0: the open-loop origin is unstable
    assert ALPHA < 0 and np.all(r.roots.real > 0)


def test_feedback_sign_mirror():
    """U = −(b1 y + b2 ẏ) with gains (b1, b2) is U = +(…) with (−b1, −b2)."""
    a = st.rightmost_roots(Model(b1=0.7, b2=-1.1, tau=1.3, feedback_sign=-1)).roots
    b = st.rightmost_roots(Model(b1=-0.7, b2=1.1, tau=1.3, feedback_sign=1)).roots
    assert np.allclose(a, b, rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("tau", [0.4, 1.2])
def test_hopf_curve_points_are_imaginary_roots(tau):
    curves = st.boundary_curves(Model(tau=tau), b1_range=(-3, 2), b2_range=(-3, 2))
    hopf = [c for c in curves if c.kind == "hopf"]
    assert hopf and any(c.kind == "static" for c in curves)
    for c in curves:
        b1, b2, s = c.points.T
        val = P(1j * s, b1, b2, tau, ALPHA, 1)
        assert np.all(np.abs(val) <= 1e-12 * (1 + s**2 + np.abs(b1) + np.abs(b2 * s)))


def test_chart_labels_agree_with_spectral_roots():
    ch = st.stability_chart(Model(tau=0.8), b1_range=(-3, 2), b2_range=(-3, 2), grid=61, spectral_grid=0)
    idx = np.arange(3, 61, 8)
    for i2 in idx:
        for i1 in idx:
            spec = st.unstable_roots_spectral(Model(b1=ch.b1[i1], b2=ch.b2[i2], tau=0.8))
            assert spec == ch.unstable_counts[i2, i1], (ch.b1[i1], ch.b2[i2])
    # every region's label at its representative point, too
    for reg in ch.regions:
        at = Model(b1=reg["point"][0], b2=reg["point"][1], tau=0.8)
        assert st.unstable_roots_spectral(at) == reg["unstable_roots"]
    assert 0 in {r["unstable_roots"] for r in ch.regions}


def test_no_delay_chart_is_routh_hurwitz():
    """τ = 0: stable iff both coefficients of the quadratic are positive (live SymPy coefficients)."""
    c2, c1, c0 = sp.Poly(characteristic().subs({tau_sym: 0, sfb: 1}), mu).all_coeffs()
    ch = st.stability_chart(Model(), b1_range=(-3, 2), b2_range=(-3, 2), grid=41, spectral_grid=0)
    B1, B2 = np.meshgrid(ch.b1, ch.b2)
    f1 = sp.lambdify((a_sym, b1_sym, b2_sym), c1)
    f0 = sp.lambdify((a_sym, b1_sym, b2_sym), c0)
    rh = (f1(ALPHA, B1, B2) > 0) & (f0(ALPHA, B1, B2) > 0)
    assert np.array_equal(ch.stable_mask, rh)


@pytest.mark.parametrize("tau, sign", [(0.4, 1), (1.2, 1), (0.8, -1)])
def test_count_changes_by_crossing_multiplicity(tau, sign):
    """Across each curve the count changes by its stated crossing (±2 Hopf, ±1 static), both ways counted."""
    box = ((-3, 2), (-3, 2)) if sign == 1 else ((-2, 3), (-2, 3))
    curves = st.boundary_curves(Model(tau=tau, feedback_sign=sign), *box)
    allpts = np.vstack([c.points[:, :2] for c in curves])
    delta = 2e-3
    checked = 0
    for c in curves:
        n = c.normals()
        for k in np.linspace(2, len(c.points) - 3, 9).astype(int):
            x = c.points[k, :2]
            if c.crossing[k] == 0:
                continue
            # stay away from other curves, self-intersections and the box edge
            dist = np.linalg.norm(allpts - x, axis=1)
            own = np.linalg.norm(c.points[:, :2] - x, axis=1)
            near_other = np.sum(dist < 30 * delta) > np.sum(own < 30 * delta)
            far_own = np.abs(np.arange(len(c.points)) - k) > 60
            if near_other or np.any(own[far_own] < 30 * delta):
                continue
            if not (box[0][0] + 0.05 < x[0] < box[0][1] - 0.05 and box[1][0] + 0.05 < x[1] < box[1][1] - 0.05):
                continue
            plus, minus = x + delta * n[k], x - delta * n[k]
            m = Model(tau=tau, feedback_sign=sign)
            ap = st.unstable_root_count(m, np.array([plus[0], minus[0]]), np.array([plus[1], minus[1]]))
            spec = [st.unstable_roots_spectral(m.replace(b1=plus[0], b2=plus[1])),
                    st.unstable_roots_spectral(m.replace(b1=minus[0], b2=minus[1]))]
            assert ap[0] - ap[1] == c.crossing[k] == spec[0] - spec[1], (c.kind, x)
            checked += 1
    assert checked >= 8


def test_stable_area_shrinks_for_small_delays():
    """The paper's claim on τ ≤ 1.2 (its plausible range): each area below the previous, beyond grid error."""
    rows = [st.stable_area(Model(tau=t), grid=121) for t in (0.4, 0.8, 1.2)]
    for a, b in zip(rows, rows[1:]):
        assert a.bounded and b.bounded
        assert b.area + b.uncertainty < a.area - a.uncertainty


# --------------------------------------------------------------------------
# refusals

@pytest.mark.parametrize("kwargs", [
    dict(b1=0.1, b2=0.1, tau=-0.1),
    dict(b1=float("nan"), b2=0.1, tau=1.0),
    dict(b1=0.1, b2=float("inf"), tau=1.0),
    dict(b1=0.1, b2=0.1, tau=float("nan")),
    dict(b1=0.1, b2=0.1, tau=1.0, alpha=float("nan")),
    dict(b1=0.1, b2=0.1, tau=1.0, feedback_sign=2),
    dict(b1=0.1, b2=0.1, tau=1.0, count=0),
])
def test_rightmost_roots_refuses(kwargs):
    kwargs = dict(kwargs)
    count = kwargs.pop("count", 6)
    with pytest.raises(InputError):
        st.rightmost_roots(Model(**kwargs), count=count)


@pytest.mark.parametrize("kwargs", [
    dict(b1_range=(1.0, 1.0)),
    dict(b2_range=(2.0, -1.0)),
    dict(b1_range=(float("nan"), 1.0)),
    dict(grid=2),
])
def test_chart_refuses(kwargs):
    with pytest.raises(InputError):
        st.stability_chart(Model(tau=0.5), **kwargs)


def test_a_solver_refuses_anything_but_a_model():
    with pytest.raises(InputError, match="qcar.model.Model"):
        st.rightmost_roots(0.3)


@pytest.mark.parametrize("argv", [
    ["stability", "roots", "--b1", "0.1", "--b2", "0.1", "--tau", "-1"],
    ["stability", "roots", "--b1", "nan", "--b2", "0.1", "--tau", "1"],
    ["stability", "roots", "--b1", "0.1", "--b2", "0.1", "--tau", "1", "--count", "0"],
    ["stability", "chart", "--tau", "0.4", "--b1-range", "2", "1"],
    ["stability", "chart", "--tau", "0.4", "--b2-range", "0", "nan"],
    ["stability", "chart", "--tau", "-0.4"],
    ["stability", "chart", "--tau", "0.4", "--png", "/nonexistent-dir/x.png"],
])
def test_cli_refuses_with_one_sentence(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        code = main(argv)
        raise SystemExit(code)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "error" in err[0]


def test_cli_roots_json(capsys):
    assert main(["stability", "roots", "--b1", "0.3", "--b2", "0.8", "--tau", "0.4", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    z = np.array([complex(a, b) for a, b in out["roots"]])
    assert len(out["residuals"]) == z.size >= 6
    assert np.all(np.diff(z.real) <= 1e-12)
    assert np.all(np.abs(P(z, 0.3, 0.8, 0.4, ALPHA, 1)) <= 1e-13 * _scale(z, 0.3, 0.8, 0.4))


def test_cli_chart_json_and_png(tmp_path, capsys):
    png = tmp_path / "c.png"
    argv = ["stability", "chart", "--tau", "0.4", "1.2", "--grid", "41", "--spectral-grid", "3",
            "--png", str(png), "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert [c["tau"] for c in out["charts"]] == [0.4, 1.2]
    assert png.stat().st_size > 0
    for c in out["charts"]:
        kinds = {cv["kind"] for cv in c["curves"]}
        assert kinds == {"static", "hopf"}
        for cv in c["curves"]:
            pts = np.array(cv["points"])
            val = P(1j * pts[:, 2], pts[:, 0], pts[:, 1], c["tau"], ALPHA, 1)
            assert np.all(np.abs(val) <= 1e-12 * (1 + pts[:, 2] ** 2 + np.abs(pts[:, 0]) + np.abs(pts[:, 1])))
        sr = c["stable_region"]
        mask = np.array(sr["mask"])
        assert mask.shape == (41, 41)
        box = (c["b1_range"][1] - c["b1_range"][0]) * (c["b2_range"][1] - c["b2_range"][0])
        assert sr["area"] == pytest.approx(mask.sum() * box / mask.size)
        assert c["spectral_check"]["disagreements"] == []




@pytest.mark.slow
def test_root_finder_sweep():
    """400 random cases, |b| <= 5, tau in (0, 5]: residual, Newton step and completeness (about 10 s)."""
    rng = np.random.default_rng(11)
    for _ in range(400):
        b1, b2 = rng.uniform(-5, 5, 2)
        tau = float(rng.choice([rng.uniform(0.001, 0.3), rng.uniform(0.3, 5)]))
        sign = int(rng.choice([1, -1]))
        z = st.rightmost_roots(Model(b1=b1, b2=b2, tau=tau, feedback_sign=sign)).roots
        live = np.abs(P(z, b1, b2, tau, ALPHA, sign))
        assert np.all(live / np.abs(DP(z, b1, b2, tau, ALPHA, sign)) <= 1e-10 * np.maximum(1, np.abs(z)))
        re = np.unique(np.round(z.real, 9))[::-1]
        if re.size >= 2 and tau >= 0.05:
            sigma = 0.5 * (re[-1] + re[-2])
            got = _count_right_of(sigma, b1, b2, tau, sign, step=min(2e-3, 0.02 / tau))
            assert got == np.count_nonzero(z.real > sigma), (b1, b2, tau, sign)
