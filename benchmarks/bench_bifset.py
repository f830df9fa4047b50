"""Benchmark: the primary resonance's bifurcation set at the paper's coefficients (issue 23's target: under a minute
on 2 cores).

Run from the repository root:

    python benchmarks/bench_bifset.py [--reps 2] [--levels 0.49 0.645] [--points 15]

Writes benchmarks/results/bench_bifset.md and .json.

Work: ``qcar.orbits.bifset.bifurcation_set`` in Ω ∈ [0.25, 1.6], F0 ∈ [0.02, 0.8] at the coefficients of the
paper's resonance figures (``qcar.studies.bifurcations``: the car, b1, b2 = 0.3, 0.8, τ = 0.4, sign −1), started
from frequency responses at the given F0 values, each curve followed both ways with every point confirmed by the
Floquet monodromy: the quick resolution of the reproduction report.  Timed: the whole call, split into the
starting responses and the curves; the estimate of ``qcar.limits.bifurcation_set_cost`` beside it.  One thread of
BLAS (as qcar sets it), so the 2 cores are one run; the load average before and after is recorded.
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

from qcar import limits  # noqa: E402
from qcar.orbits import bifset  # noqa: E402
from qcar.studies import bifurcations as study  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--reps", type=int, default=2)
    p.add_argument("--levels", type=float, nargs="+", default=list(study.QUICK["levels"]))
    p.add_argument("--points", type=int, default=study.QUICK["points"])
    args = p.parse_args(argv)
    model = study.paper_model()
    runs = []
    for _ in range(args.reps):
        load0 = os.getloadavg()[0]
        marks = []
        t0 = time.perf_counter()
        bs = bifset.bifurcation_set(model, "primary", study.BOX, levels=tuple(args.levels), points=args.points,
                                    density=study.QUICK["density"], seeds=study.QUICK["seeds"],
                                    progress=lambda s: marks.append((time.perf_counter(), s)))
        wall = time.perf_counter() - t0
        responses = max((t for t, s in marks if s.startswith("F0 =")), default=t0) - t0
        runs.append({"wall_s": wall, "responses_s": responses, "curves_s": wall - responses,
                     "curves": len(bs.curves), "points": sum(len(c.points) for c in bs.curves),
                     "special": [(pt.label, pt.p1, pt.p2) for _, pt in bs.special_points()],
                     "load_before": load0, "load_after": os.getloadavg()[0]})
    _, est = limits.bifurcation_set_cost(len(args.levels), args.points, study.QUICK["density"], study.QUICK["seeds"],
                                         0, study.BOX[0][0], model.tau, Omega_hi=study.BOX[0][1])
    best = min(r["wall_s"] for r in runs)
    out = {"machine": f"{platform.platform()}, {os.cpu_count()} CPUs, Python {platform.python_version()}",
           "levels": args.levels, "points": args.points, "box": study.BOX, "runs": runs, "best_s": best,
           "estimate_s": 60.0 * est, "target_s": 60.0, "met": best < 60.0}
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "bench_bifset.json").write_text(json.dumps(out, indent=1) + "\n")
    r0 = runs[0]
    lines = ["# The primary resonance's bifurcation set (issue 23)", "",
             f"Measured {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} by `benchmarks/bench_bifset.py` on "
             f"{out['machine']}. Ω ∈ [{study.BOX[0][0]:g}, {study.BOX[0][1]:g}], F0 ∈ [{study.BOX[1][0]:g}, "
             f"{study.BOX[1][1]:g}] at the paper's resonance coefficients (b1, b2 = {model.b1:g}, {model.b2:g}, "
             f"τ = {model.tau:g}, sign {model.feedback_sign:+d}), starting responses at F0 = "
             + ", ".join(f"{v:g}" for v in args.levels) + f", {args.points} points per unit arclength.", "",
             "| run | wall | starting responses | curves | curves (points) | load before / after |",
             "|---|---|---|---|---|---|"]
    for i, r in enumerate(runs):
        lines.append(f"| {i + 1} | {r['wall_s']:.1f} s | {r['responses_s']:.1f} s | {r['curves_s']:.1f} s | "
                     f"{r['curves']} ({r['points']}) | {r['load_before']:.2f} / {r['load_after']:.2f} |")
    lines += ["", f"Target: under 60 s on 2 cores: **{'met' if out['met'] else 'missed'}** (best {best:.1f} s). "
              f"The cost estimate (`qcar.limits.bifurcation_set_cost`) is {out['estimate_s']:.0f} s, "
              f"{out['estimate_s'] / best:.2f} times the best run.", "",
              "Codimension-two points found: " + "; ".join(f"{lab} at ({a:.5f}, {b:.5f})" for lab, a, b in
                                                          r0["special"]) + ".", ""]
    (RESULTS / "bench_bifset.md").write_text("\n".join(lines))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
