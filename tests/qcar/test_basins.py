"""qcar.basins: the dimension estimators on sets of known dimension, and the safe-basin grid."""

import math

import numpy as np
import pytest

from qcar.errors import InputError
from qcar import basins, dde
from qcar.model import Model

N = 1024
_Y, _X = np.mgrid[0:N, 0:N]


def carpet(level):
    a = np.ones((1, 1), dtype=bool)
    for _ in range(level):
        z = np.zeros_like(a)
        a = np.block([[a, a, a], [a, z, a], [a, a, a]])
    return a


def test_filled_disk_set_two_boundary_one():
    disk = (_X - N / 2 + 0.5) ** 2 + (_Y - N / 2 + 0.5) ** 2 < (0.35 * N) ** 2
    m = basins.basin_measures(disk)
    assert m["safe_fraction"] == pytest.approx(math.pi * 0.35**2, rel=2e-3)
    # a set of positive area: 2; over boxes up to N/16 the perimeter term biases the slope low by
    # ~ (perimeter/area) * s_max / N ~ 0.04 for this disk, hence the tolerance
    assert abs(m["dimension_safe_set"]["value"] - 2) < 0.06
    # a smooth curve: 1 (pixel staircase and finite range: 0.08)
    assert abs(m["dimension_boundary"]["value"] - 1) < 0.08
    # uncertain fraction of a smooth boundary grows linearly with eps: alpha = 1, D = 1
    assert abs(m["uncertainty_exponent"]["value"] - 1) < 0.03
    assert m["uncertainty_exponent"]["dimension"] == pytest.approx(2 - m["uncertainty_exponent"]["value"])


def test_sierpinski_carpet():
    c = carpet(6)  # 729 x 729
    d = math.log(8) / math.log(3)
    exact = basins.basin_measures(c, box_sizes=[1, 3, 9, 27, 81])
    # boxes aligned with the construction count exactly 8^k: the slope is log 8 / log 3 to rounding
    assert exact["dimension_safe_set"]["value"] == pytest.approx(d, abs=1e-9)
    dyadic = basins.basin_measures(c)
    # boxes of 2^k pixels do not align with the 3-adic construction: a few percent
    assert abs(dyadic["dimension_safe_set"]["value"] - d) < 0.05
    # every point of the carpet is a boundary point: same dimension
    assert abs(dyadic["dimension_boundary"]["value"] - d) < 0.06


def test_random_fractal_boundary_brownian_graph():
    # region below the graph of a Brownian path: boundary dimension 1.5 (graph of an H = 1/2 process),
    # uncertainty exponent 1/2 (horizontal eps-uncertainty ~ range of B over eps ~ eps^(1/2))
    bd, ue = [], []
    for seed in range(3):
        rng = np.random.default_rng(seed)
        b = np.cumsum(rng.standard_normal(N))
        b = (b - b.min()) / (b.max() - b.min()) * 0.8 * N + 0.1 * N
        m = basins.basin_measures(_Y < b[None, :])
        bd.append(m["dimension_boundary"]["value"])
        ue.append(m["uncertainty_exponent"]["dimension"])
        assert m["dimension_boundary"]["ci"][0] < m["dimension_boundary"]["value"] < m["dimension_boundary"]["ci"][1]
    # finite scaling range of a 1024-step path: estimates scatter by about 0.1 around 1.5
    assert 1.33 < np.mean(bd) < 1.6
    assert 1.33 < np.mean(ue) < 1.6


def test_measures_refuse_bad_arrays():
    with pytest.raises(InputError):
        basins.basin_measures(np.zeros((7, 7), dtype=bool))
    with pytest.raises(InputError):
        basins.basin_measures(np.zeros((16, 8), dtype=bool))
    with pytest.raises(InputError):
        basins.basin_measures(np.full((16, 16), 0.5))


def test_empty_set_gives_nan_not_a_crash():
    m = basins.basin_measures(np.zeros((32, 32), dtype=bool))
    assert m["safe_fraction"] == 0 and math.isnan(m["dimension_safe_set"]["value"])


PARAMS = Model(b1=0.3, b2=0.8, tau=0.4, F0=0.2624, feedback_sign=-1)


def test_tiling_gives_the_same_basin():
    whole = basins.safe_basin(PARAMS, grid=24, window=(-1.5, 1.5, -1.5, 1.5), periods=3)
    tiled = basins.safe_basin(PARAMS, grid=24, window=(-1.5, 1.5, -1.5, 1.5), periods=3, tile=50)
    assert np.array_equal(whole.safe, tiled.safe)
    assert np.array_equal(whole.escape_time, tiled.escape_time, equal_nan=True)


def test_grid_orientation_and_escape_rule():
    res = basins.safe_basin(PARAMS, grid=12, window=(-1.4, 1.0, -0.9, 0.7), periods=2)
    assert res.escape == pytest.approx(basins.ESCAPE_FACTOR * math.sqrt(-1 / PARAMS.lam))
    # safe[i, j] is the fate of (y1, y2) = (linspace(y1 range)[j], linspace(y2 range)[i])
    i, j = 3, 9
    y1 = np.linspace(-1.4, 1.0, 12)[j]
    y2 = np.linspace(-0.9, 0.7, 12)[i]
    one = dde.solve(PARAMS, y1, y2, 2 * 2 * math.pi / PARAMS.Omega, escape_radius=res.escape)
    assert res.safe[i, j] == (not one.escaped[0])
    assert 0 < res.safe.mean() < 1


def test_states_far_beyond_the_saddles_are_unsafe():
    res = basins.safe_basin(PARAMS, grid=8, window=(2.0, 3.0, -0.1, 0.1), periods=1)
    assert not res.safe.any()


@pytest.mark.parametrize("kwargs", [dict(grid=7), dict(grid=8.5), dict(window=(1, 1, 0, 1)),
                                    dict(window=(0, 1, 2, 1)), dict(periods=0), dict(periods=-2),
                                    dict(escape=0.0)])
def test_bad_inputs_refused(kwargs):
    kw = dict(grid=8, window=(-1, 1, -1, 1), periods=1)
    kw.update(kwargs)
    with pytest.raises(InputError):
        basins.safe_basin(PARAMS, **kw)


def test_sampled_uncertainty_exponent_runs_and_is_consistent():
    # a smooth-boundary panel: alpha near 1 (independent of any grid)
    r = basins.uncertainty_exponent_sampled(PARAMS, periods=3, eps=(1e-3, 3e-3, 1e-2, 3e-2), points=1500)
    assert 0.6 < r["value"] < 1.4 and r["dimension"] == pytest.approx(2 - r["value"])


_THREADS_SCRIPT = """
import hashlib, numba, numpy as np
from qcar import basins, dde
from qcar.model import Model
p = Model(b1=0.3, b2=0.8, tau=0.4, F0=0.2624, feedback_sign=-1)
res = basins.safe_basin(p, grid=40, periods=3)
rng = np.random.default_rng(3)
sol = dde.solve(p, rng.uniform(-1.5, 1.5, 600), rng.uniform(-1.5, 1.5, 600), 12.0, escape_radius=2.0)
h = hashlib.sha256()
for a in (res.safe, res.escape_time, sol.y1, sol.y2, sol.escape_time):
    h.update(np.ascontiguousarray(a).tobytes())
print(numba.get_num_threads(), int(res.safe.sum()), h.hexdigest())
"""


def test_results_identical_with_one_and_two_threads():
    # fresh processes, so NUMBA_NUM_THREADS really sets the size of the thread pool
    import os
    import subprocess
    import sys

    outs = []
    for threads in ("1", "2"):
        env = dict(os.environ, NUMBA_NUM_THREADS=threads)
        p = subprocess.run([sys.executable, "-c", _THREADS_SCRIPT], capture_output=True, text=True, env=env,
                           timeout=300)
        assert p.returncode == 0, p.stderr
        outs.append(p.stdout.split())
    assert [o[0] for o in outs] == ["1", "2"]
    assert 0 < int(outs[0][1]) < 1600  # a basin with a boundary, so the comparison means something
    assert outs[0][1:] == outs[1][1:]


def test_history_choice_matters_only_with_a_delay():
    ode = Model(b1=0.3, b2=0.8, tau=0.0, F0=0.2624, feedback_sign=-1)
    a = basins.safe_basin(ode, grid=12, periods=2, history="initial")
    b = basins.safe_basin(ode, grid=12, periods=2, history="rest")
    assert np.array_equal(a.escape_time, b.escape_time, equal_nan=True)  # tau = 0: no history at all
    c = basins.safe_basin(PARAMS, grid=12, periods=2, history="initial")
    d = basins.safe_basin(PARAMS, grid=12, periods=2, history="rest")
    assert not np.array_equal(c.escape_time, d.escape_time, equal_nan=True)
    with pytest.raises(InputError):
        basins.safe_basin(PARAMS, grid=12, periods=2, history="zero")
