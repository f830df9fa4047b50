"""``qcar basin-dimension``: the basin measures of any saved boolean array (.npy)."""

from qcar.commands._common import add_limit_options, finite_float, print_json, say


def register(sub):
    p = sub.add_parser("basin-dimension", help="fractal measures of a saved boolean basin array",
                       description="Run qcar basin's estimators (safe fraction, box-counting dimensions of "
                                   "the set and of its boundary, uncertainty exponent) on a square boolean "
                                   "array saved with numpy (e.g. by qcar basin --npy).")
    p.add_argument("--npy", required=True, metavar="FILE", help="square boolean array, N >= 8")
    p.add_argument("--window", type=finite_float, nargs=4, default=None,
                   metavar=("Y1MIN", "Y1MAX", "Y2MIN", "Y2MAX"),
                   help="window of the array, to give fit ranges in state units (optional)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    add_limit_options(p)
    p.set_defaults(func=run)


MAX_SIDE = 20_000
"""Largest array side basin-dimension reads (a 20000² boolean basin is 400 MB; its measures need a few times that)."""


def run(args):
    import numpy as np

    from qcar import limits
    from qcar.errors import InputError
    from qcar.io import npy_header

    shape, dtype, offset = npy_header(args.npy, "--npy")
    if len(shape) != 2 or shape[0] != shape[1]:
        raise InputError(f"--npy must hold a square 2-D array, got shape {shape}")
    n = shape[0]
    if n < 8 or n > MAX_SIDE:
        raise InputError(f"--npy must hold an N x N array with 8 <= N <= {MAX_SIDE:,}, got N = {n:,}")
    if dtype.kind not in "biuf":
        raise InputError(f"--npy must hold booleans (or 0/1 numbers), got {dtype}")
    limits.check(f"the measures of a {n} x {n} basin", nbytes=float(n) * n * (dtype.itemsize + 8))
    from qcar import basins           # after the checks: a refusal does not pay for numba and scipy

    arr = np.load(args.npy, allow_pickle=False, mmap_mode="r")
    window = tuple(args.window) if args.window else None
    meas = basins.basin_measures(np.asarray(arr), window)
    out = basins.summary(meas)
    out["grid"] = n
    if args.json:
        print_json(out)
    else:
        from qcar.commands.basin import text

        say(text(out))
    return 0
