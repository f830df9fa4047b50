"""The Python code blocks of docs/api.md and docs/vehicle.md run as written (so the pages stay true),
and the quick `$ qcar …` examples of docs/vehicle.md run and exit 0."""

import os
import re
import shlex
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parent.parent / "docs"
REPO = DOCS.parent
BLOCKS = [(page, i, block) for page in ("api.md", "vehicle.md")
          for i, block in enumerate(re.findall(r"```python\n(.*?)```", (DOCS / page).read_text(), flags=re.S))]
VEHICLE_EXAMPLES = [line[2:].strip() for line in (DOCS / "vehicle.md").read_text().splitlines()
                    if line.startswith("$ qcar ")]


def test_the_pages_have_code_blocks():
    assert sum(1 for page, _, _ in BLOCKS if page == "api.md") >= 5
    assert any(page == "vehicle.md" for page, _, _ in BLOCKS) and len(VEHICLE_EXAMPLES) >= 5


@pytest.mark.parametrize("page, index, block", BLOCKS, ids=[f"{p}-{i}" for p, i, _ in BLOCKS])
def test_block_runs(page, index, block, capsys, monkeypatch):
    monkeypatch.chdir(REPO)      # the pages name files relative to the repository, as a reader would run them
    exec(compile(block, f"docs/{page} block {index}", "exec"), {"__name__": "docs_api"})
    assert capsys.readouterr().out.strip()  # every block prints what it computed


@pytest.mark.parametrize("example", VEHICLE_EXAMPLES)
def test_vehicle_page_example_runs(example, tmp_path, qcar_main):
    argv = [a.replace("examples/", str(REPO / "examples") + os.sep, 1) if a.startswith("examples/") else a
            for a in shlex.split(example)[1:]]
    r = qcar_main(*argv, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
