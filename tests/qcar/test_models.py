"""A user's declared model (qcar.models): the model file, its derivation and cache, and the shipped models
against independent results (textbook formulas integrated with scipy on the emitted field, and qcar.dde)."""

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from qcar import models
from qcar.errors import InputError
from qcar.model import DeclaredModel, Model

REPO = Path(__file__).resolve().parents[2]
SHIPPED = REPO / "examples" / "models"

pytestmark = pytest.mark.xdist_group("declared-models")   # one worker compiles a declared model's kernels once


def _write(tmp_path, text, name="m.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def _free(model, y0, t_end, **kw):
    """The declared model's emitted field integrated by scipy's DOP853 (τ = 0: an ODE), as (t, y1, y2)."""
    args = model.rhs_args()
    f = model.field.rhs
    sol = solve_ivp(lambda t, y: f(y[0], y[1], y[0], y[1], t, *args), (0.0, t_end), y0, method="DOP853",
                    rtol=1e-11, atol=1e-12, dense_output=True, **kw)
    assert sol.success
    return sol


# ------------------------------------------------------------------------------------------ the file

@pytest.mark.parametrize("text, why", [
    ("[terms]\nc = 'v'\n[values]\nc = 1.0\n", "no \\[model\\] table"),
    ("[model]\nname = 'x'\n[values]\n", "no \\[terms\\] table"),
    ("[model]\nname = 'x'\n[terms]\nc = 'v'\n", "no \\[values\\] table"),
    ("[model]\nname = 'x'\n[terms]\nc = 'v'\n[values]\nc = 1.0\n[road]\nA = 1\n", "a section \\[road\\]"),
    ("[model]\nname = 'x'\nkind = 'y'\n[terms]\nc = 'v'\n[values]\nc = 1.0\n", "exactly one key"),
    ("[model]\nname = 'x'\n[terms]\nc = 3\n[values]\nc = 1.0\n", "is not text"),
    ("[model]\nname = 'x'\n[terms]\nc = 'v'\n[values]\nc = nan\n", "not a finite number"),
    ("[model]\nname = 'x'\n[terms]\nc = 'v'\n[values]\nc = true\n", "not a finite number"),
    ("[model]\nname = 'x'\n[terms]\nc = 'v^4'\n[values]\nc = 1.0\n", "powers are 1, 2 or 3"),
    ("[model]\nname = 'x'\n[terms]\ntau = 'v'\n[values]\ntau = 1.0\n", "is taken"),
    ("[model]\nname = 'x'\n[terms]\nc = 'v'\nd = 'v'\n[values]\nc = 1.0\nd = 1.0\n", "monomial v twice"),
    ("[model]\nname = 'x'\n[terms]\nc = 'v'\n[values]\n", "needs a value of c"),
    ("[model]\nname = 'x'\n[terms]\nc = 'v'\n[values]\nc = 1.0\nzz = 2.0\n", "no coefficient 'zz'"),
    ("[model]\nname = 'x'\n[terms]\nc = 'v'\n[values]\nc = 1.0\ntau = -1.0\n", "tau"),
    ("[model]\nname = 'x'\n[terms]\nc = 'v'\n[values]\nc = 1.0\nfeedback_sign = 2.0\n", "feedback_sign"),
    ("[model]\nname = 'x'\n[terms]\nif = 'v'\n[values]\n'if' = 1.0\n", "keyword"),
    ("not toml [", "not"),
])
def test_a_faulty_model_file_is_one_sentence(tmp_path, text, why):
    with pytest.raises(InputError, match=why):
        models.load(_write(tmp_path, text))


def test_the_quadratic_damper_file_is_the_model_it_declares():
    m = models.load(SHIPPED / "quadratic-damper.toml", tau=0.3)
    assert isinstance(m, DeclaredModel) and m.declared and m.spec.name == "quadratic damper"
    assert (m.lam, m.alpha, m.beta, m.c, m.tau) == (0.08, 0.02, 0.0, 0.05, 0.3)
    assert m.replace(c=0.1).c == 0.1 and m.c == 0.05 and m.replace(c=0.05) == m and hash(m.replace(c=0.05)) == hash(m)
    with pytest.raises(AttributeError):
        m.c = 1.0
    # the emitted field at random points against the declared equation written out here
    rng = np.random.default_rng(3)
    for _ in range(50):
        y1, y2, d1, d2, t = rng.uniform(-2, 2, 5)
        got = m.field.rhs(y1, y2, d1, d2, t, *m.rhs_args())
        want = (-y1 - 0.08 * y1**3 - 0.02 * y2 - 0.05 * y2 * abs(y2) + (0.0 * d1 + 0.0 * d2)
                + 0.0 * math.sin(0.8 * t))
        assert got[0] == y2 and got[1] == pytest.approx(want, rel=1e-14, abs=1e-14)


def test_the_declared_jacobians_are_the_fields_derivatives():
    m = models.load(SHIPPED / "quadratic-damper.toml", tau=0.3, b1=0.4, b2=-0.2, F0=0.3)
    rng = np.random.default_rng(4)
    f, J, P = m.field.rhs, m.field.rhs_jacobian, m.field.rhs_parameter_jacobian
    args = m.rhs_args()
    names = ["t", "lam", "alpha", "beta", "c", "b1", "b2", "F0", "Omega"]
    for _ in range(20):
        x = rng.uniform(-1.5, 1.5, 5)
        x[1] += np.sign(x[1]) * 0.1          # away from v = 0, where v|v| has no second derivative
        jac = np.array(J(*x, *args), dtype=float).reshape(2, 4)
        for k in range(4):
            h = 1e-6
            up, dn = x.copy(), x.copy()
            up[k] += h
            dn[k] -= h
            fd = (np.array(f(*up, *args)) - np.array(f(*dn, *args))) / (2 * h)
            assert jac[:, k] == pytest.approx(fd, abs=1e-7)
        pj = np.array(P(*x, *args), dtype=float).reshape(2, len(names))
        vals = dict(zip(["lam", "alpha", "beta", "c", "b1", "b2", "F0", "Omega", "feedback_sign"], args))
        for k, name in enumerate(names):
            if name == "t":
                continue
            h = 1e-6
            up = m.replace(**{name: vals[name] + h}).rhs_args()
            dn = m.replace(**{name: vals[name] - h}).rhs_args()
            fd = (np.array(f(*x, *up)) - np.array(f(*x, *dn))) / (2 * h)
            assert pj[:, k] == pytest.approx(fd, abs=1e-7), name


def test_the_papers_model_file_is_the_papers_model():
    # paper.toml declares Eq. (5)'s terms and gives no values: the paper's car, and the same field code
    m = models.load(SHIPPED / "paper.toml", tau=0.4, b1=0.3, b2=0.8, F0=0.2624, feedback_sign=-1)
    ref = Model(tau=0.4, b1=0.3, b2=0.8, F0=0.2624, feedback_sign=-1)
    assert m.rhs_args() == ref.rhs_args()
    import inspect

    from generated import model as gen

    def body(fn):
        return inspect.getsource(fn).split('"""')[2]
    for name in ("rhs", "rhs_jacobian", "rhs_parameter_jacobian"):
        assert body(getattr(m.field, name)) == body(getattr(gen, name)), name


def test_the_derivation_is_cached_and_a_second_process_reads_it(tmp_path):
    text = (SHIPPED / "asymmetric-spring.toml").read_text().replace('name = "asymmetric spring"',
                                                                    'name = "asymmetric spring, cached"')
    path = _write(tmp_path, text)
    env = dict(os.environ, QCAR_CACHE_DIR=str(tmp_path / "cache"))
    code = ("import sys, json; from qcar import models; m = models.load(sys.argv[1]); "
            "print(json.dumps({'file': m.field.__file__, 'derived': 'derive.declaration' in sys.modules}))")
    runs = [json.loads(subprocess.run([sys.executable, "-c", code, str(path)], env=env, capture_output=True,
                                      text=True, check=True, timeout=300).stdout) for _ in range(2)]
    assert runs[0]["file"] == runs[1]["file"] and runs[0]["file"].startswith(str(tmp_path / "cache" / "models"))
    assert runs[0]["derived"] and not runs[1]["derived"]        # the second run derived nothing
    assert not [p for p in (tmp_path / "cache" / "models").iterdir() if p.name.startswith(".tmp")]


# ------------------------------------------------------------------------------------------ the shipped models

def test_van_der_pol_limit_cycle_has_amplitude_two():
    # y'' + y - mu (1 - y^2) y' = 0: for small mu the limit cycle is r = 2 + O(mu^2), from any start
    m = models.load(SHIPPED / "van-der-pol-duffing.toml")
    mu = -m.alpha
    assert m.c == mu and m.lam == 0.0 and mu <= 0.1
    for y0 in ([0.1, 0.0], [3.5, 0.0]):
        sol = _free(m, y0, 600.0)
        t = np.linspace(500.0, 600.0, 20001)
        amp = np.max(np.abs(sol.sol(t)[0]))
        assert amp == pytest.approx(2.0, abs=2 * mu**2), y0


def test_quadratic_damper_at_resonance_has_its_equivalent_damping_amplitude():
    # y'' + y + c v|v| = F0 sin t: the equivalent viscous damping of c v|v| at amplitude r and frequency 1 is
    # (8/(3 pi)) c r (energy per cycle c r^3 int |cos|^3 = (8/3) c r^3), so at resonance pi F0 r = (8/3) c r^3,
    # r^2 = 3 pi F0 / (8 c) (to first order in c r)
    # (integrated by qcar.dde on the declared field: the scipy agreement is tested below)
    from qcar import dde

    F0 = 0.002
    m = models.load(SHIPPED / "quadratic-damper.toml", lam=0.0, alpha=0.0, beta=0.0, F0=F0, Omega=1.0)
    t = np.linspace(2800.0, 3000.0, 20001)
    errors = []
    for c in (0.05, 0.0125):                # a smaller c r is closer to first order
        r = math.sqrt(3 * math.pi * F0 / (8 * c))
        sol = dde.solve(m.replace(c=c), -r, 0.0, 3000.0, sample_times=t, quiet=True)
        amp = np.max(np.abs(sol.samples[:, 0, 0]))
        errors.append(abs(amp / r - 1))
    assert errors[0] < 1e-3 and errors[1] < errors[0], errors      # a wrong constant (pi/4 for 8/(3 pi)) is 8 %


def _period(sol, t0, t1):
    """The mean period of y1 between t0 and t1 from its upward zero crossings (interpolated)."""
    t = np.linspace(t0, t1, int((t1 - t0) * 200) + 1)
    y = sol.sol(t)[0]
    k = np.nonzero((y[:-1] < 0) & (y[1:] >= 0))[0]
    cross = t[k] - y[k] * (t[k + 1] - t[k]) / (y[k + 1] - y[k])
    return (cross[-1] - cross[0]) / (len(cross) - 1)


def test_asymmetric_spring_shifts_the_frequency_as_lindstedt_says():
    # y'' + y + a2 y^2 + a3 y^3 = 0: omega = 1 + (3 a3/8 - 5 a2^2/12) A^2 + O(A^3) (Lindstedt-Poincare)
    base = models.load(SHIPPED / "asymmetric-spring.toml", alpha=0.0)
    a2, a3, A = base.a2, base.a3, 0.05
    shift = (3 * a3 / 8 - 5 * a2**2 / 12) * A**2
    assert abs(shift) > 1e-4                # the example's values do not cancel
    sol = _free(base, [A, 0.0], 400.0)
    omega = 2 * math.pi / _period(sol, 0.0, 400.0)
    assert omega - 1 == pytest.approx(shift, rel=0.05), (omega - 1, shift)


def test_a_linear_term_shifts_the_linear_frequency_exactly(tmp_path):
    # y'' + y + k y = 0 oscillates at sqrt(1 + k)
    path = _write(tmp_path, "[model]\nname = 'stiffer'\n[terms]\nk = 'y'\n[values]\nk = 0.44\n")
    m = models.load(path)
    sol = _free(m, [0.3, 0.0], 200.0)
    assert 2 * math.pi / _period(sol, 0.0, 200.0) == pytest.approx(math.sqrt(1.44), rel=1e-7)


def test_the_integrator_takes_a_declared_model_and_agrees_with_scipy():
    # qcar.dde on the declared field (compiled for it) against DOP853 on the same emitted field
    from qcar import dde

    m = models.load(SHIPPED / "quadratic-damper.toml", F0=0.3, Omega=0.9)
    got = dde.solve(m, [0.1, -0.4], [0.0, 0.2], 30.0, quiet=True)
    for k, y0 in enumerate(([0.1, 0.0], [-0.4, 0.2])):
        ref = _free(m, y0, 30.0).sol(30.0)
        assert (got.y1[k], got.y2[k]) == pytest.approx(tuple(ref), abs=1e-8)


def test_simulate_and_derive_take_a_model_file(qcar_main, tmp_path):
    res = qcar_main("simulate", "--model", str(SHIPPED / "quadratic-damper.toml"), "--coef", "c=0.1", "--F0", "0.3",
                    "--y1", "0.1", "--y2", "0", "--t-end", "30", "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    m = models.load(SHIPPED / "quadratic-damper.toml", c=0.1, F0=0.3)
    ref = _free(m, [0.1, 0.0], 30.0).sol(30.0)
    assert (out["y1"], out["y2"]) == pytest.approx(tuple(ref), abs=1e-8)
    for bad, why in ((["--coef", "zz=1"], "no coefficient 'zz'"), (["--coef", "c"], "NAME=VALUE"),
                     (["--coef", "c=1", "--coef", "c=2"], "twice"),
                     (["--vehicle", str(REPO / "examples" / "vehicles" / "softening.toml")], "cannot be combined")):
        res = qcar_main("simulate", "--model", str(SHIPPED / "quadratic-damper.toml"), *bad, "--y1", "0.1", "--y2",
                        "0", "--t-end", "1")
        assert res.returncode == 2 and why in res.stderr, (bad, res.stderr)
    res = qcar_main("derive", "--model", str(SHIPPED / "quadratic-damper.toml"), "--out", str(tmp_path / "qd"))
    assert res.returncode == 0, res.stderr
    assert {p.name for p in (tmp_path / "qd").iterdir()} >= {"declaration.py", "model.py", "model.md"}
    assert "c*y2*abs(y2)" in (tmp_path / "qd" / "model.py").read_text()
    res = qcar_main("derive", "--model", str(SHIPPED / "quadratic-damper.toml"))
    assert res.returncode == 2 and "needs --out" in res.stderr


DOC = REPO / "docs" / "models.md"


@pytest.mark.parametrize("example", [line[2:].strip() for line in DOC.read_text().splitlines()
                                     if line.startswith("$ qcar ")])
def test_the_pages_examples_run(example, tmp_path, qcar_main):
    import shlex

    argv = [a.replace("examples/", str(REPO / "examples") + os.sep, 1) if a.startswith("examples/") else a
            for a in shlex.split(example)[1:]]
    r = qcar_main(*argv, cwd=tmp_path)
    assert r.returncode == 0, r.stderr


def test_the_pages_python_block_runs(capsys, monkeypatch):
    import re

    monkeypatch.chdir(REPO)
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S)
    assert blocks
    for block in blocks:
        exec(compile(block, "docs/models.md", "exec"), {"__name__": "docs_models"})
    assert "y1 at t = 50" in capsys.readouterr().out


# ------------------------------------------------------------------------------------------ linear stability

def test_the_roots_of_a_declared_model_solve_its_own_characteristic_equation(tmp_path):
    # y'' + y + k y + alpha v + c v|v| = s (b1 y(t-tau) + b2 v(t-tau)): linearised at 0 the |v| term vanishes,
    # mu^2 + alpha mu + 1 + k - s (b1 + b2 mu) e^{-mu tau} = 0 (written out here)
    from qcar.stability import rightmost_roots

    path = _write(tmp_path, "[model]\nname = 'stiffer, quadratic damper'\n[terms]\nk = 'y'\nalpha = 'v'\n"
                            "c = 'v*|v|'\n[values]\nk = 0.44\nalpha = 0.05\nc = 0.3\n")
    for sign in (1, -1):
        m = models.load(path, b1=0.3, b2=0.2, tau=0.4, feedback_sign=sign)
        res = rightmost_roots(m, count=4)
        z = res.roots
        p = z**2 + 0.05 * z + 1.44 - sign * (0.3 + 0.2 * z) * np.exp(-z * 0.4)
        assert np.all(np.abs(p) < 1e-9), p
        # the paper's model with the same linear part has other roots (its stiffness is 1, not 1 + k)
        ref = rightmost_roots(Model(alpha=0.05, b1=0.3, b2=0.2, tau=0.4, feedback_sign=sign), count=4)
        assert abs(ref.spectral_abscissa - res.spectral_abscissa) > 1e-3


def test_the_spectral_abscissa_is_the_growth_rate_of_a_simulated_small_motion(qcar_main):
    # the quadratic damper near y = 0 grows (or decays) at Re of its rightmost root: qcar.dde against the roots
    from qcar import dde

    res = qcar_main("stability", "roots", "--model", str(SHIPPED / "quadratic-damper.toml"), "--tau", "0.4",
                    "--b1", "0.3", "--b2", "0.2", "--count", "2", "--json")
    assert res.returncode == 0, res.stderr
    sigma = json.loads(res.stdout)["spectral_abscissa"]
    m = models.load(SHIPPED / "quadratic-damper.toml", tau=0.4, b1=0.3, b2=0.2)
    t = np.arange(0.0, 200.0, 0.01)
    y = dde.solve(m, 1e-7, 0.0, 200.0, sample_times=t, quiet=True).samples[:, 0, 0]
    k = np.nonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:]) & (t[1:-1] > 60.0))[0] + 1
    slope = np.polyfit(t[k], np.log(y[k]), 1)[0]
    assert abs(sigma) > 0.01 and slope == pytest.approx(sigma, abs=2e-4), (slope, sigma)


# ------------------------------------------------------------------------------------------ basins

def test_the_safe_basin_of_a_declared_model_is_what_each_trajectory_does(qcar_main, tmp_path):
    # qcar basin --model against DOP853 on the emitted field, cell by cell (τ = 0: the fate of each start is
    # whether max |y1| over the periods exceeds the escape radius); cells within 1 % of the radius are left out
    npy = tmp_path / "safe.npy"
    res = qcar_main("basin", "--model", str(SHIPPED / "quadratic-damper.toml"), "--F0", "0.3", "--omega", "1.2",
                    "--escape", "1.5", "--grid", "8", "--periods", "3", "--npy", str(npy), "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    safe = np.load(npy)
    m = models.load(SHIPPED / "quadratic-damper.toml", F0=0.3, Omega=1.2)
    w = out["window"]
    t_end = 3 * 2 * math.pi / 1.2
    checked = 0
    for i, y2 in enumerate(np.linspace(w[2], w[3], 8)):
        for j, y1 in enumerate(np.linspace(w[0], w[1], 8)):
            sol = _free(m, [y1, y2], t_end)
            peak = np.max(np.abs(sol.sol(np.linspace(0.0, t_end, 4001))[0]))
            if abs(peak - 1.5) < 0.015:
                continue
            assert bool(safe[i, j]) == (peak <= 1.5), (y1, y2, peak)
            checked += 1
    assert checked >= 40 and 0 < safe.mean() < 1
    res = qcar_main("basin", "--model", str(SHIPPED / "quadratic-damper.toml"), "--grid", "8")
    assert res.returncode == 2 and "--escape" in res.stderr


# ------------------------------------------------------------------------------------------ periodic orbits

def test_continued_orbits_of_a_smooth_declared_model_are_its_simulated_steady_states(qcar_main):
    # the asymmetric spring (smooth: Fourier collocation converges spectrally) away from resonance: each
    # continued orbit's max |y1| is that of the settled simulation (DOP853 on the emitted field) at its Omega
    res = qcar_main("continuation", "frequency-response", "--model", str(SHIPPED / "asymmetric-spring.toml"),
                    "--coef", "alpha=0.1", "--F0", "0.05", "--omega-range", "0.6", "0.7", "--density", "6",
                    "--seeds", "0", "--simulate", "0", "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["residual_max"] < 1e-8 and len(out["branches"]) == 1
    m = models.load(SHIPPED / "asymmetric-spring.toml", alpha=0.1, F0=0.05)
    for p in out["points"][:: max(1, len(out["points"]) // 3)]:
        om = p["omega"]
        sol = _free(m.replace(Omega=om), [0.0, 0.0], 400.0)
        t = np.linspace(400.0 - 3 * 2 * math.pi / om, 400.0, 6001)
        assert np.max(np.abs(sol.sol(t)[0])) == pytest.approx(p["max_abs_y1"], rel=2e-4), om
        assert p["stable"]


@pytest.mark.parametrize("bad", ["", "/nonexistent/model.toml", "."])
def test_an_unreadable_model_file_is_one_sentence_and_exit_2(qcar_main, bad):
    res = qcar_main("simulate", "--model", bad, "--y1", "0.1", "--y2", "0", "--t-end", "1")
    assert res.returncode == 2 and "--model" in res.stderr and len(res.stderr.strip().splitlines()) == 1, res.stderr


# ------------------------------------------------------------------------------------------ primary resonance

def test_averaging_of_the_papers_model_file_is_the_multiple_scales_response():
    # two derivations (first-order averaging of the declaration; Section 5's multiple scales of Eq. (5))
    # must give the same amplitudes and stability
    from qcar import resonance

    sigma = np.linspace(-0.3, 0.4, 71)
    for kw in (dict(F0=0.02), dict(F0=0.05, b1=0.1, b2=-0.05, tau=0.3), dict(F0=0.3, b1=0.3, b2=0.8, tau=0.4,
                                                                             feedback_sign=-1)):
        got = resonance.frequency_response("primary", sigma, models.load(SHIPPED / "paper.toml", **kw))
        ref = resonance.frequency_response("primary", sigma, Model(**kw))
        assert np.allclose(got.r[:, :3], ref.r, rtol=1e-9, equal_nan=True), kw
        assert np.array_equal(got.stable[:, :3], ref.stable), kw
        assert np.isnan(got.r[:, 3:]).all()


def test_the_averages_of_every_kind_of_term_are_their_quadratures(tmp_path):
    # S(r) = <h sin psi>, C(r) = <h cos psi> of y = r cos psi, v = -r sin psi against a 4096-point trapezoid
    # rule (spectrally accurate for a periodic integrand; the |.| kinks make it second order, ample here)
    terms = {"k1": "y", "k2": "y^2", "k3": "y*v", "k4": "v^2", "k5": "y*|y|", "k6": "v*|v|", "k7": "y^2*v",
             "k8": "y*v^2", "k9": "v^3", "k10": "y^3", "k11": "v"}
    vals = {k: 0.1 * (i + 1) * (-1) ** i for i, k in enumerate(terms)}
    text = "[model]\nname = 'every term'\n[terms]\n" + "".join(f"{k} = '{m}'\n" for k, m in terms.items()) + \
        "[values]\n" + "".join(f"{k} = {v}\n" for k, v in vals.items())
    m = models.load(_write(tmp_path, text), b1=0.3, b2=-0.2, tau=0.7, feedback_sign=-1)
    psi = np.linspace(0.0, 2 * np.pi, 1 << 16, endpoint=False)
    for r in (0.3, 1.7):
        y, v = r * np.cos(psi), -r * np.sin(psi)
        h = sum(vals[k] * {"y": y, "y^2": y**2, "y*v": y * v, "v^2": v**2, "y*|y|": y * abs(y),
                           "v*|v|": v * abs(v), "y^2*v": y**2 * v, "y*v^2": y * v**2, "v^3": v**3, "y^3": y**3,
                           "v": v}[mono] for k, mono in terms.items())
        b1, b2, tau, sign = 0.3, -0.2, 0.7, -1
        h = h - sign * (b1 * r * np.cos(psi - tau) + b2 * (-r * np.sin(psi - tau)))   # - s (b1 y(t-τ) + b2 v(t-τ))
        S, C = m.field.primary_averages(r, *[m.as_dict()[k] for k in terms], 0.3, -0.2, 0.7, -1)
        assert S == pytest.approx(np.mean(h * np.sin(psi)), abs=1e-9)
        assert C == pytest.approx(np.mean(h * np.cos(psi)), abs=1e-9)


def test_the_quadratic_dampers_primary_resonance_is_its_simulated_response(qcar_main):
    # qcar resonance primary --model against the settled simulation (qcar.dde) at Omega = 1 + sigma: the
    # amplitude of the settled motion agrees to first order (here ~1 %)
    from qcar import dde

    res = qcar_main("resonance", "primary", "--model", str(SHIPPED / "quadratic-damper.toml"), "--F0", "0.01",
                    "--sigma", "-0.05", "0", "0.05", "--json")
    assert res.returncode == 0, res.stderr
    pts = json.loads(res.stdout)["points"]
    assert len(pts) == 3 and all(p["stable"] for p in pts)
    m = models.load(SHIPPED / "quadratic-damper.toml", F0=0.01)
    for p in pts:
        om = 1 + p["sigma"]
        T = 2 * math.pi / om
        t_end = 150 * T
        t = np.linspace(t_end - 2 * T, t_end, 2001)
        y = dde.solve(m.replace(Omega=om), 0.0, 0.0, t_end, sample_times=t, quiet=True).samples[:, 0, 0]
        assert (y.max() - y.min()) / 2 == pytest.approx(p["r"], rel=0.03), p


# ------------------------------------------------------------------------------------------ the report

def test_report_of_a_declared_model(qcar_main, tmp_path):
    out = tmp_path / "rep"
    res = qcar_main("report", "--model", str(SHIPPED / "quadratic-damper.toml"), "--coef", "F0=0.01", "--coef",
                    "tau=0.3", "--coef", "b1=0.02", "--escape", "1.0", "--grid", "8", "--periods", "3", "--out",
                    str(out), "--json")
    assert res.returncode == 0, res.stderr
    data = json.loads(res.stdout)
    assert data == json.loads((out / "report.json").read_text())
    assert {p.name for p in out.iterdir()} >= {"report.md", "roots.png", "primary_resonance.png", "basin.png",
                                                "primary_resonance.csv"}
    # its verdicts: stable (a damped car with a small gain), and averaging within 5 % of the simulations
    # near resonance (first order: the quadratic damper's amplitude is tested on its own above)
    assert data["stability"]["stable"] and data["stability"]["margin"] > 0
    assert data["resonance"]["averaging_agrees"] and not data["warnings"]
    assert len(data["resonance"]["checks"]) == 3
    assert data["basin"] is not None and 0 < data["basin"]["safe_fraction"] <= 1
    # Section 3's chart and the Hopf criticality (v|v| gives r' = mu r + kappa r|r|, kappa < 0: supercritical)
    assert data["chart"]["tau"] == 0.3 and data["chart"]["stable_area"] > 0
    assert data["hopf"]["normal_form"] == "r' = mu r + kappa r|r|" and data["hopf"]["counts"]["supercritical"] > 0
    assert not data["hopf"]["counts"].get("subcritical")
    # a hardening spring has no saddle: no Melnikov threshold, and why
    assert data["melnikov"] is None and "no saddle" in data["melnikov_reason"]
    # a small forcing of a damped car: a periodic response, its largest Lyapunov exponent negative, below the
    # linear decay rate −alpha/2 (the quadratic damper adds damping)
    ly = data["lyapunov"]
    assert ly["motion"] == "regular" and ly["ci"][1] < -0.02 / 2
    assert "stability_chart.png" in {p.name for p in out.iterdir()}
    # v|v| is non-smooth: the hard-forced resonances are not derived, and the report says why
    assert not data["hard_resonances"] and not data["not_applicable"]
    assert all("non-smooth" in why for why in data["hard_resonance_reasons"].values())
    text = (out / "report.md").read_text()
    assert "# Report: quadratic damper" in text and "## Superharmonic resonance" in text
    for bad, why in ((["--vehicle", str(REPO / "examples" / "vehicles" / "softening.toml")], "not allowed with"),
                     (["--coef", "zz=1"], "no coefficient 'zz'")):
        r = qcar_main("report", "--model", str(SHIPPED / "quadratic-damper.toml"), *bad, "--out", str(tmp_path / "x"))
        assert r.returncode == 2 and why in r.stderr, r.stderr
        assert not (tmp_path / "x").exists()
    r = qcar_main("report", "--vehicle", str(REPO / "examples" / "vehicles" / "softening.toml"), "--escape", "1",
                  "--out", str(tmp_path / "y"))
    assert r.returncode == 2 and "go with --model" in r.stderr


# ------------------------------------------------------------------------------------------ a term added

ADDED_TERM = """[model]
name = "quadratic damper"
[terms]
lam = "y^3"
alpha = "v"
beta = "v^3"
c = "v*|v|"
[values]
c = 0.0
"""
"""Eq. (5)'s terms with one term added (c v|v|): a temporary declaration, for the next test. It declares what
examples/models/quadratic-damper.toml declares (its name and terms), so the two share one derivation and one set
of compiled kernels (the cache is keyed on the declaration)."""


def test_an_added_term_reaches_every_analysis_that_takes_a_declared_model(tmp_path):
    # a temporary declaration of Eq. (5)'s terms plus c v|v|: with c = 0 every analysis must give Eq. (5)'s
    # answer for the same lam, alpha, beta (the paper's code path), and with c != 0 every one must change
    from qcar import basins, dde, hopf, lyapunov, melnikov, resonance, stability
    from qcar.orbits.fourier import solve_orbit

    kw = dict(lam=0.08, alpha=0.02, beta=0.01, b1=0.1, b2=0.05, tau=0.3, F0=0.05, Omega=0.95)
    paper = Model(**kw)
    off = models.load(_write(tmp_path, ADDED_TERM), **kw)
    on = off.replace(c=0.02)          # small: a v|v| orbit needs many Fourier nodes (docs/models.md)
    y0 = (np.array([0.1, 0.6, -0.9]), np.array([0.0, 0.3, 0.2]))

    def sim(m):
        s = dde.solve(m, *y0, 20.0, quiet=True)
        return np.concatenate([s.y1, s.y2])

    def roots(m):
        return stability.rightmost_roots(m, count=4).roots

    def averaged(m):
        return resonance.frequency_response("primary", np.linspace(-0.2, 0.2, 9), m).r[:, :3]

    def basin(m):          # the escape times (inf or nan where safe) say more than the safe set of 64 cells
        b = basins.safe_basin(m, grid=8, periods=2, escape=2.0, window=(-1.5, 1.5, -1.5, 1.5), refine=False)
        return np.where(b.safe, -1.0, b.escape_time)

    def orbit(m):          # a looser residual: v|v|'s kink slows the Fourier series' convergence (docs/models.md)
        return solve_orbit(m, tol=1e-6).max_abs_y1()

    def chart(m):          # the unstable-root counts of Section 3's chart (the linearisation only)
        return stability.stability_chart(m, b1_range=(-1.0, 1.0), b2_range=(-1.0, 1.0), grid=9).unstable_counts

    def hopf_coefficient(m):   # the coefficient that decides the criticality along the Hopf curve (F0 = 0)
        return np.array(hopf.normal_form_coefficient(m.unforced(), np.array([0.8, 1.0, 1.2]))[0])

    def exponent(m):
        return lyapunov.largest_lyapunov(m, 0.1, 0.0, 60.0).exponent

    def threshold(m):      # softened (lam < 0): the Melnikov threshold along the heteroclinic orbits
        m = m.replace(lam=-0.5)
        return melnikov.critical_forcing(m) if not m.declared else melnikov.declared_threshold(m).F0c

    for name, fn, linear_only in (("simulate", sim, False), ("stability roots", roots, True),
                                  ("stability chart", chart, True), ("Hopf criticality", hopf_coefficient, False),
                                  ("primary resonance", averaged, False), ("basin", basin, False),
                                  ("periodic orbit", orbit, False), ("Lyapunov exponent", exponent, False),
                                  ("Melnikov threshold", threshold, False)):
        a, b, c = fn(paper), fn(off), fn(on)
        tol = 1e-6 if name == "Melnikov threshold" else 1e-9     # a quadrature beside Eq. (14)'s closed form
        assert np.allclose(a, b, rtol=tol, atol=1e-12, equal_nan=True), name
        if linear_only:     # the linearisation at y = 0 does not see c v|v| (its derivative vanishes there)
            assert np.allclose(b, c, rtol=1e-12), name
        else:
            assert not np.allclose(b, c, rtol=1e-6, equal_nan=True), name
