"""qcar.reports.assemble (qcar reproduce): refusals before any work, the report's contents, publishing into docs/."""

import re

import pytest

from qcar.errors import InputError
from qcar.reports import assemble as rep


def _no_files_under(path):
    return not path.exists() or not any(path.rglob("*"))


def test_unwritable_out_is_one_sentence_and_exit_2_before_any_work(qcar_cli, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    r = qcar_cli("reproduce", "--out", str(blocker / "sub"))
    assert r.returncode == 2 and r.stdout == ""
    assert len(r.stderr.strip().splitlines()) == 1 and "--out" in r.stderr
    assert "[reproduce]" not in r.stderr  # refused before the first step


def test_unwritable_publish_directory_is_refused_before_any_work(qcar_cli, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    out = tmp_path / "out"
    r = qcar_cli("reproduce", "--out", str(out), "--publish", str(blocker / "docs"))
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and "--publish" in r.stderr
    assert _no_files_under(out)


def test_unknown_artefact_is_refused(qcar_cli, tmp_path):
    r = qcar_cli("reproduce", "--out", str(tmp_path / "o"), "--only", "fig99")
    assert r.returncode == 2 and "unknown artefact" in r.stderr and "fig2" in r.stderr


def test_every_section_report_module_exists_and_reports():
    from qcar.figures import registry

    figures = registry()
    for title, key, mod in rep._section_reporters():
        assert callable(mod.section), f"{title}: no section()"
        assert set(mod.FIGURES) <= set(figures), f"{title} shows a figure nobody draws"


@pytest.mark.parametrize("key", [key for _, key in rep.SECTION_REPORTS])
def test_a_section_checks_every_generated_module_it_imports(key):
    """reproduce --only KEY drift-checks GENERATED_USED[KEY]: at least the modules its report, study and figure
    import (a fresh interpreter; a module imported only later, inside a function, is not seen here)."""
    import subprocess
    import sys

    code = (f"import importlib, sys\n"
            f"for name in ('qcar.reports.{key}', 'qcar.studies.{key}', 'qcar.figures.fig_{key}'):\n"
            f"    try:\n        importlib.import_module(name)\n"
            f"    except ModuleNotFoundError as e:\n        assert e.name == name, e\n"
            f"print(' '.join(m[10:] for m in sys.modules if m.startswith('generated.')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert key in rep.GENERATED_USED, f"section {key} has no entry in GENERATED_USED"
    assert set(out) <= set(rep.GENERATED_USED[key]), f"{key} imports {sorted(set(out))}"


def test_every_figure_and_section_report_is_written_and_named(tmp_path, capsys, tiny_chaos_study,
                                                             tiny_bifurcation_study):
    """The quick run without its two slowest steps (the drift check and the full verify, tested on their own),
    and with the chaos and bifurcation studies at tiny resolutions (their solvers are tested on their own:
    tests/qcar/test_lyapunov.py, tests/qcar/orbits/test_bifset.py)."""
    from qcar.figures import registry

    figures = list(registry())
    sections = [key for _, key in rep.SECTION_REPORTS]
    path = rep.reproduce(tmp_path, only=figures + sections, check_derivations=False)
    text = path.read_text()
    err = capsys.readouterr().err
    for name in figures:  # one progress line per artefact, with its time, and a row in the report
        assert re.search(rf"figure {name}: done in \d+\.\d s", err), name
        assert f"| {name} |" in text, name
    for png in tmp_path.glob("*.png"):
        assert png.stat().st_size > 5_000, png.name
        assert f"]({png.name})" in text or f"`{png.name}`" in text, png.name  # shown or named
    # the table of every figure names each one's files, all written: Fig. 3 is the chart and its regions
    rows = dict(re.findall(r"^\| (\w+) \| (.+) \|$", text.split("## All figures", 1)[1], re.M))
    assert set(figures) <= set(rows)
    for name in figures:
        assert all((tmp_path / f).stat().st_size > 5_000 for f in re.findall(r"\[([^]]+)\]", rows[name])), name
    assert re.findall(r"\[([^]]+)\]", rows["fig3"]) == ["fig3.png", "fig3_regions.png"]
    assert all((tmp_path / f).stat().st_size > 10_000 for f in ("fig3.png", "fig3_regions.png"))
    for title, _ in rep.SECTION_REPORTS:
        assert f"## {title}" in text and re.search(rf"report: {re.escape(title)}: done in", err), title
    for table in ("Table 1", "dimension"):
        assert table in text, table
    assert "Not built yet" not in text and "## Printed equations" not in text


def test_publish_copies_pngs_and_rewrites_links(tmp_path):
    src = tmp_path / "run"
    src.mkdir()
    (src / "fig9.png").write_bytes(b"\x89PNG fake")
    (src / "errata.md").write_text("# errata\n")
    (src / "report.md").write_text("see ![fig9](fig9.png) and `fig9.png`; [errata.md](errata.md)\n")
    out = rep.publish(src, tmp_path / "docs")
    text = out.read_text()
    assert "![fig9](figures/fig9.png)" in text and "[`fig9.png`](figures/fig9.png)" in text
    assert "[errata.md](errata.md)" in text
    assert (tmp_path / "docs" / "figures" / "fig9.png").read_bytes() == b"\x89PNG fake"
    assert (tmp_path / "docs" / "errata.md").read_text() == "# errata\n"


def test_publish_without_a_report_is_refused(tmp_path):
    with pytest.raises(InputError, match="run qcar reproduce first"):
        rep.publish(tmp_path, tmp_path / "docs")


@pytest.mark.slow  # the whole quick reproduction: several minutes (verify alone is ~3 min on 2 cores)
def test_the_whole_quick_run_writes_every_artefact_and_names_each(tmp_path):
    from qcar.figures import registry

    path = rep.reproduce(tmp_path, check_derivations=False)
    text = path.read_text()
    for name in registry():
        assert f"| {name} |" in text, name
    for png in tmp_path.glob("*.png"):
        assert f"]({png.name})" in text or f"`{png.name}`" in text, png.name
    assert (tmp_path / "errata.md").is_file()
    for heading in ("## Printed equations", "## Section 3", "## Section 4: Melnikov", "## Section 4: basins",
                    "## Section 4: the Melnikov threshold against the basins", "## Section 5", "Table 1"):
        assert heading in text, heading
    assert "Not built yet" not in text
