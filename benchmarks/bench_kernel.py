"""Benchmark: nanoseconds per active trajectory-step of the qcar.dde kernel, old against new, interleaved.

Run from the repository root:

    /work/venv/bin/python benchmarks/bench_kernel.py [--rev HEAD~] [--grid 400] [--reps 5] [--threads N]

Writes benchmarks/results/bench_kernel.md and .json. The Markdown below the
line ``<!-- notes -->`` (what was tried, by hand) is kept when it is rewritten.

Work (as in bench_basins.py): Eq. (5) at the Fig. 10a parameters b1 = 0.3,
b2 = 0.8, tau = 0.4, F0 = 0.2624, Omega = 0.8, feedback sign -1, a GRID x GRID
grid of initial states on [-1.5, 1.5]^2 with constant history, escape once
|y1| > 2 sqrt(-1/lam), 20 forcing periods, in tiles of 65 536 trajectories as
qcar.basins.safe_basin integrates them. The cost measure is wall time divided
by the active trajectory-steps done (``steps_taken`` summed: escaped
trajectories stop costing).

* "old" is ``git show REV:qcar/dde.py`` written to a scratch directory under
  the system's temporary directory (keyed by the commit, never inside the
  repository) and imported from there under its own module name; "new" is
  ``qcar.dde`` of the working tree. ``--candidate LABEL=PATH`` (or
  ``LABEL=rev:REV``) adds further copies of the module (experiments).
* Runs are interleaved, the order of the variants reversed every repetition,
  so that a machine loaded by other jobs slows all variants alike; the minimum
  over repetitions estimates the unloaded cost, the median the typical one.
  The load average before each run, wall and CPU time are recorded.
* Every variant's results (final states, escape flags and times, steps) must
  be bitwise identical to the new kernel's; the table says whether they are.
"""

from __future__ import annotations

import argparse
import hashlib
import importlib.util
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from qcar import dde  # noqa: E402
from qcar.parameters import ModelParameters  # noqa: E402

PARAMS = ModelParameters(b1=0.3, b2=0.8, tau=0.4, F0=0.2624, Omega=0.8, feedback_sign=-1)
WINDOW = (-1.5, 1.5, -1.5, 1.5)
PERIODS = 20
TILE = 65_536
RESULTS = ROOT / "benchmarks" / "results"
NOTES = "<!-- notes -->"


def load_revision(rev):
    """qcar/dde.py at ``rev``, imported from a scratch copy outside the repository."""
    sha = subprocess.run(["git", "rev-parse", rev], cwd=ROOT, capture_output=True, text=True,
                         check=True).stdout.strip()
    src = subprocess.run(["git", "show", f"{sha}:qcar/dde.py"], cwd=ROOT, capture_output=True, text=True,
                         check=True).stdout
    # numba keys its cache on the file: one directory per commit keeps the copy's cache valid across runs
    where = Path(tempfile.gettempdir()) / "qcar-bench-kernel" / sha[:12]
    where.mkdir(parents=True, exist_ok=True)
    path = where / f"dde_{sha[:12]}.py"
    if not path.exists() or path.read_text() != src:
        path.write_text(src)
    return load_file(path, f"dde_{sha[:12]}"), sha


def load_file(path, name):
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod  # dataclasses and numba's cache look the module up by name
    spec.loader.exec_module(mod)
    return mod


def work(grid):
    y1 = np.linspace(WINDOW[0], WINDOW[1], grid)
    y2 = np.linspace(WINDOW[2], WINDOW[3], grid)
    radius = 2.0 * math.sqrt(-1.0 / PARAMS.lam)
    t_end = PERIODS * 2.0 * math.pi / PARAMS.Omega
    return y1, y2, radius, t_end


def run(mod, grid):
    """One timed run; returns (measurements, results to compare)."""
    y1, y2, radius, t_end = work(grid)
    rows = max(1, TILE // grid)
    parts = []
    load = os.getloadavg()
    t0, c0 = time.perf_counter(), time.process_time()
    for r0 in range(0, grid, rows):
        Y1, Y2 = np.meshgrid(y1, y2[r0:r0 + rows])
        parts.append(mod.solve(PARAMS, Y1.ravel(), Y2.ravel(), t_end, escape_radius=radius))
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    steps = int(sum(int(s.steps_taken.sum()) for s in parts))
    res = {f: np.concatenate([getattr(s, f) for s in parts]) for f in ("y1", "y2", "escaped", "escape_time",
                                                                       "steps_taken")}
    return {"wall_s": wall, "cpu_s": cpu, "steps": steps, "ns_per_step": wall / steps * 1e9,
            "cpu_ns_per_step_per_thread": cpu / steps * 1e9 / numba.get_num_threads(),
            "loadavg_before": list(load)}, res


def identical(a, b):
    return all(a[k].dtype == b[k].dtype and a[k].tobytes() == b[k].tobytes() for k in a)


def summary(runs):
    ns = [r["ns_per_step"] for r in runs]
    cpu = [r["cpu_ns_per_step_per_thread"] for r in runs]
    return {"min_ns": min(ns), "median_ns": statistics.median(ns), "min_cpu_ns": min(cpu),
            "median_cpu_ns": statistics.median(cpu), "min_wall_s": min(r["wall_s"] for r in runs),
            "median_wall_s": statistics.median(r["wall_s"] for r in runs),
            "median_cpu_s": statistics.median(r["cpu_s"] for r in runs)}


def measure(args):
    if args.threads:
        numba.set_num_threads(args.threads)
    old, sha = load_revision(args.rev)
    variants = {f"old ({args.rev} = {sha[:10]})": old, "new (working tree)": dde}
    for spec in args.candidate:
        label, where = spec.rsplit("=", 1)
        if where.startswith("rev:"):
            variants[label] = load_revision(where[4:])[0]
        else:
            path = Path(where).resolve()  # one module name per file: numba's cache records it
            variants[label] = load_file(path, "qcar_bench_" + hashlib.sha1(str(path).encode()).hexdigest()[:10])
    labels = list(variants)
    new_label = labels[1]
    print("warming up (compiling or loading each kernel) ...", file=sys.stderr)
    for mod in variants.values():
        mod.solve(PARAMS, np.linspace(-1, 1, 600), np.zeros(600), 2.0, escape_radius=1.0)
    load0 = os.getloadavg()
    runs = {k: [] for k in labels}
    ref = None
    same = {k: True for k in labels}
    results = {}
    for rep in range(args.reps):
        order = labels if rep % 2 == 0 else labels[::-1]
        for label in order:
            meas, res = run(variants[label], args.grid)
            meas["rep"] = rep
            runs[label].append(meas)
            results.setdefault(label, res)
            print(f"  rep {rep} {label}: {meas['ns_per_step']:.3f} ns/step, wall {meas['wall_s']:.2f} s, "
                  f"load {meas['loadavg_before'][0]:.2f}", file=sys.stderr)
    ref = results[new_label]
    for label in labels:
        same[label] = identical(results[label], ref)
    _, _, radius, t_end = work(args.grid)
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()
    dirty = subprocess.run(["git", "diff", "--quiet", "HEAD", "--", "qcar/dde.py"], cwd=ROOT).returncode != 0
    info = {"new_kernel": head[:10] + (" + uncommitted changes" if dirty else ""),
            "machine": platform.platform(), "cpus": os.cpu_count(), "numba": numba.__version__,
            "threads": numba.get_num_threads(), "python": platform.python_version(), "grid": args.grid,
            "reps": args.reps, "periods": PERIODS, "t_end": t_end, "escape_radius": radius, "tile": TILE,
            "loadavg_before": list(load0), "loadavg_after": list(os.getloadavg()),
            "nominal_steps": int(math.ceil(t_end / dde.grid_step(PARAMS.tau)[0] * (1 - 1e-12)))}
    return {"setup": info, "variants": [{"label": k, "identical_to_new": same[k], "runs": runs[k],
                                         **summary(runs[k])} for k in labels]}


def render(r):
    i = r["setup"]
    v = r["variants"]
    old, new = v[0], v[1]
    lines = [
        f"# Benchmark: the qcar.dde kernel, {i['grid']}² basin over {i['periods']} periods, old against new",
        "",
        f"Machine: {i['machine']}, {i['cpus']} CPUs, numba {i['numba']} with {i['threads']} threads, "
        f"Python {i['python']}. Load average (1, 5, 15 min) before "
        f"({', '.join(f'{x:.2f}' for x in i['loadavg_before'])}), "
        f"after ({', '.join(f'{x:.2f}' for x in i['loadavg_after'])}); the load before each run is in the JSON."
        + (f" New kernel: working tree at {i['new_kernel']}." if "new_kernel" in i else ""),
        f"Work: Eq. (5) at b1 = 0.3, b2 = 0.8, τ = 0.4, F0 = 0.2624, Ω = 0.8, feedback sign −1, "
        f"{i['grid']} × {i['grid']} constant-history initial states on [−1.5, 1.5]², escape |y1| > "
        f"{i['escape_radius']:.4f}, t_end = {i['t_end']:.3f} ({i['nominal_steps']} steps of 0.01), tiles of "
        f"{i['tile']:,} trajectories; {old['runs'][0]['steps']:,} active trajectory-steps per run. "
        f"{i['reps']} repetitions, interleaved (order reversed every repetition).",
        "",
        "| kernel | min ns/step | median ns/step | min / median wall (s) | median CPU (s) | "
        "CPU ns/step/thread (min) | results bitwise = new |",
        "|---|---|---|---|---|---|---|",
    ]
    for x in v:
        lines.append(f"| {x['label']} | {x['min_ns']:.3f} | {x['median_ns']:.3f} | {x['min_wall_s']:.2f} / "
                     f"{x['median_wall_s']:.2f} | {x['median_cpu_s']:.2f} | {x['min_cpu_ns']:.3f} | "
                     f"{'yes' if x['identical_to_new'] else 'NO'} |")
    lines += [
        "",
        f"new / old: {new['min_ns'] / old['min_ns']:.3f} (min), {new['median_ns'] / old['median_ns']:.3f} (median).",
        "ns/step is wall time over active trajectory-steps with all threads; the CPU column is CPU time over "
        "steps and threads (it leaves out the time a thread waits for a core on a loaded machine).",
        "",
    ]
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rev", default="HEAD~", help="revision of qcar/dde.py to compare against (default HEAD~)")
    ap.add_argument("--grid", type=int, default=400, help="grid points per axis (default 400)")
    ap.add_argument("--reps", type=int, default=5, help="interleaved repetitions (default 5)")
    ap.add_argument("--threads", type=int, default=0, help="numba threads (default: all)")
    ap.add_argument("--candidate", action="append", default=[], metavar="LABEL=PATH|LABEL=rev:REV",
                    help="a further copy of qcar/dde.py to measure, a file or a revision (repeatable)")
    ap.add_argument("--rewrite", action="store_true", help="re-render the Markdown from the JSON only")
    ap.add_argument("--out", default=str(RESULTS / "bench_kernel"), help="output path without suffix")
    args = ap.parse_args()
    out = Path(args.out)
    if args.rewrite:
        r = json.loads(out.with_suffix(".json").read_text())
    else:
        r = measure(args)
        tmp = out.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(r, indent=1) + "\n")
        tmp.replace(out.with_suffix(".json"))
    md = out.with_suffix(".md")
    notes = ""
    if md.exists() and NOTES in md.read_text():
        notes = md.read_text().split(NOTES, 1)[1]
    tmp = md.with_suffix(".md.tmp")
    tmp.write_text(render(r) + "\n" + NOTES + notes)
    tmp.replace(md)
    print(render(r))


if __name__ == "__main__":
    main()
