"""qcar.refine: a refined basin has the fine step's fates where they are in doubt, for less work.

The reference is the fixed fine-step basin (``qcar.basins.safe_basin`` with
``step=fine``, ``refine=False``): a refined basin must agree with it on
>= 99.9 % of the cells, have exactly its fates on every refined cell (the
integrator's arithmetic for one trajectory does not depend on its company), be
deterministic and independent of the tiling, and cost fewer trajectory-steps.
The rounds that grow the refined region are checked on a boundary displaced
by several pixels, where the answer is known exactly.
"""

import json
import math

import numpy as np
import pytest

from qcar import basins, conventions, refine
from qcar.cli import main
from qcar.errors import InputError
from qcar.studies.basins import panel_model

FINE = conventions.BASIN_FINE_STEP


def _is_default_coarse_step(h, tau):
    """h is BASIN_COARSE_STEP reduced to divide tau: the default itself without delay, else tau/m with m the
    fewest steps per delay that keep h at or below the default."""
    big = conventions.BASIN_COARSE_STEP
    if tau == 0:
        return h == pytest.approx(big)
    m = round(tau / h)
    return h == pytest.approx(tau / m) and h <= big * (1 + 1e-12) and (m == 1 or tau / (m - 1) > big)


def _pair(panel, grid, periods):
    m = panel_model(panel)
    refined = basins.safe_basin(m, grid=grid, periods=periods)
    # the fixed-step basin at the last level the refinement reached
    fine = basins.safe_basin(m, grid=grid, periods=periods, step=refined.step, refine=False)
    coarse = basins.safe_basin(m, grid=grid, periods=periods, step=conventions.BASIN_COARSE_STEP, refine=False)
    return refined, fine, coarse


# Fig. 7 (no feedback) and Fig. 12a (state feedback), fractal-boundary cases of Section 4. In Fig. 7 the
# expensive cells (safe ones, integrated to the end) are mostly far from the boundary: refining saves most of
# the work. In Fig. 12a most cells escape at once and the expensive ones are themselves in doubt, so the
# refined basin costs about what the fixed run does: at most the levels' overhead,
# (1/0.0308 + 1/0.008 + 1/0.002) / (1/0.002) = 1.31 at tau = 0.4, plus the coarse pass.
@pytest.mark.parametrize("panel,periods,max_work", [("7", 5, 0.5), ("12a", 10, 1.4)])
def test_refined_basin_is_the_fine_step_basin(panel, periods, max_work):
    refined, fine, coarse = _pair(panel, 64, periods)
    assert _is_default_coarse_step(refined.coarse_step, refined.params.tau)
    assert refined.step in refine.refinement_steps(refined.params.tau)[1:]
    # the coarse step alone gets some fates wrong, so the comparison means something
    assert np.count_nonzero(coarse.safe != fine.safe) >= 5
    assert np.mean(refined.safe == fine.safe) >= 0.999
    # a refined cell has exactly the fine-step fate and escape time
    r = refined.refined
    assert r.any() and np.array_equal(refined.safe[r], fine.safe[r])
    assert np.array_equal(refined.escape_time[r], fine.escape_time[r], equal_nan=True)
    # an unrefined cell keeps its coarse fate
    assert np.array_equal(refined.safe[~r], coarse.safe[~r])
    assert refined.trajectory_steps < max_work * fine.trajectory_steps


def test_refinement_is_deterministic_and_independent_of_the_tiling():
    m = panel_model("12a")
    a = basins.safe_basin(m, grid=40, periods=4)
    b = basins.safe_basin(m, grid=40, periods=4)
    c = basins.safe_basin(m, grid=40, periods=4, tile=97)
    for x in (b, c):
        assert np.array_equal(a.safe, x.safe) and np.array_equal(a.refined, x.refined)
        assert np.array_equal(a.escape_time, x.escape_time, equal_nan=True)
        assert a.trajectory_steps == x.trajectory_steps


def test_rounds_follow_a_boundary_the_coarse_step_displaced(monkeypatch):
    # A stand-in integrator whose coarse fates are a disk 6 pixels too large: the first round (the coarse
    # boundary) changes every fate it touches, and each later round walks one pixel inwards, so the result
    # must be the fine disk exactly, after at least 6 rounds, touching only the band between the two circles.
    n = 64
    axis = np.linspace(-1.0, 1.0, n)
    px = axis[1] - axis[0]
    r_fine, r_coarse = 0.5, 0.5 + 6 * px

    def fake(grid, cells, step, bar=None):
        k = np.asarray(cells)
        r = r_coarse if step == pytest.approx(0.1) else r_fine
        esc = np.hypot(grid.y1[k % grid.y1.size], grid.y2[k // grid.y1.size]) > r
        return esc, np.where(esc, 1.0, np.nan), k.size

    monkeypatch.setattr(refine.CellGrid, "fates", fake)
    out = refine.refined_fates(panel_model("10a"), axis, axis, 10.0, 1.46, step=0.1, fine_step=0.01)
    Y1, Y2 = np.meshgrid(axis, axis)
    rho = np.hypot(Y1, Y2)
    assert np.array_equal(out.safe, rho <= r_fine)
    assert len(out.rounds) >= 6 and out.rounds[-1][2] == 0
    assert out.changed_cells == np.count_nonzero((rho <= r_coarse) & (rho > r_fine))
    assert not out.refined[rho < r_fine - 2 * px].any() and not out.refined[rho > r_coarse + 2 * px].any()


def test_cells_in_doubt_are_the_boundary_pixels_and_the_late_escapes():
    rng = np.random.default_rng(1)
    safe = rng.random((30, 30)) < 0.6
    # an independent implementation of the same set: basins.boundary_pixels
    assert np.array_equal(refine.uncertain_cells(safe), basins.boundary_pixels(safe))
    wide = refine.uncertain_cells(safe, halo=1)
    assert (wide >= refine.uncertain_cells(safe)).all() and wide.sum() > refine.uncertain_cells(safe).sum()
    # one escaping cell deep inside an escaping region, escaping late, is in doubt; escaping early it is not
    block = np.zeros((9, 9), dtype=bool)
    tesc = np.full((9, 9), 1.0)
    tesc[4, 4] = 50.0
    doubt = refine.uncertain_cells(block, tesc, late_time=20.0)
    assert doubt[4, 4] and doubt.sum() == 1
    assert not refine.uncertain_cells(block, tesc, late_time=60.0).any()


def test_default_basin_is_refined_and_an_explicit_step_is_not():
    m = panel_model("10a")
    d = basins.safe_basin(m, grid=16, periods=1)
    assert d.refined is not None and _is_default_coarse_step(d.coarse_step, m.tau)
    fixed = basins.safe_basin(m, grid=16, periods=1, step=0.02)
    assert fixed.refined is None and fixed.coarse_step is None and fixed.step == pytest.approx(0.02)
    both = basins.safe_basin(m, grid=16, periods=1, step=0.05, refine=True, fine_step=0.01)
    assert both.coarse_step == pytest.approx(0.05) and both.step == pytest.approx(0.01)


@pytest.mark.parametrize("kwargs", [dict(step=0.01, fine_step=0.01), dict(step=0.01, fine_step=0.05),
                                    dict(halo=-1), dict(late_periods=0.0)])
def test_bad_refinement_refused(kwargs):
    axis = np.linspace(-1, 1, 8)
    with pytest.raises(InputError):
        refine.refined_fates(panel_model("10a"), axis, axis, 1.0, 1.46, **kwargs)


def test_basin_command_reports_the_refinement(capsys):
    args = ["basin", "--grid", "16", "--periods", "1", "--b1", "0.3", "--b2", "0.8", "--tau", "0.4",
            "--feedback-sign", "-1", "--json"]
    assert main(args) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["refined"] is True and d["refined_cells"] > 0
    assert _is_default_coarse_step(d["coarse_step"], 0.4)
    assert d["step"] in refine.refinement_steps(0.4)[1:]
    assert main(args + ["--no-refine"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["refined"] is False and d["refined_cells"] is None and d["step"] == pytest.approx(FINE)


def test_basin_command_settles_unless_told_not_to(tmp_path, capsys):
    # settling stops safe cells early; the fates (the saved array) are those of the full run
    base = ["basin", "--grid", "24", "--periods", "8", "--b1", "0.3", "--b2", "0.8", "--tau", "0.4",
            "--feedback-sign", "-1", "--json"]
    fast, full = tmp_path / "settled.npy", tmp_path / "full.npy"
    assert main(base + ["--npy", str(fast)]) == 0
    assert json.loads(capsys.readouterr().out)["settle"] is True
    assert main(base + ["--no-settle", "--npy", str(full)]) == 0
    assert json.loads(capsys.readouterr().out)["settle"] is False
    assert np.array_equal(np.load(fast), np.load(full))


@pytest.mark.slow
def test_refined_fractal_basin_at_full_length():
    # Fig. 12a, whose fates are the most sensitive to the step (bench_fate.md): 128², 20 periods
    refined, fine, _ = _pair("12a", 128, conventions.DEFAULT_PERIODS)
    assert np.mean(refined.safe == fine.safe) >= 0.999
    assert refined.trajectory_steps < fine.trajectory_steps
    assert math.isfinite(basins.basin_measures(refined.safe)["uncertainty_exponent"]["value"])
