"""Benchmark: each command's estimate (qcar.limits) against its measured run, on a few sizes per command.

Run from the repository root:  /work/venv/bin/python benchmarks/bench_costing.py [--only NAME ...]
Writes benchmarks/results/bench_costing.md and .json (``--rewrite`` re-renders the Markdown from the JSON
without measuring).  Check the machine first (``uptime``): the result states the load.

Every invocation runs in this process (``qcar.cli.main``), once to warm the caches and compile the kernels
(not timed), then timed: wall time and CPU time (user + system of every thread).  The estimate is the one the
command compared with ``--max-minutes`` before it worked: the largest of the estimates passed to
``qcar.limits.check`` during the run (a command's own total includes the parts its solvers check again).
The ratio is estimate / measured wall time; the costing promises an upper estimate within a factor of 3 of the
measured time where the work is what it estimates, and says which estimates are looser (a basin's cells that
settle or escape early, the Floquet cost of short orbits).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

RESULTS = ROOT / "benchmarks" / "results"
HARDENING = str(ROOT / "examples" / "vehicles" / "hardening.toml")

CASES = {
    "simulate": [["simulate", "--y1", "0.1", "--y2", "0", "--t-end", str(t), "--tau", "0.4", "--b1", "0.3"]
                 for t in (2e4, 1e5, 4e5)],
    "basin": [["basin", "--grid", str(n), "--periods", "20", "--tau", "0.4", "--b1", "0.3", "--b2", "0.8"]
              for n in (64, 128)] + [["basin", "--grid", str(n), "--periods", "20"] for n in (64, 128)],
    "lyapunov": [["lyapunov", "--y1", "0.1", "--y2", "0", "--t-end", str(t)] for t in (1e4, 5e4)],
    "stability chart": [["stability", "chart", "--tau", str(tau), "--grid", str(g)]
                        for tau, g in ((0.4, 201), (5.0, 201), (20.0, 121))],
    "stability hopf": [["stability", "hopf", "--tau", str(tau)] for tau in (0.4, 5.0, 20.0)],
    "stability margin --png": [["stability", "margin", "--b1", "0.3", "--b2", "0.8", "--tau-max", str(t),
                                "--png", "{tmp}/m.png"] for t in (10, 50, 150)],
    "continuation frequency-response": [["continuation", "frequency-response", "--F0", "0.1", "--omega-range",
                                         "0.8", "1.2", "--tau", str(tau), "--b1", "0.1", "--density", str(d)]
                                        for tau, d in ((0.4, 40), (5.0, 40), (20.0, 20))],
    "continuation critical-force": [["continuation", "critical-force", "--resonance", r]
                                    for r in ("primary", "superharmonic")],
    "report": [["report", "--vehicle", HARDENING, "--out", "{tmp}/r", "--force", "--grid", str(n)]
               for n in (48, 96)],
    "reproduce": [["reproduce", "--out", "{tmp}/p", "--force", "--only", *only] for only in (["fig2"], ["fig6"],
                                                                                               ["melnikov"])],
}


def _load():
    try:
        return tuple(round(x, 2) for x in os.getloadavg())
    except OSError:
        return None


@contextlib.contextmanager
def _recorded():
    """Every (bytes, minutes) passed to qcar.limits.check inside the block."""
    from qcar import limits

    seen, real = [], limits.check

    def check(what, *, nbytes=0.0, minutes=0.0, **kw):
        seen.append((what, nbytes, minutes))
        return real(what, nbytes=nbytes, minutes=minutes, **kw)

    limits.check = check
    try:
        yield seen
    finally:
        limits.check = real


def _run(argv):
    from qcar.cli import main

    sink = io.StringIO()
    with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink), _recorded() as seen:
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            code = main(argv)
        except SystemExit as exc:        # argparse's usage errors, whose message went to the sink
            code = exc.code
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    if code != 0:
        raise RuntimeError(f"{' '.join(argv)} exited {code}: {sink.getvalue()[-400:]}")
    what, nbytes, minutes = max(seen, key=lambda s: s[2]) if seen else ("(no estimate)", 0.0, 0.0)
    return {"wall_s": wall, "cpu_s": cpu, "estimate_s": 60.0 * minutes, "estimate_bytes": nbytes, "what": what}


def measure(only=None) -> dict:
    out = {"machine": f"{platform.platform()}, {os.cpu_count()} CPUs, Python {platform.python_version()}",
           "when": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "load_before": _load(), "rows": []}
    with tempfile.TemporaryDirectory() as tmp:
        for name, runs in CASES.items():
            if only and name not in only:
                continue
            for argv in runs:
                argv = [a.replace("{tmp}", tmp) for a in argv]
                _run(argv)                               # caches, compiled kernels
                row = {"command": name, "argv": argv[:], **_run(argv)}
                row["argv"] = [a.replace(tmp, "TMP") for a in argv]
                row["ratio"] = row["estimate_s"] / row["wall_s"]
                out["rows"].append(row)
                print(f"{name}: estimate {row['estimate_s']:.2f} s, measured {row['wall_s']:.2f} s wall, "
                      f"{row['cpu_s']:.2f} s CPU", file=sys.stderr)
    out["load_after"] = _load()
    return out


def render(data: dict) -> str:
    rows = data["rows"]
    within = sum(1 for r in rows if 1 / 3 <= r["ratio"] <= 3)
    lines = ["# Costing: each command's estimate against its measured run", "",
             f"Measured {data['when']} by `benchmarks/bench_costing.py` on {data['machine']}"
             + (f" ({data['partial']})." if data.get("partial") else "."),
             f"Load average (1, 5, 15 min) before {data['load_before']}, after {data['load_after']}; on a busy machine "
             "the wall times are long and the ratios low.", "",
             "Each invocation runs in process, once untimed (caches, compiled kernels), then timed. The estimate is "
             "the largest one the command passed to `qcar.limits.check` before and while it worked (what it "
             "compares with `--max-minutes`); ratio = estimate / measured wall time.", "",
             "| command | invocation | estimate (s) | wall (s) | CPU (s) | ratio | estimated memory |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        argv = " ".join(a for a in r["argv"])
        lines.append(f"| {r['command']} | `qcar {argv}` | {r['estimate_s']:.2f} | {r['wall_s']:.2f} | "
                     f"{r['cpu_s']:.2f} | {r['ratio']:.2f} | {r['estimate_bytes'] / 1e6:.3g} MB |")
    lines += ["", f"{within} of {len(rows)} estimates are within a factor of 3 of the measured wall time.", "",
              "Notes", "",
              "* An estimate is an upper one by design, and two are loose by more than a factor of 3: a basin "
              "costs every cell to its last period at the coarse step and a fifth of them at each finer level, "
              "where cells that escape or settle early stop sooner (the feedback gains 0.3, 0.8 at τ = 0.4: most "
              "cells leave in the first periods); a response costs 20 × density continuation points (the most one "
              "continuation of a branch takes), each with the longest period's Floquet multipliers, where one "
              "branch across a narrow range has a few × density (72 points at density 40 over Ω in [0.8, 1.2]). "
              "The vehicle report's estimate is mostly its exact primary resonance's, so it is loose the same way.",
              "* The timed run is the second in the process: the report's first run in a fresh process took 5.8 s "
              "wall (3.8 s CPU) against its estimate of 16 s, numba's and the derivations' caches warm.",
              "* `reproduce` is costed from a table of per-artefact times measured on the shared machine "
              "(`qcar.limits.REPRODUCE_SECONDS`), its `--full` factors read from the resolutions, not measured. "
              "The whole quick reproduction, a fresh process with warm caches, measured by hand on 2026-12-24 "
              "(load 3.5-4.6): estimated 2.41 minutes (145 s), took 234 s wall and 155 s CPU (ratios 0.62 and "
              "0.93); bench_cli.md's idle machine took 83 s (ratio 1.7).", ""]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="+", default=None, help="only these commands (keys of CASES)")
    ap.add_argument("--rewrite", action="store_true", help="re-render the Markdown from the JSON")
    args = ap.parse_args(argv)
    path = RESULTS / "bench_costing.json"
    if args.rewrite:
        data = json.loads(path.read_text())
    else:
        data = measure(args.only)
        if args.only and path.is_file():       # the other commands' rows kept from the last full run
            old = json.loads(path.read_text())
            rows = [r for r in old["rows"] if r["command"] not in args.only] + data["rows"]
            order = list(CASES)
            data["rows"] = sorted(rows, key=lambda r: order.index(r["command"]))
            data["partial"] = f"rows of {', '.join(args.only)} measured {data['when']}; the others {old['when']}"
            data["when"] = old["when"]
        path.write_text(json.dumps(data, indent=1) + "\n")
    (RESULTS / "bench_costing.md").write_text(render(data))
    print(render(data))
    return 0


if __name__ == "__main__":
    sys.exit(main())
