"""Declared models (qcar.models) through the commands that took only Eq. (5) before: the exact force response
and critical force by continuation, and the sweeps. Each is checked against an independent result: linear
theory, the first-order cusp of the Lindstedt backbone, the linear characteristic roots."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from qcar import models, stability, sweep
from qcar.errors import InputError

SHIPPED = Path(__file__).resolve().parents[2] / "examples" / "models"

pytestmark = pytest.mark.xdist_group("declared-models")   # one worker compiles a declared model's kernels once


def test_the_force_response_of_a_declared_model_starts_at_its_linear_amplitude(qcar_main):
    # at a small force the asymmetric spring is linear: r = F0 / |1 − Ω² + iαΩ| (the y², y³ terms are O(r²))
    res = qcar_main("continuation", "force-response", "--model", str(SHIPPED / "asymmetric-spring.toml"),
                    "--coef", "alpha=0.1", "--omega", "0.9", "--F0-range", "0.001", "0.05", "--density", "6",
                    "--seeds", "0", "--simulate", "0", "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    first = min(out["points"], key=lambda p: p["F0"])
    linear = first["F0"] / abs(1 - 0.9**2 + 1j * 0.1 * 0.9)
    assert first["amplitude"] == pytest.approx(linear, rel=1e-3)
    assert out["residual_max"] < 1e-8 and all(p["stable"] for p in out["points"])
    # with the force the response grows, and the asymmetric spring's mean offset shows in max|y1| > amplitude
    top = max(out["points"], key=lambda p: p["F0"])
    assert top["amplitude"] > 10 * first["amplitude"] and top["max_abs_y1"] > top["amplitude"]


def test_the_exact_critical_force_of_an_asymmetric_spring_is_near_its_backbone_cusp(qcar_main):
    # first-order theory on the Lindstedt backbone Ω = 1 + κa², κ = 3a3/8 − 5a2²/12, with damping μ = α/2:
    # a²[(σ − κa²)² + μ²] = (F/2)² has a triple root at σ = √3 μ sign κ, F_c = 2 (8√3 μ³ / (9|κ|))^(1/2).
    # The exact cusp (continuation of the folds, amplitude ≈ 1) differs by the theory's next order: a few %.
    a2, a3, alpha = 0.5, 0.1, 0.1
    kappa, mu = 3 * a3 / 8 - 5 * a2**2 / 12, alpha / 2
    F_theory = 2 * math.sqrt(8 * math.sqrt(3) * mu**3 / (9 * abs(kappa)))
    om_theory = 1 + math.copysign(math.sqrt(3) * mu, kappa)
    res = qcar_main("continuation", "critical-force", "--model", str(SHIPPED / "asymmetric-spring.toml"),
                    "--coef", f"alpha={alpha}", "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["type"] == "cusp"
    assert out["F_critical"] == pytest.approx(F_theory, rel=0.06)
    assert out["omega"] == pytest.approx(om_theory, abs=0.01)


def test_a_stability_sweep_of_a_declared_model_sees_its_linear_part_only(tmp_path):
    # without feedback the rightmost root of μ² + αμ + 1 is −α/2 (α < 2); the quadratic damper's c·v|v|
    # vanishes in the linearisation, so sweeping c changes nothing
    m = models.load(SHIPPED / "quadratic-damper.toml")
    spec = sweep.make_spec("stability", ("alpha", 0.02, 0.4, 3), ("c", 0.0, 0.5, 2), {"b1": 0.0, "b2": 0.0},
                           model=m)
    assert spec.model["terms"]["c"] == "v*|v|"
    res = sweep.run_sweep(spec, tmp_path / "s", scheduler="serial", progress=False)
    alphas = spec.x.values()
    for row in res.arrays["rightmost_real"]:
        assert row == pytest.approx(-alphas / 2, abs=1e-9)
    # with feedback, every point is the declared model's own rightmost root there
    spec = sweep.make_spec("stability", ("b1", -0.3, 0.3, 2), ("b2", -0.3, 0.3, 2), {"tau": 0.4}, model=m)
    res = sweep.run_sweep(spec, tmp_path / "f", scheduler="serial", progress=False)
    for i, b2 in enumerate(spec.y.values()):
        for j, b1 in enumerate(spec.x.values()):
            want = stability.rightmost_roots(m.replace(b1=b1, b2=b2, tau=0.4), count=1).spectral_abscissa
            assert res.arrays["rightmost_real"][i, j] == pytest.approx(want, abs=1e-10)


def test_a_basin_sweep_of_a_declared_model_is_its_basins(qcar_main, tmp_path):
    from qcar import basins

    res = qcar_main("sweep", "basin", "--model", str(SHIPPED / "quadratic-damper.toml"), "--x", "c", "0", "0.2", "2",
                    "--y", "F0", "0.3", "0.3", "1", "--escape", "1.5", "--grid", "8", "--periods", "3",
                    "--scheduler", "serial", "--out", str(tmp_path / "b"), "--json", "--quiet")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    for j, c in enumerate(out["x"]):
        b = basins.safe_basin(models.load(SHIPPED / "quadratic-damper.toml", c=c, F0=0.3), grid=8, periods=3,
                              escape=1.5)
        assert out["values"][0][j] == pytest.approx(float(np.mean(b.safe)))
    assert out["values"][0][1] > out["values"][0][0]      # the quadratic damper keeps more states safe


def test_declared_sweeps_refuse_what_they_cannot_do(qcar_main, tmp_path):
    m = models.load(SHIPPED / "quadratic-damper.toml")
    with pytest.raises(InputError, match="does not apply"):    # a hardening spring: no saddle connection
        sweep.make_spec("melnikov", ("b1", 0, 1, 2), ("b2", 0, 1, 2), model=m)
    spring = models.load(SHIPPED / "asymmetric-spring.toml")
    with pytest.raises(InputError, match="lam"):          # the paper's cubic stiffness is not this model's
        sweep.make_spec("basin", ("b1", 0, 1, 2), ("lam", 0, 1, 2), {"escape": 1.0}, model=spring)
    res = qcar_main("sweep", "stability", "--model", str(SHIPPED / "quadratic-damper.toml"), "--x", "c", "0", "1",
                    "2", "--y", "b1", "0", "1", "2", "--coef", "c=0.3", "--out", str(tmp_path / "x"))
    assert res.returncode == 2 and "swept" in res.stderr and not (tmp_path / "x").exists()


def test_figures_of_a_declared_model_are_its_studys(qcar_main, tmp_path):
    res = qcar_main("figures", "--model", str(SHIPPED / "quadratic-damper.toml"), "--coef", "F0=0.01", "--only",
                    "roots", "resonance", "--out", str(tmp_path / "f"), "--json")
    assert res.returncode == 0, res.stderr
    files = json.loads(res.stdout)["files"]
    assert [Path(f).name for f in files] == ["roots.png", "primary_resonance.png"]
    assert sorted(p.name for p in (tmp_path / "f").glob("*.png")) == ["primary_resonance.png", "roots.png"]
    assert all(Path(f).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for f in files)
    for bad, word in ((["--only", "basin"], "--escape"), (["--only", "fig2"], "fig2"), (["--lam", "0.1"], "--coef")):
        res = qcar_main("figures", "--model", str(SHIPPED / "quadratic-damper.toml"), *bad, "--out",
                        str(tmp_path / "g"))
        assert res.returncode == 2 and word in res.stderr and not (tmp_path / "g").exists(), res.stderr


def test_a_branch_is_continued_in_a_declared_terms_coefficient():
    # the asymmetric spring's orbit at Ω = 0.7 continued in its quadratic stiffness a2 from 0 to 0.6: at every
    # point the orbit is the settled motion of the model at that a2 (scipy's DOP853 on the emitted field, τ = 0)
    from scipy.integrate import solve_ivp

    from qcar.orbits import continue_orbit
    from qcar.orbits.fourier import continuation_parameters, solve_orbit

    m = models.load(SHIPPED / "asymmetric-spring.toml", a2=0.0, alpha=0.1, F0=0.1, Omega=0.7)
    assert {"a2", "a3", "alpha"} <= set(continuation_parameters(m))
    branch = continue_orbit(solve_orbit(m), "a2", 0.0, 0.6, points=6)
    pts = branch.points
    assert pts[-1].parameter == pytest.approx(0.6) and all(bp.stable for bp in pts)
    for bp in pts[:: max(1, len(pts) // 3)]:
        mm = bp.orbit.model
        f, args = mm.field.rhs, mm.rhs_args()
        sol = solve_ivp(lambda t, y: f(y[0], y[1], y[0], y[1], t, *args), (0.0, 300.0), [0.0, 0.0],
                        method="DOP853", rtol=1e-11, atol=1e-12, dense_output=True)
        t = np.linspace(300.0 - 2 * math.pi / 0.7, 300.0, 4001)
        y = sol.sol(t)[0]
        on_orbit = bp.orbit.evaluate(np.linspace(0.0, bp.orbit.period, 4001))[0]
        assert y.max() == pytest.approx(on_orbit.max(), abs=1e-6), mm.a2
        assert y.min() == pytest.approx(on_orbit.min(), abs=1e-6), mm.a2
    # the quadratic term shifts the orbit's mean (its zeroth harmonic) downwards as a2 grows
    means = [float(np.mean(bp.orbit.values[0])) for bp in pts]
    assert means[0] == pytest.approx(0.0, abs=1e-9) and means[-1] < -1e-3


def test_the_quadratic_dampers_branch_is_continued_across_its_peak(qcar_main):
    # v|v| is non-smooth: the orbit is resolved by its Fourier tail (qcar.orbits.fourier.resolved), and the
    # branch goes through the peak; each orbit is the settled simulation (DOP853 on the emitted field)
    from scipy.integrate import solve_ivp

    res = qcar_main("continuation", "frequency-response", "--model", str(SHIPPED / "quadratic-damper.toml"),
                    "--F0", "0.02", "--omega-range", "0.99", "1.03", "--density", "4", "--seeds", "0",
                    "--simulate", "0", "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["branches"][0]["end"] == "range"
    peak = max(out["points"], key=lambda p: p["amplitude"])
    assert out["points"][0]["omega"] < peak["omega"] < out["points"][-1]["omega"]    # the peak is inside
    m = models.load(SHIPPED / "quadratic-damper.toml", F0=0.02)
    for p in (out["points"][0], peak):
        mm = m.replace(Omega=p["omega"])
        f, args = mm.field.rhs, mm.rhs_args()
        sol = solve_ivp(lambda t, y: f(y[0], y[1], y[0], y[1], t, *args), (0.0, 700.0), [0.0, 0.0],
                        method="DOP853", rtol=1e-11, atol=1e-12, dense_output=True)
        t = np.linspace(700.0 - 2 * math.pi / p["omega"], 700.0, 4001)
        assert np.max(np.abs(sol.sol(t)[0])) == pytest.approx(p["max_abs_y1"], abs=1e-5), p["omega"]


def test_a_melnikov_sweep_of_a_declared_softening_spring_is_eq_14s_threshold(tmp_path):
    # Eq. (5) declared in a model file, softening: the threshold by quadrature along the numerically computed
    # heteroclinic orbits (qcar.melnikov.declared_threshold) at each point is Eq. (14)'s closed form
    from qcar.melnikov import critical_forcing
    from qcar.model import Model

    kw = dict(lam=-0.5, alpha=0.05, beta=0.02, tau=0.3, Omega=1.2)
    m = models.load(SHIPPED / "paper.toml", **kw)
    spec = sweep.make_spec("melnikov", ("b1", -0.2, 0.2, 2), ("b2", 0.0, 0.1, 2), model=m)
    res = sweep.run_sweep(spec, tmp_path / "m", scheduler="serial", progress=False)
    for i, b2 in enumerate(spec.y.values()):
        for j, b1 in enumerate(spec.x.values()):
            want = critical_forcing(Model(**kw, b1=b1, b2=b2))
            assert res.arrays["F0c"][i, j] == pytest.approx(want, rel=1e-6)
