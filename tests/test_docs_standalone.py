"""The docs, the README and the printed registry stand alone: none of them cites a file outside the project
(the transcription sheet and the extracted text the registry was read from are not shipped), and every time
they quote is a measured figure from benchmarks/results/."""

import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
TEXTS = sorted([REPO / "README.md", *(REPO / "docs").glob("*.md"), *(REPO / "derive" / "printed").glob("*.py")])


@pytest.mark.parametrize("path", TEXTS, ids=lambda p: str(p.relative_to(REPO)))
def test_no_reference_to_a_file_outside_the_project(path):
    text = path.read_text(encoding="utf-8")
    for outside in ("EQUATIONS.md", "naik-singru-2011-extracted", "shared/paper", "../shared"):
        assert outside not in text, f"{path.name} cites {outside}, which a reader of the project does not have"


# "a few minutes", "about 20 s", "well under a minute": a duration stated without its measurement
_VAGUE = re.compile(r"\b(a few|several|well under a|under a|about|~) ?(\d+(\.\d+)?[–-]?\d* ?)?"
                    r"(s|min|minutes?|seconds?|hours?)\b")


@pytest.mark.parametrize("path", [p for p in TEXTS if p.suffix == ".md"], ids=lambda p: str(p.relative_to(REPO)))
def test_every_quoted_time_names_its_benchmark(path):
    """A paragraph that quotes a duration links the benchmarks/results/ file it was measured in."""
    for para in path.read_text(encoding="utf-8").split("\n\n"):
        if _VAGUE.search(para):
            assert "benchmarks/results/" in para or "bench_" in para, \
                f"{path.name}: a time without its measurement: {_VAGUE.search(para).group(0)!r} in {para[:200]!r}"
