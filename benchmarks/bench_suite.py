"""Benchmark: the README's test command on a fresh clone, step by step (issue 19).

Run from the repository root (any Python >= 3.11; the benchmark makes its own environment):

    python3 benchmarks/bench_suite.py [--slow] [--latest] [--rewrite]

What a new machine meets: the committed HEAD is cloned into a temporary directory (so the numba
and qcar caches start empty and nothing of this checkout's is reused), a fresh virtual environment
is made there, and the README's second command runs in it, each step timed on its own:

1. ``pip install -c constraints.txt -e ".[test,distributed]"`` (``--latest``: without the
   constraints, the newest releases);
2. ``qcar derive --check``;
3. ``pytest`` (what CI runs);
4. with ``--slow``, ``pytest -m slow`` with every test's duration, for docs/install.md's list of
   what stays behind the marker.

Each step records its wall time, the user + system CPU time of its process tree (``os.wait4``),
the 1-minute load average before and after it, and the exit code; pytest's closing line is kept.
Writes benchmarks/results/bench_suite.json and .md (``--slow`` writes bench_suite_slow.*, ``--latest``
bench_suite_latest.*; ``--rewrite`` re-renders the Markdown from the JSON without measuring).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
TARGET_S = 300.0      # issue 19: pytest within 5 minutes on the idle 2-core machine


def _step(name, argv, cwd, env, log):
    """One command, timed: wall, CPU of its process tree, load before and after, exit code, last line."""
    load0 = os.getloadavg()[0]
    t0 = time.perf_counter()
    with open(log, "w") as fh:
        proc = subprocess.Popen(argv, cwd=cwd, env=env, stdout=fh, stderr=subprocess.STDOUT)
        _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    text = Path(log).read_text(errors="replace")
    closing = [ln for ln in text.splitlines() if re.search(r"\d+ (passed|failed|error)", ln)]
    row = {"step": name, "command": " ".join(argv), "wall_s": round(wall, 1),
           "cpu_s": round(usage.ru_utime + usage.ru_stime, 1), "load_before": round(load0, 2),
           "load_after": round(os.getloadavg()[0], 2), "exit_code": os.waitstatus_to_exitcode(status),
           "closing_line": closing[-1].strip("= ") if closing else ""}
    print(f"[bench_suite] {name}: {row['wall_s']} s wall, {row['cpu_s']} s CPU, exit {row['exit_code']}"
          f" {row['closing_line']}", file=sys.stderr)
    return row, text


def _durations(text):
    """``[(seconds, phase, test id)]`` from pytest's --durations table."""
    out = []
    for m in re.finditer(r"^\s*([0-9.]+)s (call|setup|teardown)\s+(\S+)", text, re.M):
        out.append((float(m.group(1)), m.group(2), m.group(3)))
    return out


def measure(slow: bool, latest: bool) -> dict:
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                          check=True).stdout.strip()
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                           capture_output=True, text=True, check=True).stdout.strip()
    with tempfile.TemporaryDirectory(prefix="qcar-bench-suite-") as tmp:
        clone = Path(tmp) / "qcar"
        subprocess.run(["git", "clone", "--quiet", str(ROOT), str(clone)], check=True)
        venv = Path(tmp) / "venv"
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        env = {k: v for k, v in os.environ.items() if not k.startswith(("QCAR_", "NUMBA_", "PYTEST"))}
        env.update(PATH=f"{venv / 'bin'}:{env.get('PATH', '')}", VIRTUAL_ENV=str(venv),
                   HOME=str(Path(tmp) / "home"), XDG_CACHE_HOME=str(Path(tmp) / "cache"))
        Path(env["HOME"]).mkdir()
        py = str(venv / "bin" / "python")
        install = [py, "-m", "pip", "install", "--quiet"] + ([] if latest else ["-c", "constraints.txt"]) \
            + ["-e", ".[test,distributed]"]
        rows = []
        row, _ = _step("install", install, clone, env, Path(tmp) / "install.log")
        rows.append(row)
        row, _ = _step("derive --check", [str(venv / "bin" / "qcar"), "derive", "--check"], clone, env,
                       Path(tmp) / "derive.log")
        rows.append(row)
        row, text = _step("pytest", [py, "-m", "pytest", "-q", "-p", "no:cacheprovider", "--durations=15"],
                          clone, env, Path(tmp) / "pytest.log")
        rows.append(row)
        slowest = _durations(text)
        slow_tests = []
        if slow:
            row, text = _step("pytest -m slow", [py, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-m", "slow",
                                                 "--durations=0"], clone, env, Path(tmp) / "slow.log")
            rows.append(row)
            slow_tests = _durations(text)
        freeze = subprocess.run([py, "-m", "pip", "freeze", "--exclude-editable"], capture_output=True, text=True,
                                check=True).stdout.split()
    pins = dict(line.split("==", 1) for line in freeze if "==" in line)
    return {
        "measured": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "commit": head, "dirty_tracked_files": bool(dirty), "constraints": not latest,
        "machine": platform.platform(), "cpus": os.cpu_count(), "python": platform.python_version(),
        "versions": {k: pins.get(k) for k in ("numpy", "scipy", "sympy", "numba", "mpmath", "matplotlib",
                                              "pytest", "pytest-xdist", "hypothesis", "dask")},
        "steps": rows, "slowest": slowest, "slow_tests": slow_tests, "target_s": TARGET_S,
    }


def render(r: dict) -> str:
    pytest_row = next(s for s in r["steps"] if s["step"] == "pytest")
    lines = [f"# The README's test command on a fresh clone{' (newest releases)' if not r['constraints'] else ''}",
             "", f"Measured {r['measured']} by `benchmarks/bench_suite.py` on {r['machine']}, {r['cpus']} CPUs, "
             f"Python {r['python']}, commit `{r['commit'][:12]}`"
             + (" (with uncommitted changes to tracked files, not measured)" if r["dirty_tracked_files"] else "")
             + ". A fresh clone, a fresh venv, empty qcar and numba caches; "
             + ("the dependencies pinned by constraints.txt: " if r["constraints"] else
                "the newest releases pip served (no constraints): ")
             + ", ".join(f"{k} {v}" for k, v in r["versions"].items() if v) + ".", "",
             "| step | wall | CPU (process tree) | load before / after | exit | result |", "|---|---|---|---|---|---|"]
    for s in r["steps"]:
        lines.append(f"| `{s['step']}` | {s['wall_s']:.1f} s | {s['cpu_s']:.1f} s | {s['load_before']:.2f} / "
                     f"{s['load_after']:.2f} | {s['exit_code']} | {s['closing_line']} |")
    ok = pytest_row["wall_s"] <= r["target_s"] and pytest_row["exit_code"] == 0
    lines += ["", f"Target: `pytest` within {r['target_s']:.0f} s on the idle 2-core machine: "
              f"**{'met' if ok else 'missed'}** ({pytest_row['wall_s']:.1f} s, exit {pytest_row['exit_code']}; "
              f"the load before it {pytest_row['load_before']:.2f}).", "",
              "The slowest tests of that run (seconds, phase, test):", ""]
    lines += [f"- {t:.1f} s {phase} `{name}`" for t, phase, name in r["slowest"]]
    if r["slow_tests"]:
        lines += ["", "Behind `-m slow` (`pytest -m slow`), each test's time in that run:", ""]
        calls = {}
        for t, _, name in r["slow_tests"]:
            calls[name] = calls.get(name, 0.0) + t
        lines += [f"- {t:.1f} s `{name}`" for name, t in sorted(calls.items(), key=lambda kv: -kv[1])]
    return "\n".join(lines) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--slow", action="store_true", help="also time pytest -m slow, test by test")
    ap.add_argument("--latest", action="store_true", help="install the newest releases, without constraints.txt")
    ap.add_argument("--rewrite", action="store_true", help="re-render the Markdown from the JSON")
    args = ap.parse_args(argv)
    stem = RESULTS / ("bench_suite" + ("_latest" if args.latest else "") + ("_slow" if args.slow else ""))
    if args.rewrite:
        r = json.loads(stem.with_suffix(".json").read_text())
    else:
        r = measure(args.slow, args.latest)
        stem.with_suffix(".json").write_text(json.dumps(r, indent=1) + "\n")
    stem.with_suffix(".md").write_text(render(r))
    print(stem.with_suffix(".md"))


if __name__ == "__main__":
    main()
