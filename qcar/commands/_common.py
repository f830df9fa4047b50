"""Helpers shared by the subcommands: typed options, JSON output, output paths."""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np


def finite_float(text: str) -> float:
    """argparse type: a finite real number."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return x


def sign_type(text: str) -> int:
    """argparse type: +1 or -1."""
    x = finite_float(text)
    if x not in (1.0, -1.0):
        raise argparse.ArgumentTypeError(f"expected +1 or -1, got {text!r}")
    return int(x)


def add_model_options(parser: argparse.ArgumentParser, *, gains=True, forcing=True, delay=True):
    """The coefficients of Eq. (5) as options; λ, α, β default to the paper's values."""
    from qcar.parameters import paper_dimensionless

    paper = paper_dimensionless()
    g = parser.add_argument_group("model (Eq. (5); defaults: the paper's vehicle)")
    g.add_argument("--lam", type=finite_float, default=paper["lam"], help="cubic stiffness λ = k2/k1")
    g.add_argument("--alpha", type=finite_float, default=paper["alpha"], help="linear damping α")
    g.add_argument("--beta", type=finite_float, default=paper["beta"], help="cubic damping β")
    if gains:
        g.add_argument("--b1", type=finite_float, default=0.0, help="delayed displacement gain b1")
        g.add_argument("--b2", type=finite_float, default=0.0, help="delayed velocity gain b2")
        g.add_argument("--feedback-sign", type=sign_type, default=1,
                       help="sign of U = ±(b1 y(t−τ) + b2 ẏ(t−τ)); +1 as printed in Eq. (5)")
    if delay:
        g.add_argument("--tau", type=finite_float, default=0.0, help="delay τ (>= 0)")
    if forcing:
        g.add_argument("--F0", type=finite_float, default=0.0, help="forcing amplitude F0")
        g.add_argument("--omega", type=finite_float, default=0.8, help="forcing frequency Ω (> 0)")
    return g


def model_from_args(args):
    """A validated ``ModelParameters`` from the options of ``add_model_options``."""
    from qcar.parameters import ModelParameters

    kw = {k: getattr(args, k) for k in ("lam", "alpha", "beta", "b1", "b2", "tau", "F0")
          if hasattr(args, k)}
    if hasattr(args, "omega"):
        kw["Omega"] = args.omega
    if hasattr(args, "feedback_sign"):
        kw["feedback_sign"] = args.feedback_sign
    return ModelParameters(**kw)


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        x = float(obj)
        return x if math.isfinite(x) else None
    return obj


def print_json(obj) -> None:
    """Exactly one JSON object on stdout (NaN/inf become null)."""
    sys.stdout.write(json.dumps(_jsonable(obj), indent=2, ensure_ascii=False) + "\n")
    sys.stdout.flush()


def needs_subcommand(args) -> int:
    """``func`` of a command whose sub-command is missing: its help on stderr, exit 2.

    Register with ``parser.set_defaults(func=needs_subcommand, _parser=parser)``.
    """
    args._parser.print_help(sys.stderr)
    return 2


def info(message: str) -> None:
    """A human message on stderr."""
    print(message, file=sys.stderr)
