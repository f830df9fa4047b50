"""The Python code blocks of docs/api.md run as written (so the API page stays true)."""

import re
from pathlib import Path

import pytest

API = Path(__file__).resolve().parent.parent / "docs" / "api.md"
BLOCKS = re.findall(r"```python\n(.*?)```", API.read_text(), flags=re.S)


def test_the_page_has_code_blocks():
    assert len(BLOCKS) >= 5


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_block_runs(index, capsys):
    exec(compile(BLOCKS[index], f"docs/api.md block {index}", "exec"), {"__name__": "docs_api"})
    assert capsys.readouterr().out.strip()  # every block prints what it computed
