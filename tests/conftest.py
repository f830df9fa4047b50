"""Shared test fixtures."""

import os
import shutil
import subprocess
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Tests that derive with live SymPy (their fixtures and the section derivations are cached within a process):
# one pytest-xdist worker takes all of them, so each derivation is done once per run, not once per worker.
LIVE_SYMPY = ("derive", "generated")


_warming = []


def pytest_configure(config):
    """On pytest-xdist's controller, as the workers start: compile the numba kernels in the background.

    A fresh clone has no kernel cache, and every worker and every subprocess test that needs a kernel
    before one is written compiles it again (about 30 s of CPU for all of them); compiled here while the
    workers collect, the later ones load it. Nothing waits for it: a test that needs a kernel first
    compiles it itself, as without this (numba writes its cache atomically).
    """
    if hasattr(config, "workerinput") or not getattr(config.option, "numprocesses", None):
        return
    _warming.append(subprocess.Popen([sys.executable, "-c", _WARM_KERNELS], cwd=REPO, stdout=subprocess.DEVNULL,
                                     stderr=subprocess.DEVNULL))


def pytest_unconfigure(config):
    for proc in _warming:
        proc.wait(timeout=600)


# every compiled path the suite takes: constant and sampled history, escapes that thin the blocks (packing),
# settling (retiring lanes), sample times, and the Lyapunov tangent kernel
_WARM_KERNELS = """
import numpy as np
from qcar import dde, lyapunov
from qcar.model import Model
m = Model(b1=0.3, b2=0.8, tau=0.4, F0=0.2624, feedback_sign=-1)
y = np.linspace(-1.5, 1.5, 8 * 256 * 2)
dde.solve(m, y, 0.0 * y, 20.0, escape_radius=2.0, sample_times=[1.0, 2.0], quiet=True)
dde.solve(m, y[:600], 0.0 * y[:600], 3 * 2 * np.pi / 0.8, settle=(2 * np.pi / 0.8, 1e-6), quiet=True)
dde.solve(m, 0.1, 0.0, 1.0, history=lambda t: (0.1, 0.0), quiet=True)
lyapunov.largest_lyapunov(m, 0.1, 0.0, 20.0)
"""


def pytest_collection_modifyitems(config, items):
    tests = os.path.join(REPO, "tests")
    for item in items:
        if os.path.relpath(str(item.path), tests).split(os.sep)[0] in LIVE_SYMPY:
            item.add_marker(pytest.mark.xdist_group("live-sympy"))


def run_qcar(*args, env=None, cwd=None):
    """Run the qcar CLI in a subprocess; returns CompletedProcess with text output."""
    full_env = dict(os.environ)
    full_env.update(env or {})
    return subprocess.run([sys.executable, "-m", "qcar", *args], capture_output=True, text=True,
                          env=full_env, cwd=cwd or REPO, timeout=600)


@pytest.fixture(scope="session", autouse=True)
def _private_derive_cache(tmp_path_factory):
    """The derive cache (derive.cache) of the test session lives in a temporary directory, shared by every
    test and subprocess of the session (and by every pytest-xdist worker: their base directories share a
    parent; entries are written atomically), never written in the user's own cache directory.

    It starts with the user's entries for exactly these sources and library versions (the key of every
    entry; what ``qcar derive --check`` just derived, in the README's test command), copied: a cache makes
    a run faster and never changes what it says (tests/derive/test_cache.py), and the tests that must
    derive afresh do so in their own process or their own cache directory.
    """
    if "QCAR_CACHE_DIR" not in os.environ:
        from derive import cache as derive_cache

        base = tmp_path_factory.getbasetemp()
        root = base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base
        cache = root / "qcar-cache"
        cache.mkdir(exist_ok=True)
        users = derive_cache.cache_dir()
        if users is not None and users.is_dir():
            suffix = f"-{derive_cache.source_key()[:32]}.pickle"
            for entry in users.glob(f"*{suffix}"):
                if not (cache / entry.name).exists():
                    tmp = cache / f".{entry.name}.{os.getpid()}.tmp"
                    shutil.copyfile(entry, tmp)
                    os.replace(tmp, cache / entry.name)
        os.environ["QCAR_CACHE_DIR"] = str(cache)
    yield


@pytest.fixture
def tiny_chaos_study(monkeypatch):
    """qcar.studies.chaos at a tiny resolution (its section and figure in seconds), its caches cleared around."""
    from qcar.studies import chaos

    monkeypatch.setattr(chaos, "QUICK", {"grid": 24, "starts": 3, "t_end": 120.0, "transient": 40.0,
                                         "fine_step": 0.025, "fine_starts": 3, "doublings": 1, "density": 8})
    chaos.section4.cache_clear()
    yield chaos
    chaos.section4.cache_clear()


@pytest.fixture
def tiny_bifurcation_study(monkeypatch):
    """qcar.studies.bifurcations at a tiny resolution (one starting response in a small box, coarse curves, two
    fold-of-cycles branches), its caches cleared around."""
    from qcar.studies import bifurcations

    monkeypatch.setattr(bifurcations, "QUICK", {"levels": (0.645,), "points": 8, "density": 12, "seeds": 5,
                                                "theory_levels": 8, "cycle_points": 10, "fold_branches": 2,
                                                "paper_reach": 0.05})
    monkeypatch.setattr(bifurcations, "BOX", ((0.7, 0.95), (0.6, 0.8)))
    bifurcations.paper_set.cache_clear()
    bifurcations.cycles_study.cache_clear()
    yield bifurcations
    bifurcations.paper_set.cache_clear()
    bifurcations.cycles_study.cache_clear()


@pytest.fixture
def qcar_cli():
    return run_qcar


@pytest.fixture
def qcar_main(capsys, monkeypatch):
    """``qcar_cli`` in this process: ``qcar.cli.main`` (the console script's entry point) run in ``cwd``, its
    exit code, stdout and stderr returned like a CompletedProcess. Without a new interpreter per command (its
    imports cost more than many a command), for the tests that run the docs' examples."""
    from types import SimpleNamespace

    from qcar.cli import main

    def run(*args, cwd=None):
        monkeypatch.chdir(cwd or REPO)
        try:
            code = main(list(args))
        except SystemExit as exc:       # argparse's own exits (--help, usage errors)
            code = exc.code
        res = capsys.readouterr()
        return SimpleNamespace(returncode=code, stdout=res.out, stderr=res.err)

    return run


def _melnikov_quadrature(tv):
    """D1(τ), D2(τ) of Eq. (13) by 40-digit mpmath quadrature, independent of every closed form.

    ``tv`` is τ as a decimal string (exact). The break points sit at the two bumps (t = 0, t = τ).
    mpmath's tolerance is absolute and D2 ~ e^{−√2τ} is tiny at large τ, so its integrand is scaled
    to O(1) by e^{√2τ}: the accuracy is relative.
    """
    import mpmath

    with mpmath.workdps(40):
        x = mpmath.mpf(tv)
        h = 1 / mpmath.sqrt(2)
        pts = [-mpmath.inf, 0, x, mpmath.inf] if x else [-mpmath.inf, 0, mpmath.inf]
        scale = mpmath.exp(mpmath.sqrt(2) * x)
        q1 = mpmath.quad(lambda s: mpmath.sech(h * s) ** 2 * mpmath.tanh(h * (s - x)), pts)
        q2 = mpmath.quad(lambda s: scale * mpmath.sech(h * s) ** 2 * mpmath.sech(h * (s - x)) ** 2, pts) / scale
        return q1, q2


@pytest.fixture
def melnikov_quadrature():
    """The function ``tv -> (D1, D2)`` by quadrature (shared by the Section 4 tests)."""
    return _melnikov_quadrature
