"""Benchmark: where users wait at the command line (issue 14's table).

Run from the repository root with the environment qcar is installed in:

    /work/venv/bin/python benchmarks/bench_cli.py [--quick] [--skip NAME ...]

Writes benchmarks/results/bench_cli.json and .md (``--rewrite`` re-renders the
Markdown from the JSON without measuring).

Every row is a fresh process of the installed ``qcar`` command (the console
script beside this interpreter), timed from fork to exit: wall time, and the
child's user + system CPU time from ``os.wait4``. The machine's 1-minute load
average is read before every run and recorded with it, because on a shared
2-core machine a row is only as good as its load.

"Cold" means what a new user's first run meets: an empty qcar cache
(``QCAR_CACHE_DIR``) and an empty numba cache (``NUMBA_CACHE_DIR``), both fresh
temporary directories. "Warm" repeats the run with the caches the cold run
left. Outputs go to a temporary directory, never the repository.

The basin row (400^2 x 20 periods against jitcdde at matched fate accuracy)
is measured by benchmarks/bench_fate.py; this file quotes its result file
when it exists.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
QCAR = str(Path(sys.executable).with_name("qcar"))
PY = sys.executable


def _run(argv, env, cwd):
    """One process: (wall s, cpu s, exit code, load average before)."""
    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    proc = subprocess.Popen(argv, env=env, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)
    return {"wall": wall, "cpu": usage.ru_utime + usage.ru_stime, "rc": proc.returncode, "load": load}


def _huge_header(tmp):
    """A .npy file whose header claims 10^6 x 10^6 float64 (10^12 elements) over a few bytes of data."""
    import numpy.lib.format as npf

    path = Path(tmp) / "huge_header.npy"
    with open(path, "wb") as fh:
        npf.write_array_header_1_0(fh, {"descr": "<f8", "fortran_order": False, "shape": (10**6, 10**6)})
        fh.write(b"\0" * 64)
    return str(path)


def _summary(runs, expect=0):
    walls = [r["wall"] for r in runs]
    return {
        "runs": runs,
        "wall_min": min(walls),
        "wall_median": statistics.median(walls),
        "cpu_min": min(r["cpu"] for r in runs),
        "load_min": min(r["load"] for r in runs),
        "load_max": max(r["load"] for r in runs),
        "ok": all(r["rc"] == expect for r in runs),
    }


def _fresh_env(tmp):
    env = dict(os.environ)
    cache = Path(tempfile.mkdtemp(prefix="cache-", dir=tmp))
    env["QCAR_CACHE_DIR"] = str(cache / "qcar")
    env["NUMBA_CACHE_DIR"] = str(cache / "numba")
    return env


ROWS = [
    # name, argv (OUT replaced by a fresh directory), cold?, warm repetitions, target seconds, target text
    ("import numpy", [PY, "-c", "import numpy"], False, 9, None, "(reference)"),
    ("qcar --version", [QCAR, "--version"], False, 9, 0.25, "<= 0.25 s and <= 2x import numpy"),
    ("qcar params --json", [QCAR, "params", "--json"], False, 9, 0.25, "<= 0.25 s and <= 2x import numpy"),
    ("qcar verify", [QCAR, "verify"], True, 3, 60.0, "cold <= 60 s; warm <= 20 s"),
    ("qcar derive --check", [QCAR, "derive", "--check"], True, 3, 20.0, "<= 20 s"),
    ("qcar reproduce --only fig2", [QCAR, "reproduce", "--only", "fig2", "--out", "OUT"], True, 3, 15.0,
     "<= 15 s"),
    ("qcar reproduce", [QCAR, "reproduce", "--out", "OUT"], True, 1, 180.0, "<= 180 s"),
    # issue 15: refusals before any work (exit 2), whole process included
    ("refuse qcar basin --grid 30000", [QCAR, "basin", "--grid", "30000"], False, 5, 1.0, "refused (exit 2) < 1 s"),
    ("refuse qcar basin --periods 1e9", [QCAR, "basin", "--periods", "1e9"], False, 5, 1.0,
     "refused (exit 2) < 1 s"),
    ("refuse qcar basin-dimension --npy (1e12-element header)",
     [QCAR, "basin-dimension", "--npy", "HUGE_NPY"], False, 5, 1.0, "refused (exit 2) < 1 s"),
]
EXPECT = {name: (2 if name.startswith("refuse") else 0) for name, *_ in ROWS}


def measure(quick, skip):
    tmp = Path(tempfile.mkdtemp(prefix="qcar-bench-cli-"))
    rows = {}
    try:
        for name, argv, cold, reps, target, text in ROWS:
            if name in skip:
                continue
            if quick:
                reps = min(reps, 2)
            env = _fresh_env(tmp)
            row = {"target": target, "target_text": text, "argv": argv[1:] if argv[0] == QCAR else argv}
            outs = iter(range(1000))

            huge = _huge_header(tmp)

            def argv_now(argv=argv, outs=outs, huge=huge):
                return [str(tmp / f"out-{next(outs)}") if a == "OUT" else huge if a == "HUGE_NPY" else a
                        for a in argv]

            if cold:
                row["cold"] = _summary([_run(argv_now(), env, tmp)], EXPECT[name])
                print(f"{name}: cold {row['cold']['wall_min']:.2f} s", file=sys.stderr, flush=True)
            else:
                _run(argv_now(), env, tmp)  # page cache and the interpreter's bytecode
            row["warm"] = _summary([_run(argv_now(), env, tmp) for _ in range(reps)], EXPECT[name])
            print(f"{name}: warm min {row['warm']['wall_min']:.2f} s", file=sys.stderr, flush=True)
            rows[name] = row
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return {
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "python": platform.python_version()},
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "quick": quick,
        "rows": rows,
    }


def _verdict(name, row, rows):
    numpy_ref = rows.get("import numpy", {}).get("warm", {}).get("wall_min")
    warm = row["warm"]["wall_min"]
    if name in ("qcar --version", "qcar params --json"):
        ok = warm <= row["target"] and (numpy_ref is None or warm <= 2 * numpy_ref)
        return "met" if ok else "not met"
    if name == "qcar verify":
        ok = row["cold"]["wall_min"] <= 60 and warm <= 20
        return "met" if ok else "not met"
    if name.startswith("refuse"):
        return "met" if warm <= row["target"] and row["warm"]["ok"] else "not met"
    if row["target"] is None:
        return ""
    key = "cold" if "cold" in row else "warm"
    worst = max(row[key]["wall_min"], warm)
    return "met" if worst <= row["target"] else "not met"


def _fate_row():
    path = RESULTS / "bench_fate.json"
    if not path.exists():
        return None
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def render(data):
    lines = [
        "# Where users wait: the command line (issue 14)",
        "",
        f"Measured {data['date']} by `benchmarks/bench_cli.py` on {data['machine']['platform']}, "
        f"{data['machine']['cpus']} CPUs, Python {data['machine']['python']}"
        + (" (--quick)" if data.get("quick") else "") + ".",
        "Each run is a fresh process of the installed `qcar`; wall time from fork to exit, CPU time "
        "(user + system) of the child; the 1-minute load average read before each run. "
        "Cold: empty qcar and numba caches. Warm: the caches the cold run left.",
        "",
        "| what | cold wall | cold CPU | warm wall (min / median) | warm CPU | load | target | verdict |",
        "|---|---|---|---|---|---|---|---|",
    ]
    rows = data["rows"]
    for name, row in rows.items():
        cold = row.get("cold")
        warm = row["warm"]
        loads = [r["load"] for part in ("cold", "warm") if part in row for r in row[part]["runs"]]
        lines.append(
            f"| `{name}` | "
            + (f"{cold['wall_min']:.2f} s | {cold['cpu_min']:.2f} s | " if cold else "- | - | ")
            + f"{warm['wall_min']:.2f} / {warm['wall_median']:.2f} s | {warm['cpu_min']:.2f} s | "
            f"{min(loads):.1f}-{max(loads):.1f} | {row['target_text']} | {_verdict(name, row, rows)}"
            + ("" if all(row[part]["ok"] for part in ("cold", "warm") if part in row) else " (a run failed)")
            + " |"
        )
    fate = _fate_row()
    if fate is not None:
        # the verdict is bench_fate's own rule (imported only here: it loads qcar, which the timed rows must not)
        from bench_fate import TARGET, jitcdde_target
    lines.append("")
    if fate is None:
        lines.append("Basin 400² × 20 periods against jitcdde: see bench_fate.md (not yet measured).")
    else:
        lines.append("Basin 400² × 20 periods against jitcdde at matched fate accuracy: measured by "
                     "`benchmarks/bench_fate.py` (its own run, its load in its file), see "
                     "[bench_fate.md](bench_fate.md):")
        lines += ["", "| case | qcar default wall (min / median) | jitcdde wall, extrapolated (min / median) "
                  "| ratio (min / median) | target | verdict |", "|---|---|---|---|---|---|"]
        for case, b in fate.get("benchmark", {}).items():
            s, j = b.get("summary", {}), b.get("jitcdde", {})
            if "jitcdde" not in s:
                lines.append(f"| Fig. {case} | {s['qcar_default']['wall_min']:.2f} / "
                             f"{s['qcar_default']['wall_median']:.2f} s | – | – | >= {TARGET}x jitcdde | "
                             f"no comparison: jitcdde {j.get('status', 'not run')} |")
                continue
            q, jt = s["qcar_default"], s["jitcdde"]
            t = jitcdde_target(s, fate["setup"]["threads"])
            lines.append(f"| Fig. {case} | {q['wall_min']:.2f} / {q['wall_median']:.2f} s | {jt['wall_min']:.1f} / "
                         f"{jt['wall_median']:.1f} s | {jt['wall_min'] / q['wall_min']:.0f}x / {t['wall']:.0f}x | "
                         f">= {TARGET}x jitcdde | {'met' if t['met'] else 'not met'} (medians of wall and CPU: "
                         f"{t['wall']:.0f}x, {t['cpu']:.0f}x) |")
    lines += [
        "",
        "Notes",
        "",
        "* The start-up rows are bounded below by the interpreter and numpy: `qcar --version` does not import "
        "numpy; `qcar params --json` does (the model is numbers).",
        "* `qcar verify` cold judges every printed entry in 2 forked workers; warm reads the derived objects "
        "and the verdicts from the cache (keyed by every file of derive/ and the SymPy, mpmath and Python "
        "versions); cold and warm give the same bytes (tests/derive/test_cache.py).",
        "* `qcar reproduce` cold includes compiling the numba kernel once and the whole drift check.",
        "",
    ]
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="at most 2 warm repetitions per row")
    parser.add_argument("--skip", nargs="*", default=[], metavar="NAME", help="rows to leave out (their names)")
    parser.add_argument("--rewrite", action="store_true", help="re-render the Markdown from the JSON")
    args = parser.parse_args()
    RESULTS.mkdir(parents=True, exist_ok=True)
    if args.rewrite:
        data = json.loads((RESULTS / "bench_cli.json").read_text())
    else:
        data = measure(args.quick, set(args.skip))
        (RESULTS / "bench_cli.json").write_text(json.dumps(data, indent=1) + "\n")
    (RESULTS / "bench_cli.md").write_text(render(data))
    print(RESULTS / "bench_cli.md")


if __name__ == "__main__":
    main()
