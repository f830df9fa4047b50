"""Work costed before it starts (issue 25, points 5 and 6): the continuation commands' Floquet multipliers and the
exact critical force. Each refusal is one sentence and exit 2 before any work; the memory estimate is compared with
the measured peak (tracemalloc) within a factor of 3 (times are machine-dependent: their comparison is a benchmark's
job, not a test's)."""

import time
import tracemalloc

import numpy as np
import pytest

from qcar import limits
from qcar.model import Model
from qcar.orbits import floquet
from qcar.orbits.fourier import solve_orbit


@pytest.mark.parametrize("argv, says", [
    (["frequency-response", "--F0", "0.1", "--omega-range", "1e-6", "2e-6"], "TB of memory"),
    (["force-response", "--F0-range", "0.1", "0.2", "--omega", "1e-6"], "TB of memory"),
    (["frequency-response", "--F0", "0.1", "--omega-range", "0.8", "1.2", "--tau", "1e4", "--b1", "0.1"],
     "GB of memory"),
    (["critical-force", "--max-minutes", "0.0001"], "more than the limit of 0.0001 minutes"),
])
def test_a_continuation_too_big_is_refused_before_any_work(argv, says, qcar_main, tmp_path):
    start = time.perf_counter()
    r = qcar_main("continuation", *argv, "--json", cwd=tmp_path)
    assert r.returncode == 2 and says in r.stderr and r.stdout == ""
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr
    assert time.perf_counter() - start < 5.0 and not any(tmp_path.iterdir())


def test_the_solver_refuses_a_monodromy_matrix_too_big():
    # the API too: qcar.orbits.floquet costs its dense matrices before it builds them
    from qcar.errors import InputError

    orbit = solve_orbit(Model(lam=0.1, alpha=0.1, beta=0.0, F0=0.05, Omega=0.8, tau=3000.0, b1=0.05))
    with pytest.raises(InputError, match="Floquet multipliers .* memory"):
        floquet.floquet_multipliers(orbit)


@pytest.mark.parametrize("omega, tau", [(0.3, 0.4), (0.1, 2.0), (0.05, 5.0)])
def test_the_floquet_memory_estimate_is_the_measured_peak_within_a_factor_of_3(omega, tau):
    orbit = solve_orbit(Model(lam=0.1, alpha=0.1, beta=0.0, F0=0.05, Omega=omega, tau=tau, b1=0.1))
    h = floquet._default_length(orbit)
    pieces = max(1, int(np.ceil(orbit.period / h)))
    nbytes, minutes = limits.floquet_cost(orbit.period, tau, orbit.omega, floquet.DEFAULT_DEGREE,
                                          piece=orbit.period / pieces)
    tracemalloc.start()
    floquet.floquet_multipliers(orbit)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert 1 / 3 < nbytes / peak < 3 and minutes > 0


@pytest.mark.parametrize("argv, says", [
    (["chart", "--tau", "1e6", "--grid", "11"], "more than the limit of 1,000,000"),
    (["chart", "--tau", "0.4", "--grid", "11", "--max-minutes", "0.0001"], "more than the limit of 0.0001 minutes"),
    (["hopf", "--tau", "100", "--max-minutes", "0.001"], "more than the limit of 0.001 minutes"),
])
def test_a_chart_or_hopf_too_big_is_refused_before_any_work(argv, says, qcar_main, tmp_path):
    start = time.perf_counter()
    r = qcar_main("stability", *argv, "--json", cwd=tmp_path)
    assert r.returncode == 2 and says in r.stderr and r.stdout == "" and len(r.stderr.strip().splitlines()) == 1
    assert time.perf_counter() - start < 5.0


def test_the_root_count_cost_counts_the_samples_the_count_takes():
    # the argument principle's samples, as costed, are the frequencies unstable_root_count evaluates p at
    from qcar.stability import counts

    m = Model(tau=7.0, alpha=0.1)
    seen = []
    real_p = counts._p

    def spy(mu, model, **gains):
        out = real_p(mu, model, **gains)
        if np.ndim(mu) == 2:             # (frequencies, gain pairs); p(0) is the one call of another shape
            seen.append(np.shape(mu)[0])
        return out

    import unittest.mock as mock

    with mock.patch.object(counts, "_p", spy):
        counts.unstable_root_count(m, np.array([1.5, -2.0]), np.array([0.5, -1.0]))
    assert sum(seen) == counts.count_samples(m, 2.0, 1.0)
