"""Benchmark: an ensemble of 1,000 road realisations × 60 s at one speed (issue 24's target: under 10 s on 2 cores).

Run from the repository root:

    python benchmarks/bench_road.py [--realisations 1000] [--duration 60] [--speed 20] [--reps 3]

Writes benchmarks/results/bench_road.md and .json (the Markdown below the line ``<!-- notes -->`` is kept).

Work: ``qcar.road.simulate`` for the example car examples/vehicles/hardening.toml with its delayed controller
(τ = 30 ms) on an ISO 8608 class C road at 20 m/s: each realisation is synthesised (one inverse FFT), integrated
through its warm-up and the analysed 60 s by the sampled-forcing RK4 kernel (all realisations one batch, in groups
of ``qcar.road.GROUP_BYTES``), and reduced to its statistics (a_w by one FFT per realisation, travel, exceedance);
the linear theory is computed once.  The first call (numba's cache load) is not timed.  Each repetition's wall
time is split into the synthesis, the kernel and the W_k weighting by timing those functions.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numba  # noqa: E402

from qcar import _road_kernels, comfort, road  # noqa: E402
from qcar.vehicle import load  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"


def _timed(mod, name, bucket):
    fn = getattr(mod, name)

    def wrapper(*a, **k):
        t0 = time.perf_counter()
        try:
            return fn(*a, **k)
        finally:
            bucket[name] = bucket.get(name, 0.0) + time.perf_counter() - t0
    setattr(mod, name, wrapper)
    return fn


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--realisations", type=int, default=1000)
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--speed", type=float, default=20.0)
    ap.add_argument("--reps", type=int, default=3)
    args = ap.parse_args()
    v = load(ROOT / "examples" / "vehicles" / "hardening.toml")
    model, omega, rd = v.model(), v.omega, road.iso8608("C")
    road.simulate(model, omega, rd, args.speed, realisations=4, duration=2.0)      # numba's cache, imports
    h, m = road.car_step(model, omega, rd, args.speed)
    warm = road.warmup_seconds(model, omega)
    bucket: dict = {}
    originals = [(_road_kernels, "road_run", _timed(_road_kernels, "road_run", bucket)),
                 (road, "_columns", _timed(road, "_columns", bucket)),
                 (comfort, "weighted_rms", _timed(comfort, "weighted_rms", bucket))]
    runs = []
    try:
        for _ in range(args.reps):
            bucket.clear()
            load_before = os.getloadavg()
            t0, c0 = time.perf_counter(), time.process_time()
            e = road.simulate(model, omega, rd, args.speed, realisations=args.realisations, duration=args.duration,
                              quiet=True)
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
            steps = args.realisations * round((e.warmup + e.duration) / e.step_s)
            runs.append({"wall_s": wall, "cpu_s": cpu, "load_before": load_before, "trajectory_steps": steps,
                         "kernel_s": bucket.get("road_run", 0.0), "synthesis_s": bucket.get("_columns", 0.0),
                         "weighting_s": bucket.get("weighted_rms", 0.0),
                         "a_w_rms_m_s2": e.summary()["a_w_rms_m_s2"]})
    finally:
        for mod, name, fn in originals:
            setattr(mod, name, fn)
    best = min(runs, key=lambda r: r["wall_s"])
    info = {"machine": platform.platform(), "cpus": os.cpu_count(), "numba_threads": numba.get_num_threads(),
            "python": platform.python_version(), "realisations": args.realisations, "duration_s": args.duration,
            "speed_m_s": args.speed, "warmup_s": e.warmup, "step_ms": e.step_s * 1e3, "steps_per_delay": m,
            "runs": runs}
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "bench_road.json").write_text(json.dumps(info, indent=1) + "\n")
    lines = [
        f"# Benchmark: {args.realisations:,} road realisations × {args.duration:g} s at one speed",
        "",
        f"Machine: {info['machine']}, {info['cpus']} CPUs, numba {numba.__version__} with "
        f"{info['numba_threads']} threads, Python {info['python']}.",
        f"Work: `qcar.road.simulate`, examples/vehicles/hardening.toml with its controller (τ = 30 ms, "
        f"{m} steps per delay), ISO 8608 class C at {args.speed:g} m/s; warm-up {e.warmup:.3g} s + "
        f"{e.duration:.4g} s analysed, step {e.step_s * 1e3:.4g} ms, {best['trajectory_steps']:,} "
        "trajectory-steps per run (all realisations one batch). Target (issue 24): under 10 s on 2 cores.",
        "",
        "| run | load before (1 min) | wall (s) | CPU (s) | synthesis (s) | kernel (s) | W_k weighting (s) | "
        "kernel ns/step | a_w (m/s²) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for i, r in enumerate(runs, 1):
        lines.append(f"| {i} | {r['load_before'][0]:.2f} | {r['wall_s']:.2f} | {r['cpu_s']:.2f} | "
                     f"{r['synthesis_s']:.2f} | {r['kernel_s']:.2f} | {r['weighting_s']:.2f} | "
                     f"{r['kernel_s'] / r['trajectory_steps'] * 1e9:.1f} | {r['a_w_rms_m_s2']:.4f} |")
    lines += ["", f"Best wall time {best['wall_s']:.2f} s "
              f"({'within' if best['wall_s'] < 10 else 'over'} the 10 s target). The rest of the wall time "
              "(statistics, the linear theory, the warm-up's root) is the difference of the columns.", ""]
    md = RESULTS / "bench_road.md"
    notes = ""
    if md.exists() and "<!-- notes -->" in md.read_text():
        notes = md.read_text().split("<!-- notes -->", 1)[1]
    md.write_text("\n".join(lines) + "\n<!-- notes -->" + notes)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
