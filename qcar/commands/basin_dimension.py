"""``qcar basin-dimension``: the basin measures of any saved boolean array (.npy)."""

from pathlib import Path

from qcar.commands._common import finite_float, print_json, say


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
    p.set_defaults(func=run)


def run(args):
    import numpy as np

    from qcar import basins
    from qcar.commands.basin import text
    from qcar.errors import InputError

    path = Path(args.npy)
    if not path.is_file():
        raise InputError(f"--npy {str(path)!r} is not a readable file")
    try:
        arr = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise InputError(f"--npy {str(path)!r} is not a numpy array file ({exc})") from None
    meas = basins.basin_measures(arr, tuple(args.window) if args.window else None)
    out = basins.summary(meas)
    out["grid"] = int(arr.shape[0])
    if args.json:
        print_json(out)
    else:
        say(text(out))
    return 0
