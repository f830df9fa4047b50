"""qcar.resonance: branches, stability, folds and the critical force, checked against independent facts.

* every branch is a fixed point of the emitted polar slow flow (a phase θ exists with r' = θ' = 0),
  found here by a search over θ, not by the frequency-response formula;
* P, Q against the eigenvalues of a finite-difference Jacobian of the slow flow;
* the primary response against the exact steady state of the linear delayed oscillator
  ÿ + αẏ + y = s(b1 y(t−τ) + b2 ẏ(t−τ)) + F0 sin Ωt, |Y| = F0/|1 − Ω² + jαΩ − s(b1 + jΩb2)e^{−jΩτ}|,
  which multiple scales must reproduce to first order in the small coefficients;
* the number of steady states, counted by sign changes of the residual on a fine r grid, changes
  exactly at the critical force (checked on both sides);
* the CLI's JSON shape and its refusals.
"""

import json
import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from qcar.errors import InputError
from qcar import resonance as R
from qcar.model import Model, call

# damped, softening regimes (a_e < 0, 3√3|λ| > 9β) where the primary and superharmonic responses bend
# over and have a cusp near σ = 0, and a hardening one with nontrivial subharmonic branches
DAMPED = dict(lam=-6.0, alpha=0.2, beta=0.3, b1=0.05, b2=-0.03, tau=0.4)
SUPER = dict(lam=-2.0, alpha=0.05, beta=0.1, b1=0.01, b2=-0.005, tau=0.4)
SUB = dict(lam=3.0, alpha=0.05, beta=0.02, b1=0.02, b2=0.01, tau=0.3)
BASE = {"primary": DAMPED, "superharmonic": SUPER, "subharmonic": SUB}
SIGMAS = {"primary": np.linspace(-1.0, 0.6, 33), "superharmonic": np.linspace(-0.6, 0.3, 31),
          "subharmonic": np.linspace(-1.5, 1.5, 31)}
FORCES = {"primary": 0.5, "superharmonic": 0.45, "subharmonic": 2.0}


def _params(kind, **over):
    base = dict(BASE[kind])
    base["F0"] = FORCES[kind]
    base.update(over)
    return Model(**base)


def _fixed_point_phase(kind, r, s, p):
    """θ minimising r'² + θ'² of the slow flow at amplitude r (grid, then Brent)."""
    def cost(th):
        dr, dth = R.slow_flow(kind, r, th, s, p)
        return dr ** 2 + (r * dth) ** 2
    grid = np.linspace(-math.pi, math.pi, 721)
    c = cost(grid)
    i = min(max(int(np.argmin(c)), 1), grid.size - 2)
    res = minimize_scalar(lambda t: float(np.ravel(cost(t))[0]), bounds=(grid[i - 1], grid[i + 1]),
                          method="bounded", options={"xatol": 1e-13})
    return res.x, res.fun


@pytest.mark.parametrize("kind", R.KINDS)
def test_branches_are_slow_flow_fixed_points(kind):
    p = _params(kind)
    fr = R.frequency_response(kind, SIGMAS[kind], p)
    first = 1 if kind == "subharmonic" else 0
    n_checked = 0
    multi = 0
    for i, s in enumerate(fr.sigma):
        rs = fr.r[i, first:][np.isfinite(fr.r[i, first:])]
        multi += rs.size > 1
        for r in rs:
            _, cost = _fixed_point_phase(kind, r, s, p)
            scale = max(1e-3, r) ** 2
            assert cost < 1e-16 * max(1.0, scale), (kind, s, r, cost)
            n_checked += 1
    assert n_checked >= len(fr.sigma) // 2
    assert multi > 0, "the parameter set should produce a multivalued range"


@pytest.mark.parametrize("kind", R.KINDS)
def test_residual_is_zero_on_branches_and_not_off_them(kind):
    p = _params(kind)
    fr = R.frequency_response(kind, SIGMAS[kind], p)
    first = 1 if kind == "subharmonic" else 0
    ok = np.isfinite(fr.r[:, first:])
    rows = np.nonzero(ok)[0]
    r = fr.r[:, first:][ok]
    G = R.residual(kind, r, fr.sigma[rows], p)
    G_off = R.residual(kind, 1.05 * r, fr.sigma[rows], p)
    assert np.all(np.abs(G) <= 1e-9 * np.maximum(1.0, np.abs(G_off)))
    assert np.all(np.abs(G_off) > 1e3 * np.abs(G).max())


@pytest.mark.parametrize("kind", R.KINDS)
def test_P_Q_against_finite_difference_jacobian(kind):
    p = _params(kind)
    fr = R.frequency_response(kind, SIGMAS[kind], p)
    first = 1 if kind == "subharmonic" else 0
    h = 1e-6
    checked = 0
    for i in range(0, len(fr.sigma), 4):
        s = fr.sigma[i]
        for j in range(first, 3):
            r = fr.r[i, j]
            if not np.isfinite(r):
                continue
            th, _ = _fixed_point_phase(kind, r, s, p)

            def F(x):
                dr, dth = R.slow_flow(kind, [x[0]], [x[1]], [s], p)
                return np.array([dr[0], dth[0]])
            J = np.column_stack([(F([r + h, th]) - F([r - h, th])) / (2 * h),
                                 (F([r, th + h]) - F([r, th - h])) / (2 * h)])
            P, Q = fr.P[i, j], fr.Q[i, j]
            assert -np.trace(J) == pytest.approx(P, rel=1e-5, abs=1e-7)
            assert np.linalg.det(J) == pytest.approx(Q, rel=1e-5, abs=1e-7)
            ev = np.sort_complex(np.linalg.eigvals(J))
            mu = np.sort_complex(np.roots([1.0, P, Q]).astype(complex))
            assert np.allclose(ev, mu, rtol=1e-4, atol=1e-5)
            assert fr.stable[i, j] == bool(np.all(ev.real < 0))
            checked += 1
    assert checked >= 3


def test_subharmonic_trivial_rate_is_the_small_amplitude_growth_rate():
    p = _params("subharmonic")
    s = np.array([-0.7, 0.0, 0.9])
    rate = R.trivial_rate(s, p)
    r = 1e-7
    for th in (0.0, 1.0, 2.5):
        dr, _ = R.slow_flow("subharmonic", r, th, s, p)
        assert np.allclose(dr / r, rate, rtol=1e-4, atol=1e-12)   # the K r² term adds O(r)
    fr = R.frequency_response("subharmonic", s, p)
    assert np.array_equal(fr.stable[:, 0], rate < 0)
    assert np.all(fr.r[:, 0] == 0.0)


@pytest.mark.parametrize("tau, b1, b2, sign", [(0.0, 0.0, 0.0, 1), (0.7, 2e-3, -1.5e-3, 1), (1.9, -1e-3, 2e-3, -1)])
def test_primary_matches_exact_linear_delayed_oscillator(tau, b1, b2, sign):
    eps = 1e-3
    alpha = 2 * eps
    p = Model(lam=0.0, beta=0.0, alpha=alpha, b1=b1, b2=b2, tau=tau, F0=eps, feedback_sign=sign)
    sig = eps * np.linspace(-3, 3, 13)
    fr = R.frequency_response("primary", sig, p)
    assert np.all(np.isfinite(fr.r[:, 0])) and np.all(np.isnan(fr.r[:, 1:]))
    Om = R.forcing_frequency("primary", sig)
    exact = p.F0 / np.abs(1 - Om**2 + 1j * alpha * Om - sign * (b1 + 1j * Om * b2) * np.exp(-1j * Om * tau))
    # first-order multiple scales: relative error O(eps) (here a few eps with tau ~ 1)
    assert np.allclose(fr.r[:, 0], exact, rtol=10 * eps)
    assert np.all(fr.stable[:, 0])            # damped linear response


def _count_by_scan(kind, s, p, rmax=3.0, n=60001):
    """Steady states at σ = s by sign changes of the residual on a fine r grid (no polynomial roots)."""
    r = np.linspace(1e-6, rmax, n)
    G = R.residual(kind, r, np.full_like(r, s), p)
    return int(np.sum(np.sign(G[:-1]) * np.sign(G[1:]) < 0))


@pytest.mark.parametrize("kind", ["primary", "superharmonic"])
def test_number_of_solutions_changes_at_the_critical_force(kind):
    p = _params(kind)
    cf = R.critical_force(kind, p)
    assert cf.F_critical > 0 and cf.r > 0
    # the cusp is a triple root of the residual there
    G = R.residual(kind, [cf.r], [cf.sigma], Model(**{**p.as_dict(), "F0": cf.F_critical}))
    assert abs(G[0]) < 1e-10
    window = np.linspace(cf.sigma - 0.5, cf.sigma + 0.5, 2001)
    below = Model(**{**p.as_dict(), "F0": cf.F_critical * 0.98})
    above = Model(**{**p.as_dict(), "F0": cf.F_critical * 1.02})
    n_below = np.isfinite(R.frequency_response(kind, window, below).r).sum(axis=1)
    n_above = np.isfinite(R.frequency_response(kind, window, above).r).sum(axis=1)
    assert n_below.max() == 1
    assert n_above.max() == 3
    # independently: count by scanning the residual in r at the σ with three roots, and near the cusp below
    s3 = window[np.argmax(n_above)]
    assert _count_by_scan(kind, s3, above) == 3
    assert _count_by_scan(kind, cf.sigma, below) == 1
    # folds exist above and not below
    assert len(R.saddle_nodes(kind, above, window[0], window[-1])) == 2
    assert R.saddle_nodes(kind, below, window[0], window[-1]) == []


def test_saddle_nodes_are_double_roots():
    p = _params("primary", F0=1.0)
    folds = R.saddle_nodes("primary", p, -6.0, 2.0)   # folds near sigma = -4.6 and -1.6
    assert len(folds) == 2
    for fd in folds:
        s, r = fd["sigma"], fd["r"]
        pp = Model(**p.as_dict())
        assert abs(R.residual("primary", [r], [s], pp)[0]) < 1e-9
        vt = call(R._gen.primary_vertical_tangent, pp, r=r, **R._args("primary", np.array([s]), "tied"))
        assert abs(np.asarray(vt)[0]) < 1e-7
        n_left = np.isfinite(R.frequency_response("primary", [s - 1e-4], p).r).sum()
        n_right = np.isfinite(R.frequency_response("primary", [s + 1e-4], p).r).sum()
        assert abs(n_left - n_right) == 2
        # Q vanishes at the fold (det of the slow-flow Jacobian ∝ dG/du)
        _, Q = R.stability("primary", r, s, p)
        assert abs(Q) < 1e-6


def test_subharmonic_folds_and_births_change_the_branch_count():
    p = _params("subharmonic")
    pts = R.saddle_nodes("subharmonic", p, -1.5, 1.5)   # Omega = 3 + sigma, away from the pole at sigma = -2
    assert pts
    for d in pts:
        s = d["sigma"]
        n_l = np.isfinite(R.frequency_response("subharmonic", [s - 1e-5], p).r[:, 1:]).sum()
        n_r = np.isfinite(R.frequency_response("subharmonic", [s + 1e-5], p).r[:, 1:]).sum()
        # a fold creates two nontrivial states, a birth from r = 0 one
        assert abs(n_l - n_r) == (2 if d["type"] == "fold" else 1)
        if d["type"] == "fold":
            assert abs(R.residual("subharmonic", [d["r"]], [s], p)[0]) < 1e-9
    # the pair born at the fold: the upper state stable, the lower a saddle (Q < 0)
    s = pts[0]["sigma"] + 0.05
    fr = R.frequency_response("subharmonic", [s], p)
    assert fr.stable[0, 2] and not fr.stable[0, 1] and fr.Q[0, 1] < 0


def test_amplitude_vs_tau_rows_are_branches():
    p = _params("primary")
    taus = np.linspace(0.0, 2.8, 8)
    tr = R.amplitude_vs_tau("primary", 0.1, taus, p)
    for row in tr.rows():
        pp = Model(**{**p.as_dict(), "tau": row["tau"]})
        assert abs(R.residual("primary", [row["r"]], [0.1], pp)[0]) < 1e-10
    assert {row["tau"] for row in tr.rows()} == set(taus.tolist())


def test_critical_force_refused_when_multivalued_at_vanishing_forcing():
    # the paper's alpha < 0 without feedback: a_e = -alpha/2 > 0 and beta > 0 (a free limit cycle)
    with pytest.raises(InputError, match="multivalued already"):
        R.critical_force("primary", Model(tau=0.01))


def test_printed_primary_response_is_the_derived_one():
    p = _params("primary")
    s = SIGMAS["primary"]
    a, b = R.frequency_response("primary", s, p), R.printed_frequency_response("primary", s, p)
    assert np.array_equal(np.isnan(a.r), np.isnan(b.r))
    assert np.allclose(a.r[np.isfinite(a.r)], b.r[np.isfinite(b.r)])


@pytest.mark.parametrize("call", [
    lambda: R.frequency_response("quadratic", [0.1], Model()),
    lambda: R.frequency_response("primary", [np.nan], Model()),
    lambda: R.frequency_response("primary", [0.1], Model(), omega="sometimes"),
    lambda: R.frequency_response("superharmonic", [2.0], Model(F0=1.0)),
    lambda: R.frequency_response("subharmonic", [-3.5], Model(F0=1.0)),
    lambda: R.residual("primary", [-0.1], [0.0], Model()),
    lambda: R.critical_force("subharmonic", Model()),
    lambda: R.amplitude_vs_tau("primary", 0.0, [-0.1, 0.2], Model()),
    lambda: R.frequency_response("primary", [0.1], {"tau": 0.1}),
    lambda: Model(tau=-1.0),
])
def test_bad_input_is_refused(call):
    with pytest.raises(InputError):
        call()


def test_cli_points_json(qcar_cli):
    p = DAMPED
    out = qcar_cli("resonance", "primary", "--sigma", "-0.5", "-0.3", "0.2", "--F0", "0.5", "--tau", str(p["tau"]),
                   "--b1", str(p["b1"]), "--b2", str(p["b2"]), "--lam", str(p["lam"]), "--alpha", str(p["alpha"]),
                   "--beta", str(p["beta"]), "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert set(data) == {"points", "order", "ordering"}      # issue 22: the expansion's order and ordering
    assert data["order"] == 1 and data["ordering"] == {"lam": 1, "alpha": 1, "beta": 1, "b1": 1, "b2": 1, "F0": 1}
    assert all(set(q) == {"sigma", "r", "stable"} for q in data["points"])
    assert {q["sigma"] for q in data["points"]} == {-0.5, -0.3, 0.2}
    fr = R.frequency_response("primary", [-0.5, -0.3, 0.2], _params("primary"))
    assert len(data["points"]) == len(fr.points())
    sub = qcar_cli("resonance", "subharmonic", "--sigma", "0.0", "--F0", "2", "--lam", "3", "--json")
    assert sub.returncode == 0, sub.stderr
    pts = json.loads(sub.stdout)["points"]
    assert pts[0]["r"] == 0.0 and isinstance(pts[0]["stable"], bool)


def test_cli_critical_force_and_sweep(qcar_cli):
    args = ["--tau", "0.4", "--b1", "0.05", "--b2", "-0.03", "--lam", "-6", "--alpha", "0.2", "--beta", "0.3"]
    out = qcar_cli("resonance", "critical-force", "primary", *args, "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["F_critical"] == pytest.approx(R.critical_force("primary", _params("primary")).F_critical, rel=1e-12)
    sw = qcar_cli("resonance", "sweep", "primary", "--sigma", "0.1", "--F0", "0.5", "--tau-max", "2.8",
                  "--tau-count", "5", "--lam", "-6", "--alpha", "0.2", "--beta", "0.3", "--b1", "0.05", "--json")
    assert sw.returncode == 0, sw.stderr
    rows = json.loads(sw.stdout)["rows"]
    assert rows and all(set(q) == {"tau", "r", "stable"} for q in rows)


@pytest.mark.parametrize("argv", [
    ["resonance", "primary", "--sigma", "0", "--F0", "0.3", "--tau", "-0.1"],
    ["resonance", "primary", "--sigma", "nan", "--F0", "0.3"],
    ["resonance", "quartic", "--sigma", "0", "--F0", "0.3"],
    ["resonance", "critical-force", "primary", "--tau", "0.01"],      # paper's alpha < 0: no critical force
    ["resonance", "superharmonic", "--sigma", "2", "--F0", "1"],       # Omega = 1, Lambda infinite
])
def test_cli_refusals(qcar_cli, argv):
    out = qcar_cli(*argv, "--json")
    assert out.returncode == 2
    assert out.stdout == ""
    assert out.stderr.strip()


def test_batched_positive_roots_are_numpy_roots_row_by_row():
    """The stacked companion matrices give exactly what numpy.roots gives for each row, zero coefficients at
    either end included."""
    from qcar.resonance import _positive_real_roots_rows

    rng = np.random.default_rng(1)
    for degree in (2, 3, 4):
        rows = rng.normal(size=(600, degree + 1))
        rows[::7, 0] = 0.0
        rows[::11, -1] = 0.0
        rows[::13, :2] = 0.0
        rows[5] = 0.0
        rows[6, :-1] = 0.0
        for row, got in zip(rows, _positive_real_roots_rows(rows)):
            ref = np.roots(row) if np.any(row) else np.empty(0)
            ref = np.sort(ref[ref.imag == 0.0].real)
            np.testing.assert_array_equal(got, ref[ref > 0.0])
