"""qcar.dde: the RK4 delay integrator against an independent method-of-steps solution.

The reference integrates Eq. (5) one delay interval at a time with scipy's
DOP853 at rtol = atol = 1e-13, the delayed state taken from the previous
interval's dense output (or from the history): an independent method, sharing
only the generated right-hand side with qcar.dde.
"""

import json
import math
import os
import signal
import subprocess
import sys
import time

import numba
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from generated import model as gen_model
from qcar import dde
from qcar.model import Model
from qcar.studies.basins import panel_model

# Bounded trajectories need the stabilising sign of U for the paper's gains (see docs/basins.md).
STABLE = Model(b1=0.3, b2=0.8, tau=0.4, F0=0.2624, feedback_sign=-1)


def method_of_steps(params, y0, t_end, history=None, rtol=1e-13, atol=1e-13):
    """Dense solution of Eq. (5) on [0, t_end] by DOP853, one interval of length tau at a time."""
    tau = params.tau
    args = params.rhs_args()
    hist = history or (lambda s: (y0[0], y0[1]))
    pieces = []
    t0, y = 0.0, np.array(y0, dtype=float)

    def dense(s):
        k = min(int(s // tau), len(pieces) - 1) if tau > 0 else 0
        return pieces[k][2](s)

    while t0 < t_end - 1e-12:
        t1 = min(t0 + tau, t_end) if tau > 0 else t_end
        # on [k tau, (k+1) tau] the delayed state is the previous interval's solution (or the history
        # for k = 0): a jump of the history at t = 0 is seen only through the left limit, as it should be
        before = pieces[-1][2] if pieces else hist

        def f(t, u, before=before):
            d = before(t - tau) if tau > 0 else u
            return gen_model.rhs(u[0], u[1], d[0], d[1], t, *args)

        sol = solve_ivp(f, (t0, t1), y, method="DOP853", rtol=rtol, atol=atol, dense_output=True)
        assert sol.success
        pieces.append((t0, t1, sol.sol))
        t0, y = t1, sol.y[:, -1]
    return y, dense


@pytest.mark.parametrize("y0", [(0.2, 0.0), (-0.3, 0.25), (0.5, -0.2)])
def test_agrees_with_method_of_steps_over_50_time_units(y0):
    ref, _ = method_of_steps(STABLE, y0, 50.0)
    sol = dde.solve(STABLE, y0[0], y0[1], 50.0)
    assert not sol.escaped[0]
    # the brief's requirement: 1e-8 at the default step over 50 time units
    assert abs(sol.y1[0] - ref[0]) < 1e-8 and abs(sol.y2[0] - ref[1]) < 1e-8


def test_batch_of_states_each_agrees():
    y1 = np.array([0.2, -0.3, 0.5])
    y2 = np.array([0.0, 0.25, -0.2])
    sol = dde.solve(STABLE, y1, y2, 20.0)
    for k in range(3):
        ref, _ = method_of_steps(STABLE, (y1[k], y2[k]), 20.0)
        assert np.allclose([sol.y1[k], sol.y2[k]], ref, atol=1e-9, rtol=0)


def test_convergence_order_is_four():
    # errors against the tight method-of-steps reference at h, h/2, h/4; RK4 + Hermite gives order 4
    ref, _ = method_of_steps(STABLE, (0.4, 0.1), 20.0)
    steps = [0.1, 0.05, 0.025]
    errs = []
    for h in steps:
        s = dde.solve(STABLE, 0.4, 0.1, 20.0, step=h)
        errs.append(math.hypot(s.y1[0] - ref[0], s.y2[0] - ref[1]))
    orders = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    assert all(3.6 < p < 4.4 for p in orders), (errs, orders)


def test_nonconstant_and_discontinuous_history():
    # a smooth history, and one that jumps at t = 0 (history(0) != initial state)
    smooth = lambda s: (0.3 * math.cos(s), -0.3 * math.sin(s))  # noqa: E731
    jump = lambda s: (0.1, 0.05)  # noqa: E731
    for hist, y0 in ((smooth, (0.3, 0.0)), (jump, (0.35, -0.1))):
        ref, _ = method_of_steps(STABLE, y0, 30.0, history=hist)
        sol = dde.solve(STABLE, y0[0], y0[1], 30.0, history=hist)
        assert np.allclose([sol.y1[0], sol.y2[0]], ref, atol=1e-8, rtol=0)


def test_sampled_history_matches_callable():
    hist = lambda s: (0.3 * math.cos(s), -0.3 * math.sin(s))  # noqa: E731
    ts = np.linspace(-0.4, 0.0, 201)
    samples = (ts, 0.3 * np.cos(ts), -0.3 * np.sin(ts))
    a = dde.solve(STABLE, 0.3, 0.0, 10.0, history=hist)
    b = dde.solve(STABLE, 0.3, 0.0, 10.0, history=samples)
    # cubic spline of the samples: O(dt^4) ~ 1e-13 interpolation error
    assert abs(a.y1[0] - b.y1[0]) < 1e-9 and abs(a.y2[0] - b.y2[0]) < 1e-9


def test_zero_delay_is_the_ode():
    p = Model(b1=0.3, b2=0.8, tau=0.0, F0=0.2624, feedback_sign=-1)
    args = p.rhs_args()
    ref = solve_ivp(lambda t, u: gen_model.rhs(u[0], u[1], u[0], u[1], t, *args), (0, 30.0), [0.3, 0.1],
                    method="DOP853", rtol=1e-13, atol=1e-13)
    sol = dde.solve(p, 0.3, 0.1, 30.0)
    assert np.allclose([sol.y1[0], sol.y2[0]], ref.y[:, -1], atol=1e-9, rtol=0)


def test_dense_output_samples():
    times = np.array([7.3, 0.0, 3.14159, 12.005])  # off-grid and unsorted on purpose
    sol = dde.solve(STABLE, 0.2, 0.0, 12.5, sample_times=times)
    _, dense = method_of_steps(STABLE, (0.2, 0.0), 12.5)
    for k, tk in enumerate(times):
        ref = dense(tk) if tk > 0 else (0.2, 0.0)
        assert np.allclose(sol.samples[k, 0], ref, atol=1e-8, rtol=0), tk


@pytest.mark.parametrize("excess", [0.0, 3e-13, -3e-13])
def test_an_end_time_a_rounding_error_off_the_grid_is_the_last_grid_time(excess):
    """t_end = N h (1 + excess) with |excess| below the grid's 1e-12: the final state and a sample at t_end
    are the solution there (they were NaN when t_end fell a hair beyond the last grid point)."""
    h, _ = dde.grid_step(STABLE.tau, None)
    t_end = 1000 * h * (1 + excess)
    sol = dde.solve(STABLE, 0.2, 0.0, t_end, sample_times=[0.5 * t_end, t_end])
    _, dense = method_of_steps(STABLE, (0.2, 0.0), t_end)
    assert np.allclose([sol.y1[0], sol.y2[0]], dense(t_end), atol=1e-8, rtol=0)
    assert np.allclose(sol.samples[1, 0], dense(t_end), atol=1e-8, rtol=0)


def test_escape_time_and_cost():
    # uncontrolled oscillator started beyond the saddle at sqrt(-1/lam) escapes; one inside stays
    p = Model(F0=0.0)
    saddle = math.sqrt(-1 / p.lam)
    sol = dde.solve(p, [1.2 * saddle, 0.3 * saddle], [0.0, 0.0], 40.0, escape_radius=3.0,
                    sample_times=[0.5, 39.0])
    assert sol.escaped.tolist() == [True, False]
    assert np.isnan(sol.escape_time[1])
    # the crossing time of |y1| = 3 from an independent ODE solve (tau = 0 here), within one step
    args = p.rhs_args()
    ev = lambda t, u: abs(u[0]) - 3.0  # noqa: E731
    ev.terminal = True
    ref = solve_ivp(lambda t, u: gen_model.rhs(u[0], u[1], u[0], u[1], t, *args), (0, 40.0),
                    [1.2 * saddle, 0.0], rtol=1e-12, atol=1e-12, events=ev)
    t_cross = ref.t_events[0][0]
    assert t_cross <= sol.escape_time[0] <= t_cross + sol.step + 1e-12
    assert abs(sol.y1[0]) > 3.0
    # escaped trajectories stop costing steps; samples after escape are nan
    assert sol.steps_taken[0] < sol.steps_taken[1]
    assert np.all(np.isnan(sol.samples[1, 0])) and np.all(np.isfinite(sol.samples[:, 1]))


FIELDS = ("y1", "y2", "escaped", "escape_time", "steps_taken", "samples")


def bitwise_equal(a, b):
    return all(getattr(a, f).tobytes() == getattr(b, f).tobytes() for f in FIELDS)


def mixed_states():
    rng = np.random.default_rng(1)
    return rng.uniform(-1.3, 1.3, 700), rng.uniform(-1.3, 1.3, 700)


def mixed_run(**kw):
    # escapes, samples spread over the run, the history phase and t = tau all inside the run
    y1, y2 = mixed_states()
    return dde.solve(STABLE, y1, y2, 15.0, escape_radius=2.0, sample_times=[0.13, 0.4, 0.41, 5.005, 14.9], **kw)


SAMPLED = (np.linspace(-0.4, 0.0, 9), 0.2 * np.cos(np.linspace(-0.4, 0.0, 9)), np.full(9, -0.1))


@pytest.mark.parametrize("history", [None, lambda s: (0.0, 0.0), SAMPLED], ids=["constant", "jump", "sampled"])
def test_results_identical_for_any_thread_count_and_batching(history):
    old = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        a = mixed_run(history=history)
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
        b = mixed_run(history=history)
    finally:
        numba.set_num_threads(old)
    assert a.escaped.any() and not a.escaped.all()
    assert bitwise_equal(a, b)
    y1, y2 = mixed_states()
    one = dde.solve(STABLE, y1[123], y2[123], 15.0, escape_radius=2.0, history=history)
    assert a.y1[123] == one.y1[0] and a.y2[123] == one.y2[0]


@pytest.mark.parametrize("history", [None, lambda s: (0.0, 0.0), SAMPLED], ids=["constant", "jump", "sampled"])
def test_results_identical_for_any_steps_per_kernel_call_and_packing(history, monkeypatch):
    # the kernel runs in calls of about _CALL_WORK trajectory-steps (so that Ctrl-C is seen between them) and
    # packs the live trajectories into fewer blocks as others escape; one call for the whole run without
    # packing, 1 step per call, odd call lengths that grow as trajectories escape, with packing, agree bitwise
    packs = []
    pack = dde._KERNELS._pack
    monkeypatch.setattr(dde._KERNELS, "_pack", lambda *a: packs.append(a[-1]) or pack(*a))
    monkeypatch.setattr(dde, "_CALL_WORK", 1 << 62)
    monkeypatch.setattr(dde, "_MIN_PACKED_BLOCKS", 1 << 62)
    whole = mixed_run(history=history)
    monkeypatch.setattr(dde, "_MIN_PACKED_BLOCKS", 1)
    for work in (1, 7 * 700 + 3):
        monkeypatch.setattr(dde, "_CALL_WORK", work)
        packs.clear()
        assert bitwise_equal(mixed_run(history=history), whole), work
        assert packs, "the run should have packed its blocks"


def test_a_long_run_is_interrupted_promptly_by_ctrl_c():
    # a run of 10^11 steps in a subprocess: SIGINT must end it with KeyboardInterrupt between two kernel
    # calls (each about 0.15 s of work), not after the run
    code = (
        # a shell without job control starts background commands with SIGINT ignored, and Python then installs no
        # handler: the child takes Python's own, whatever the suite was started from
        "import signal\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "import math\n"
        "import numpy as np\n"
        "from qcar import dde\n"
        "from qcar.model import Model\n"
        "p = Model(b1=0.3, b2=0.8, tau=0.4, F0=0.2624, feedback_sign=-1)\n"
        "y = np.linspace(-0.5, 0.5, 65536)\n"
        "dde.solve(p, y[:600], y[:600], 1.0)\n"  # compile (or load) the kernel before the clock starts
        "print('running', flush=True)\n"
        "dde.solve(p, y, 0.0 * y, 1e9, max_minutes=math.inf)\n"
        "print('finished', flush=True)\n")
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "running", proc.stderr.read()
        time.sleep(0.5)  # well inside the kernel
        sent = time.monotonic()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=10)
        latency = time.monotonic() - sent
    finally:
        proc.kill()
        proc.wait()
    assert "KeyboardInterrupt" in err and "finished" not in out, err
    assert latency < 1.5, latency


# Settling (for basin fates): the smooth basin of Fig. 10a and the fractal one of Fig. 12a (state feedback), where
# few cells settle and many linger near the chaotic saddle before they escape late.
SETTLE_CASES = {"smooth": panel_model("10a"), "fractal": panel_model("12a")}
PERIOD = 2 * math.pi / SETTLE_CASES["smooth"].Omega


def _grid(n=40):
    ax = np.linspace(-1.5, 1.5, n)
    y1, y2 = np.meshgrid(ax, ax)
    return y1.ravel(), y2.ravel()


@pytest.mark.parametrize("case", list(SETTLE_CASES))
def test_settling_keeps_every_fate_and_escape_time(case):
    params = SETTLE_CASES[case]
    y1, y2 = _grid()
    radius = 2 * math.sqrt(-1 / params.lam)
    full = dde.solve(params, y1, y2, 20 * PERIOD, step=0.15, escape_radius=radius)
    fast = dde.solve(params, y1, y2, 20 * PERIOD, step=0.15, escape_radius=radius, settle=(PERIOD, 1e-6))
    assert full.settle_time is None
    assert np.array_equal(full.escaped, fast.escaped)
    assert np.array_equal(full.escape_time, fast.escape_time, equal_nan=True)
    settled = np.isfinite(fast.settle_time)
    assert not (settled & fast.escaped).any()
    # settle times are multiples of the period, at least three periods in (two changes are compared)
    k = fast.settle_time[settled] / PERIOD
    assert np.allclose(k, np.round(k), atol=1e-9) and (k >= 3 - 1e-9).all()
    # a settled trajectory costs only the steps up to its settle time; the others what the full run costs
    assert (fast.steps_taken[settled] < full.steps_taken[settled]).all()
    assert np.array_equal(fast.steps_taken[~settled], full.steps_taken[~settled])
    if case == "smooth":
        assert fast.steps_taken.sum() < 0.5 * full.steps_taken.sum()


def test_a_settled_state_is_on_the_period_one_orbit():
    # the settled state is a fixed point of the period map: an independent integrator (DOP853, method of steps)
    # run from the same initial state for 20 periods is back at it after each of the last periods
    params = SETTLE_CASES["smooth"]
    y1, y2 = _grid(12)
    radius = 2 * math.sqrt(-1 / params.lam)
    sol = dde.solve(params, y1, y2, 20 * PERIOD, step=0.15, escape_radius=radius, settle=(PERIOD, 1e-6))
    settled = np.flatnonzero(np.isfinite(sol.settle_time))
    assert settled.size >= 10
    for i in settled[:: max(1, settled.size // 4)]:
        _, dense = method_of_steps(params, (y1[i], y2[i]), 20 * PERIOD, rtol=1e-11, atol=1e-11)
        for k in (18, 19, 20):
            ref = dense(k * PERIOD - 1e-12)
            assert abs(ref[0] - sol.y1[i]) < 1e-4 and abs(ref[1] - sol.y2[i]) < 1e-4


@pytest.mark.parametrize("settle", [(0.0, 1e-6), (PERIOD, -1e-6), (PERIOD, float("nan")), 5.0, (PERIOD,)])
def test_bad_settle_refused(settle):
    with pytest.raises(ValueError):
        dde.solve(STABLE, 0.1, 0.0, 10.0, settle=settle)
    with pytest.raises(ValueError, match="sample_times"):
        dde.solve(STABLE, 0.1, 0.0, 10.0, settle=(PERIOD, 1e-6), sample_times=[1.0])


def test_step_divides_the_delay():
    h, m = dde.grid_step(0.4)
    assert m * h == pytest.approx(0.4, rel=1e-15) and h <= dde.DEFAULT_STEP
    assert dde.grid_step(0.0) == (dde.DEFAULT_STEP, 0)


@pytest.mark.parametrize("kwargs", [
    dict(t_end=0.0), dict(t_end=-1.0), dict(step=0.0), dict(escape_radius=-1.0),
    dict(sample_times=[-1.0]), dict(history=(np.array([-0.1, 0.0]), np.zeros(2), np.zeros(2))),
    dict(history=lambda s: 1.0),
])
def test_bad_input_refused(kwargs):
    kw = dict(t_end=1.0)
    kw.update(kwargs)
    t_end = kw.pop("t_end")
    with pytest.raises(ValueError):
        dde.solve(STABLE, 0.1, 0.0, t_end, **kw)


def test_negative_delay_refused():
    with pytest.raises(ValueError):
        Model(tau=-0.1)


def test_kernel_cache_is_keyed_on_the_compiled_rhs():
    # numba stamps a kernel's cache with its own file only; qcar.kernel_cache adds the source of the rhs
    from qcar import kernel_cache

    assert dde._CACHE and dde._KERNELS.FIELD is dde._gen_model.rhs
    assert kernel_cache.depends(dde._KERNELS) == (dde._gen_model.rhs,)


_KERNEL = """
import numba
from qcar import kernel_cache
from field import rhs as FIELD
_CACHE = kernel_cache.cache_keyed_on(globals(), FIELD)
_f = numba.njit(cache=_CACHE)(FIELD)


@numba.njit(cache=_CACHE)
def kernel(x):
    return _f(x) + 0.5
"""

_RUN_KERNEL = (
    "import sys, json\n"
    "sys.path[:0] = [sys.argv[1], sys.argv[2]]\n"
    "if sys.argv[3] == 'unkeyed':\n"
    "    from qcar import kernel_cache\n"
    "    kernel_cache.sources_sha256 = lambda *f: 'one key for every source'\n"
    "import kern\n"
    "y = kern.kernel(3.0)\n"
    "print(json.dumps({'y': y, 'hits': sum(kern.kernel.stats.cache_hits.values())}))\n"
)


def test_a_regenerated_field_is_compiled_afresh_and_then_cached_under_its_own_key(tmp_path):
    # the stale-cache case numba does not see: a kernel file unchanged, the field it compiles in rewritten under
    # the same module name (what `qcar derive` does to generated/model.py). qcar.kernel_cache keys the kernel on
    # the field's source: the new field is compiled afresh, then cached; with one key for every source (the
    # mechanism switched off) the stale machine code is what runs
    kdir, fdir = tmp_path / "k", tmp_path / "f"
    kdir.mkdir()
    fdir.mkdir()
    (kdir / "kern.py").write_text(_KERNEL)
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))

    def run(field_body, how="keyed"):
        (fdir / "field.py").write_text(f"def rhs(x):\n    return {field_body}\n")
        out = subprocess.run([sys.executable, "-c", _RUN_KERNEL, str(kdir), str(fdir), how], capture_output=True,
                             text=True, timeout=300, env=env)
        assert out.returncode == 0, out.stderr
        return json.loads(out.stdout)

    first, again = run("2.0 * x"), run("2.0 * x")
    assert (first["y"], first["hits"]) == (6.5, 0) and (again["y"], again["hits"]) == (6.5, 1)
    new, new_again = run("x * x"), run("x * x")
    assert (new["y"], new["hits"]) == (9.5, 0) and (new_again["y"], new_again["hits"]) == (9.5, 1)
    stale = [run(body, "unkeyed") for body in ("x - 1.0", "x + 100.0")]
    assert stale[1]["y"] == stale[0]["y"] == 2.5                   # without the key: the old field's code
