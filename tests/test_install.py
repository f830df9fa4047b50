"""qcar installed as a library (not editable), run from an unrelated directory.

`pip install --no-deps --target DIR .` builds the wheel the way a user's `pip install .`
does; DIR is put first on PYTHONPATH so the installed copy, not this checkout, is imported.
verify, derive --check and reproduce must then work and write nothing outside the paths they
were given (Python's and numba's own __pycache__ directories aside).
"""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent


def _snapshot(root: Path) -> dict:
    return {str(p.relative_to(root)): p.stat().st_mtime_ns for p in root.rglob("*")
            if p.is_file() and "__pycache__" not in p.parts}


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    target = tmp_path_factory.mktemp("site")
    build = tmp_path_factory.mktemp("build")
    r = subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
                        "--target", str(target), str(REPO)], capture_output=True, text=True, timeout=600,
                       cwd=build, env={**os.environ, "PIP_NO_INPUT": "1"})
    assert r.returncode == 0, r.stderr[-3000:]
    return target


def _run(installed, cwd, *args):
    env = {**os.environ, "PYTHONPATH": str(installed)}
    return subprocess.run([sys.executable, "-m", "qcar", *args], capture_output=True, text=True, cwd=cwd, env=env,
                          timeout=600)


def test_the_installed_copy_is_the_one_imported(installed, tmp_path):
    r = subprocess.run([sys.executable, "-c", "import qcar, generated, derive; print(qcar.__file__)"],
                       capture_output=True, text=True, cwd=tmp_path, env={**os.environ, "PYTHONPATH": str(installed)})
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().startswith(str(installed))


def test_verify_derive_check_and_reproduce_touch_nothing_but_their_outputs(installed, tmp_path):
    before_site, before_repo = _snapshot(installed), _snapshot(REPO / "docs")
    errata = tmp_path / "errata.md"
    r = _run(installed, tmp_path, "verify", "--section", "2", "--errata", str(errata))
    assert r.returncode == 0, r.stderr[-2000:]
    assert "eq8" in r.stdout and errata.is_file()
    r = _run(installed, tmp_path, "derive", "--check")
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    assert "fresh" in r.stdout
    out = tmp_path / "out"
    r = _run(installed, tmp_path, "reproduce", "--only", "fig2", "--out", str(out))
    assert r.returncode == 0, r.stderr[-2000:]
    assert (out / "report.md").is_file() and (out / "fig2.png").is_file()
    # writing generated/ of an installed package is refused, with the way out named
    r = _run(installed, tmp_path, "derive")
    assert r.returncode == 2 and "--out DIR" in r.stderr
    assert _snapshot(installed) == before_site, "the installed package was written to"
    assert _snapshot(REPO / "docs") == before_repo, "the source tree's docs were written to"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["errata.md", "out"]


def _bash_blocks(text):
    return re.findall(r"^```bash\n(.*?)^```", text, re.S | re.M)


def test_ci_runs_the_readme_test_command_pinned_and_the_readme_names_the_newest_releases_command():
    """.ci/run takes the first line of the README's second bash block and runs it; that line installs what
    constraints.txt pins and runs the drift check and the suite; the third block is the same without the pins."""
    readme = (REPO / "README.md").read_text()
    blocks = _bash_blocks(readme)
    main_job, tests, latest = (b.splitlines()[0] for b in blocks[:3])
    assert "pip install -c constraints.txt -e ." in main_job and main_job.endswith("qcar reproduce --out reproduce-out")
    assert tests.startswith("python3 -m venv ") and "pip install -c constraints.txt -e \".[test,distributed]\"" in tests
    assert tests.endswith("&& qcar derive --check && pytest")
    assert "constraints" not in latest and latest.replace(".venv-latest", ".venv") == tests.replace(
        "-c constraints.txt ", "")
    ci = (REPO / ".ci" / "run").read_text()
    extracted = subprocess.run(["bash", "-c", re.search(r'cmd="\$\((awk .*?)\)"', ci).group(1)], cwd=REPO,
                               capture_output=True, text=True, check=True).stdout.strip()
    assert extracted == tests
    assert 'bash -c "$cmd"' in ci


def test_constraints_pin_every_declared_dependency_and_say_how_they_were_made():
    import tomllib

    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    declared = list(project["dependencies"])
    for extra in ("test", "distributed"):
        declared += project["optional-dependencies"][extra]
    text = (REPO / "constraints.txt").read_text()
    assert "tools/refresh-constraints" in text.splitlines()[2]
    pins = {}
    for line in text.splitlines():
        if line and not line.startswith("#"):
            name, version = line.split("==")
            pins[re.sub(r"[-_.]+", "-", name).lower()] = version
    for req in declared:
        name = re.sub(r"[-_.]+", "-", re.match(r"[A-Za-z0-9_.-]+", req).group(0)).lower()
        assert name in pins, f"{req} is not pinned in constraints.txt"
    # a library keeps ranges: only SymPy is exact (generated/ depends on its printer)
    assert [r for r in project["dependencies"] if "==" in r] == ["sympy==1.14.0"]
    assert pins["sympy"] == "1.14.0"
