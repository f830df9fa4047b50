"""Sweep kinds and grids: what a sweep evaluates, over which two parameters, at which fixed values.

A *sweep kind* names a pure point function ``value(params) -> {output: float}``
(the Melnikov threshold F0c, the rightmost characteristic root, the safe-basin
measures; see ``qcar.sweep.kinds``), the parameters it takes with their
defaults, and which of them may be swept.  :func:`make_spec` fixes a grid
``x × y`` and the other parameters, validated before any work.
"""

from __future__ import annotations

import hashlib
import json
import sys
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from qcar import limits
from qcar import validation as check
from qcar.errors import InputError

FORMAT = "qcar-sweep/1"
"""Manifest format tag; a manifest with another tag is not resumed."""


# --------------------------------------------------------------------------- kinds


@dataclass(frozen=True)
class Param:
    """One parameter of a sweep kind.

    Parameters
    ----------
    name : str
        Key in the point function's ``params`` dict.
    default : object or callable
        The default value, or a zero-argument callable giving it (resolved when
        a sweep is specified, so e.g. an evaluator's own signature default can
        be recorded in the manifest).
    help : str
        One line for ``--help``.
    type : {"float", "int", "sign", "window", "optional_float", "text", "coefs"}
        How the command line parses it; ``window`` is four floats.  ``text`` (a string) and ``coefs`` (a dict
        of names to finite numbers) are not command-line options of their own (the command fills them, e.g. from
        ``--model FILE``); at their default (None, {}) they are left out of the fixed parameters, so the
        manifests of sweeps that do not use them are what they were.
    check : callable, optional
        ``check(name, value) -> value`` raising ``InputError`` (one sentence);
        applied to the fixed value and to every value of a swept axis.
    symbol : str
        Axis label (matplotlib mathtext) for heat maps.
    """

    name: str
    default: Any
    help: str
    type: str = "float"
    check: Callable | None = None
    symbol: str = ""

    def resolve_default(self):
        return self.default() if callable(self.default) else self.default


@dataclass(frozen=True)
class SweepKind:
    """A registered kind of sweep.

    Parameters
    ----------
    name : str
        Name on the command line (``qcar sweep NAME``).
    summary : str
        One line for ``--help``.
    params : tuple of Param
        Every parameter the point function reads, with defaults.
    axes : tuple of str
        The parameters that may be swept (``--x``/``--y``); each must be a float ``Param``.
    outputs : tuple of str
        Keys of the point function's result; ``outputs[0]`` is the sweep's ``values``.
    value : callable
        ``value(params: dict) -> dict`` of floats, pure and picklable (module
        level), evaluated once per grid point.
    default_tile : int
        Default tile side in grid points (tiles are ``tile × tile`` blocks).
    labels : dict
        Colour-bar label (mathtext) per output.
    cost : callable, optional
        ``cost(values: dict) -> (bytes, minutes)`` of one grid point (``values``: every parameter,
        swept ones at a corner of the grid); the sweep is costed at its dearest corner before any work.
    check : callable, optional
        ``check(values: dict) -> None`` raising ``InputError`` where the parameters, each allowed on its
        own, do not make a point the point function accepts (a transient longer than the run); called at
        every corner of the grid before any work, so a sweep is not refused at its first tile.
    levels : dict
        Outputs whose value has a meaningful level (e.g. 0 for the real part of
        the rightmost root: the stability boundary), drawn with a diverging
        colour map centred there and that level as a contour.
    """

    name: str
    summary: str
    params: tuple
    axes: tuple
    outputs: tuple
    value: Callable
    default_tile: int = 8
    labels: dict = field(default_factory=dict)
    levels: dict = field(default_factory=dict)
    cost: Callable | None = None
    check: Callable | None = None

    def param(self, name: str) -> Param:
        for p in self.params:
            if p.name == name:
                return p
        raise KeyError(name)

    def __post_init__(self):
        names = [p.name for p in self.params]
        if len(set(names)) != len(names):
            raise InputError(f"sweep kind {self.name} lists a parameter twice")
        for a in self.axes:
            if a not in names or self.param(a).type != "float":
                raise InputError(f"sweep kind {self.name}: axis {a} must be a float parameter")
        if not self.outputs:
            raise InputError(f"sweep kind {self.name} must have at least one output")


KINDS: dict[str, SweepKind] = {}
"""The registry of sweep kinds, by name."""


def register_kind(kind: SweepKind, replace: bool = False) -> SweepKind:
    """Add ``kind`` to :data:`KINDS` (``replace`` to overwrite one of the same name)."""
    if kind.name in KINDS and not replace:
        raise InputError(f"sweep kind {kind.name} is already registered")
    KINDS[kind.name] = kind
    return kind


def unregister_kind(name: str) -> None:
    """Remove a kind from :data:`KINDS` (no error if absent)."""
    KINDS.pop(name, None)


def get_kind(name: str) -> SweepKind:
    """The registered kind ``name``; ``InputError`` naming the available ones otherwise."""
    try:
        return KINDS[name]
    except KeyError:
        raise InputError(f"unknown sweep kind {name!r}; available: {', '.join(sorted(KINDS))}") from None


# --------------------------------------------------------------------------- grid


@dataclass(frozen=True)
class Axis:
    """One swept parameter: ``n`` points ``numpy.linspace(lo, hi, n)`` (just ``lo`` if n = 1)."""

    name: str
    lo: float
    hi: float
    n: int

    def values(self) -> np.ndarray:
        return np.linspace(self.lo, self.hi, self.n)

    def as_dict(self) -> dict:
        return {"name": self.name, "lo": self.lo, "hi": self.hi, "n": self.n}


@dataclass(frozen=True)
class Tile:
    """A block ``rows[0]:rows[1]`` (y) × ``cols[0]:cols[1]`` (x) of the grid."""

    id: str
    rows: tuple
    cols: tuple


@dataclass(frozen=True)
class SweepSpec:
    """A fully specified sweep: kind, the two axes, every fixed parameter, the tile side."""

    kind: str
    x: Axis
    y: Axis
    fixed: dict
    tile: int

    def parameters(self) -> dict:
        """The parameter set recorded in (and compared against) the manifest."""
        return {
            "kind": self.kind,
            "x": self.x.as_dict(),
            "y": self.y.as_dict(),
            "fixed": dict(sorted(self.fixed.items())),
            "tile": self.tile,
            "outputs": list(get_kind(self.kind).outputs),
        }

    def digest(self) -> str:
        """sha256 of the canonical JSON of :meth:`parameters` (floats round-trip exactly)."""
        text = json.dumps(self.parameters(), sort_keys=True, separators=(",", ":"), allow_nan=False)
        return hashlib.sha256(f"{FORMAT}\n{text}".encode()).hexdigest()

    def tiles(self) -> list[Tile]:
        out = []
        for ty, r0 in enumerate(range(0, self.y.n, self.tile)):
            for tx, c0 in enumerate(range(0, self.x.n, self.tile)):
                out.append(Tile(f"tile-y{ty:04d}-x{tx:04d}",
                                (r0, min(r0 + self.tile, self.y.n)),
                                (c0, min(c0 + self.tile, self.x.n))))
        return out


def _check_value(kind: SweepKind, p: Param, value):
    """Parse/validate one parameter value according to its type and check."""
    label = p.name
    if value is None and p.type in ("int", "window", "optional_float"):
        return None  # the evaluator's own default, when its signature says None
    if p.type == "float":
        value = check.finite(label, value)
    elif p.type == "optional_float":
        value = check.finite(label, value)
    elif p.type == "int":
        value = check.integer_at_least(label, value, -sys.maxsize)
    elif p.type == "sign":
        value = check.sign(label, value)
    elif p.type == "text":
        if value is not None and not isinstance(value, str):
            raise InputError(f"{label} must be text, got {type(value).__name__}")
    elif p.type == "coefs":
        if not isinstance(value, dict) or not all(isinstance(n, str) for n in value):
            raise InputError(f"{label} must map coefficient names to numbers")
        value = {n: check.finite(f"{label} {n}", v) for n, v in sorted(value.items())}
    elif p.type == "window":
        vals = [check.finite(f"{label} entry", v) for v in value]
        if len(vals) != 4:
            raise InputError(f"{label} must be four numbers Y1MIN Y1MAX Y2MIN Y2MAX, got {len(vals)}")
        check.interval(f"{label} y1 range", vals[0], vals[1])
        check.interval(f"{label} y2 range", vals[2], vals[3])
        value = vals
    else:  # a kind defined with an unknown type is a programming error
        raise TypeError(f"parameter {label} of sweep kind {kind.name} has unknown type {p.type!r}")
    if p.check is not None:
        value = p.check(label, value)
    return value


def _axis(kind: SweepKind, which: str, spec) -> Axis:
    if isinstance(spec, Axis):
        spec = (spec.name, spec.lo, spec.hi, spec.n)
    try:
        name, lo, hi, n = spec
    except (TypeError, ValueError):
        raise InputError(f"--{which} must be NAME LO HI N") from None
    name = _canonical_name(kind, str(name))
    if name not in kind.axes:
        raise InputError(f"--{which} {name} cannot be swept in a {kind.name} sweep; "
                         f"choose one of {', '.join(kind.axes)}")
    lo = check.finite(f"--{which} {name} LO", lo)
    hi = check.finite(f"--{which} {name} HI", hi)
    n = check.integer_at_least(f"--{which} {name} N", _as_int(n, f"--{which} {name} N"), 1)
    if n > 1 and not lo < hi:
        raise InputError(f"--{which} {name} needs LO < HI when N > 1, got LO = {lo:g}, HI = {hi:g}")
    limits.grid_points(f"--{which} {name} {lo:g} {hi:g} {n}", n)   # before any array of n values is built
    axis = Axis(name, lo, hi, n)
    p = kind.param(name)
    for v in axis.values():
        try:
            _check_value(kind, p, float(v))
        except ValueError as exc:
            raise InputError(f"--{which} {name} {lo:g} {hi:g} {n} leaves the allowed range: {exc}") from None
    return axis


def _as_int(n, label):
    if isinstance(n, str):
        try:
            return int(n)
        except ValueError:
            raise InputError(f"{label} must be an integer, got {n!r}") from None
    return n


def _canonical_name(kind: SweepKind, name: str) -> str:
    """Accept parameter names case-insensitively (``omega`` → ``Omega``, ``f0`` → ``F0``)."""
    names = {p.name.lower(): p.name for p in kind.params}
    return names.get(name.lower(), name)


def make_spec(kind: str, x, y, fixed: dict | None = None, tile: int | None = None) -> SweepSpec:
    """Validate a sweep before any work.

    Parameters
    ----------
    kind : str
        A registered kind (``melnikov``, ``stability``, ``basin``, …).
    x, y : (name, lo, hi, n) or Axis
        The swept parameters; ``values[i][j]`` of the result is at ``y[i], x[j]``.
        ``n >= 1``; ``lo < hi`` when ``n > 1``; every grid value must be allowed
        for that parameter (e.g. τ >= 0).
    fixed : dict, optional
        Values of the other parameters; missing ones take the kind's defaults.
        A swept parameter may not also be fixed.
    tile : int, optional
        Tile side in grid points (default: the kind's ``default_tile``).

    Returns
    -------
    SweepSpec

    Raises
    ------
    InputError
        One sentence naming the bad input.
    """
    k = get_kind(kind)
    ax, ay = _axis(k, "x", x), _axis(k, "y", y)
    if ax.name == ay.name:
        raise InputError(f"--x and --y both sweep {ax.name}; choose two different parameters")
    given = {_canonical_name(k, str(n)): v for n, v in (fixed or {}).items()}
    unknown = sorted(set(given) - {p.name for p in k.params})
    if unknown:
        raise InputError(f"{k.name} sweep has no parameter {unknown[0]}; "
                         f"its parameters are {', '.join(p.name for p in k.params)}")
    for a in (ax.name, ay.name):
        if a in given:
            raise InputError(f"{a} is swept, so it cannot also be given a fixed value")
    values = {}
    for p in k.params:
        if p.name in (ax.name, ay.name):
            continue
        if p.type in ("text", "coefs") and given.get(p.name) in (None, {}):
            continue                        # unused: not in the manifest (a point function reads it with .get)
        values[p.name] = _check_value(k, p, given.get(p.name, p.resolve_default()))
    tile = k.default_tile if tile is None else check.integer_at_least("tile", tile, 1)
    points = ax.n * ay.n
    limits.grid_points(f"a {ay.n} x {ax.n} sweep", points)
    corners = [dict(values, **{ax.name: xv, ay.name: yv}) for xv in (ax.lo, ax.hi) for yv in (ay.lo, ay.hi)]
    if k.check is not None:
        for c in corners:
            k.check(c)
    if k.cost is not None:
        costs = [k.cost(c) for c in corners]
        limits.check(f"a {ay.n} x {ax.n} {k.name} sweep", nbytes=max(c[0] for c in costs),
                     minutes=points * max(c[1] for c in costs))
    return SweepSpec(k.name, ax, ay, values, tile)
