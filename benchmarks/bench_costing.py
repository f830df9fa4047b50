"""Benchmark: each command's estimate (qcar.limits) against its measured run, on a few sizes per command.

Run from the repository root:  python benchmarks/bench_costing.py [--only NAME ...]
Writes benchmarks/results/bench_costing.md and .json (``--rewrite`` re-renders the Markdown from the JSON
without measuring) and exits 1 if an estimate is outside a factor of 3 of its measured wall time (the band of
issue 25).  Check the machine first (``uptime``): the result states the load.

Every invocation runs in this process (``qcar.cli.main``), once to warm the caches and compile the kernels
(not timed), then ``TIMED_RUNS`` times: the row is the run of median wall time, with its CPU time (user + system
of every thread).  The estimate is the one the command compared with ``--max-minutes`` before it worked: the
largest of the estimates passed to ``qcar.limits.check`` during the run (a command's own total includes the parts
its solvers check again; a refined basin's is the one read from its sample of cells).  The ratio is estimate /
measured wall time.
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
DAMPER = str(ROOT / "examples" / "models" / "quadratic-damper.toml")
TIMED_RUNS = 3
"""Timed runs of each invocation (after the untimed one); the row is their median."""

CASES = {
    "simulate": [["simulate", "--y1", "0.1", "--y2", "0", "--t-end", str(t), "--tau", "0.4", "--b1", "0.3"]
                 for t in (2e4, 1e5, 4e5)],
    "basin": [["basin", "--grid", str(n), "--periods", "20", "--tau", "0.4", "--b1", "0.3", "--b2", "0.8"]
              for n in (64, 128, 384)] + [["basin", "--grid", str(n), "--periods", "20"] for n in (64, 128, 384)],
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
    "stability cycles": [["stability", "cycles", "--lam", "1", "--alpha", "0.1", "--beta", "0.02", "--tau", "1",
                          "--feedback-sign", "1", "--b1", "0", "--b2", "-0.485", "--vary", "b1", "--range", "-0.5",
                          "0.2", "--points", str(n)] for n in (15, 60)],
    "report": [["report", "--vehicle", HARDENING, "--out", "{tmp}/r", "--force", "--grid", str(n)]
               for n in (48, 96)],
    "report --model": [["report", "--model", DAMPER, "--coef", "F0=0.01", "--coef", "tau=0.3", "--coef", "b1=0.02",
                        "--escape", "1.0", "--grid", str(n), "--periods", "5", "--out", "{tmp}/d", "--force"]
                       for n in (16, 64)],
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
        if kw.get("max_time") != float("inf"):      # a solver's own check inside a costed request compares nothing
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


FRESH = {"reproduce"}
"""Commands timed in a fresh process each run: the drift check of ``qcar reproduce`` is kept in memory after its
first run in a process, where a user's run reads it from the derivation cache on disk (what its estimate costs)."""


def _run_fresh(argv):
    """:func:`_run` in a new interpreter (its imports not timed)."""
    import subprocess

    res = subprocess.run([sys.executable, __file__, "--one", json.dumps(argv)], capture_output=True, text=True,
                         cwd=ROOT, check=True)
    return json.loads(res.stdout.strip().splitlines()[-1])


def measure(only=None) -> dict:
    out = {"machine": f"{platform.platform()}, {os.cpu_count()} CPUs, Python {platform.python_version()}",
           "when": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "load_before": _load(), "rows": []}
    with tempfile.TemporaryDirectory() as tmp:
        for name, runs in CASES.items():
            if only and name not in only:
                continue
            for argv in runs:
                argv = [a.replace("{tmp}", tmp) for a in argv]
                run = _run_fresh if name in FRESH else _run
                load = _load()
                run(argv)                                # caches, compiled kernels
                runs = sorted((run(argv) for _ in range(TIMED_RUNS)), key=lambda r: r["wall_s"])
                row = {"command": name, "argv": argv[:], **runs[len(runs) // 2],
                       "walls_s": [r["wall_s"] for r in runs], "load": load[0] if load else None}
                row["argv"] = [a.replace(tmp, "TMP") for a in argv]
                row["ratio"] = row["estimate_s"] / row["wall_s"]
                out["rows"].append(row)
                print(f"{name}: estimate {row['estimate_s']:.2f} s, measured {row['wall_s']:.2f} s wall, "
                      f"{row['cpu_s']:.2f} s CPU", file=sys.stderr)
    out["load_after"] = _load()
    return out


BAND = (1 / 3, 3.0)
"""The estimate / measured wall time every row must lie in."""


def outside(rows) -> list:
    return [r for r in rows if not BAND[0] <= r["ratio"] <= BAND[1]]


def render(data: dict) -> str:
    rows = data["rows"]
    out = outside(rows)
    ratios = [r["ratio"] for r in rows]
    lines = ["# Costing: each command's estimate against its measured run", "",
             f"Measured {data['when']} by `benchmarks/bench_costing.py` on {data['machine']}"
             + (f" ({data['partial']})." if data.get("partial") else "."),
             f"Load average (1, 5, 15 min) before {data['load_before']}, after {data['load_after']}; on a busy machine "
             "the wall times are long and the ratios low.", "",
             "Each invocation runs in process, once untimed (caches, compiled kernels), then "
             f"{data.get('timed_runs', 1)} times: the row is the run of median wall time (all its wall times beside "
             "it), and the 1-minute load average before it. The estimate is the largest one the command passed to "
             "`qcar.limits.check` before and while it worked (what it compares with `--max-minutes`); ratio = "
             "estimate / measured wall time.", "",
             "| command | invocation | estimate (s) | wall (s) | walls (s) | CPU (s) | ratio | load | "
             "estimated memory |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        argv = " ".join(a for a in r["argv"])
        walls = ", ".join(f"{w:.2f}" for w in r.get("walls_s", [r["wall_s"]]))
        lines.append(f"| {r['command']} | `qcar {argv}` | {r['estimate_s']:.2f} | {r['wall_s']:.2f} | {walls} | "
                     f"{r['cpu_s']:.2f} | {r['ratio']:.2f} | {r.get('load', '')} | "
                     f"{r['estimate_bytes'] / 1e6:.3g} MB |")
    lines += ["", f"{len(rows) - len(out)} of {len(rows)} estimates are within a factor of 3 of the measured wall "
              f"time (ratios {min(ratios):.2f}-{max(ratios):.2f})"
              + ("." if not out else "; outside: " + "; ".join(f"`qcar {' '.join(r['argv'])}` ({r['ratio']:.2f})"
                                                               for r in out) + "."), ""]
    if data.get("notes"):
        lines += ["Notes", ""] + [f"* {n}" for n in data["notes"]] + [""]
    return "\n".join(lines)


NOTES = [
    "How each estimate is made is docs/guide.md's \"Costing\" and qcar/limits.py's; its per-unit constants were "
    "measured on this machine with its two cores free (each constant's docstring says where), so where the other "
    "users' jobs held the cores (a load of 2 or more before the row) the wall times are longer and the ratios lower.",
    "A small refined basin's time is then mostly the integrator's parallel calls (one a forcing period), each "
    "waiting for a core: 3.6-10 ms a call against 0.05 ms on the free machine (the default 128² basin took 0.03 s "
    "free and 0.16-1.4 s busy within a few minutes). Its estimate prices them at what the calls of its sample of "
    "cells cost.",
    "`reproduce` is costed from a table of per-artefact times measured on the shared machine "
    "(`qcar.limits.REPRODUCE_SECONDS`), its `--full` factors read from the resolutions, not measured; its rows run "
    "in a fresh interpreter each time (the drift check read from the derivation cache on disk).",
]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="+", default=None, help="only these commands (keys of CASES)")
    ap.add_argument("--rewrite", action="store_true", help="re-render the Markdown from the JSON")
    ap.add_argument("--one", metavar="ARGV", help=argparse.SUPPRESS)       # _run_fresh's child: one run, as JSON
    args = ap.parse_args(argv)
    if args.one:
        from qcar.cli import main as _imports   # noqa: F401  (imported before the clock starts)

        print(json.dumps(_run(json.loads(args.one))))
        return 0
    path = RESULTS / "bench_costing.json"
    if args.rewrite:
        data = json.loads(path.read_text())
    else:
        data = measure(args.only)
        data["timed_runs"] = TIMED_RUNS
        if args.only and path.is_file():       # the other commands' rows kept from the last full run
            old = json.loads(path.read_text())
            rows = [r for r in old["rows"] if r["command"] not in args.only] + data["rows"]
            order = list(CASES)
            data["rows"] = sorted(rows, key=lambda r: order.index(r["command"]))
            data["partial"] = f"rows of {', '.join(args.only)} measured {data['when']}; the others {old['when']}"
            data["when"] = old["when"]
        data["notes"] = NOTES
        path.write_text(json.dumps(data, indent=1) + "\n")
    (RESULTS / "bench_costing.md").write_text(render(data))
    print(render(data))
    return 1 if outside(data["rows"]) else 0


if __name__ == "__main__":
    sys.exit(main())
