"""Parameter sweeps over a two-parameter grid, tiled and run serially or with Dask.

A *sweep kind* names a pure point function ``value(params) -> {output: float}``
(the Melnikov threshold F0c of Eq. (14), the rightmost root of the
characteristic equation (9), the safe-basin measures of Section 4), the
parameters it takes with their defaults, and which of them may be swept.
:func:`make_spec` fixes a grid ``x × y`` and the other parameters;
:func:`run_sweep` cuts the grid into tiles, evaluates the missing ones
(serially, with Dask's local scheduler, or on a ``dask.distributed``
cluster) and writes each finished tile atomically into the output directory,
so an interrupted sweep is completed by running it again.

Layout of the output directory::

    manifest.json               the full parameter set, its digest, the grid, the tile list
    tiles/tile-yRRRR-xCCCC.npy  float64 array (n_outputs, rows, cols) of one tile
    tiles/tile-yRRRR-xCCCC.json rows, cols, output names, manifest digest, sha256 of the .npy
    result.json                 the assembled sweep (written when every tile is done)
    result-<output>.npy         each output as an (len(y), len(x)) array

A tile counts as done only if its ``.json`` (written after its ``.npy``) carries
the manifest's digest and the ``.npy``'s checksum, so neither a killed writer
nor a stale tile from another sweep can enter a result.  Every grid point is
evaluated by the same scalar function whatever the scheduler, so the assembled
result is bit-identical between serial and parallel runs.

Dask is imported only when a parallel scheduler is asked for; the ``serial``
scheduler and the rest of qcar never need it.
"""

from __future__ import annotations

import hashlib
import inspect
import json
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from qcar import validation as check
from qcar.io import save_npy, writable_dir, writable_file, write_text

FORMAT = "qcar-sweep/1"
"""Manifest format tag; a manifest with another tag is not resumed."""

INSTALL_HINT = "pip install 'qcar[distributed]'"

SCHEDULERS = ("serial", "threads", "local")
"""Named schedulers; anything else is taken as a ``dask.distributed`` scheduler address."""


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
    type : {"float", "int", "sign", "window", "optional_float"}
        How the command line parses it; ``window`` is four floats.
    check : callable, optional
        ``check(name, value) -> value`` raising ``ValueError`` (one sentence);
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

    def param(self, name: str) -> Param:
        for p in self.params:
            if p.name == name:
                return p
        raise KeyError(name)

    def __post_init__(self):
        names = [p.name for p in self.params]
        if len(set(names)) != len(names):
            raise ValueError(f"sweep kind {self.name} lists a parameter twice")
        for a in self.axes:
            if a not in names or self.param(a).type != "float":
                raise ValueError(f"sweep kind {self.name}: axis {a} must be a float parameter")
        if not self.outputs:
            raise ValueError(f"sweep kind {self.name} must have at least one output")


KINDS: dict[str, SweepKind] = {}
"""The registry of sweep kinds, by name."""


def register_kind(kind: SweepKind, replace: bool = False) -> SweepKind:
    """Add ``kind`` to :data:`KINDS` (``replace`` to overwrite one of the same name)."""
    if kind.name in KINDS and not replace:
        raise ValueError(f"sweep kind {kind.name} is already registered")
    KINDS[kind.name] = kind
    return kind


def unregister_kind(name: str) -> None:
    """Remove a kind from :data:`KINDS` (no error if absent)."""
    KINDS.pop(name, None)


def get_kind(name: str) -> SweepKind:
    """The registered kind ``name``; ``ValueError`` naming the available ones otherwise."""
    try:
        return KINDS[name]
    except KeyError:
        raise ValueError(f"unknown sweep kind {name!r}; available: {', '.join(sorted(KINDS))}") from None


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
    elif p.type == "window":
        vals = [check.finite(f"{label} entry", v) for v in value]
        if len(vals) != 4:
            raise ValueError(f"{label} must be four numbers Y1MIN Y1MAX Y2MIN Y2MAX, got {len(vals)}")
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
        raise ValueError(f"--{which} must be NAME LO HI N") from None
    name = _canonical_name(kind, str(name))
    if name not in kind.axes:
        raise ValueError(f"--{which} {name} cannot be swept in a {kind.name} sweep; "
                         f"choose one of {', '.join(kind.axes)}")
    lo = check.finite(f"--{which} {name} LO", lo)
    hi = check.finite(f"--{which} {name} HI", hi)
    n = check.integer_at_least(f"--{which} {name} N", _as_int(n, f"--{which} {name} N"), 1)
    if n > 1 and not lo < hi:
        raise ValueError(f"--{which} {name} needs LO < HI when N > 1, got LO = {lo:g}, HI = {hi:g}")
    axis = Axis(name, lo, hi, n)
    p = kind.param(name)
    for v in axis.values():
        try:
            _check_value(kind, p, float(v))
        except ValueError as exc:
            raise ValueError(f"--{which} {name} {lo:g} {hi:g} {n} leaves the allowed range: {exc}") from None
    return axis


def _as_int(n, label):
    if isinstance(n, str):
        try:
            return int(n)
        except ValueError:
            raise ValueError(f"{label} must be an integer, got {n!r}") from None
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
    ValueError
        One sentence naming the bad input.
    """
    k = get_kind(kind)
    ax, ay = _axis(k, "x", x), _axis(k, "y", y)
    if ax.name == ay.name:
        raise ValueError(f"--x and --y both sweep {ax.name}; choose two different parameters")
    given = {_canonical_name(k, str(n)): v for n, v in (fixed or {}).items()}
    unknown = sorted(set(given) - {p.name for p in k.params})
    if unknown:
        raise ValueError(f"{k.name} sweep has no parameter {unknown[0]}; "
                         f"its parameters are {', '.join(p.name for p in k.params)}")
    for a in (ax.name, ay.name):
        if a in given:
            raise ValueError(f"{a} is swept, so it cannot also be given a fixed value")
    values = {}
    for p in k.params:
        if p.name in (ax.name, ay.name):
            continue
        values[p.name] = _check_value(k, p, given.get(p.name, p.resolve_default()))
    tile = k.default_tile if tile is None else check.integer_at_least("tile", tile, 1)
    return SweepSpec(k.name, ax, ay, values, tile)


# --------------------------------------------------------------------------- evaluation


def compute_tile(value: Callable, fixed: dict, x_name: str, y_name: str, xs, ys, outputs) -> np.ndarray:
    """Evaluate ``value`` at every point of a tile.

    Returns an array ``(len(outputs), len(ys), len(xs))``; point ``(i, j)`` gets
    ``fixed`` with ``y_name = ys[i]`` and ``x_name = xs[j]``.  A ``ValueError``
    from the point function is re-raised naming the point.
    """
    out = np.empty((len(outputs), len(ys), len(xs)))
    for i, yv in enumerate(ys):
        for j, xv in enumerate(xs):
            params = dict(fixed)
            params[x_name] = float(xv)
            params[y_name] = float(yv)
            try:
                res = value(params)
            except ValueError as exc:
                raise ValueError(f"at {x_name} = {float(xv):g}, {y_name} = {float(yv):g}: {exc}") from None
            missing = [o for o in outputs if o not in res]
            if missing:
                raise KeyError(f"point function returned no {missing[0]!r} at {x_name}={xv}, {y_name}={yv}")
            out[:, i, j] = [float(res[o]) for o in outputs]
    return out


def _tile_task(value, fixed, x_name, y_name, xs, ys, outputs, tile_id):
    """What a worker runs: (tile id, array, seconds).  Module level so it pickles by reference."""
    start = time.perf_counter()
    arr = compute_tile(value, fixed, x_name, y_name, xs, ys, outputs)
    return tile_id, arr, time.perf_counter() - start


# --------------------------------------------------------------------------- files


def _paths(out: Path, tile: Tile) -> tuple[Path, Path]:
    return out / "tiles" / f"{tile.id}.npy", out / "tiles" / f"{tile.id}.json"


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _read_tile(out: Path, tile: Tile, digest: str, n_outputs: int) -> np.ndarray | None:
    """The tile's array if it is complete and belongs to this sweep, else None."""
    npy, meta = _paths(out, tile)
    try:
        info = json.loads(meta.read_text(encoding="utf-8"))
        if info.get("digest") != digest or info.get("sha256") != _sha256(npy):
            return None
        arr = np.load(npy, allow_pickle=False)
    except (OSError, ValueError):
        return None
    shape = (n_outputs, tile.rows[1] - tile.rows[0], tile.cols[1] - tile.cols[0])
    return arr if arr.shape == shape and arr.dtype == np.float64 else None


def _write_tile(out: Path, tile: Tile, digest: str, outputs, arr: np.ndarray, seconds: float) -> None:
    """Write the ``.npy`` then its ``.json`` receipt, each atomically (temp file + rename)."""
    npy, meta = _paths(out, tile)
    save_npy(npy, np.ascontiguousarray(arr, dtype=np.float64))
    info = {"id": tile.id, "rows": list(tile.rows), "cols": list(tile.cols), "outputs": list(outputs),
            "digest": digest, "sha256": _sha256(npy), "seconds": round(seconds, 6)}
    write_text(meta, json.dumps(info, indent=1) + "\n")


def _manifest(spec: SweepSpec) -> dict:
    import qcar

    return {
        "format": FORMAT,
        "digest": spec.digest(),
        "parameters": spec.parameters(),
        "grid": {"x": spec.x.values().tolist(), "y": spec.y.values().tolist()},
        "tiles": [{"id": t.id, "rows": list(t.rows), "cols": list(t.cols)} for t in spec.tiles()],
        "qcar_version": qcar.__version__,
    }


def _differences(old, new, prefix=""):
    """Human list of where two parameter sets differ."""
    if isinstance(old, dict) and isinstance(new, dict):
        out = []
        for key in sorted(set(old) | set(new), key=str):
            sub = f"{prefix}.{key}" if prefix else str(key)
            if key not in old:
                out.append(f"{sub} not set there")
            elif key not in new:
                out.append(f"{sub} not set here")
            else:
                out += _differences(old[key], new[key], sub)
        return out
    return [] if old == new else [f"{prefix or 'parameters'} = {old!r} there but {new!r} here"]


def check_manifest(out: Path, spec: SweepSpec) -> bool:
    """True if ``out`` already holds this sweep's manifest; False if it holds none.

    Raises ``ValueError`` if it holds a different sweep, so results are never mixed.
    """
    path = Path(out) / "manifest.json"
    if not path.exists():
        return False
    try:
        old = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        raise ValueError(f"{path} is not a readable qcar sweep manifest; use another --out") from None
    if not isinstance(old, dict) or old.get("format") != FORMAT:
        raise ValueError(f"{path} is not a {FORMAT} manifest; use another --out")
    new = spec.parameters()
    if old.get("parameters") != new:
        diff = _differences(old.get("parameters"), new)
        raise ValueError(f"{out} already holds a different sweep ({'; '.join(diff[:3])}); "
                         "use another --out, or delete that directory to start afresh")
    return True


# --------------------------------------------------------------------------- results


@dataclass
class SweepResult:
    """An assembled sweep: the axes and one ``(len(y), len(x))`` array per output."""

    spec: SweepSpec
    x: np.ndarray
    y: np.ndarray
    arrays: dict
    computed: int = 0
    skipped: int = 0

    @property
    def values(self) -> np.ndarray:
        """The kind's main output (``outputs[0]``)."""
        return self.arrays[get_kind(self.spec.kind).outputs[0]]

    def to_json(self) -> dict:
        """``{"x": [...], "y": [...], "values": [[...]], <other outputs>: [[...]], ...}`` (NaN → None)."""
        kind = get_kind(self.spec.kind)
        obj = {"kind": kind.name, "x_name": self.spec.x.name, "y_name": self.spec.y.name,
               "value_name": kind.outputs[0],
               "x": _listify(self.x), "y": _listify(self.y), "values": _listify(self.values)}
        for name in kind.outputs[1:]:
            obj[name] = _listify(self.arrays[name])
        obj["fixed"] = dict(sorted(self.spec.fixed.items()))
        obj["tile"] = self.spec.tile
        obj["tiles"] = len(self.spec.tiles())
        obj["computed"] = self.computed
        obj["skipped"] = self.skipped
        return obj


def _listify(arr):
    """Nested lists of floats with NaN and infinities as None (JSON null)."""
    a = np.asarray(arr, dtype=float)
    if a.ndim == 0:
        return float(a) if math.isfinite(a) else None
    return [_listify(v) for v in a]


def assemble(out, spec: SweepSpec) -> SweepResult:
    """Read every tile of ``spec`` from ``out`` into a result; ``ValueError`` if any is missing."""
    out = Path(out)
    kind = get_kind(spec.kind)
    digest = spec.digest()
    arrays = {o: np.full((spec.y.n, spec.x.n), np.nan) for o in kind.outputs}
    missing = []
    for tile in spec.tiles():
        arr = _read_tile(out, tile, digest, len(kind.outputs))
        if arr is None:
            missing.append(tile.id)
            continue
        for k, o in enumerate(kind.outputs):
            arrays[o][tile.rows[0]:tile.rows[1], tile.cols[0]:tile.cols[1]] = arr[k]
    if missing:
        raise ValueError(f"{out} lacks {len(missing)} of {len(spec.tiles())} tiles (first: {missing[0]}); "
                         "run the same sweep again to complete it")
    return SweepResult(spec, spec.x.values(), spec.y.values(), arrays)


def _need_dask(scheduler: str):
    try:
        import dask  # noqa: F401
        if scheduler not in ("threads", "local"):
            import distributed  # noqa: F401
    except ImportError:
        raise ValueError(f"--scheduler {scheduler} needs Dask, which is not installed; install it with "
                         f"{INSTALL_HINT} (or use --scheduler serial)") from None


def _is_address(scheduler: str) -> bool:
    return "://" in scheduler or (":" in scheduler and scheduler.rsplit(":", 1)[1].isdigit())


def check_scheduler(scheduler: str) -> str:
    """``serial``, ``threads``, ``local`` or a dask.distributed address; ``ValueError`` otherwise."""
    scheduler = str(scheduler).strip()
    if scheduler in SCHEDULERS or _is_address(scheduler):
        return scheduler
    raise ValueError(f"--scheduler must be serial, threads, local or a dask.distributed address "
                     f"such as tcp://host:8786, got {scheduler!r}")


def run_sweep(spec: SweepSpec, out, scheduler: str = "local", workers: int | None = None,
              progress: bool = True, png=None) -> SweepResult:
    """Evaluate the missing tiles of ``spec`` into ``out`` and return the assembled result.

    Parameters
    ----------
    spec : SweepSpec
        From :func:`make_spec`.
    out : path
        Output directory (created if needed). If it already holds this sweep's
        manifest, finished tiles are kept and only missing ones are computed;
        if it holds a different sweep, nothing is done (``ValueError``).
    scheduler : str
        ``serial`` (no Dask), ``threads`` or ``local`` (Dask's local threaded or
        multiprocessing scheduler), or the address of a running
        ``dask.distributed`` scheduler (e.g. ``tcp://10.0.0.5:8786``). Results
        travel back to this process, which writes every tile, so workers need no
        access to ``out``.  ``local`` starts its processes with ``spawn``, which
        re-imports the main module: call this under ``if __name__ == "__main__":``
        in a script, or the workers die at start.
    workers : int, optional
        Worker count for ``threads``/``local`` (default: Dask's, the CPU count).
    progress : bool
        A progress bar on stderr.
    png : path, optional
        Also draw the heat map there (checked writable before any work).

    Returns
    -------
    SweepResult
    """
    scheduler = check_scheduler(scheduler)
    if scheduler != "serial":
        _need_dask(scheduler)
    if workers is not None:
        workers = check.integer_at_least("workers", workers, 1)
    if png is not None:
        writable_file(png, "--png")
    out = writable_dir(out, "--out")
    writable_dir(out / "tiles", "--out tiles directory")
    resumed = check_manifest(out, spec)
    kind = get_kind(spec.kind)
    digest = spec.digest()
    if not resumed:
        write_text(out / "manifest.json", json.dumps(_manifest(spec), indent=1) + "\n")
    xs_all, ys_all = spec.x.values(), spec.y.values()
    tiles = spec.tiles()
    todo = [t for t in tiles if _read_tile(out, t, digest, len(kind.outputs)) is None]
    skipped = len(tiles) - len(todo)
    _say(progress, f"sweep {kind.name}: {spec.y.n} {spec.y.name} x {spec.x.n} {spec.x.name} points in "
                   f"{len(tiles)} tiles of up to {spec.tile}x{spec.tile}; {skipped} already done, "
                   f"{len(todo)} to compute ({scheduler}) into {out}")
    by_id = {t.id: t for t in todo}
    args = {t.id: (kind.value, spec.fixed, spec.x.name, spec.y.name,
                   xs_all[t.cols[0]:t.cols[1]], ys_all[t.rows[0]:t.rows[1]], kind.outputs, t.id)
            for t in todo}
    bar = _bar(progress, len(todo), kind.name)

    def done(tile_id, arr, seconds):
        _write_tile(out, by_id[tile_id], digest, kind.outputs, arr, seconds)
        bar.update(1)

    try:
        if not todo:
            pass
        elif scheduler == "serial":
            for t in todo:
                done(*_tile_task(*args[t.id]))
        elif scheduler in ("threads", "local"):
            _run_dask_local(args, scheduler, workers, done)
        else:
            _run_distributed(args, scheduler, digest, done)
    finally:
        bar.close()
    result = assemble(out, spec)
    result.computed, result.skipped = len(todo), skipped
    obj = result.to_json()
    write_text(out / "result.json", json.dumps(obj, indent=1, allow_nan=False) + "\n")
    for name, arr in result.arrays.items():
        save_npy(out / f"result-{name}.npy", arr)
    if png is not None:
        plot(result, png)
    return result


def _run_dask_local(args: dict, scheduler: str, workers, done) -> None:
    import dask
    from dask.callbacks import Callback

    keys = {f"qcar-sweep-{tid}": tid for tid in args}
    finished = []

    def posttask(key, result, dsk, state, worker_id):
        # Called in this (the client) process as each task finishes, so tiles
        # land on disk one by one even though dask.compute returns at the end.
        if key in keys:
            done(*result)
            finished.append(key)

    tasks = [dask.delayed(_tile_task)(*a, dask_key_name=k) for k, a in
             ((k, args[tid]) for k, tid in keys.items())]
    get = "threads" if scheduler == "threads" else "processes"
    kw = {} if workers is None else {"num_workers": workers}
    from concurrent.futures.process import BrokenProcessPool

    try:
        with Callback(posttask=posttask):
            dask.compute(*tasks, scheduler=get, **kw)
    except BrokenProcessPool:
        # The local process pool cannot replace a dead worker; what was
        # written stays valid, so the sweep resumes from there.
        raise ValueError(f"a worker process died during the sweep; the {len(finished)} tiles finished "
                         "are kept, so run the same command again to compute the rest") from None


def _run_distributed(args: dict, address: str, digest: str, done) -> None:
    from distributed import Client, KilledWorker, as_completed

    try:
        client = Client(address, timeout="20s", set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise ValueError(f"cannot reach the dask scheduler at {address}: {exc}") from None
    try:
        ids = list(args)
        keys = [f"qcar-sweep-{digest[:12]}-{t}" for t in ids]
        by_key = dict(zip(keys, ids))
        futures = client.map(_tile_task, *zip(*(args[t] for t in ids)), key=keys, pure=False)
        finished = 0
        try:
            for fut in as_completed(futures, loop=client.loop):
                done(*fut.result())
                fut.release()
                finished += 1
        except KilledWorker as exc:
            # The scheduler retries a tile whose worker died until
            # distributed.scheduler.allowed-failures is exceeded, then gives up.
            tile = by_key.get(getattr(exc, "task", None), "a tile")
            raise ValueError(f"the dask scheduler gave up on {tile} after the workers running it died; "
                             f"the {finished} tiles finished are kept, so run the same command again to "
                             "compute the rest") from None
    finally:
        client.close()


def _say(on: bool, msg: str) -> None:
    if on:
        print(msg, file=sys.stderr)


class _NoBar:
    def update(self, n=1):
        pass

    def close(self):
        pass


def _bar(on: bool, total: int, name: str):
    if not on or total == 0:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, desc=f"sweep {name}", unit="tile", file=sys.stderr)


# --------------------------------------------------------------------------- heat map


def _edges(v: np.ndarray) -> np.ndarray:
    if len(v) == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = (v[1:] + v[:-1]) / 2
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


def plot(result: SweepResult, path, output: str | None = None) -> Path:
    """Heat map of one output (default: the main one) over the sweep grid, saved atomically as PNG."""
    from qcar.figures import new_figure
    from qcar.io import save_figure

    kind = get_kind(result.spec.kind)
    output = output or kind.outputs[0]
    z = np.ma.masked_invalid(result.arrays[output])
    level = kind.levels.get(output)
    fig, ax = new_figure(figsize=(6.4, 4.8))
    try:
        straddles = level is not None and z.count() and z.min() < level < z.max()
        if straddles:
            from matplotlib.colors import TwoSlopeNorm

            style = {"cmap": "RdBu_r", "norm": TwoSlopeNorm(vcenter=level, vmin=z.min(), vmax=z.max())}
        else:
            style = {"cmap": "viridis"}
        mesh = ax.pcolormesh(_edges(result.x), _edges(result.y), z, shading="flat", **style)
        if straddles and min(z.shape) > 1:
            ax.contour(result.x, result.y, z, levels=[level], colors="k", linewidths=1.2)
        fig.colorbar(mesh, ax=ax, label=kind.labels.get(output, output))
        sx, sy = (kind.param(a.name).symbol or a.name for a in (result.spec.x, result.spec.y))
        ax.set_xlabel(sx)
        ax.set_ylabel(sy)
        fixed = ", ".join(f"{kind.param(k).symbol} = {v:+d}" if isinstance(v, int) else
                          f"{kind.param(k).symbol} = {v:.4g}" for k, v in sorted(result.spec.fixed.items())
                          if kind.param(k).symbol and isinstance(v, (int, float)) and not isinstance(v, bool))
        ax.set_title(f"qcar sweep {kind.name}: {kind.labels.get(output, output)} over ({sx}, {sy})\n{fixed}",
                     fontsize=10)
        return save_figure(fig, path)
    finally:
        import matplotlib.pyplot as plt

        plt.close(fig)


# --------------------------------------------------------------------------- the real kinds


def _paper(key: str):
    def default():
        from qcar.parameters import paper_dimensionless

        return paper_dimensionless()[key]
    return default


def _signature_default(module: str, func: str, arg: str):
    """The default of ``module.func``'s argument ``arg`` (so a sweep matches the single command)."""
    def default():
        import importlib

        try:
            fn = getattr(importlib.import_module(module), func)
        except (ImportError, AttributeError):
            raise ValueError(f"{module}.{func} is not available in this qcar; "
                             f"give --{arg} explicitly or update qcar") from None
        d = inspect.signature(fn).parameters[arg].default
        if d is inspect.Parameter.empty:
            raise ValueError(f"{module}.{func} has no default for {arg}; give --{arg}")
        return list(d) if isinstance(d, tuple) else d
    return default


def _nonzero(name, v):
    if v == 0:
        raise ValueError(f"{name} must be nonzero (γ = β/α and 1/α enter Eq. (14)), got 0")
    return v


def _basin_grid(name, v):
    """N >= 8, and large enough for the default scales of ``basin_measures`` (tried on an empty set)."""
    n = check.integer_at_least(name, v, 8)
    from qcar.basins import basin_measures

    try:
        basin_measures(np.zeros((n, n), dtype=bool))
    except ValueError as exc:
        raise ValueError(f"{name} = {n} is too small for the basin measures ({exc})") from None
    return n


def _lam_negative(name, v):
    return check.negative(name, v, " (the heteroclinic cycle of Section 4 needs λ < 0)")


def _model_params(*, lam_check=None, alpha_check=None):
    return (
        Param("lam", _paper("lam"), "cubic stiffness λ = k2/k1 (default: the paper's)", check=lam_check,
              symbol=r"$\lambda$"),
        Param("alpha", _paper("alpha"), "linear damping α (default: the paper's)", check=alpha_check,
              symbol=r"$\alpha$"),
        Param("beta", _paper("beta"), "cubic damping β (default: the paper's)", symbol=r"$\beta$"),
    )


_GAINS = (
    Param("b1", 0.0, "delayed displacement gain b1", symbol="$b_1$"),
    Param("b2", 0.0, "delayed velocity gain b2", symbol="$b_2$"),
)
_TAU = Param("tau", 0.0, "delay τ (>= 0)", check=check.nonnegative, symbol=r"$\tau$")
_OMEGA = Param("Omega", 0.8, "forcing frequency Ω (> 0)", check=check.positive, symbol=r"$\Omega$")
_SIGN = Param("feedback_sign", 1, "sign of U = ±(b1 y(t−τ) + b2 ẏ(t−τ)); +1 as printed in Eq. (5)",
              type="sign", symbol="$s_{fb}$")


def _scalar(v) -> float:
    """A measure as a float: basin_measures may give a float or a dict with a "value" key."""
    if isinstance(v, dict):
        v = v.get("value")
    return float("nan") if v is None else float(v)


def melnikov_value(p: dict) -> dict:
    """F0c, the Melnikov threshold of Eq. (14), at one point (``qcar.melnikov.critical_forcing``)."""
    from qcar.melnikov import critical_forcing

    f0c = critical_forcing(p["tau"], p["b1"], p["b2"], p["Omega"], lam=p["lam"], alpha=p["alpha"],
                           beta=p["beta"], feedback_sign=p["feedback_sign"])
    return {"F0c": float(f0c)}


def stability_value(p: dict) -> dict:
    """The rightmost characteristic root of Eq. (9) at one point (``qcar.stability.rightmost_roots``).

    Asks for ``count=1`` (the rightmost root, or pair): that is all the sweep
    reports, and asking for more would make the convergence of roots far to the
    left a condition (with the default count = 6 the root finder gives up at
    b1 = 4.4e-16, b2 = 0, τ = 0.4, a point ``linspace(-2.4, 2.1, 46)`` produces).
    """
    from qcar.stability import rightmost_roots

    res = rightmost_roots(p["b1"], p["b2"], p["tau"], alpha=p["alpha"], feedback_sign=p["feedback_sign"],
                          count=1)
    mu = complex(np.asarray(res.roots)[0])
    return {"rightmost_real": mu.real, "rightmost_frequency": abs(mu.imag)}


def basin_value(p: dict) -> dict:
    """Safe-basin fraction and dimensions of Section 4 at one point (``qcar.basins``)."""
    from qcar.basins import basin_measures, safe_basin
    from qcar.parameters import ModelParameters

    model = ModelParameters(lam=p["lam"], alpha=p["alpha"], beta=p["beta"], b1=p["b1"], b2=p["b2"],
                            tau=p["tau"], F0=p["F0"], Omega=p["Omega"], feedback_sign=p["feedback_sign"])
    window = None if p["window"] is None else tuple(p["window"])
    res = safe_basin(model, grid=p["grid"], window=window, periods=p["periods"], escape=p["escape"],
                     progress=False, step=p["step"])
    m = basin_measures(res.safe, window=getattr(res, "window", window))
    return {k: _scalar(m.get(k)) for k in
            ("safe_fraction", "dimension_safe_set", "dimension_boundary", "uncertainty_exponent")}


register_kind(SweepKind(
    name="melnikov",
    summary="Melnikov threshold F0c (Eq. (14)) over two of τ, Ω, b1, b2, λ, α, β",
    params=(_TAU, _OMEGA) + _GAINS + _model_params(lam_check=_lam_negative, alpha_check=_nonzero) + (_SIGN,),
    axes=("tau", "Omega", "b1", "b2", "lam", "alpha", "beta"),
    outputs=("F0c",),
    value=melnikov_value,
    default_tile=16,
    labels={"F0c": "$F_{0c}$ (Eq. (14))"},
))

register_kind(SweepKind(
    name="stability",
    summary="rightmost characteristic root (Eq. (9)) over two of b1, b2, τ, α",
    params=_GAINS + (_TAU, Param("alpha", _paper("alpha"), "linear damping α (default: the paper's)",
                                 symbol=r"$\alpha$"), _SIGN),
    axes=("b1", "b2", "tau", "alpha"),
    outputs=("rightmost_real", "rightmost_frequency"),
    value=stability_value,
    default_tile=8,
    labels={"rightmost_real": r"max Re $\mu$ (Eq. (9))", "rightmost_frequency": r"|Im $\mu$| of the rightmost root"},
    levels={"rightmost_real": 0.0},
))

register_kind(SweepKind(
    name="basin",
    summary="safe-basin fraction and fractal dimensions (Section 4) over two of τ, F0, b1, b2, Ω",
    params=(_TAU, Param("F0", 0.0, "forcing amplitude F0 (as in qcar basin; Figs. 7-12 use 0.2624-0.66)",
                        symbol="$F_0$"),
            _OMEGA) + _GAINS + _model_params() + (
        _SIGN,
        Param("grid", _signature_default("qcar.basins", "safe_basin", "grid"),
              "initial conditions per side of each basin (default: qcar basin's)", type="int",
              check=_basin_grid),
        Param("window", _signature_default("qcar.basins", "safe_basin", "window"),
              "initial-condition window Y1MIN Y1MAX Y2MIN Y2MAX (default: qcar basin's)", type="window"),
        Param("periods", _signature_default("qcar.basins", "safe_basin", "periods"),
              "forcing periods 2π/Ω integrated per initial condition (default: qcar basin's)",
              check=check.positive),
        Param("escape", _signature_default("qcar.basins", "safe_basin", "escape"),
              "escape radius on |y1| (default: qcar basin's rule, none = that rule)", type="optional_float",
              check=check.positive),
        Param("step", _signature_default("qcar.basins", "safe_basin", "step"),
              "RK4 step (default: qcar basin's, none = qcar.dde's)", type="optional_float", check=check.positive),
    ),
    axes=("tau", "F0", "b1", "b2", "Omega"),
    outputs=("safe_fraction", "dimension_safe_set", "dimension_boundary", "uncertainty_exponent"),
    value=basin_value,
    default_tile=1,
    labels={"safe_fraction": "safe-basin fraction", "dimension_safe_set": "box dimension of the safe set",
            "dimension_boundary": "box dimension of the basin boundary",
            "uncertainty_exponent": "uncertainty exponent"},
))
