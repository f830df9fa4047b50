"""Every `$ qcar …` example in docs/guide.md runs as written and exits 0 (JSON examples print one object)."""

import json
import shlex
from pathlib import Path

import pytest

GUIDE = Path(__file__).resolve().parent.parent / "docs" / "guide.md"
# reproduce and derive are exercised by their own tests (each redoes every derivation)
EXAMPLES = [line[2:].strip() for line in GUIDE.read_text().splitlines()
            if line.startswith("$ qcar ") and "|" not in line
            and not line.startswith(("$ qcar reproduce", "$ qcar derive"))]


def test_the_guide_has_examples_of_every_section_command():
    commands = {shlex.split(e)[1] for e in EXAMPLES}
    assert {"stability", "melnikov", "simulate", "basin", "basin-dimension", "resonance", "sweep",
            "params", "figures", "report"} <= commands


def _argv(example):
    """The example's arguments, with the repository's example files named by their full path."""
    repo = GUIDE.parent.parent
    return [str(repo / a) if a.startswith("examples/") else a for a in shlex.split(example)[1:]]


@pytest.mark.parametrize("example", EXAMPLES)
def test_example_runs(example, tmp_path, qcar_main):
    """Each example through the console script's entry point, in this process (``qcar_main``)."""
    argv = _argv(example)
    if argv[0] == "basin-dimension":  # needs the array the basin example saves
        r = qcar_main(*_argv(next(e for e in EXAMPLES if e.startswith("qcar basin "))), cwd=tmp_path)
        assert r.returncode == 0, r.stderr
    r = qcar_main(*argv, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    if "--json" in argv:
        assert isinstance(json.loads(r.stdout), dict)
