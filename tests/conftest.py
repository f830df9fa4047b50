"""Shared test fixtures."""

import os
import subprocess
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Tests that derive with live SymPy (their fixtures and the section derivations are cached within a process):
# one pytest-xdist worker takes all of them, so each derivation is done once per run, not once per worker.
LIVE_SYMPY = ("derive", "generated")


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
    parent; entries are written atomically), never in the user's own cache directory."""
    if "QCAR_CACHE_DIR" not in os.environ:
        base = tmp_path_factory.getbasetemp()
        root = base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base
        cache = root / "qcar-cache"
        cache.mkdir(exist_ok=True)
        os.environ["QCAR_CACHE_DIR"] = str(cache)
    yield


@pytest.fixture
def qcar_cli():
    return run_qcar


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
