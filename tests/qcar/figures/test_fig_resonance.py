"""qcar.figures.fig_resonance: what the drawing itself must get right."""

import numpy as np

from qcar.figures import fig_resonance as figs


def test_branch_columns_break_at_folds():
    """Sorted roots change identity where their count changes: no line may join them there."""
    r = np.array([[0.1, np.nan, np.nan], [0.2, 0.5, 0.9], [0.25, 0.45, 0.95], [1.0, np.nan, np.nan]])
    _, out, _ = figs._breaks(np.arange(4.0), r, np.ones_like(r, dtype=bool))
    assert np.all(np.isnan(out[1])) and np.all(np.isnan(out[3]))
    assert out[2, 0] == 0.25 and out[0, 0] == 0.1
