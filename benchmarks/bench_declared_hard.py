"""Benchmark: the cold derivation of a declared model's hard-forced resonances to second order.

Run from the repository root:  python benchmarks/bench_declared_hard.py
Writes benchmarks/results/bench_declared_hard.md and .json.  Check the machine first (``uptime``): the result
states the load.

Each model derives its ``resonance2_hard`` part (``derive.multiple_scales2.declared_hard_functions``, both the
superharmonic and the subharmonic) in a fresh interpreter with an empty cache directory, so nothing is reused:
the wall and CPU time of that first request, then of a second one in the same cache (loading the written part).
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
SPRING = ROOT / "examples" / "models" / "asymmetric-spring.toml"
EVERY_AT_EPS = "\n[ordering]\na3 = 1\nalpha = 1\nb1 = 1\nb2 = 1\nF0 = 1\n"

# one request of the part, timed inside the child (its imports are not the derivation's)
CHILD = """
import json, sys, time
from qcar import models
m = models.load(sys.argv[1], F0=1.0)
t0, c0 = time.perf_counter(), time.process_time()
m.spec.part("resonance2_hard")
print(json.dumps({"wall": time.perf_counter() - t0, "cpu": time.process_time() - c0}))
"""


def _load():
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:
        return None


def _request(path: Path, cache: Path) -> dict:
    env = dict(os.environ, QCAR_CACHE_DIR=str(cache))
    env.pop("QCAR_NO_CACHE", None)
    out = subprocess.run([sys.executable, "-c", CHILD, str(path)], capture_output=True, text=True, env=env,
                         cwd=ROOT, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    rows = []
    before = _load()
    with tempfile.TemporaryDirectory() as tmp:
        every = Path(tmp) / "spring-every-at-eps.toml"
        every.write_text(SPRING.read_text() + EVERY_AT_EPS)
        for label, path in (("paper (examples/models/paper.toml)", ROOT / "examples" / "models" / "paper.toml"),
                            ("asymmetric spring, default ordering", SPRING),
                            ("asymmetric spring, every coefficient at eps", every)):
            cache = Path(tempfile.mkdtemp(dir=tmp))
            cold = _request(path, cache)
            warm = _request(path, cache)
            rows.append({"model": label, "cold_wall_s": cold["wall"], "cold_cpu_s": cold["cpu"],
                         "warm_wall_s": warm["wall"]})
            print(rows[-1], flush=True)
    meta = {"measured": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "platform": platform.platform(),
            "cpus": os.cpu_count(), "python": platform.python_version(), "load_before": before,
            "load_after": _load()}
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "bench_declared_hard.json").write_text(json.dumps({"meta": meta, "rows": rows}, indent=2) + "\n")
    lines = ["# A declared model's hard-forced resonances to second order: the cold derivation", "",
             f"Measured {meta['measured']} by `benchmarks/bench_declared_hard.py` on {meta['platform']}, "
             f"{meta['cpus']} CPUs, Python {meta['python']}.",
             f"Load average (1, 5, 15 min) before {meta['load_before']}, after {meta['load_after']}.", "",
             "The first request of the model's `resonance2_hard` part (superharmonic and subharmonic) in a fresh "
             "interpreter with an empty cache, then a second request in the same cache (the written part loaded).",
             "", "| model | cold wall (s) | cold CPU (s) | cached wall (s) |", "|---|---|---|---|"]
    lines += [f"| {r['model']} | {r['cold_wall_s']:.1f} | {r['cold_cpu_s']:.1f} | {r['warm_wall_s']:.2f} |"
              for r in rows]
    (RESULTS / "bench_declared_hard.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
