"""``qcar lyapunov-map``: the largest Lyapunov exponent over two parameters, through the sweep package.

The same sweep as ``qcar sweep lyapunov`` (kind ``lyapunov`` of ``qcar.sweep.kinds``): tiled, resumable,
on Dask's schedulers or a dask.distributed cluster; this command is its name in the Lyapunov family.
"""

from __future__ import annotations

import argparse

from qcar.commands._common import add_limit_options, integer


def register(sub):
    from qcar.commands import sweep as sweep_command
    from qcar.sweep import SCHEDULERS, get_kind

    kind = get_kind("lyapunov")
    p = sub.add_parser(
        "lyapunov-map", help="largest Lyapunov exponent over a grid of two parameters (a sweep: tiled, on Dask)",
        description="The largest Lyapunov exponent of the trajectory from (y1, y2) at every point of a grid of two "
                    "of " + ", ".join(kind.axes) + " (qcar lyapunov at each point; the same sweep as qcar sweep "
                    "lyapunov). Outputs lyapunov_max, its 95% interval ci_low, ci_high, and escaped (1 when the "
                    "trajectory escaped: no exponent).",
        epilog=sweep_command._EPILOG)
    g = p.add_argument_group("grid")
    g.add_argument("--x", nargs=4, required=True, default=argparse.SUPPRESS, metavar=("NAME", "LO", "HI", "N"),
                   help=f"column parameter, N points from LO to HI; NAME one of {', '.join(kind.axes)}")
    g.add_argument("--y", nargs=4, required=True, default=argparse.SUPPRESS, metavar=("NAME", "LO", "HI", "N"),
                   help="row parameter, as --x")
    g.add_argument("--tile", type=integer, default=kind.default_tile,
                   help="tile side in grid points (tiles are TILE x TILE blocks)")
    fixed = p.add_argument_group("fixed parameters (a swept one may not be given)")
    for param in kind.params:
        sweep_command._add_param(fixed, param)
    r = p.add_argument_group("run")
    r.add_argument("--out", required=True, default=argparse.SUPPRESS, metavar="DIR",
                   help="output directory: manifest.json, tiles/, result.json (created if needed)")
    r.add_argument("--scheduler", default=None, metavar="|".join(SCHEDULERS) + "|ADDRESS",
                   help="serial, threads, local, or a dask.distributed address tcp://host:port "
                        "(default: local when Dask is installed, else serial)")
    r.add_argument("--workers", type=integer, default=argparse.SUPPRESS,
                   help="worker count for threads/local (default: the CPU count)")
    r.add_argument("--png", metavar="FILE", default=argparse.SUPPRESS, help="also draw a heat map of the exponent")
    r.add_argument("--csv", metavar="FILE", default=argparse.SUPPRESS,
                   help="also write the values as CSV, one row per grid point (x, y, every output)")
    r.add_argument("--force", action="store_true",
                   help="write into an existing DIR that holds other files but no sweep manifest")
    r.add_argument("--quiet", action="store_true", help="no progress on stderr")
    r.add_argument("--json", action="store_true",
                   help='print {"x": [...], "y": [...], "values": [[...]], ...} on stdout')
    add_limit_options(p)
    p.set_defaults(func=sweep_command.run, kind="lyapunov")
