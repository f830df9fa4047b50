"""Benchmark: qcar.lyapunov's largest Lyapunov exponent against jitcdde's jitcdde_lyap, trajectory by trajectory.

Run from the repository root:  /work/venv/bin/python benchmarks/bench_lyapunov.py
Writes benchmarks/results/bench_lyapunov.md and .json (``--rewrite`` re-renders the
Markdown from the JSON without measuring).

jitcdde is a peer for this benchmark only, not a qcar dependency: ``pip install jitcdde``
(it compiles C with the system's gcc).

Cases (Ω = 0.8, sign of U −1, the paper's λ, α, β), each one trajectory from a constant history:

* the stable origin with Fig. 10's gains (b1, b2, τ) = (0.3, 0.8, 0.4): exact answer, the real part of the
  rightmost characteristic root (``qcar.stability.rightmost_roots``);
* a stable forced orbit, Fig. 10 gains, F0 = 0.2: exact answer log|μ|/T of the leading Floquet multiplier
  (``qcar.orbits``);
* two chaotic attractors found by qcar.studies.chaos (just before the safe basin dies): no feedback at
  F0 = 0.315 and Fig. 10 gains at F0 = 0.6725 (no exact answer: the two methods must agree within their
  statistical intervals).

Both integrate to T_END with the first TRANSIENT discarded. qcar: RK4 at its default step, the tangent segment
renormalised every time unit; jitcdde_lyap: its adaptive Bogacki–Shampine method (rtol = atol = TOL) with the
tangent renormalised at every ``integrate`` call (every time unit), the exponent the weighted mean of the local
exponents it returns. The no-feedback case is given τ = 0.4 and b1 = 1e-12 (jitcdde's tangent stays
zero on a field without a delay term); both integrate that same equation. Times: wall time per trajectory
for each; qcar also for a batch of 256 trajectories (its use).
"""

from __future__ import annotations

import json
import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from qcar import lyapunov  # noqa: E402
from qcar.model import Model  # noqa: E402

T_END = 3000.0
TRANSIENT = 500.0
TOL = 1e-9
RESULTS = ROOT / "benchmarks" / "results"
FIG10 = {"b1": 0.3, "b2": 0.8, "tau": 0.4, "feedback_sign": -1, "Omega": 0.8}
NO_FEEDBACK = {"b1": 1e-12, "b2": 0.0, "tau": 0.4, "feedback_sign": -1, "Omega": 0.8}
"""jitcdde refuses a field without a delay term (its tangent stays zero), so "no feedback" is b1 = 1e-12."""
CASES = (
    ("stable origin, Fig. 10 gains", dict(FIG10), (0.0, 0.0)),
    ("stable forced orbit, Fig. 10 gains, F0 = 0.2", dict(FIG10, F0=0.2), None),
    ("chaotic, no feedback, F0 = 0.315", dict(NO_FEEDBACK, F0=0.315), "attractor"),
    ("chaotic, Fig. 10 gains, F0 = 0.6725", dict(FIG10, F0=0.6725), "attractor"),
)


def exact(model: Model, start):
    """The exact exponent where there is one, and the start on the orbit for the periodic case."""
    if model.F0 == 0:
        from qcar.stability import rightmost_roots

        return float(rightmost_roots(model, count=2).roots[0].real), start
    if start is None:
        from qcar.orbits import floquet_multipliers, solve_orbit

        orbit = solve_orbit(model)
        mult = floquet_multipliers(orbit, tol=1e-10).multipliers
        y = orbit.evaluate([0.0])
        return math.log(abs(mult[0])) / orbit.period, (float(y[0, 0]), float(y[1, 0]))
    return None, on_attractor(model)


def on_attractor(model: Model):
    """A state on the bounded attractor: the state at t = 500 (a whole number of forcing periods) of the first
    of a few starts that stays bounded (the chaotic attractors live beside the escape, so most starts escape)."""
    from qcar import dde

    rng = np.random.default_rng(1)
    y1, y2 = rng.uniform(-1.0, 1.0, (2, 64))
    t_end = 2 * math.pi / model.Omega * round(500 * model.Omega / (2 * math.pi))
    sol = dde.solve(model, y1, y2, t_end, escape_radius=2 * model.saddle_distance)
    k = int(np.argmin(sol.escaped))
    if sol.escaped[k]:
        raise RuntimeError(f"no bounded start found at {model}")
    return float(sol.y1[k]), float(sol.y2[k])


def jitcdde_lyap_model(model: Model):
    """jitcdde_lyap from the derived field of Eq. (5) (derive.model.field), not a hand-typed copy."""
    import symengine
    from jitcdde import jitcdde_lyap, t, y

    import derive.model as dm
    import derive.symbols as S

    subs = {S.lam: model.lam, S.alpha: model.alpha, S.beta: model.beta, S.b1: model.b1, S.b2: model.b2,
            S.F0: model.F0, S.Omega: model.Omega}
    rep = {symengine.Symbol(str(S.y1)): y(0), symengine.Symbol(str(S.y2)): y(1),
           symengine.Symbol(str(S.y1d)): y(0, t - model.tau), symengine.Symbol(str(S.y2d)): y(1, t - model.tau),
           symengine.Symbol(str(S.t)): t}
    f = [symengine.sympify(e.subs(subs)).subs(rep) for e in dm.field(feedback_sign=model.feedback_sign)]
    dde = jitcdde_lyap(f, n_lyap=1, max_delay=model.tau, verbose=False)
    dde.compile_C(simplify=False, verbose=False)
    return dde


def run_jitcdde(model: Model, start, blocks=10):
    t0 = time.perf_counter()
    dde = jitcdde_lyap_model(model)
    compile_s = time.perf_counter() - t0
    dde.set_integration_parameters(atol=TOL, rtol=TOL)
    t0 = time.perf_counter()
    dde.constant_past([start[0], start[1]], time=0.0)
    dde.step_on_discontinuities()
    times = np.arange(math.ceil(dde.t) + 1.0, T_END + 1e-9, 1.0)
    lyaps, weights = [], []
    for tt in times:
        _, lyap, weight = dde.integrate(tt)
        lyaps.append(lyap[0])
        weights.append(weight)
    seconds = time.perf_counter() - t0
    lyaps, weights = np.array(lyaps), np.array(weights)
    keep = times > TRANSIENT
    lyaps, weights, tk = lyaps[keep], weights[keep], times[keep]
    value = float(np.sum(lyaps * weights) / np.sum(weights))
    edges = np.linspace(tk[0], tk[-1], blocks + 1)
    block = [float(np.sum(lyaps[s] * weights[s]) / np.sum(weights[s]))
             for s in (slice(int(np.searchsorted(tk, a)), int(np.searchsorted(tk, b))) for a, b in
                       zip(edges[:-1], edges[1:]))]
    from scipy.special import stdtrit

    half = float(stdtrit(blocks - 1, 0.975)) * float(np.std(block, ddof=1)) / math.sqrt(blocks)
    return {"exponent": value, "ci": [value - half, value + half], "seconds": seconds, "compile_s": compile_s}


def main():
    import numba

    RESULTS.mkdir(parents=True, exist_ok=True)
    info = {"t_end": T_END, "transient": TRANSIENT, "jitcdde_tol": TOL, "threads": numba.get_num_threads(),
            "cpus": os.cpu_count(), "machine": platform.platform(), "python": platform.python_version(),
            "numba": numba.__version__, "loadavg_before": list(os.getloadavg())}
    try:
        import jitcdde

        info["jitcdde"] = jitcdde.__version__ if hasattr(jitcdde, "__version__") else "installed"
        have_jit = True
    except ImportError:
        have_jit = False
    lyapunov.largest_lyapunov(Model(), 0.1, 0.0, 10.0)     # compile or load the kernel first
    rows = []
    for label, kw, start in CASES:
        m = Model(**kw)
        ref, start = exact(m, start)
        t0 = time.perf_counter()
        q = lyapunov.largest_lyapunov(m, start[0], start[1], T_END, transient=TRANSIENT)
        one = time.perf_counter() - t0
        row = {"case": label, "model": m.as_dict(), "start": list(start), "exact": ref,
               "qcar": {"exponent": float(q.exponent[0]), "ci": [float(v) for v in q.ci[0]], "seconds": one,
                        "escaped": bool(q.escaped[0]), "step": q.step}}
        if have_jit:
            try:
                row["jitcdde"] = run_jitcdde(m, start)
            except Exception as exc:  # noqa: BLE001 - the results file must say what happened
                row["jitcdde"] = {"status": f"failed: {type(exc).__name__}: {exc}"}
        else:
            row["jitcdde"] = {"status": "skipped: jitcdde is not installed (pip install jitcdde)"}
        print(json.dumps(row), file=sys.stderr)
        rows.append(row)
    # the batched speed, on the forced orbit (near the origin a decaying state becomes subnormal, which is slow)
    m = Model(**CASES[1][1])
    y = np.array(rows[1]["start"])[:, None] + 1e-3 * np.random.default_rng(0).standard_normal((2, 256))
    t0 = time.perf_counter()
    res = lyapunov.largest_lyapunov(m, y[0], y[1], T_END, transient=TRANSIENT)
    batch = time.perf_counter() - t0
    info["batch_256_seconds"] = batch
    info["ns_per_trajectory_step_batched"] = batch / (256 * T_END / res.step) * 1e9
    info["loadavg_after"] = list(os.getloadavg())
    out = {"setup": info, "rows": rows}
    (RESULTS / "bench_lyapunov.json").write_text(json.dumps(out, indent=2) + "\n")
    (RESULTS / "bench_lyapunov.md").write_text(markdown(out))
    print(markdown(out))


def _fmt(x, digits=6):
    return "–" if x is None else f"{x:.{digits}f}"


def markdown(out) -> str:
    s = out["setup"]
    lines = [
        "# Benchmark: the largest Lyapunov exponent, qcar.lyapunov against jitcdde_lyap",
        "",
        f"Machine: {s['machine']}, {s['cpus']} CPUs, numba {s['numba']} with {s['threads']} threads, Python "
        f"{s['python']}; load average before {tuple(round(v, 2) for v in s['loadavg_before'])}, after "
        f"{tuple(round(v, 2) for v in s['loadavg_after'])}.",
        f"Each case: one trajectory to t = {s['t_end']:g}, the first {s['transient']:g} discarded; qcar RK4 at its "
        f"default step, tangent segment renormalised every time unit; jitcdde_lyap adaptive at rtol = atol = "
        f"{s['jitcdde_tol']:g}, renormalised every time unit. Intervals: 95 % from 10 block means.",
        "",
        "| case | exact | qcar | qcar 95 % | qcar − exact | jitcdde_lyap | jitcdde 95 % | qcar − jitcdde | "
        "qcar s | jitcdde s (+ compile) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in out["rows"]:
        q, j = r["qcar"], r["jitcdde"]
        ref = r["exact"]
        dq = "–" if ref is None else f"{q['exponent'] - ref:+.1e}"
        if "exponent" in j:
            jv, jci = _fmt(j["exponent"]), f"[{j['ci'][0]:.4f}, {j['ci'][1]:.4f}]"
            diff = f"{q['exponent'] - j['exponent']:+.1e}"
            jt = f"{j['seconds']:.2f} (+ {j['compile_s']:.1f})"
        else:
            jv, jci, diff, jt = j.get("status", "–"), "–", "–", "–"
        lines.append(f"| {r['case']} | {_fmt(ref)} | {_fmt(q['exponent'])} | [{q['ci'][0]:.4f}, {q['ci'][1]:.4f}] "
                     f"| {dq} | {jv} | {jci} | {diff} | {q['seconds']:.2f} | {jt} |")
    lines += [
        "",
        f"qcar batched: 256 trajectories of the forced-orbit case in {s['batch_256_seconds']:.1f} s, "
        f"{s['ns_per_trajectory_step_batched']:.0f} ns per trajectory-step (wall, all threads, on the load above).",
        "",
        "Reading: where an exact answer exists (the root, the Floquet multiplier) qcar meets it far inside 1e-3; "
        "on the chaotic attractors no exact value exists and the two independent integrators (different schemes, "
        "different tangent norms) must agree within their intervals.",
    ]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    if "--rewrite" in sys.argv:
        data = json.loads((RESULTS / "bench_lyapunov.json").read_text())
        (RESULTS / "bench_lyapunov.md").write_text(markdown(data))
    else:
        main()
