"""``qcar lyapunov-map``: the largest Lyapunov exponent over two parameters, through the sweep package.

The same sweep as ``qcar sweep lyapunov`` (kind ``lyapunov`` of ``qcar.sweep.kinds``): tiled, resumable,
on Dask's schedulers or a dask.distributed cluster; this command is its name in the Lyapunov family.
"""

from __future__ import annotations


from qcar.commands._common import add_limit_options


def register(sub):
    from qcar.commands import sweep as sweep_command
    from qcar.sweep import get_kind

    kind = get_kind("lyapunov")
    p = sub.add_parser(
        "lyapunov-map", help="largest Lyapunov exponent over a grid of two parameters (a sweep: tiled, on Dask)",
        description="The largest Lyapunov exponent of the trajectory from (y1, y2) at every point of a grid of two "
                    "of " + ", ".join(kind.axes) + " (qcar lyapunov at each point; the same sweep as qcar sweep "
                    "lyapunov). Outputs lyapunov_max, its 95% interval ci_low, ci_high, and escaped (1 when the "
                    "trajectory escaped: no exponent).",
        epilog=sweep_command._EPILOG)
    sweep_command.add_sweep_options(p, kind, heat_map_of="the exponent")
    add_limit_options(p)
    p.set_defaults(func=sweep_command.run, kind="lyapunov")
