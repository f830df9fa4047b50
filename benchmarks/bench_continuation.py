"""Benchmark: a 200-point frequency response of Eq. (5) with Floquet stability, by qcar.orbits.

Run from the repository root:  /work/venv/bin/python benchmarks/bench_continuation.py
Writes benchmarks/results/bench_continuation.md and .json (``--rewrite`` re-renders the Markdown from
the JSON without measuring).  Check the machine first (``uptime``): the result states the load.

Work: the primary response of the paper's car with the figure gains (b1, b2 = 0.3, 0.8, τ = 0.4,
F0 = 0.2624, sign of U −1) over Ω ∈ [0.2, 4], the branch from rest continued by pseudo-arclength
with the Floquet multipliers of every point (the monodromy operator on the history segment), each
orbit refined until Eq. (5)'s residual between the nodes is below 1e-8.  The density is chosen so
that the branch has about 200 points; no multiple-scales or simulation seeds (a single branch: the
response has no folds at these coefficients), so the time is the continuation's own.

Target (issue 12): under 10 s on 2 cores.
"""

from __future__ import annotations

import json
import os
import platform
import resource
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from qcar.model import Model  # noqa: E402
from qcar.orbits import frequency_response  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
MODEL = Model(b1=0.3, b2=0.8, tau=0.4, F0=0.2624, Omega=0.2, feedback_sign=-1)
RANGE = (0.2, 4.0)
DENSITY = 60
REPEATS = 3
TARGET_S = 10.0


def _load():
    try:
        return tuple(round(x, 2) for x in os.getloadavg())
    except OSError:
        return None


def measure() -> dict:
    frequency_response(MODEL, "primary", *RANGE, density=8, simulate=0, seeds=0)     # imports, caches
    runs = []
    for _ in range(REPEATS):
        c0, w0 = time.process_time(), time.perf_counter()
        resp = frequency_response(MODEL, "primary", *RANGE, density=DENSITY, simulate=0, seeds=0)
        runs.append((time.perf_counter() - w0, time.process_time() - c0))
    pts = resp.points()
    stab = sum(1 for p in pts if p["stable"])
    c0, w0 = time.process_time(), time.perf_counter()
    seeded = frequency_response(MODEL, "primary", *RANGE, density=DENSITY)      # the command's default seeding
    seeded_run = (time.perf_counter() - w0, time.process_time() - c0, len(seeded.points()), seeded.seeds)
    return {
        "seeded_wall_s": seeded_run[0], "seeded_cpu_s": seeded_run[1], "seeded_points": seeded_run[2],
        "seeded_seeds": seeded_run[3],
        "machine": f"{platform.platform()}, {os.cpu_count()} CPUs, Python {platform.python_version()}",
        "load_before": None, "load_after": _load(),
        "points": len(pts), "stable_points": stab, "residual_max": resp.residual_max,
        "nodes": sorted({bp.orbit.nodes for br in resp.branches for bp in br.points}),
        "wall_s": [r[0] for r in runs], "cpu_s": [r[1] for r in runs],
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "density": DENSITY, "range": RANGE,
    }


def markdown(r: dict) -> str:
    wall, cpu = min(r["wall_s"]), min(r["cpu_s"])
    lb, la = r["load_before"], r["load_after"]
    busy = lb is not None and lb[0] > 1.0
    lines = [
        "# Benchmark: a 200-point frequency response with stability (qcar.orbits)", "",
        f"Machine: {r['machine']}.",
        f"Load average (1, 5, 15 min) before the run {lb}, after {la}"
        + (": **the machine was busy** (more than one runnable job on average), so the wall times are "
           "pessimistic; the CPU time is the idle-machine estimate (it does not count waiting for a core)."
           if busy else ": the machine was quiet."),
        f"Work: primary response of Eq. (5), λ, α, β of the paper's car, b1 = 0.3, b2 = 0.8, τ = 0.4, F0 = 0.2624, "
        f"sign −1, Ω ∈ [{r['range'][0]:g}, {r['range'][1]:g}], density {r['density']}: {r['points']} points "
        f"({r['stable_points']} stable), each refined to a residual of Eq. (5) below 1e-8 between the nodes "
        f"(largest {r['residual_max']:.1e}; {', '.join(map(str, r['nodes']))} nodes), each with its Floquet "
        "multipliers. One BLAS thread (the matrices are small).",
        "",
        "| quantity | value |", "|---|---|",
        f"| wall time, best of {len(r['wall_s'])} (s) | {wall:.2f} |",
        f"| all wall times (s) | {', '.join(f'{x:.2f}' for x in r['wall_s'])} |",
        f"| CPU time, best (s) | {cpu:.2f} |",
        f"| per point (ms, wall) | {1e3 * wall / r['points']:.1f} |",
        f"| peak RSS (MB) | {r['peak_rss_mb']:.0f} |",
        f"| the same with the command's default seeding (25 multiple-scales values, 3 DDE runs), one run: wall, "
        f"CPU (s) | {r['seeded_wall_s']:.2f}, {r['seeded_cpu_s']:.2f} ({r['seeded_points']} points; branches from "
        f"{r['seeded_seeds']}) |",
        "", "## Target", "", "| target | measured | verdict |", "|---|---|---|",
        f"| 200-point frequency response with stability under {TARGET_S:g} s on 2 cores | {wall:.2f} s wall, "
        f"{cpu:.2f} s CPU for {r['points']} points | {'met' if wall < TARGET_S else 'MISSED'} |",
    ]
    return "\n".join(lines) + "\n"


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    RESULTS.mkdir(parents=True, exist_ok=True)
    js = RESULTS / "bench_continuation.json"
    if "--rewrite" in argv:
        r = json.loads(js.read_text())
    else:
        before = _load()
        r = measure()
        r["load_before"] = before
        js.write_text(json.dumps(r, indent=2) + "\n")
    (RESULTS / "bench_continuation.md").write_text(markdown(r))
    print(markdown(r))


if __name__ == "__main__":
    main()
