"""Edge numbers for every numeric option of the newer commands (issue 25, second pass): refused in one sentence.

For each option of ``OPTIONS`` (continuation frequency-response, force-response and critical-force; stability
hopf, chart and margin; lyapunov; lyapunov-map; report, with a vehicle file and with a model file; figures with a
model file) each value of ``EDGES`` -- nan, ±inf, a subnormal, ±1e308, a negative number in scientific notation,
0 and -0.0 -- is given in turn, and must be refused with exit code 2, exactly one line on stderr (no traceback),
nothing on stdout and nothing written, before any work (the integrators' kernels fail the test if they run), except
the values ``ACCEPTED`` lists, which are numbers the option takes (a start at y1 = 0, no simulation seeds): those
are not run here.  The model options (--lam, --tau, ...) of every command are test_hostile.py's, the vehicle and
model files and the paths test_hostile_inputs.py's and test_hostile_declared.py's.

46 test cases (one per option, its nine values in turn, 374 invocations), this count, and 2 more (a subnormal
coefficient refused by the API as by the command line; 0 written any way, -0.0 or 0e-400, is 0), about 5 s on
one core (pytest -n 0).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from qcar.cli import main

ROOT = Path(__file__).resolve().parents[3]
HARDENING = str(ROOT / "examples" / "vehicles" / "hardening.toml")
MODEL = str(ROOT / "examples" / "models" / "van-der-pol-duffing.toml")

EDGES = ("nan", "inf", "-inf", "5e-324", "1e308", "-1e308", "-1e-3", "0", "-0.0")

BASE = {
    "continuation frequency-response": ["continuation", "frequency-response", "--F0", "0.1", "--omega-range", "0.8",
                                        "1.2"],
    "continuation force-response": ["continuation", "force-response", "--omega", "0.9", "--F0-range", "0", "0.2"],
    "continuation critical-force": ["continuation", "critical-force"],
    "stability hopf": ["stability", "hopf", "--tau", "0.4"],
    "stability chart": ["stability", "chart", "--tau", "0.4", "--grid", "11"],
    "stability margin": ["stability", "margin", "--b1", "0.3", "--b2", "0.8"],
    "lyapunov": ["lyapunov", "--y1", "0.1", "--y2", "0", "--t-end", "10"],
    "lyapunov-map": ["lyapunov-map", "--x", "F0", "0", "0.2", "2", "--y", "b1", "0", "0.1", "2", "--t-end", "20",
                     "--out", "m", "--scheduler", "serial", "--quiet"],
    "report": ["report", "--vehicle", HARDENING, "--out", "o"],
    "report --model": ["report", "--model", MODEL, "--out", "o"],
    "figures --model": ["figures", "--only", "basin", "--out", "o", "--model", MODEL],
}

OPTIONS = {
    "continuation frequency-response": ["--omega-range HI", "--density", "--seeds", "--simulate", "--max-memory",
                                        "--max-minutes"],
    "continuation force-response": ["--F0-range HI", "--density", "--seeds", "--simulate"],
    "continuation critical-force": ["--omega-range HI", "--max-minutes"],
    "stability hopf": ["--b1-range HI", "--b2-range HI", "--ds", "--grid"],
    "stability chart": ["--b1-range HI", "--b2-range HI", "--grid", "--spectral-grid", "--tau"],
    "stability margin": ["--tau-max"],
    "lyapunov": ["--y1", "--y2", "--t-end", "--transient", "--blocks", "--renormalize", "--step", "--escape"],
    "lyapunov-map": ["--x HI", "--x N", "--tile", "--y1", "--t-end", "--transient", "--blocks", "--renormalize",
                     "--step", "--escape", "--workers"],
    "report": ["--grid", "--periods"],
    "report --model": ["--escape", "--grid"],
    "figures --model": ["--escape"],
}
"""Each command's numeric options; ``--x HI`` is the upper end of a range (its lower end 0.5, or 0 for --x), ``--x N``
a sweep axis's count."""

ACCEPTED = {
    ("continuation frequency-response", "--seeds"): {"0", "-0.0"},
    ("continuation frequency-response", "--simulate"): {"0", "-0.0"},
    ("continuation frequency-response", "--max-memory"): {"1e308"},
    ("continuation frequency-response", "--max-minutes"): {"1e308"},
    ("continuation force-response", "--seeds"): {"0", "-0.0"},
    ("continuation force-response", "--simulate"): {"0", "-0.0"},
    ("continuation critical-force", "--max-minutes"): {"1e308"},
    ("stability chart", "--spectral-grid"): {"0", "-0.0"},
    ("stability chart", "--tau"): {"0", "-0.0"},
    ("lyapunov", "--y1"): {"1e308", "-1e308", "-1e-3", "0", "-0.0"},
    ("lyapunov", "--y2"): {"1e308", "-1e308", "-1e-3", "0", "-0.0"},
    ("lyapunov", "--transient"): {"0", "-0.0"},
    ("lyapunov", "--renormalize"): {"1e308"},        # an interval past the run: none within it
    ("lyapunov", "--escape"): {"1e308"},
    ("lyapunov-map", "--y1"): {"1e308", "-1e308", "-1e-3", "0", "-0.0"},
    ("lyapunov-map", "--transient"): {"0", "-0.0"},
    ("lyapunov-map", "--renormalize"): {"1e308"},
    ("lyapunov-map", "--escape"): {"1e308"},
    ("report --model", "--escape"): {"1e308"},         # every start escapes at once: a basin with no safe cell
    ("figures --model", "--escape"): {"1e308"},
}
"""Values an option takes (they run, so they are not invoked here)."""


def _argv(command: str, option: str, value: str) -> list[str]:
    flag, _, part = option.partition(" ")
    if part == "HI":
        given = ["F0", "0", value, "2"] if flag == "--x" else ["0.5", value]
    elif part == "N":
        given = ["F0", "0", "0.2", value]
    else:
        given = [value]
    base = BASE[command]
    if flag == "--x":                                  # the sweep's own --x replaced
        base = base[:1] + base[6:]
    return base + [flag] + given


CASES = [pytest.param(command, option, id=f"{command} {option}") for command, opts in OPTIONS.items()
         for option in opts]


def test_the_docstring_counts_the_cases():
    invocations = sum(len([v for v in EDGES if v not in ACCEPTED.get((c, o), set())])
                      for c, opts in OPTIONS.items() for o in opts)
    assert __doc__.split("\n\n")[-1].split()[:2] == [str(len(CASES)), "test"]
    assert f"{invocations} invocations" in __doc__


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    import qcar.dde
    import qcar.lyapunov

    def no_work(*args, **kwargs):
        raise AssertionError("an integrator ran: the request was not refused before any work")

    monkeypatch.setattr(qcar.dde, "_advance", no_work)
    monkeypatch.setattr(qcar.lyapunov, "kernels_for", no_work)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def _run(argv, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:       # argparse's usage errors
        code = exc.code
    res = capsys.readouterr()
    return code, res.out, res.err


@pytest.mark.parametrize("command, option", CASES)
def test_every_edge_number_is_refused_in_one_sentence(command, option, workdir, capsys):
    wrong = []
    for value in EDGES:
        if value in ACCEPTED.get((command, option), ()):
            continue
        argv = _argv(command, option, value)
        code, out, err = _run(argv, capsys)
        lines = [ln for ln in err.splitlines() if ln.strip() and not ln.startswith("warning:")]
        written = sorted(p.name for p in workdir.iterdir())
        if not (code == 2 and out == "" and len(lines) == 1 and "Traceback" not in err and "error" in lines[0]
                and not written):
            wrong.append(f"{value}: exit {code}, {len(lines)} lines, wrote {written}: {err[-300:]}")
    assert not wrong, "\n".join(wrong)


def test_a_subnormal_coefficient_is_refused_by_the_api_as_by_the_command_line():
    from qcar.errors import InputError
    from qcar.model import Model

    for key, value in (("lam", -1e-320), ("b1", 5e-324), ("tau", 2e-308)):
        with pytest.raises(InputError, match=f"{key} = .* is nonzero but below 2.2e-308"):
            Model(**{key: value})
    assert Model(lam=-2.3e-308).lam == -2.3e-308 and Model(b1=-0.0).b1 == 0.0


def test_zero_written_any_way_is_zero():
    import argparse

    from qcar.commands._common import finite_float

    assert [finite_float(t) for t in ("0", "-0.0", "0e-400", "1e-300")] == [0.0, 0.0, 0.0, 1e-300]
    for text in ("1e-400", "-4.9e-324", "2e-308"):
        with pytest.raises(argparse.ArgumentTypeError, match="nonzero but below 2.2e-308"):
            finite_float(text)
