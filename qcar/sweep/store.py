"""The tile store of a sweep: manifest, tiles written atomically with receipts, resume, assembly.

Layout of the output directory::

    manifest.json               the full parameter set, its digest, the grid, the tile list
    tiles/tile-yRRRR-xCCCC.npy  float64 array (n_outputs, rows, cols) of one tile
    tiles/tile-yRRRR-xCCCC.json rows, cols, output names, manifest digest, sha256 of the .npy
    result.json                 the assembled sweep (written when every tile is done)
    result-<output>.npy         each output as an (len(y), len(x)) array

A tile counts as done only if its ``.json`` (written after its ``.npy``) carries
the manifest's digest and the ``.npy``'s checksum, so neither a killed writer
nor a stale tile from another sweep can enter a result.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from qcar.errors import InputError
from qcar.io import is_leftover, npy_header, read_json, save_npy, writable_dir, write_text
from qcar.sweep.spec import FORMAT, SweepSpec, Tile, get_kind


def _paths(out: Path, tile: Tile) -> tuple[Path, Path]:
    return out / "tiles" / f"{tile.id}.npy", out / "tiles" / f"{tile.id}.json"


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _read_tile(out: Path, tile: Tile, digest: str, n_outputs: int) -> np.ndarray | None:
    """The tile's array if it is complete and belongs to this sweep, else None (and then it is recomputed).

    Everything read back is checked before use: the receipt is a small JSON object, the ``.npy``
    a regular file of exactly the size its shape needs (so nothing huge or endless is read or hashed).
    """
    npy, meta = _paths(out, tile)
    shape = (n_outputs, tile.rows[1] - tile.rows[0], tile.cols[1] - tile.cols[0])
    try:
        info = read_json(meta, "tile receipt", max_bytes=64 << 10)
        if not isinstance(info, dict) or info.get("digest") != digest:
            return None
        got, dtype, _ = npy_header(npy, "tile")
        if got != shape or dtype != np.float64 or info.get("sha256") != _sha256(npy):
            return None
        arr = np.load(npy, allow_pickle=False)
    except (InputError, OSError, ValueError):
        return None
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

    Raises ``InputError`` if it holds a different sweep, so results are never mixed.
    """
    path = Path(out) / "manifest.json"
    if not path.exists():
        return False
    try:
        old = read_json(path, "the sweep manifest")
    except InputError as exc:
        raise InputError(f"{exc}; it is not a readable qcar sweep manifest, so use another --out") from None
    if not isinstance(old, dict) or old.get("format") != FORMAT:
        raise InputError(f"{path} is not a {FORMAT} manifest; use another --out")
    new = spec.parameters()
    if old.get("parameters") != new:
        diff = _differences(old.get("parameters"), new)
        raise InputError(f"{out} already holds a different sweep ({'; '.join(diff[:3])}); "
                         "use another --out, or delete that directory to start afresh")
    return True


def _left_by_qcar(entry: Path) -> bool:
    """An entry a qcar run leaves before its manifest exists: its own temporaries, or an empty ``tiles/``.

    (qcar before issue 25 made ``tiles/`` first, so a run that stopped before its manifest left it empty.)
    """
    if is_leftover(entry.name):
        return True
    if entry.name != "tiles" or entry.is_symlink() or not entry.is_dir():
        return False
    try:
        return all(is_leftover(q.name) for q in entry.iterdir())
    except OSError:
        return False


def open_store(out, spec: SweepSpec, force: bool = False) -> Path:
    """Make ``out`` the directory of ``spec``'s sweep (resumed if it holds this sweep's manifest); its path.

    Called once the sweep is validated and costed, and before any tile is computed. The manifest is
    written (atomically) before ``tiles/`` or any tile, so a directory without a manifest holds nothing
    of a sweep but qcar's own temporaries: another run of the same sweep, started at the same time, or
    again after a refusal, a crash or a full disk, takes it over without ``--force``.

    Raises
    ------
    InputError
        If ``out`` holds a different sweep, or files that are not a sweep's and ``force`` is not given.
    """
    target = Path(out)
    if target.is_dir() and not force:
        try:
            foreign = sorted(q.name for q in target.iterdir() if not _left_by_qcar(q))
        except OSError as exc:
            raise InputError(f"--out {str(target)!r} cannot be read: {exc.strerror}") from None
        # listed before the manifest is looked for: whatever a concurrent run made before the listing
        # (tiles/, tiles) it made after its manifest, which is then found
        if foreign and not (target / "manifest.json").exists():
            raise InputError(f"--out {str(target)!r} already holds files and no sweep manifest "
                             f"({', '.join(foreign[:3])}); choose a new directory, or add --force")
    target = writable_dir(target, "--out")
    if not check_manifest(target, spec):
        write_text(target / "manifest.json", json.dumps(_manifest(spec), indent=1) + "\n")
    writable_dir(target / "tiles", "--out tiles directory")
    return target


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
        if self.spec.model is not None:
            obj["model"] = self.spec.model          # the declaration of a sweep of a declared model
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
    """Read every tile of ``spec`` from ``out`` into a result; ``InputError`` if any is missing."""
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
        raise InputError(f"{out} lacks {len(missing)} of {len(spec.tiles())} tiles (first: {missing[0]}); "
                         "run the same sweep again to complete it")
    return SweepResult(spec, spec.x.values(), spec.y.values(), arrays)
