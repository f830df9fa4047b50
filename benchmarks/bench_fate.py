"""Benchmark: safe basins at matched fate accuracy (issue 14, item 4).

Run from the repository root:

    /work/venv/bin/python benchmarks/bench_fate.py [--grid 400] [--repeats 5] [--cases 10a,12a] [--no-jitcdde]
    /work/venv/bin/python benchmarks/bench_fate.py --rewrite     # re-render the Markdown from the JSON

Writes benchmarks/results/bench_fate.md and .json. Fixed-step basins are
cached (keyed by the panel, grid, periods, step and a hash of qcar/dde.py and
generated/model.py) under the system's temporary directory, so that a second
run reuses the hour of reference integrations; ``--fresh`` ignores the cache.

What a basin must get right is each cell's fate. Every panel of Figs. 7-12
(``qcar.paper.BASIN_PANELS``, feedback sign -1, Omega = 0.8, window
[-1.5, 1.5]^2, constant history, escape once |y1| > 2 sqrt(-1/lam), 20 forcing
periods) is integrated on the GRID x GRID grid:

1. **Fate agreement against the step.** Fixed-step basins at the steps of
   ``STEPS`` against the reference at ``REF_STEP`` = 0.001: the fraction of
   cells with the reference's fate, and whether the three dimensions
   (``qcar.basins.basin_measures``) fall inside the reference's 95 % intervals.
   The rule for a default: >= 99.9 % of the cells agree on every panel and every
   dimension is inside its interval.
   These fixed-step basins, the reference among them, are the plain definition:
   every safe cell is integrated for the whole run (``settle=False``).
2. **The reference checked**: at ``CHECK_STEP`` = 0.0005 on the full grid of
   the fractal panels, and against scipy's DOP853 method of steps at
   rtol = atol = 1e-10 (escape as a terminal event, so in continuous time) on
   cells sampled from the reference's boundary band, where fates are in doubt.
3. **The refined basin** (``qcar.refine``) at several coarse steps and at the
   defaults: its agreement with the reference and with the fixed fine-step
   basin, the cells refined, and its trajectory-steps against the fixed
   fine-step run's. The defaults stop a safe cell once it has settled on a
   period-1 orbit (``BASIN_SETTLE_TOL``); "default, no settling" is the same
   refinement without that.
4. **The 400² x 20-period benchmark** (the cases of ``--cases``; 10a is the
   basin of benchmarks/bench_basins.py): qcar's default (refined) basin, the
   fixed-step run at the fine step, and the old default (fixed step 0.01),
   against jitcdde at the tolerance chosen by the same fate rule. jitcdde's
   fate agreement is estimated on a stratified sample (cells of the
   reference's boundary band, within 2 pixels of a fate change, and cells
   outside it, weighted by the strata's sizes); the fastest of its
   configurations (tolerance x escape-check interval) whose estimate meets
   99.9 % is timed on a uniform random sample of grid cells and extrapolated to
   the grid. qcar and jitcdde runs are interleaved (order reversed every
   repetition); wall and CPU time and the load average before each run are
   recorded. jitcdde runs on one core, qcar on all (2): the CPU-time ratio
   compares work, the wall-time ratio what a user waits.

jitcdde is a peer for this benchmark only (``pip install jitcdde``); it is
driven as in benchmarks/bench_basins.py (compiled once from derive.model's field,
past purged and reset to the constant initial state per trajectory,
discontinuities stepped on, |y1| checked every CHECK interval); a trajectory
whose integration fails (blow-up between checks) counts as escaped, as a
non-finite state does in qcar.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import platform
import statistics
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from qcar import basins, conventions, paper, refine  # noqa: E402
from qcar.studies.basins import panel_model  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
GRID = 400
PERIODS = conventions.DEFAULT_PERIODS
WINDOW = conventions.DEFAULT_WINDOW
REF_STEP = 0.001
CHECK_STEP = 0.0005
STEPS = (0.2, 0.15, 0.1, 0.05, 0.02, 0.01, 0.005, 0.0025, 0.002)
FRACTAL = ("7", "12a", "12b")
AGREEMENT = 0.999
COARSE_STEPS = (0.2, 0.15, 0.1, 0.05)
N_DOP853 = 24          # boundary-band cells per panel checked against DOP853 (four times as many on FRACTAL)
DOP853_TOL = 1e-10
BAND_HALO = 2          # the stratified sample's boundary band: within 2 pixels of a fate change
N_BAND, N_REST = 400, 200
N_TIMING = 1000
TARGET = 200           # issue 14: the default basin >= 200x jitcdde at matched fate accuracy
JIT_TOLS = (1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12)
JIT_CHECKS = (0.1, 1.0, 2.0)
MEASURES = (("D set", lambda m: (m["dimension_safe_set"]["value"], m["dimension_safe_set"]["ci"])),
            ("D boundary", lambda m: (m["dimension_boundary"]["value"], m["dimension_boundary"]["ci"])),
            ("2 - alpha", lambda m: (m["uncertainty_exponent"]["dimension"],
                                     m["uncertainty_exponent"]["dimension_ci"])))


# ---------------------------------------------------------------------------------------------- helpers


def _code_stamp():
    h = hashlib.sha256()
    for f in ("qcar/dde.py", "generated/model.py"):
        h.update((ROOT / f).read_bytes())
    return h.hexdigest()[:12]


class Cache:
    """Fixed-step basins on disk: safe (bit-packed), escape times, work, wall and CPU seconds."""

    def __init__(self, where, fresh):
        self.dir = Path(where) / _code_stamp()
        self.dir.mkdir(parents=True, exist_ok=True)
        self.fresh = fresh

    def basin(self, panel, grid, step):
        path = self.dir / f"{panel}_{grid}_{PERIODS}_{step:g}.npz"
        if path.exists() and not self.fresh:
            z = np.load(path)
            safe = np.unpackbits(z["safe"])[: grid * grid].reshape(grid, grid).astype(bool)
            return {"safe": safe, "escape_time": z["escape_time"], "work": int(z["work"]), "wall": float(z["wall"]),
                    "cpu": float(z["cpu"]), "step": float(z["step"])}
        load = os.getloadavg()[0]
        c0 = time.process_time()
        res = basins.safe_basin(panel_model(panel), grid=grid, window=WINDOW, periods=PERIODS, step=step,
                                refine=False, settle=False, max_minutes=math.inf)
        cpu = time.process_time() - c0
        print(f"  {panel} step {step:g}: {res.seconds:.1f} s wall, {cpu:.1f} s CPU (load {load:.1f})",
              file=sys.stderr, flush=True)
        tmp = path.with_suffix(".tmp.npz")
        np.savez(tmp, safe=np.packbits(res.safe), escape_time=res.escape_time.astype(np.float32),
                 work=res.trajectory_steps, wall=res.seconds, cpu=cpu, step=res.step)
        tmp.replace(path)
        return {"safe": res.safe, "escape_time": res.escape_time, "work": res.trajectory_steps, "wall": res.seconds,
                "cpu": cpu, "step": res.step}


def _measures(safe):
    m = basins.basin_measures(safe, WINDOW)
    return {name: get(m) for name, get in MEASURES}


def _inside(value, ci):
    return bool(np.isfinite(value) and ci[0] <= value <= ci[1])


def reference_fate(model, y0, t_end, escape, tol=DOP853_TOL):
    """Escaped? by DOP853 at rtol = atol = tol, escape as a terminal event (method of steps for tau > 0)."""
    from scipy.integrate import solve_ivp

    if model.tau > 0:
        from bench_basins import method_of_steps

        return bool(method_of_steps(model, y0, t_end, method="DOP853", rtol=tol, atol=tol, escape=escape)[1])
    from generated import model as gen_model

    args = model.rhs_args()

    def f(t, u):
        return gen_model.rhs(u[0], u[1], u[0], u[1], t, *args)

    def event(t, u):
        return escape - abs(u[0])
    event.terminal = True
    if abs(y0[0]) > escape:
        return True
    sol = solve_ivp(f, (0.0, t_end), list(y0), method="DOP853", rtol=tol, atol=tol, events=event)
    return bool(sol.status == 1 or not np.all(np.isfinite(sol.y[:, -1])))


def _cell_states(cells, grid):
    axis = np.linspace(WINDOW[0], WINDOW[1], grid)
    axis2 = np.linspace(WINDOW[2], WINDOW[3], grid)
    return [(float(axis[k % grid]), float(axis2[k // grid])) for k in cells]


def _timed(fn):
    load = os.getloadavg()[0]
    w0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    return out, {"wall": time.perf_counter() - w0, "cpu": time.process_time() - c0, "load": load}


# ---------------------------------------------------------------------------------------------- part 1, 2


def fate_ladder(cache, grid):
    """Part 1: agreement and dimensions of each fixed step against the reference, per panel."""
    out = {}
    for panel in paper.BASIN_PANELS:
        ref = cache.basin(panel, grid, REF_STEP)
        ref_m = _measures(ref["safe"])
        rows = {}
        for step in STEPS:
            b = cache.basin(panel, grid, step)
            m = _measures(b["safe"])
            diff = int(np.count_nonzero(b["safe"] != ref["safe"]))
            rows[f"{step:g}"] = {
                "step_used": b["step"], "differ": diff, "agreement": 1 - diff / ref["safe"].size,
                "work": b["work"], "wall": b["wall"], "cpu": b["cpu"],
                "dims": {k: {"value": v[0], "inside_ref_ci": _inside(v[0], ref_m[k][1])} for k, v in m.items()}}
        out[panel] = {"reference": {"step": REF_STEP, "work": ref["work"], "wall": ref["wall"], "cpu": ref["cpu"],
                                    "safe_fraction": float(ref["safe"].mean()),
                                    "dims": {k: {"value": v[0], "ci": list(v[1])} for k, v in ref_m.items()}},
                      "steps": rows}
    return out


def rule_step(ladder):
    """The largest step meeting the rule on every panel, and the panels each step fails on."""
    verdict = {}
    for step in STEPS:
        key = f"{step:g}"
        fails = []
        for panel, d in ladder.items():
            r = d["steps"][key]
            why = []
            if r["agreement"] < AGREEMENT:
                why.append(f"{r['agreement']:.3%}")
            why += [f"{k} outside CI" for k, v in r["dims"].items() if not v["inside_ref_ci"]]
            if why:
                fails.append(f"{panel} ({', '.join(why)})")
        verdict[key] = fails
    ok = [s for s in STEPS if not verdict[f"{s:g}"]]
    return {"largest_passing": max(ok) if ok else None, "fails": verdict}


def reference_checks(cache, grid, seed=2011):
    """Part 2: the reference against a finer step (fractal panels) and against DOP853 on boundary cells."""
    rng = np.random.default_rng(seed)
    out = {"finer_step": {}, "dop853": {}}
    for panel in FRACTAL:
        ref = cache.basin(panel, grid, REF_STEP)["safe"]
        fin = cache.basin(panel, grid, CHECK_STEP)["safe"]
        out["finer_step"][panel] = {"step": CHECK_STEP, "differ": int(np.count_nonzero(ref != fin)),
                                    "cells": int(ref.size)}
    t_end = PERIODS * 2 * math.pi / conventions.SECTION4_OMEGA
    for panel in paper.BASIN_PANELS:
        model = panel_model(panel)
        escape = basins.default_escape(model)
        ref = cache.basin(panel, grid, REF_STEP)["safe"]
        band = np.flatnonzero(refine.uncertain_cells(ref))
        cells = rng.choice(band, size=min(N_DOP853 * (4 if panel in FRACTAL else 1), band.size), replace=False)
        c0 = time.process_time()
        fates = np.array([not reference_fate(model, s, t_end, escape) for s in _cell_states(cells, grid)])
        mism = int(np.count_nonzero(fates != ref.ravel()[cells]))
        out["dop853"][panel] = {"cells": int(cells.size), "differ": mism, "cpu": time.process_time() - c0}
        print(f"  DOP853 {panel}: {mism} of {cells.size} boundary cells differ from step {REF_STEP:g}",
              file=sys.stderr, flush=True)
    return out


def refined_table(cache, grid):
    """Part 3: refined basins per panel at several coarse steps (the other settings the defaults), and ablations."""
    t_end = PERIODS * 2 * math.pi / conventions.SECTION4_OMEGA
    axis = np.linspace(WINDOW[0], WINDOW[1], grid)
    variants = [(f"coarse {c:g}" + (" (default)" if c == conventions.BASIN_COARSE_STEP else ""), dict(step=c))
                for c in COARSE_STEPS]
    variants += [("default, no late-escape rule", dict(late_periods=None)), ("default, halo 1", dict(halo=1)),
                 ("default, no settling", dict(settle=False))]
    out = {}
    for panel in paper.BASIN_PANELS:
        model = panel_model(panel)
        escape = basins.default_escape(model)
        ref = cache.basin(panel, grid, REF_STEP)["safe"]
        ref_m = _measures(ref)
        rule = cache.basin(panel, grid, conventions.BASIN_FINE_STEP)
        fixed01 = cache.basin(panel, grid, conventions.DEFAULT_STEP)
        rows = {}
        for label, kw in variants:
            r, t = _timed(lambda kw=kw: refine.refined_fates(model, axis, axis, t_end, escape,  # noqa: B023
                                                             max_minutes=math.inf, **kw))
            last = cache.basin(panel, grid, r.fine_step)  # the fixed-step basin at the last level reached
            rows[label] = {
                "steps": list(r.steps), "refined_cells": r.refined_cells,
                "refined_fraction": r.refined_cells / r.safe.size, "rounds": [list(x) for x in r.rounds],
                "differ_last_level": int(np.count_nonzero(r.safe != last["safe"])),
                "differ_ref": int(np.count_nonzero(r.safe != ref)),
                "agreement_ref": float(np.mean(r.safe == ref)), "work": r.trajectory_steps,
                "coarse_work": r.coarse_steps, "work_vs_rule_step": r.trajectory_steps / rule["work"],
                "work_vs_fixed_0.01": r.trajectory_steps / fixed01["work"], "wall": t["wall"], "cpu": t["cpu"],
                "dims": {k: {"value": v[0], "inside_ref_ci": _inside(v[0], ref_m[k][1])}
                         for k, v in _measures(r.safe).items()}}
        out[panel] = {"rule_step_fixed": {"step": rule["step"], "work": rule["work"],
                                          "differ_ref": int(np.count_nonzero(rule["safe"] != ref))},
                      "variants": rows}
        print(f"  refined {panel}: " + "; ".join(f"{k} {v['differ_ref']} differ, {v['refined_fraction']:.1%} refined"
                                              for k, v in rows.items()), file=sys.stderr, flush=True)
    return out


# ---------------------------------------------------------------------------------------------- part 4


def _jit_fate(jit_model, y0, t_end, tol, escape, check_every):
    from bench_basins import jitcdde_run

    if abs(y0[0]) > escape:
        return True
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return bool(jitcdde_run(jit_model, y0, t_end, tol, escape, check_every=check_every)[1])
    except Exception:  # noqa: BLE001 - an integration that fails (blow-up between checks) has escaped
        return True


def stratified_agreement(fates, band_idx, rest_idx, ref_flat, w_band):
    """Estimated fraction of grid cells with the reference's fate, from the strata's samples."""
    nb = len(band_idx)
    d_band = float(np.mean(fates[:nb] != ref_flat[band_idx]))
    d_rest = float(np.mean(fates[nb:] != ref_flat[rest_idx]))
    return 1.0 - (w_band * d_band + (1 - w_band) * d_rest), d_band, d_rest


def benchmark_case(cache, panel, grid, repeats, use_jitcdde, seed=14):
    model = panel_model(panel)
    escape = basins.default_escape(model)
    t_end = PERIODS * 2 * math.pi / model.Omega
    rng = np.random.default_rng(seed)
    ref = cache.basin(panel, grid, REF_STEP)
    ref_flat = ref["safe"].ravel()
    n = grid * grid
    band = refine.uncertain_cells(ref["safe"], halo=BAND_HALO).ravel()
    w_band = float(band.mean())
    band_idx = rng.choice(np.flatnonzero(band), size=min(N_BAND, int(band.sum())), replace=False)
    rest_idx = rng.choice(np.flatnonzero(~band), size=min(N_REST, int((~band).sum())), replace=False)
    timing_idx = rng.choice(n, size=N_TIMING, replace=False)
    out = {"panel": panel, "grid": grid, "band_fraction": w_band, "band_sample": int(band_idx.size),
           "rest_sample": int(rest_idx.size), "timing_sample": int(timing_idx.size)}

    # warm the kernel and the refinement once (numba's cache makes this short)
    basins.safe_basin(model, grid=16, window=WINDOW, periods=1)

    def q_refined():
        return basins.safe_basin(model, grid=grid, window=WINDOW, periods=PERIODS)

    def q_fixed(step):
        return lambda: basins.safe_basin(model, grid=grid, window=WINDOW, periods=PERIODS, step=step, refine=False,
                                         max_minutes=math.inf)

    first = q_refined()
    out["qcar_default"] = {"agreement_ref": float(np.mean(first.safe == ref["safe"])),
                           "differ_ref": int(np.count_nonzero(first.safe != ref["safe"])),
                           "refined_cells": int(first.refined.sum()), "coarse_step": first.coarse_step,
                           "fine_step": first.step, "work": first.trajectory_steps,
                           "stratified_agreement": stratified_agreement(
                               first.safe.ravel()[np.concatenate([band_idx, rest_idx])], band_idx, rest_idx,
                               ref_flat, w_band)[0]}
    fine = cache.basin(panel, grid, conventions.BASIN_FINE_STEP)
    out["qcar_fixed_fine"] = {"step": fine["step"], "agreement_ref": float(np.mean(fine["safe"] == ref["safe"])),
                              "work": fine["work"]}
    old = cache.basin(panel, grid, conventions.DEFAULT_STEP)
    out["qcar_fixed_0.01"] = {"step": old["step"], "agreement_ref": float(np.mean(old["safe"] == ref["safe"])),
                              "work": old["work"]}

    runs = {"qcar_default": q_refined, "qcar_fixed_fine": q_fixed(conventions.BASIN_FINE_STEP),
            "qcar_fixed_0.01": q_fixed(conventions.DEFAULT_STEP)}
    jit = {"status": "skipped (--no-jitcdde)"}
    if use_jitcdde:
        try:
            import jitcdde  # noqa: F401
        except ImportError:
            jit = {"status": "skipped: jitcdde is not installed (pip install jitcdde)"}
        else:
            jit = jitcdde_ladder(model, band_idx, rest_idx, timing_idx, ref_flat, w_band, grid, t_end, escape)
            if jit.get("status") == "ok":
                jm, tol, ce = jit["_model"], jit["tol"], jit["check_every"]
                states = _cell_states(timing_idx, grid)
                runs["jitcdde"] = lambda: [_jit_fate(jm, s, t_end, tol, escape, ce) for s in states]
    names = list(runs)
    times = {k: [] for k in names}
    for r in range(repeats):
        order = names if r % 2 == 0 else names[::-1]
        for k in order:
            _, t = _timed(runs[k])
            if k == "jitcdde":  # a sample, extrapolated to the grid
                t = {"wall": t["wall"] / N_TIMING * n, "cpu": t["cpu"] / N_TIMING * n, "load": t["load"]}
            times[k].append(t)
            print(f"  {panel} repeat {r}: {k} {t['wall']:.2f} s wall, {t['cpu']:.2f} s CPU (load {t['load']:.1f})",
                  file=sys.stderr, flush=True)
    jit.pop("_model", None)
    out["jitcdde"] = jit
    out["times"] = times
    summary = {}
    for k, ts in times.items():
        summary[k] = {"wall_min": min(t["wall"] for t in ts), "wall_median": statistics.median(t["wall"] for t in ts),
                      "cpu_min": min(t["cpu"] for t in ts), "cpu_median": statistics.median(t["cpu"] for t in ts)}
    out["summary"] = summary
    return out


def jitcdde_ladder(model, band_idx, rest_idx, timing_idx, ref_flat, w_band, grid, t_end, escape):
    """jitcdde's configurations by the fate rule; the fastest passing one (timed on the uniform sample)."""
    from bench_basins import jitcdde_model

    t0 = time.perf_counter()
    try:
        jm = jitcdde_model(model)
    except Exception as exc:  # noqa: BLE001 - the results must say what happened
        return {"status": f"failed to compile: {type(exc).__name__}: {exc}"}
    out = {"status": "ok", "compile_s": time.perf_counter() - t0, "ladder": []}
    strat = _cell_states(np.concatenate([band_idx, rest_idx]), grid)
    timing = _cell_states(timing_idx, grid)
    passing = []
    for ce in JIT_CHECKS:
        passed_at = None
        for tol in JIT_TOLS:
            if passed_at is not None and tol < passed_at / 10 * (1 - 1e-9):
                break  # one tolerance beyond the first that passes (a looser one can be slower: rejected steps)
            c0 = time.process_time()
            fates = ~np.array([_jit_fate(jm, s, t_end, tol, escape, ce) for s in strat])
            agree, d_band, d_rest = stratified_agreement(fates, band_idx, rest_idx, ref_flat, w_band)
            row = {"tol": tol, "check_every": ce, "agreement": agree, "differ_band": int(round(d_band * len(band_idx))),
                   "differ_rest": int(round(d_rest * len(rest_idx))), "cpu_sample": time.process_time() - c0}
            print(f"  jitcdde tol {tol:g} check {ce:g}: estimated agreement {agree:.4%} "
                  f"({row['differ_band']} of {len(band_idx)} band, {row['differ_rest']} of {len(rest_idx)} rest)",
                  file=sys.stderr, flush=True)
            if agree >= AGREEMENT:
                c0 = time.process_time()
                [_jit_fate(jm, s, t_end, tol, escape, ce) for s in timing]
                row["cpu_per_trajectory"] = (time.process_time() - c0) / len(timing)
                passing.append(row)
                passed_at = tol if passed_at is None else passed_at
            out["ladder"].append(row)
    if not passing:
        out["status"] = "no configuration met the fate rule"
        return out
    best = min(passing, key=lambda r: r["cpu_per_trajectory"])
    out.update(tol=best["tol"], check_every=best["check_every"], agreement=best["agreement"], _model=jm)
    return out


# ---------------------------------------------------------------------------------------------- main


def main(argv=None):
    import numba

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--grid", type=int, default=GRID)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--cases", default="10a,12a")
    ap.add_argument("--no-jitcdde", action="store_true")
    ap.add_argument("--cache", default=str(Path(tempfile.gettempdir()) / "qcar-bench-fate"))
    ap.add_argument("--fresh", action="store_true")
    ap.add_argument("--rewrite", action="store_true")
    ap.add_argument("--dry", action="store_true", help="only part 4, results printed, nothing written (a check)")
    a = ap.parse_args(argv)
    if a.rewrite:
        (RESULTS / "bench_fate.md").write_text(markdown(json.loads((RESULTS / "bench_fate.json").read_text())))
        return
    cache = Cache(a.cache, a.fresh)
    info = {"grid": a.grid, "periods": PERIODS, "window": WINDOW, "threads": numba.get_num_threads(),
            "cpus": os.cpu_count(), "machine": platform.platform(), "python": platform.python_version(),
            "numba": numba.__version__, "loadavg_before": list(os.getloadavg()),
            "defaults": {"coarse_step": conventions.BASIN_COARSE_STEP, "fine_step": conventions.BASIN_FINE_STEP,
                         "settle_tol": conventions.BASIN_SETTLE_TOL, "late_periods": refine.LATE_PERIODS, "halo": refine.HALO, "level_ratio": refine.LEVEL_RATIO,
                         "step_tolerance": refine.STEP_TOLERANCE}}
    w0, c0 = time.perf_counter(), time.process_time()
    if a.dry:
        for c in a.cases.split(","):
            print(json.dumps(benchmark_case(cache, c, a.grid, a.repeats, not a.no_jitcdde), indent=1, default=str))
        return
    print("part 1: fixed-step basins against the reference ...", file=sys.stderr)
    ladder = fate_ladder(cache, a.grid)
    print("part 2: the reference checked ...", file=sys.stderr)
    checks = reference_checks(cache, a.grid)
    print("part 3: refined basins ...", file=sys.stderr)
    refined = refined_table(cache, a.grid)
    print("part 4: the benchmark ...", file=sys.stderr)
    cases = {c: benchmark_case(cache, c, a.grid, a.repeats, not a.no_jitcdde) for c in a.cases.split(",") if c}
    info["loadavg_after"] = list(os.getloadavg())
    info["total_wall_s"] = time.perf_counter() - w0
    info["total_cpu_s"] = time.process_time() - c0
    out = {"setup": info, "ladder": ladder, "rule": rule_step(ladder), "reference_checks": checks,
           "refined": refined, "benchmark": cases}
    RESULTS.mkdir(parents=True, exist_ok=True)
    tmp = RESULTS / "bench_fate.json.tmp"
    tmp.write_text(json.dumps(out, indent=2) + "\n")
    tmp.replace(RESULTS / "bench_fate.json")
    (RESULTS / "bench_fate.md").write_text(markdown(out))
    print(markdown(out))


# ---------------------------------------------------------------------------------------------- report


def jitcdde_target(summary, threads):
    """Issue 14's rule on one case's medians: wall and CPU ratios to jitcdde, both >= TARGET (and the idle-machine
    wall estimate, jitcdde's CPU against qcar's CPU spread over its threads, for the record)."""
    q, j = summary["qcar_default"], summary["jitcdde"]
    wall, cpu = j["wall_median"] / q["wall_median"], j["cpu_median"] / q["cpu_median"]
    return {"wall": wall, "cpu": cpu, "idle": j["cpu_median"] / (q["cpu_median"] / threads),
            "met": min(wall, cpu) >= TARGET, "missed_by": TARGET / min(wall, cpu)}


def _load(avg):
    return "(" + ", ".join(f"{x:.2f}" for x in avg) + ")"


def markdown(r):
    i, lad, rule, chk, ref, bench = r["setup"], r["ladder"], r["rule"], r["reference_checks"], r["refined"], \
        r["benchmark"]
    panels = list(lad)
    d = i["defaults"]
    L = [f"# Benchmark: safe basins at matched fate accuracy ({i['grid']}², {i['periods']} forcing periods)", "",
         f"Machine: {i['machine']}, {i['cpus']} CPUs, numba {i['numba']} with {i['threads']} threads, Python "
         f"{i['python']}. Load average (1, 5, 15 min) at the start {_load(i['loadavg_before'])}, at the end "
         f"{_load(i['loadavg_after'])}; the machine was shared with other engineers' jobs, so CPU times are the "
         f"better guide (the load before every timed run is in the JSON). Whole run: "
         f"{i['total_wall_s'] / 60:.0f} min wall, {i['total_cpu_s'] / 60:.0f} min CPU (fixed-step basins reused "
         "from the cache count neither).",
         "",
         "Cases: the panels of Figs. 7–12 (`qcar.paper.BASIN_PANELS`), feedback sign −1, Ω = 0.8, window "
         "[−1.5, 1.5]², constant history, escape once |y1| > 2√(−1/λ), 20 forcing periods. A cell's fate is "
         "safe or escaped. Fig. 7 and Figs. 12a/b have fractal boundaries, Figs. 8–11 smooth ones.", "",
         f"## 1. Fate agreement against the step (reference: step {REF_STEP:g})", "",
         "Percentage of the grid's cells whose fixed-step fate is the reference's; ✗ marks a dimension (box "
         "dimension of the safe set, of the boundary, 2 − α) outside the reference's 95 % interval.", "",
         "| step | " + " | ".join(panels) + " |", "|---|" + "---|" * len(panels)]
    for step in STEPS:
        k = f"{step:g}"
        cells = []
        for p in panels:
            row = lad[p]["steps"][k]
            bad = [n for n, v in row["dims"].items() if not v["inside_ref_ci"]]
            mark = f" ✗ {', '.join(bad)}" if bad else ""
            cells.append(f"{100 * row['agreement']:.3f}{mark}")
        L.append(f"| {k} | " + " | ".join(cells) + " |")
    L += ["", "Cells that differ from the reference:", "",
          "| step | " + " | ".join(panels) + " |", "|---|" + "---|" * len(panels)]
    for step in STEPS:
        k = f"{step:g}"
        L.append(f"| {k} | " + " | ".join(str(lad[p]["steps"][k]["differ"]) for p in panels) + " |")
    L.append("| ref. safe fraction | " + " | ".join(f"{lad[p]['reference']['safe_fraction']:.3f}" for p in panels)
             + " |")
    L += ["", f"The rule (≥ {AGREEMENT:.1%} of the cells agree on every panel, every dimension inside its "
          f"interval): the largest fixed step that passes is **{rule['largest_passing']}**. Failing steps:", ""]
    for step in STEPS:
        fails = rule["fails"][f"{step:g}"]
        L.append(f"- {step:g}: " + ("passes" if not fails else "; ".join(fails)))
    L += ["", "## 2. The reference checked", "",
          "| check | " + " | ".join(chk["finer_step"]) + " |", "|---|" + "---|" * len(chk["finer_step"]),
          f"| step {CHECK_STEP:g} against {REF_STEP:g}, whole grid: cells that differ | "
          + " | ".join(str(v["differ"]) for v in chk["finer_step"].values()) + " |", "",
          f"DOP853 method of steps at rtol = atol = {DOP853_TOL:g} (escape as a terminal event) on cells sampled "
          f"from each panel's boundary band (cells with a 4-neighbour of the other fate):", "",
          "| panel | " + " | ".join(chk["dop853"]) + " |", "|---|" + "---|" * len(chk["dop853"]),
          "| cells differing / checked | " + " | ".join(f"{v['differ']} / {v['cells']}" for v in chk["dop853"].values())
          + " |", "",
          f"## 3. The refined basin (`qcar.refine`; defaults: coarse step {d['coarse_step']:g}, levels "
          f"down to {d['fine_step']:g} by factors of {d['level_ratio']}, stopping once a level changes at most "
          f"{d['step_tolerance']:g} of the cells; late escape after {d['late_periods']:g} periods; halo {d['halo']})",
          "",
          "Per panel: cells that differ from the reference and from the fixed-step basin at the last level reached "
          "(only unrefined cells can), the cells refined, the steps used, and the trajectory-steps against the "
          f"fixed-step run at {d['fine_step']:g} (the step the rule of part 1 chose) and at 0.01 (the old default).",
          "",
          "A dimension marked ✗ (box dimension of the safe set, of the boundary, 2 − α) lies outside the "
          "reference's 95 % interval.", "",
          "| panel | variant | differ (ref) | agreement (ref) | dimensions | differ (last level) | refined | steps "
          f"| rounds | work / fixed {d['fine_step']:g} | work / fixed 0.01 |",
          "|---|---|---|---|---|---|---|---|---|---|---|"]
    for p in panels:
        for label, v in ref[p]["variants"].items():
            steps = " → ".join(f"{h:.3g}" for h in v["steps"])
            bad = [n for n, x in v.get("dims", {}).items() if not x["inside_ref_ci"]]
            dims = ("✗ " + ", ".join(bad)) if bad else ("inside" if "dims" in v else "–")
            L.append(f"| {p} | {label} | {v['differ_ref']} | {100 * v['agreement_ref']:.3f} % | {dims} | "
                     f"{v['differ_last_level']} | {v['refined_fraction']:.2%} | {steps} | {len(v['rounds'])} | "
                     f"{v['work_vs_rule_step']:.3f} | {v['work_vs_fixed_0.01']:.3f} |")
    L += ["", f"The fixed-step basin at {d['fine_step']:g} itself differs from the reference on: "
          + ", ".join(f"{p} {ref[p]['rule_step_fixed']['differ_ref']}" for p in panels) + " cells.", ""]
    L += ["## 4. The benchmark: qcar against jitcdde at matched fate accuracy", "",
          "Every qcar run here is `qcar.basins.safe_basin` as a user calls it: safe cells stop once settled on a "
          "period-1 orbit (`BASIN_SETTLE_TOL`), in the fixed-step runs too; the fate agreement is against the "
          "unsettled reference of part 1.", ""]
    for case, b in bench.items():
        s = b["summary"]
        n = b["grid"] ** 2
        L += [f"### Fig. {case}, {b['grid']}² × {i['periods']} periods", ""]
        qd = b["qcar_default"]
        L.append(f"qcar default: coarse step {qd['coarse_step']:.3g}, fine step {qd['fine_step']:.3g}, "
                 f"{qd['refined_cells']:,} cells refined ({qd['refined_cells'] / n:.2%}), "
                 f"{qd['work']:,} trajectory-steps; fate agreement with the reference "
                 f"{100 * qd['agreement_ref']:.4f} % "
                 f"({qd['differ_ref']} cells differ; the stratified estimate used for jitcdde gives "
                 f"{100 * qd['stratified_agreement']:.4f} %).")
        j = b["jitcdde"]
        if j.get("status") == "ok":
            L.append("")
            L.append(f"jitcdde's fate rule: a stratified sample of {b['band_sample']} cells of the reference's "
                     f"boundary band ({b['band_fraction']:.2%} of the grid, within {BAND_HALO} pixels of a fate "
                     f"change) and {b['rest_sample']} outside it. Ladder (tightening the tolerance until the estimate "
                     f"meets {AGREEMENT:.1%}, and one tolerance beyond, at each escape-check interval):")
            L += ["", "| check every | rtol = atol | estimated agreement | band cells differing | outside differing "
                  "| CPU ms / trajectory (uniform sample) |", "|---|---|---|---|---|---|"]
            for row in j["ladder"]:
                cpt = f"{row['cpu_per_trajectory'] * 1e3:.2f}" if "cpu_per_trajectory" in row else "–"
                L.append(f"| {row['check_every']:g} | {row['tol']:g} | {100 * row['agreement']:.3f} % | "
                         f"{row['differ_band']} / {b['band_sample']} | {row['differ_rest']} / {b['rest_sample']} "
                         f"| {cpt} |")
            L += ["", f"Chosen: rtol = atol = {j['tol']:g}, escape checked every {j['check_every']:g} "
                  f"(the fastest passing configuration); compile {j['compile_s']:.1f} s (not counted). Timed on "
                  f"{b['timing_sample']} uniformly sampled cells, extrapolated to the {n:,} cells."]
        else:
            L += ["", f"jitcdde: {j.get('status')}"]
        L += ["", "| run | fate agreement with the reference | wall min / median (s) | CPU min / median (s) |",
              "|---|---|---|---|"]
        agree = {"qcar_default": qd["agreement_ref"], "qcar_fixed_fine": b["qcar_fixed_fine"]["agreement_ref"],
                 "qcar_fixed_0.01": b["qcar_fixed_0.01"]["agreement_ref"],
                 "jitcdde": j.get("agreement", float("nan"))}
        label = {"qcar_default": "qcar default (refined)",
                 "qcar_fixed_fine": f"qcar fixed step {b['qcar_fixed_fine']['step']:.3g}",
                 "qcar_fixed_0.01": f"qcar fixed step {b['qcar_fixed_0.01']['step']:.3g} (the old default)",
                 "jitcdde": "jitcdde (extrapolated)"}
        for k, v in s.items():
            est = " (estimated)" if k == "jitcdde" else ""
            L.append(f"| {label[k]} | {100 * agree[k]:.4f} %{est} | {v['wall_min']:.2f} / {v['wall_median']:.2f} | "
                     f"{v['cpu_min']:.2f} / {v['cpu_median']:.2f} |")
        q = s["qcar_default"]
        L += ["", "| ratio | wall (min, median) | CPU (min, median) |", "|---|---|---|"]
        for k in ("qcar_fixed_fine", "qcar_fixed_0.01", "jitcdde"):
            if k in s:
                L.append(f"| {label[k]} / qcar default | {s[k]['wall_min'] / q['wall_min']:,.1f}× , "
                         f"{s[k]['wall_median'] / q['wall_median']:,.1f}× | {s[k]['cpu_min'] / q['cpu_min']:,.1f}× , "
                         f"{s[k]['cpu_median'] / q['cpu_median']:,.1f}× |")
        if "jitcdde" in s:
            t = jitcdde_target(s, i["threads"])
            verdict = "met" if t["met"] else f"MISSED by a factor {t['missed_by']:.2f} (on the lower of the two)"
            L += ["", f"Target ≥ {TARGET}× jitcdde at matched fate accuracy: {t['wall']:,.0f}× (wall, medians), "
                  f"{t['cpu']:,.0f}× (CPU, medians: the work, qcar's over {i['threads']} threads, jitcdde's on one); "
                  f"an idle-machine wall estimate (jitcdde's CPU against qcar's CPU spread over its threads) "
                  f"{t['idle']:,.0f}×. **{verdict}.**", ""]
    return "\n".join(L) + "\n"


if __name__ == "__main__":
    main()
