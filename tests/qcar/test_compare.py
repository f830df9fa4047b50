"""qcar.compare: the F0 sweep of the safe basin beside the Melnikov threshold."""

import math

import numpy as np
import pytest

from qcar.errors import InputError
from qcar import basins, compare, melnikov
from qcar.model import Model

GRID, PERIODS = 16, 4


def test_first_crossing():
    x = np.array([0.0, 0.1, 0.2, 0.3])
    assert compare.first_crossing(x, [False, False, True, False]) == 0.2
    assert math.isnan(compare.first_crossing(x, [False] * 4))
    with pytest.raises(InputError):
        compare.first_crossing(x, [True])


def test_sweep_is_the_basins_and_the_threshold_at_the_same_parameters():
    f0 = [0.0, 0.3, 1.5]
    model = Model(b1=0.3, b2=0.8, tau=0.4, Omega=0.8, feedback_sign=-1)
    s = compare.melnikov_vs_basins(model, f0, grid=GRID, periods=PERIODS)
    # each point is the safe basin at that F0 (same grid, window, run length, sign)
    for k, x in enumerate(f0):
        p = Model(b1=0.3, b2=0.8, tau=0.4, F0=x, Omega=0.8, feedback_sign=-1)
        direct = basins.safe_basin(p, grid=GRID, periods=PERIODS)
        assert s.safe_fraction[k] == direct.safe.mean()
    assert s.unforced_safe_fraction == s.safe_fraction[0] > 0
    # a forcing far above any threshold empties the window: erosion must be detected by then
    assert s.safe_fraction[-1] < 0.5 * s.safe_fraction[0]
    assert s.erosion_onset <= 1.5
    # F0c under the same sign of U; the two signs differ at these gains, so a dropped sign would show
    assert s.F0c == pytest.approx(melnikov.critical_forcing(model), rel=1e-12)
    assert s.F0c_printed == pytest.approx(melnikov.critical_forcing_printed(model), rel=1e-12)
    assert abs(s.F0c - melnikov.critical_forcing(model.replace(feedback_sign=1))) > 0.1


def test_reference_basin_added_when_zero_is_not_swept():
    s = compare.melnikov_vs_basins(Model(feedback_sign=-1), [0.2, 0.4], grid=GRID, periods=PERIODS)
    ref = basins.safe_basin(Model(F0=0.0, Omega=0.8, feedback_sign=-1), grid=GRID, periods=PERIODS)
    assert s.unforced_safe_fraction == ref.safe.mean()


@pytest.mark.parametrize("f0", [[0.1], [0.2, 0.1], [-0.1, 0.2], [0.0, float("nan")]])
def test_bad_forcing_lists_refused(f0):
    with pytest.raises(InputError):
        compare.melnikov_vs_basins(Model(b1=0.3, b2=0.8, tau=0.4), f0, grid=GRID, periods=PERIODS)


def test_figure_written(tmp_path):
    from qcar.figures.fig_compare import figure

    s = compare.melnikov_vs_basins(Model(), [0.0, 0.3, 0.6], grid=GRID, periods=2)
    path = figure([("no feedback", s)], tmp_path / "c.png")
    assert path.stat().st_size > 5000
