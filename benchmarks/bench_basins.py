"""Benchmark: a 400 x 400 safe basin over 20 forcing periods, qcar against jitcdde and a scipy loop.

Run from the repository root:  /work/venv/bin/python benchmarks/bench_basins.py
Writes benchmarks/results/bench_basins.md and .json (``--rewrite`` re-renders the
Markdown from the JSON without measuring).

jitcdde is a peer for this benchmark only, not a qcar dependency. Install it
into the same environment with ``pip install jitcdde`` (it compiles C with the
system's gcc); without it the jitcdde row says "skipped" and the rest runs.

Work: Eq. (5) at the paper's Fig. 10a parameters b1 = 0.3, b2 = 0.8, tau = 0.4,
F0 = 0.2624, Omega = 0.8, with feedback sign -1 (under the printed +1 the whole
grid escapes within a few periods, which would benchmark nothing), window
[-1.5, 1.5]^2, constant history, escape once |y1| > 2 sqrt(-1/lam).

* qcar: qcar.basins.safe_basin on the full grid (numba kernel, all threads).
* jitcdde: compiled once; per initial state the past is purged and reset to
  the constant state, discontinuities are stepped on, and the trajectory is
  integrated to 20 periods (escape checked every 0.1 time units). Timed on a
  random sample of grid points and extrapolated to the grid.
* scipy: solve_ivp method-of-steps loop (one interval of length tau at a
  time, the delayed state from the previous interval's dense output, escape as
  a terminal event). Timed on a smaller sample and extrapolated.

Matched accuracy: each peer's tolerance is the loosest of a ladder for which
the states at t = 10 of sampled bounded trajectories are within 1e-6 of a
DOP853 method-of-steps reference at rtol = atol = 1e-12; qcar runs at its
default step, whose error is reported too.
"""

from __future__ import annotations

import json
import math
import os
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from generated import model as gen_model  # noqa: E402
from qcar import basins, dde  # noqa: E402
from qcar.parameters import ModelParameters  # noqa: E402

GRID = 400
PERIODS = 20
WINDOW = (-1.5, 1.5, -1.5, 1.5)
PARAMS = ModelParameters(b1=0.3, b2=0.8, tau=0.4, F0=0.2624, Omega=0.8, feedback_sign=-1)
T_CHECK = 10.0
TARGET_ERR = 1e-6
N_ACCURACY = 24
N_JITCDDE = 300
N_SCIPY = 16
RESULTS = ROOT / "benchmarks" / "results"


def method_of_steps(params, y0, t_end, method="DOP853", rtol=1e-12, atol=1e-12, escape=None):
    """One trajectory by solve_ivp, one delay interval at a time; returns (state, escaped)."""
    tau, args = params.tau, params.rhs_args()
    before = None
    t0, y = 0.0, np.array(y0, dtype=float)
    const = (float(y0[0]), float(y0[1]))
    event = None
    if escape is not None:
        def event(t, u):
            return escape - abs(u[0])
        event.terminal = True
    while t0 < t_end - 1e-12:
        if escape is not None and not abs(y[0]) <= escape:
            # crossed exactly at an interval end, where the event of that interval cannot see it
            return y, True
        t1 = min(t0 + tau, t_end)

        def f(t, u, before=before):
            d = const if before is None else before(t - tau)
            return gen_model.rhs(u[0], u[1], d[0], d[1], t, *args)

        sol = solve_ivp(f, (t0, t1), y, method=method, rtol=rtol, atol=atol, dense_output=True, events=event)
        if sol.status == 1 or not np.all(np.isfinite(sol.y[:, -1])):
            return sol.y[:, -1], True
        before, t0, y = sol.sol, t1, sol.y[:, -1]
    return y, False


def jitcdde_model(params):
    """jitcdde from the derived field of Eq. (5) (derive.model.field), not a hand-typed copy."""
    import symengine
    from jitcdde import jitcdde, t, y

    import derive.model as dm
    import derive.symbols as S

    subs = {S.lam: params.lam, S.alpha: params.alpha, S.beta: params.beta, S.b1: params.b1, S.b2: params.b2,
            S.F0: params.F0, S.Omega: params.Omega}
    rep = {symengine.Symbol(str(S.y1)): y(0), symengine.Symbol(str(S.y2)): y(1),
           symengine.Symbol(str(S.y1d)): y(0, t - params.tau), symengine.Symbol(str(S.y2d)): y(1, t - params.tau),
           symengine.Symbol(str(S.t)): t}
    f = [symengine.sympify(e.subs(subs)).subs(rep) for e in dm.field(feedback_sign=params.feedback_sign)]
    model = jitcdde(f, max_delay=params.tau, verbose=False)
    model.compile_C(simplify=False, verbose=False)
    return model


def jitcdde_run(model, y0, t_end, tol, escape=None, check_every=0.1):
    model.set_integration_parameters(atol=tol, rtol=tol)
    model.purge_past()
    model.constant_past([float(y0[0]), float(y0[1])], time=0.0)
    model.step_on_discontinuities()
    if escape is None:
        return model.integrate(t_end), False
    state = None
    for tt in np.arange(model.t + check_every, t_end + 1e-12, check_every):
        state = model.integrate(min(tt, t_end))
        if not (abs(state[0]) <= escape):
            return state, True
    if model.t < t_end:
        state = model.integrate(t_end)
    return state, False


def _hwm_code(body):
    # VmHWM, not ru_maxrss: Linux keeps ru_maxrss across fork + exec, so a child would report the parent's peak
    return ("import sys; sys.path.insert(0, %r)\n" % str(ROOT) + body +
            "\nprint([int(l.split()[1]) for l in open('/proc/self/status') if l.startswith('VmHWM')][0])")


def peak_memory_1000(periods=2):
    """Peak RSS (MB) of a fresh process computing a 1000 x 1000 basin, and of one that only imports qcar."""
    run = ("from qcar import basins\nfrom qcar.parameters import ModelParameters\n"
           "p = ModelParameters(b1=0.3, b2=0.8, tau=0.4, F0=0.2624, feedback_sign=-1)\n"
           f"basins.safe_basin(p, grid=1000, window=(-1.5, 1.5, -1.5, 1.5), periods={periods})")
    out = subprocess.run([sys.executable, "-c", _hwm_code(run)], capture_output=True, text=True, check=True)
    out0 = subprocess.run([sys.executable, "-c", _hwm_code("import qcar.basins, qcar.dde")], capture_output=True,
                          text=True, check=True)
    return int(out.stdout.split()[-1]) / 1024, int(out0.stdout.split()[-1]) / 1024


def bench_jitcdde(states, refs, sample, fates_q, t_end, escape, n_traj):
    """jitcdde at the loosest tolerance that matches the accuracy target; skipped if not installed."""
    try:
        import jitcdde  # noqa: F401
    except ImportError:
        status = "skipped: jitcdde is not installed (pip install jitcdde)"
        print(f"jitcdde {status}", file=sys.stderr)
        return {"status": status}
    jit = {}
    try:
        t0 = time.perf_counter()
        model = jitcdde_model(PARAMS)
        jit["compile_s"] = time.perf_counter() - t0
        for tol in (1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11):
            got = np.array([jitcdde_run(model, s, T_CHECK, tol)[0] for s in states])
            err = float(np.max(np.abs(got - refs)))
            if err <= TARGET_ERR:
                break
        jit.update(tol=tol, max_error_t10=err)
        t0, c0 = time.perf_counter(), time.process_time()
        fates = np.array([jitcdde_run(model, s, t_end, tol, escape)[1] for s in sample])
        per = (time.perf_counter() - t0) / len(sample)
        per_cpu = (time.process_time() - c0) / len(sample)
        jit.update(status="ok", per_trajectory_s=per, wall_s=per * n_traj, per_trajectory_cpu_s=per_cpu,
                   cpu_s=per_cpu * n_traj, sample=len(sample), fate_agreement=float(np.mean(fates == fates_q)))
        print(f"jitcdde: tol {tol:g}, {per * 1e3:.2f} ms per trajectory", file=sys.stderr)
    except Exception as exc:  # noqa: BLE001 - the results file must say what happened
        jit["status"] = f"failed: {type(exc).__name__}: {exc}"
        print(f"jitcdde failed: {exc}", file=sys.stderr)
    return jit


def main():
    import numba

    RESULTS.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(2011)
    t_end = PERIODS * 2 * math.pi / PARAMS.Omega
    escape = basins.default_escape(PARAMS)
    load_before = os.getloadavg()
    info = {"grid": GRID, "periods": PERIODS, "window": WINDOW, "params": PARAMS.as_dict(), "escape": escape,
            "t_end": t_end, "threads": numba.get_num_threads(), "cpus": os.cpu_count(),
            "machine": platform.platform(), "python": platform.python_version(), "numba": numba.__version__}
    print("warming up the qcar kernel ...", file=sys.stderr)
    basins.safe_basin(PARAMS, grid=8, window=WINDOW, periods=1)

    # ---- qcar: the whole grid
    cpu0 = time.process_time()
    res = basins.safe_basin(PARAMS, grid=GRID, window=WINDOW, periods=PERIODS, progress=True)
    cpu = time.process_time() - cpu0
    n_traj = GRID * GRID
    nominal_steps = int(math.ceil(t_end / res.step - 1e-9))
    q = {"wall_s": res.seconds, "cpu_s": cpu, "trajectory_steps": res.trajectory_steps,
         "ns_per_active_step": res.seconds / res.trajectory_steps * 1e9,
         "ns_per_active_step_per_thread": res.seconds * numba.get_num_threads() / res.trajectory_steps * 1e9,
         "safe_fraction": float(res.safe.mean()), "step": res.step, "nominal_steps": nominal_steps}
    print(f"qcar: {res.seconds:.2f} s, {q['ns_per_active_step']:.2f} ns per active trajectory-step", file=sys.stderr)

    # ---- accuracy at t = 10 on sampled bounded trajectories
    y1g, y2g = res.y1, res.y2
    ii, jj = np.nonzero(res.safe)
    pick = rng.choice(ii.size, size=min(N_ACCURACY, ii.size), replace=False)
    states = [(y1g[jj[k]], y2g[ii[k]]) for k in pick]
    print("reference solutions for the accuracy check ...", file=sys.stderr)
    refs = np.array([method_of_steps(PARAMS, s, T_CHECK)[0] for s in states])
    qs = dde.solve(PARAMS, [s[0] for s in states], [s[1] for s in states], T_CHECK)
    q["max_error_t10"] = float(np.max(np.abs(np.column_stack([qs.y1, qs.y2]) - refs)))

    # the timing sample: random grid points (bounded or not), the same for both peers
    flat = rng.choice(n_traj, size=N_JITCDDE, replace=False)
    sample = [(y1g[k % GRID], y2g[k // GRID]) for k in flat]
    fates_q = ~res.safe.ravel()[flat]

    # ---- jitcdde
    jit = bench_jitcdde(states, refs, sample, fates_q, t_end, escape, n_traj)

    # ---- scipy method-of-steps loop
    sp = {}
    for rtol in (1e-6, 1e-7, 1e-8, 1e-9, 1e-10):
        got = np.array([method_of_steps(PARAMS, s, T_CHECK, method="RK45", rtol=rtol, atol=rtol)[0]
                        for s in states[:8]])
        err = float(np.max(np.abs(got - refs[:8])))
        if err <= TARGET_ERR:
            break
    print(f"scipy: tolerance {rtol:g} matches (error {err:.1e}); timing {N_SCIPY} trajectories", file=sys.stderr)
    t0, c0 = time.perf_counter(), time.process_time()
    fates_s = []
    for k, s in enumerate(sample[:N_SCIPY]):
        c1 = time.process_time()
        fates_s.append(method_of_steps(PARAMS, s, t_end, method="RK45", rtol=rtol, atol=rtol, escape=escape)[1])
        print(f"  scipy trajectory {k}: {time.process_time() - c1:.2f} s CPU", file=sys.stderr)
    fates_s = np.array(fates_s)
    per = (time.perf_counter() - t0) / N_SCIPY
    per_cpu = (time.process_time() - c0) / N_SCIPY
    sp.update(method="RK45", tol=rtol, max_error_t10=err, per_trajectory_s=per, wall_s=per * n_traj,
              per_trajectory_cpu_s=per_cpu, cpu_s=per_cpu * n_traj,
              sample=N_SCIPY, fate_agreement=float(np.mean(fates_s == fates_q[:N_SCIPY])))
    print(f"scipy: tol {rtol:g}, {per * 1e3:.1f} ms per trajectory", file=sys.stderr)

    # ---- memory, 1000 x 1000
    print("peak memory of a 1000 x 1000 basin ...", file=sys.stderr)
    peak, base = peak_memory_1000()
    q["peak_rss_1000x1000_MB"] = peak
    q["rss_after_import_MB"] = base
    q["peak_rss_this_process_MB"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024

    info["loadavg_before"] = list(load_before)
    info["loadavg_after"] = list(os.getloadavg())
    out = {"setup": info, "qcar": q, "jitcdde": jit, "scipy": sp}
    (RESULTS / "bench_basins.json").write_text(json.dumps(out, indent=2) + "\n")
    (RESULTS / "bench_basins.md").write_text(markdown(out))
    print(markdown(out))


def _load(avg):
    return "(" + ", ".join(f"{x:.2f}" for x in avg) + ")"


def markdown(r):
    q, j, s, i = r["qcar"], r["jitcdde"], r["scipy"], r["setup"]
    work = q["trajectory_steps"]

    def row(name, wall, tol, err, extra=""):
        ns = wall / work * 1e9
        return (f"| {name} | {wall:,.1f} | {ns:,.2f} | {wall / q['wall_s']:,.0f}× | {tol} | {err:.1e} | {extra} |")

    lines = [
        "# Benchmark: 400 × 400 safe basin, 20 forcing periods",
        "",
        f"Machine: {i['machine']}, {i['cpus']} CPUs, numba {i['numba']} with {i['threads']} threads, "
        f"Python {i['python']}.",
        f"Load average (1, 5, 15 min) before the run {_load(i['loadavg_before'])}, after {_load(i['loadavg_after'])}: "
        + (f"**the run was on a loaded machine** (about {max(i['loadavg_before'][0], i['loadavg_after'][0]):.1f} "
           f"runnable jobs for {i['cpus']} CPUs), so every wall time here is pessimistic, qcar's most (it uses all "
           "threads, the peers one). The CPU-time rows estimate an idle machine: CPU time does not count the "
           "time a job waits for a core, though it still includes the cost of sharing caches."
           if max(i["loadavg_before"][0], i["loadavg_after"][0]) > 0.5 else "an idle machine."),
        f"Work: Eq. (5), b1 = 0.3, b2 = 0.8, τ = 0.4, F0 = 0.2624, Ω = 0.8, feedback sign −1 "
        f"(the sign that keeps most of the grid bounded; under +1 everything escapes), window {i['window']}, "
        f"escape |y1| > {i['escape']:.4f}, t_end = {i['t_end']:.3f}.",
        f"qcar did {work:,} active trajectory-steps (step {q['step']:.4g}; {q['nominal_steps']} steps for a "
        f"trajectory that stays; safe fraction {q['safe_fraction']:.3f}).",
        "",
        "| integrator | wall time (s) | ns per qcar trajectory-step | time / qcar | tolerance | max error at t = 10 "
        "| notes |",
        "|---|---|---|---|---|---|---|",
        row("qcar (numba RK4)", q["wall_s"], f"step {q['step']:.3g}", q["max_error_t10"],
            f"CPU {q['cpu_s']:.1f} s"),
    ]
    if j.get("status") == "ok":
        lines.append(row("jitcdde (extrapolated)", j["wall_s"], f"rtol=atol={j['tol']:g}", j["max_error_t10"],
                         f"{j['per_trajectory_s'] * 1e3:.2f} ms/trajectory over {j['sample']} sampled; "
                         f"fate agrees with qcar on {j['fate_agreement']:.1%}; compile {j['compile_s']:.1f} s"))
    else:
        lines.append(f"| jitcdde | – | – | – | – | – | {j.get('status')} |")
    lines.append(row("scipy solve_ivp method of steps (extrapolated)", s["wall_s"], f"{s['method']} rtol=atol="
                     f"{s['tol']:g}", s["max_error_t10"],
                     f"{s['per_trajectory_s'] * 1e3:.1f} ms/trajectory over {s['sample']} sampled; "
                     f"fate agrees on {s['fate_agreement']:.1%}"))
    ratio_j = j["wall_s"] / q["wall_s"] if j.get("status") == "ok" else float("nan")
    ratio_s = s["wall_s"] / q["wall_s"]
    # idle-machine estimates: CPU time of the single-threaded peers against qcar's CPU time spread over its threads
    q_idle = q["cpu_s"] / i["threads"]
    cpu_j = j["cpu_s"] / q_idle if j.get("status") == "ok" else float("nan")
    cpu_s = s["cpu_s"] / q_idle
    def ok(measured, target, more_is_better):
        if not math.isfinite(measured):
            return "not measured"
        met = measured >= target if more_is_better else measured <= target
        if met:
            return "met"
        factor = target / measured if more_is_better else measured / target
        return f"MISSED by a factor {factor:.2f}"

    lines += [
        "",
        "## Targets",
        "",
        "| target | measured | verdict |",
        "|---|---|---|",
        f"| ≥ 100× faster than jitcdde (wall) | {ratio_j:,.0f}× | {ok(ratio_j, 100, True)} |",
        f"| the same from CPU times (idle-machine estimate) | {cpu_j:,.0f}× | {ok(cpu_j, 100, True)} |",
        f"| ≥ 3000× faster than the scipy loop (wall) | {ratio_s:,.0f}× | {ok(ratio_s, 3000, True)} |",
        f"| the same from CPU times (idle-machine estimate) | {cpu_s:,.0f}× | {ok(cpu_s, 3000, True)} |",
        f"| ≤ 10 ns per active trajectory-step (wall, all threads) | {q['ns_per_active_step']:.2f} ns "
        f"({q['ns_per_active_step_per_thread']:.2f} ns × threads) | {ok(q['ns_per_active_step'], 10, False)} |",
        f"| the same from CPU time, an idle-machine estimate (CPU time / threads / steps) | "
        f"{q['cpu_s'] / i['threads'] / work * 1e9:.2f} ns | {ok(q['cpu_s'] / i['threads'] / work * 1e9, 10, False)} |",
        f"| peak memory < 1 GB for 1000 × 1000 | {q['peak_rss_1000x1000_MB']:.0f} MB peak RSS of the whole process "
        f"({q['rss_after_import_MB']:.0f} MB after imports alone; 2 periods, memory does not grow with run length) "
        f"| {ok(q['peak_rss_1000x1000_MB'], 1024, False)} |",
        "",
        "Matched accuracy: each peer's tolerance is the loosest of a ladder meeting |error| ≤ 1e-6 at t = 10 "
        "against a DOP853 method-of-steps reference (rtol = atol = 1e-12) on sampled bounded trajectories; "
        "qcar runs at its default step (more accurate than required). Peers are timed on a random sample of grid "
        "points (bounded and escaping alike) and extrapolated linearly to the 160 000 trajectories.",
        "",
    ]
    return "\n".join(lines)


if __name__ == "__main__":
    if sys.argv[1:] == ["--rewrite"]:  # re-render the Markdown from the last run's JSON, measuring nothing
        (RESULTS / "bench_basins.md").write_text(markdown(json.loads((RESULTS / "bench_basins.json").read_text())))
    else:
        main()
