"""Work costed before it starts (issue 25, points 5 and 6, and the second pass): the continuation commands' Floquet
multipliers and the exact critical force, the stability chart, Hopf curves and delay margin's figure, a vehicle's
report, a declared model's report and the paper's reproduction.  Each refusal is one sentence and exit 2 before any
work, and writes nothing; the memory estimate is compared with the measured peak (tracemalloc) within a factor of 3.
Nothing here is timed (the shared machine's wall and CPU times vary several-fold with the other users' load): the
counts the time estimates are made of are checked against a run's own counts (a response's points, a basin sample's
steps and cells in doubt) and the estimates' scaling against the sizes; the time of every command on a few sizes,
against the factor-of-3 band, is benchmarks/bench_costing.py's (benchmarks/results/bench_costing.md).

28 cases, about 6 s on one core (pytest -n 0) once numba's cache is warm."""

import time
import tracemalloc
from pathlib import Path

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
     "B of memory, more than the limit of 8 GB"),
    (["critical-force", "--max-minutes", "0.0001"], "more than the limit of 0.0001 minutes"),
    (["frequency-response", "--F0", "0.1", "--omega-range", "0.8", "1.2", "--tau", "300", "--max-minutes", "0.5"],
     "more than the limit of 0.5 minutes"),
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


# --------------------------------------------------------------------------- the second pass

VEHICLES = Path(__file__).resolve().parents[3] / "examples" / "vehicles"


def _no_work(*args, **kwargs):
    raise AssertionError("the integrator ran: the request was not refused before any work")


def _one_sentence(r, cwd, start, seconds=5.0):
    lines = [ln for ln in r.stderr.splitlines() if ln.strip() and not ln.startswith("warning:")]
    assert r.returncode == 2 and r.stdout == "" and len(lines) == 1, r.stderr
    assert "Traceback" not in r.stderr and "error" in lines[0]
    assert time.perf_counter() - start < seconds, "refused only after some work"
    assert not any(cwd.iterdir()), "a refused command wrote something"
    return lines[0]


@pytest.mark.parametrize("argv, says", [
    (["--out", "p", "--max-minutes", "0.05"], "artefacts would take about"),
    (["--out", "p", "--full", "--only", "fig7", "--max-minutes", "0.2"], "--full of 2 artefacts"),
    (["--out", "p", "--only", "basins", "--max-minutes", "0.2", "--publish", "docs"], "artefacts would take"),
])
def test_a_reproduction_over_a_limit_is_refused_before_its_first_file(argv, says, qcar_main, tmp_path, monkeypatch):
    """Every artefact costed and summed before the first is written: no partial --out, no --publish directory."""
    from qcar import dde

    monkeypatch.setattr(dde, "_advance", _no_work)
    start = time.perf_counter()
    assert says in _one_sentence(qcar_main("reproduce", *argv, cwd=tmp_path), tmp_path, start)


def test_every_artefact_of_the_reproduction_has_its_own_estimate():
    """No figure or section of the registry falls back on the unknown artefact's cost, and the estimate is the sum of
    the artefacts' (at --full each multiplied by its factor)."""
    from qcar.figures import registry
    from qcar.reports.assemble import SECTION_REPORTS

    names = list(registry()) + [f"section {key}" for _, key in SECTION_REPORTS] + ["derivations", "verify"]
    assert set(names) == set(limits.REPRODUCE_SECONDS)
    quick = sum(limits.REPRODUCE_SECONDS[n][0] for n in names)
    full = sum(q * f for q, f in (limits.REPRODUCE_SECONDS[n] for n in names))
    assert limits.reproduce_cost(names)[1] == pytest.approx(quick / 60)
    assert limits.reproduce_cost(names, full=True)[1] == pytest.approx(full / 60)
    warm = limits.reproduce_cost(names, warm=("derivations", "verify"))[1]
    cold = limits.REPRODUCE_SECONDS["derivations"][0] + limits.REPRODUCE_SECONDS["verify"][0]
    kept = limits.REPRODUCE_WARM_SECONDS["derivations"] + limits.REPRODUCE_WARM_SECONDS["verify"]
    assert warm == pytest.approx((quick - cold + kept) / 60)


def test_a_report_over_the_time_limit_is_refused_before_any_part(qcar_main, tmp_path, monkeypatch):
    """Issue 25's report with a long delay (3 s in the file: it runs 5 minutes on the idle machine, its exact
    resonance estimated at 10.5, its chart at 10 s) and --max-minutes 0.5: its parts' estimates summed, the part over
    the limit by itself named, refused before the basin or any other part."""
    from qcar import dde

    monkeypatch.setattr(dde, "_advance", _no_work)
    car = tmp_path / "slow.toml"
    car.write_text((VEHICLES / "hardening.toml").read_text().replace("delay = 0.03 ", "delay = 3.0 "))
    work = tmp_path / "work"
    work.mkdir()
    start = time.perf_counter()
    r = qcar_main("report", "--vehicle", str(car), "--out", "r", "--max-minutes", "0.5", cwd=work)
    assert "exact resonance" in _one_sentence(r, work, start)
    # a limit above every part but below their sum: the sum is refused, naming its longest part
    from qcar.studies.vehicle import costs
    from qcar.vehicle import load

    minutes = [m for _, _, m in costs(load(car), 96, 20.0).values()]
    start = time.perf_counter()
    r = qcar_main("report", "--vehicle", str(car), "--out", "r", "--max-minutes",
                  f"{(max(minutes) + sum(minutes)) / 2:.6g}", cwd=work)
    assert "the report of this car" in _one_sentence(r, work, start) and "longest part the exact resonance" in r.stderr


def test_the_report_costs_each_of_its_parts():
    from qcar.studies.vehicle import costs
    from qcar.vehicle import load

    parts = costs(load(VEHICLES / "hardening.toml"), 96, 20.0)
    assert set(parts) == {"safe basin", "ride from rest", "rightmost roots", "stability chart", "exact resonance",
                          "road section"}
    assert all(b >= 0 and 0 < m < 2 for _, b, m in parts.values())
    nbytes, minutes = limits.total((b, m) for _, b, m in parts.values())
    assert nbytes == max(b for _, b, _ in parts.values()) and minutes == sum(m for _, _, m in parts.values())


@pytest.mark.parametrize("argv, says", [
    (["--tau-max", "1e4"], "where the characteristic roots do not converge"),
    (["--tau-max", "30", "--max-minutes", "0.001"], "the figure of --png"),
])
def test_the_delay_margin_figure_is_refused_before_its_roots_and_the_csv(argv, says, qcar_main, tmp_path):
    start = time.perf_counter()
    r = qcar_main("stability", "margin", "--b1", "0.3", "--b2", "0.8", *argv, "--png", "m.png", "--csv", "m.csv",
                  cwd=tmp_path)
    assert says in _one_sentence(r, tmp_path, start)


MODELS = Path(__file__).resolve().parents[3] / "examples" / "models"
DAMPER = ["--model", str(MODELS / "quadratic-damper.toml"), "--coef", "F0=0.01", "--coef", "tau=0.3", "--coef",
          "b1=0.02", "--escape", "1.0", "--grid", "16", "--periods", "5"]


def test_a_declared_report_over_a_limit_is_refused_before_any_part(qcar_main, tmp_path, monkeypatch):
    """``qcar report --model``: its sections costed and summed before any runs (issue 25): a limit below one section
    names it; a limit above every section but below their sum names the whole and its longest section."""
    from qcar import dde
    from qcar.models import load
    from qcar.studies.declared import costs

    monkeypatch.setattr(dde, "solve", _no_work)
    parts = costs(load(MODELS / "quadratic-damper.toml", F0=0.01, tau=0.3, b1=0.02), escape=1.0, grid=16,
                  periods=5.0)
    longest = max(parts, key=lambda k: parts[k][2])
    minutes = [m for _, _, m in parts.values()]
    start = time.perf_counter()
    line = _one_sentence(qcar_main("report", *DAMPER, "--out", "r", "--max-minutes", f"{max(minutes) / 2:.6g}",
                                   cwd=tmp_path), tmp_path, start)
    assert "the report's" in line and "more than the limit" in line
    start = time.perf_counter()
    line = _one_sentence(qcar_main("report", *DAMPER, "--out", "r", "--max-minutes",
                                   f"{(max(minutes) + sum(minutes)) / 2:.6g}", cwd=tmp_path), tmp_path, start)
    assert "the report of this model" in line and f"its longest part the {longest}" in line


def test_the_declared_report_costs_the_sections_it_runs():
    """A section the study skips (no forcing: no resonance; no escape radius: no basin) is not costed, and the whole
    is the parts' largest memory and summed time."""
    from qcar.models import load
    from qcar.studies.declared import costs

    model = load(MODELS / "quadratic-damper.toml", F0=0.01, tau=0.3, b1=0.02)
    every = costs(model, escape=1.0, grid=16, periods=5.0)
    assert set(every) == {"rightmost roots", "averaged resonances", "safe basin", "stability chart",
                          "Hopf criticality", "Melnikov threshold", "Lyapunov exponent"}
    assert all(b >= 0 and m > 0 for _, b, m in every.values())
    bare = costs(model.replace(F0=0.0), escape=None, grid=16, periods=5.0)
    assert set(every) - set(bare) == {"averaged resonances", "safe basin"}


# --------------------------------------------------------------------------- the estimates' models, untimed
# (time on the shared machine is benchmarks/bench_costing.py's, which asserts the factor-of-3 band: these check
# the counts the estimates are made of against the counts of a run, and how the estimates scale with the sizes)

@pytest.mark.parametrize("tau, density", [(0.4, 20), (5.0, 20)])
def test_a_response_takes_the_points_its_estimate_counts_within_a_factor_of_2(tau, density):
    from qcar.orbits.responses import frequency_response

    resp = frequency_response(Model(F0=0.1, b1=0.1, tau=tau), "primary", 0.8, 1.2, density=density)
    points = sum(len(br.points) for br in resp.branches)
    assert 1 / 2 <= limits.CONTINUATION_POINTS_PER_DENSITY * density / points <= 2, points


@pytest.mark.parametrize("gains", [{}, {"tau": 0.4, "b1": 0.3, "b2": 0.8}], ids=["paper", "escaping"])
def test_a_basin_sample_predicts_the_refined_cells_and_the_coarse_steps(gains):
    """The 16 x 16 sample of a 64 x 64 basin against the basin itself: the fraction of the coarse pass's
    trajectory-steps within 25 %, and the cells refined at the first level within a factor of 2 (none where every
    cell escapes at once)."""
    from qcar import basins, refine

    req = basins.basin_request(Model(**gains), grid=64, periods=20.0)
    steps = refine.refinement_steps(req.model.tau)
    late = refine.LATE_PERIODS * 2 * np.pi / req.model.Omega
    sample = refine.pilot(req.cells, steps[0], late)
    run = refine.refine(req.cells)
    h = steps[0]
    coarse = run.coarse_steps / (req.cells.cells * (req.cells.t_end / h + 1))
    assert 0.75 <= sample.steps / coarse <= 1.25, (sample.steps, coarse)
    first = sum(c for hh, c, _ in run.rounds if hh == steps[1])
    if first == 0:
        assert sample.doubt(64) <= 64
    else:
        assert 1 / 2 <= sample.doubt(64) / first <= 2, (sample.doubt(64), first)


def test_the_estimates_scale_with_the_work():
    """Doubling a size multiplies the estimate by what it multiplies the work by: a basin's cells (its upper estimate,
    4 x for twice the side), a response's points (2 x for twice the density), a trajectory's steps (2 x for twice
    t_end), a chart's gain pairs (4 x), and the monodromy matrix's eigenvalues at a long delay (8 x for twice τ:
    its side doubles)."""
    from qcar import basins, refine

    def basin(n):
        req = basins.basin_request(Model(), grid=n, periods=20.0)
        return refine.refined_cost(req.cells, refine.refinement_steps(req.model.tau))[1]

    assert basin(256) / basin(128) == pytest.approx(4.0, rel=0.02)
    per_point = limits.continuation_cost(80, 0, 0, 1.0) - limits.continuation_cost(40, 0, 0, 1.0)
    assert limits.continuation_cost(40, 0, 0, 1.0) == pytest.approx(
        limits.RESPONSE_SECONDS / 60 + per_point)
    assert limits.dde_cost(256, 2e4, 0.01, 40)[1] / limits.dde_cost(256, 1e4, 0.01, 40)[1] == pytest.approx(2.0,
                                                                                                           rel=1e-3)
    chart = [limits.chart_cost(g, 500, 1000, 0, 0.4)[1] for g in (200, 400)]
    assert chart[1] / chart[0] == pytest.approx(4.0)
    eig = [limits.floquet_cost(7.85, tau, 0.8)[1] for tau in (400.0, 800.0)]
    assert 7.0 < eig[1] / eig[0] < 8.5
