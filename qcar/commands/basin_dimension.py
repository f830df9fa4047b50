"""``qcar basin-dimension``: the basin measures and basin entropy of any saved basin array (.npy): boolean
(safe/escaped) or labelled by k outcomes."""

from qcar.commands._common import add_limit_options, finite_float, integer, print_json, say


def register(sub):
    p = sub.add_parser("basin-dimension", help="fractal measures and basin entropy of a saved basin array",
                       description="Run qcar basin's estimators (safe fraction, box-counting dimensions of "
                                   "the set and of its boundary, uncertainty exponent) and the basin entropy S_b, "
                                   "S_bb (Daza et al. 2016) with its resolution dependence on a square array saved "
                                   "with numpy: boolean or 0/1 (True safe, e.g. by qcar basin --npy), or integer "
                                   "labels of k outcomes (an attractor or escape per initial state), whose basins "
                                   "are each measured against the others.")
    p.add_argument("--npy", required=True, metavar="FILE",
                   help="square array, N >= 8: booleans (safe) or integer outcome labels")
    p.add_argument("--entropy-box", type=integer, default=None, metavar="PIXELS",
                   help="box side of the basin entropy (default 5, smaller on grids under 10 so two boxes fit a "
                        "side)")
    p.add_argument("--window", type=finite_float, nargs=4, default=None,
                   metavar=("Y1MIN", "Y1MAX", "Y2MIN", "Y2MAX"),
                   help="window of the array, to give fit ranges in state units (optional)")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object on stdout: a boolean array's measures as qcar basin prints them "
                        "and \"basin_entropy\"; a labelled one's {\"outcomes\", \"labels\", \"basins\": [{\"label\", "
                        "\"fraction\", \"dimension_set\", \"dimension_boundary\", \"uncertainty_exponent\"}], "
                        "\"uncertainty_exponent\", \"basin_entropy\"}")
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
        raise InputError(f"--npy must hold booleans or integer outcome labels, got {dtype}")
    limits.check(f"the measures of a {n} x {n} basin", nbytes=float(n) * n * (dtype.itemsize + 8))
    from qcar import basins           # after the checks: a refusal does not pay for numba and scipy

    arr = np.asarray(np.load(args.npy, allow_pickle=False, mmap_mode="r"))
    window = tuple(args.window) if args.window else None
    box = min(basins.ENTROPY_BOX, n // 2) if args.entropy_box is None else args.entropy_box
    if dtype.kind == "f" and not (np.all(np.isfinite(arr)) and np.all(arr == np.rint(arr))):
        raise InputError("--npy must hold booleans or integer outcome labels; its numbers are not all whole")
    if dtype.kind == "b" or np.all((arr == 0) | (arr == 1)):      # a safe basin: today's measures, True safe
        out = basins.summary(basins.basin_measures(arr, window))
        out["grid"] = n
    else:
        out = basins.outcome_measures(arr, window)
    out["basin_entropy"] = basins.entropy_summary(arr, box_pixels=box, window=window)
    if args.json:
        print_json(out)
    elif "basins" in out:
        say(outcomes_text(out))
    else:
        from qcar.commands.basin import text

        say(text(out))
    return 0


def outcomes_text(out) -> str:
    """The measures of ``qcar.basins.outcome_measures`` and the basin entropy as aligned lines."""
    lines = [f"{out['outcomes']} outcome{'s' if out['outcomes'] != 1 else ''} on a {out['grid']} x {out['grid']} grid"]
    for b in out["basins"]:
        lines.append(f"outcome {b['label']:<12} fraction {b['fraction']:.4f}, dim (basin) "
                     f"{b['dimension_set']['value']:.4f}, dim (boundary) {b['dimension_boundary']['value']:.4f}, "
                     f"2 - alpha {b['uncertainty_exponent']['dimension']:.4f}")
    ue = out["uncertainty_exponent"]
    lines.append(f"{'uncertainty exp.':<20} {ue['value']:.4f}  95% CI [{ue['ci'][0]:.4f}, {ue['ci'][1]:.4f}] "
                 f"(any two outcomes; 2 - alpha {ue['dimension']:.4f})")
    be = out["basin_entropy"]
    test = ("S_bb > log 2: the boundary is fractal (sufficient test)" if be["log2_exceeded"] else
            "S_bb <= log 2: the sufficient test does not fire")
    lines.append(f"{'basin entropy':<20} S_b {be['S_b']:.4f}, S_bb {be['S_bb']:.4f} in {be['box_pixels']} px boxes; "
                 f"{test}; S_b ~ eps^{be['resolution']['exponent']:.3f}")
    return "\n".join(lines)
