"""qcar.lyapunov: the largest Lyapunov exponent against the two exact answers, and the batch contract."""

import json
import math

import numpy as np
import pytest

from qcar import dde, lyapunov
from qcar.cli import main
from qcar.errors import InputError
from qcar.model import Model
from qcar.stability import rightmost_roots

FIG10 = dict(b1=0.3, b2=0.8, tau=0.4, feedback_sign=-1)   # Fig. 10's gains under the figures' sign



@pytest.fixture(autouse=True)
def _default_limits(monkeypatch):
    """The limits of qcar.limits as shipped: an earlier in-process test may have configured others."""
    from qcar import limits

    monkeypatch.setattr(limits, "_OVERRIDE", {})

def test_kernel_cache_is_keyed_on_the_compiled_field_and_jacobian():
    from qcar import kernel_cache

    assert lyapunov._CACHE
    assert kernel_cache.depends(lyapunov._KERNELS) == (lyapunov._gen_model.rhs, lyapunov._gen_model.rhs_jacobian)


def test_command_defaults_are_the_solvers():
    from qcar.commands import lyapunov as command

    assert (command.DEFAULT_BLOCKS, command.DEFAULT_RENORMALIZE) == (lyapunov.DEFAULT_BLOCKS,
                                                                       lyapunov.DEFAULT_RENORMALIZE)


@pytest.mark.parametrize("model", [Model(**FIG10), Model(alpha=0.2), Model(alpha=3.0, b1=0.5, tau=0.7)],
                         ids=["delay, complex pair", "ode, complex pair", "delay, real root"])
def test_at_a_stable_equilibrium_it_is_the_rightmost_root(model):
    """From the origin the tangent equation is the linear DDE: the exponent is Re of the rightmost root."""
    root = rightmost_roots(model, count=2).roots[0]
    assert root.real < 0
    res = lyapunov.largest_lyapunov(model, 0.0, 0.0, 5000.0, transient=500.0)
    # the error is the bounded oscillation of log N about the exponential over the run (measured 1e-5 .. 6e-5
    # at t = 2000, 6.5e-6 at 20000); the requirement is 1e-3
    assert abs(res.exponent[0] - root.real) < 1e-4
    assert res.ci[0, 0] <= res.exponent[0] <= res.ci[0, 1]


def test_on_a_stable_forced_orbit_it_is_the_leading_floquet_exponent():
    """Fig. 10 gains, F0 = 0.2: log|mu_1|/T of the orbit's monodromy operator (qcar.orbits)."""
    from qcar.orbits import floquet_multipliers, solve_orbit

    m = Model(**FIG10, F0=0.2)
    orbit = solve_orbit(m)
    mult = floquet_multipliers(orbit, tol=1e-10).multipliers
    floquet = math.log(abs(mult[0])) / orbit.period
    y0 = orbit.evaluate([0.0])
    res = lyapunov.largest_lyapunov(m, y0[0], y0[1], 4000.0, transient=500.0)
    # measured difference 4.8e-5 (the run's finite length); the requirement is 1e-3
    assert abs(res.exponent[0] - floquet) < 1e-3 and abs(res.exponent[0] - floquet) < 2e-4


def test_renormalisation_interval_does_not_change_the_exponent():
    """Renormalisation divides by powers of two (exact): every interval gives the same tangent, to the bit."""
    m = Model(**FIG10, F0=0.3)
    y1, y2 = np.array([0.1, -0.4, 0.7]), np.array([0.0, 0.3, -0.2])
    runs = [lyapunov.largest_lyapunov(m, y1, y2, 300.0, renormalize=r) for r in (0.01, 0.5, 1.0, 7.3, 40.0)]
    for r in runs[1:]:
        np.testing.assert_array_equal(r.exponent, runs[0].exponent)
        np.testing.assert_array_equal(r.block_exponents, runs[0].block_exponents)


def test_batched_equals_one_at_a_time_bit_for_bit():
    m = Model(**FIG10, F0=0.4)
    rng = np.random.default_rng(7)
    y1, y2 = rng.uniform(-1.2, 1.2, 9), rng.uniform(-1.2, 1.2, 9)
    batch = lyapunov.largest_lyapunov(m, y1, y2, 200.0)
    assert batch.escaped.any() and not batch.escaped.all()       # both kinds in the batch
    for i in range(y1.size):
        one = lyapunov.largest_lyapunov(m, y1[i], y2[i], 200.0)
        for key in ("exponent", "ci", "block_exponents", "escaped", "escape_time", "y1", "y2"):
            np.testing.assert_array_equal(getattr(one, key)[0], getattr(batch, key)[i], err_msg=key)
    # a parameter batch (one model per lane: the per-lane kernel) as well, against the shared-coefficient kernel
    models = [m.replace(F0=f) for f in (0.1, 0.25, 0.4)]
    pbatch = lyapunov.largest_lyapunov(models, 0.2, 0.1, 200.0)
    for k, mk in enumerate(models):
        np.testing.assert_array_equal(lyapunov.largest_lyapunov(mk, 0.2, 0.1, 200.0).exponent[0],
                                      pbatch.exponent[k])
    mixed = lyapunov.largest_lyapunov([m] * y1.size + [m.replace(F0=0.1)], np.append(y1, 0.0), np.append(y2, 0.0),
                                      200.0)
    np.testing.assert_array_equal(mixed.exponent[:-1], batch.exponent)


def test_trajectory_is_the_basin_kernels():
    """The trajectory integrated beside the tangent is qcar.dde's (its final state is dense output, so the
    last bits may differ), with the same escapes."""
    m = Model(**FIG10, F0=0.5)
    y1 = np.linspace(-1.4, 1.4, 40)
    y2 = np.linspace(1.0, -1.0, 40)
    res = lyapunov.largest_lyapunov(m, y1, y2, 150.0)
    sol = dde.solve(m, y1, y2, 150.0, escape_radius=2 * m.saddle_distance)
    np.testing.assert_array_equal(res.escaped, sol.escaped)
    np.testing.assert_array_equal(res.escape_time, sol.escape_time)
    ok = ~res.escaped
    assert np.max(np.abs(res.y1[ok] - sol.y1[ok])) < 1e-14 and np.all(np.isnan(res.exponent[res.escaped]))


@pytest.mark.parametrize("kwargs,match", [
    (dict(model=[Model(tau=0.1), Model(tau=0.2)]), "same delay"),
    (dict(tangent=(0.0, 0.0)), "zero vector"),
    (dict(tangent=1.0), "two numbers"),
    (dict(transient=99.999), "fewer than"),
    (dict(t_end=0.0), "t_end"),
    (dict(blocks=1), "blocks"),
    (dict(renormalize=-1.0), "renormalize"),
    (dict(model=[]), "empty"),
])
def test_refusals(kwargs, match):
    args = dict(model=Model(), y1_0=0.1, y2_0=0.0, t_end=100.0)
    args.update(kwargs)
    with pytest.raises(InputError, match=match):
        lyapunov.largest_lyapunov(args.pop("model"), args.pop("y1_0"), args.pop("y2_0"), args.pop("t_end"), **args)


def test_command_json(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    argv = ["lyapunov", "--y1", "0", "--y2", "0", "--b1", "0.3", "--b2", "0.8", "--tau", "0.4",
            "--feedback-sign", "-1", "--t-end", "3000", "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"lyapunov_max", "ci", "escaped"} <= set(out)
    assert abs(out["lyapunov_max"] - rightmost_roots(Model(**FIG10)).roots[0].real) < 1e-3
    assert out["ci"][0] <= out["lyapunov_max"] <= out["ci"][1] and out["escaped"] is False
    assert not list(tmp_path.iterdir())


def _exit_code(argv) -> int:
    """``qcar ARGV`` in-process; argparse's own usage errors exit through SystemExit."""
    try:
        return main(argv)
    except SystemExit as exc:
        return exc.code


@pytest.mark.parametrize("extra", [
    [], ["--t-end", "0"], ["--t-end", "-5"], ["--t-end", "1e12"], ["--t-end", "10", "--transient", "20"],
    ["--t-end", "10", "--blocks", "1"], ["--t-end", "10", "--renormalize", "0"], ["--t-end", "10", "--step", "0"],
    ["--t-end", "10", "--escape", "-1"], ["--t-end", "10", "--tau", "-1"], ["--t-end", "10", "--lam", "nan"],
])
def test_command_refusals(extra, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert _exit_code(["lyapunov", "--y1", "0.1", "--y2", "0"] + extra) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and len(captured.err.strip().splitlines()) == 1 and "Traceback" not in captured.err
    assert not list(tmp_path.iterdir())


def test_lyapunov_map_is_the_sweep_of_the_point_exponent(capsys, tmp_path):
    """``qcar lyapunov-map`` (the sweep kind ``lyapunov``) gives at each grid point the exponent of qcar.lyapunov."""
    out = tmp_path / "map"
    argv = ["lyapunov-map", "--x", "F0", "0.1", "0.5", "3", "--y", "b2", "0.6", "0.8", "2", "--b1", "0.3",
            "--tau", "0.4", "--feedback-sign", "-1", "--t-end", "300", "--out", str(out), "--scheduler", "serial",
            "--quiet", "--json"]
    assert main(argv) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["kind"] == "lyapunov" and res["value_name"] == "lyapunov_max"
    for i, b2 in enumerate(res["y"]):
        for j, f0 in enumerate(res["x"]):
            m = Model(b1=0.3, b2=b2, tau=0.4, feedback_sign=-1, F0=f0)
            assert res["values"][i][j] == lyapunov.largest_lyapunov(m, 0.1, 0.0, 300.0).exponent[0]


def test_the_bounded_motions_of_the_paper_car():
    """What Section 4's verdict rests on: without feedback the unforced car is on its self-excited cycle
    (exponent 0), at F0 = 0.2 on a periodic orbit (exponent < 0), and at F0 = 0.315, just below the F0 where
    every motion escapes, on a chaotic attractor (exponent > 0; jitcdde_lyap gives 0.0796, benchmarks/)."""
    m = Model(feedback_sign=-1)
    assert abs(lyapunov.largest_lyapunov(m, 0.1, 0.0, 2000.0).exponent[0]) < 1e-3
    assert lyapunov.largest_lyapunov(m.replace(F0=0.2), 0.1, 0.0, 1000.0).exponent[0] < -0.3
    chaotic = m.replace(F0=0.315)
    y1, y2 = np.random.default_rng(1).uniform(-1.0, 1.0, (2, 64))
    periods = 2 * math.pi / chaotic.Omega * 64          # a whole number of forcing periods: the phase of t = 0
    sol = dde.solve(chaotic, y1, y2, periods, escape_radius=2 * chaotic.saddle_distance)
    k = int(np.argmin(sol.escaped))
    assert not sol.escaped[k]
    res = lyapunov.largest_lyapunov(chaotic, sol.y1[k], sol.y2[k], 3000.0, transient=500.0)
    assert not res.escaped[0] and res.ci[0, 0] > 0.05


def test_section4_report_and_figure(tmp_path, tiny_chaos_study):
    """The chaos section at a tiny resolution: every part is written, the figure drawn, the verdict given."""
    from qcar.figures import fig_chaos
    from qcar.reports import chaos as report

    text = report.section(tmp_path)
    (path,) = fig_chaos.make(tmp_path)
    assert path.name == "chaos_section4.png" and path.stat().st_size > 10_000
    for part in ("**Verdict.**", "#### no feedback", "#### Fig. 10 gains", "S_bb", "(chaos_section4.png)",
                 "(fig3_hopf.png)", "F0c = 0.251", "**Route to chaos** (no feedback", "doublings at F0 = 0.304"):
        assert part in text, part


@pytest.mark.parametrize("argv", [
    ["lyapunov-map", "--x", "bogus", "0", "1", "3", "--y", "b2", "0", "1", "2", "--out", "m"],
    ["lyapunov-map", "--x", "F0", "0", "1", "3", "--y", "b2", "0", "1", "2", "--t-end", "0", "--out", "m"],
    ["lyapunov-map", "--x", "F0", "0", "1", "3", "--y", "b2", "0", "1", "2", "--blocks", "1", "--out", "m"],
    ["lyapunov-map", "--x", "F0", "0", "1", "3", "--y", "b2", "0", "1", "2", "--t-end", "1e12", "--out", "m"],
    ["lyapunov-map", "--x", "F0", "0", "1", "3", "--y", "F0", "0", "1", "2", "--out", "m"],
])
def test_map_refusals(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert _exit_code(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and len(captured.err.strip().splitlines()) == 1 and "Traceback" not in captured.err
    assert not list(tmp_path.iterdir())
