"""Writing outputs all-or-nothing: check the target first, write to a temporary file, rename."""

from __future__ import annotations

import contextlib
import errno
import os
import tempfile
from pathlib import Path

from qcar.errors import InputError


NAME_MAX = 255
"""Longest file name (bytes) the common Linux file systems take."""

PATH_MAX = 4096
"""Longest path (bytes) Linux takes."""

TMP_MARK = ".qcar-tmp-"
"""Infix of qcar's own temporary files: ``.<name>.qcar-tmp-<pid>-<random><suffix>``."""

OUT_MARK = ".qcar-out"
"""The file qcar leaves in an output directory it writes into (so a later run may write there again)."""


def _probe(directory: Path, name: str, target: str) -> None:
    """Create and remove a file in ``directory``: the only test of writability that file systems answer truly."""
    try:
        fd, tmp = tempfile.mkstemp(dir=directory, prefix=f".qcar-probe-{os.getpid()}-")
    except OSError as exc:
        raise InputError(f"{name} {target!r} cannot be written: {exc.strerror.lower()} in "
                         f"directory {str(directory)!r}") from None
    os.close(fd)
    os.unlink(tmp)


def _check_name(p: Path, name: str) -> None:
    text = str(p)
    if not text.strip():
        raise InputError(f"{name} must name a file, got an empty string")
    if "\x00" in text:
        raise InputError(f"{name} must not contain a NUL character")
    # every component, not just the last: a long directory name fails stat() with ENAMETOOLONG as surely
    longest = max(p.parts, key=lambda part: len(os.fsencode(part)), default="")
    if len(os.fsencode(longest)) > NAME_MAX:
        what = "name" if longest == p.name else "directory name"
        raise InputError(f"{name}: the {what} {longest[:20]}… is {len(os.fsencode(longest))} bytes long, more "
                         f"than the {NAME_MAX} a file system takes")
    if len(os.fsencode(text)) > PATH_MAX:
        raise InputError(f"{name}: the path is longer than {PATH_MAX} bytes")


def check_path(path, name: str) -> Path:
    """``path`` as a Path, refused before any look-up if no file system takes it.

    Empty, holding a NUL, a component longer than ``NAME_MAX`` bytes, or the whole longer than
    ``PATH_MAX``: each one sentence naming the option ``name``, where ``stat()`` would raise.
    """
    if path is None:
        raise InputError(f"{name} must name a file")
    if not str(path).strip():          # Path("") is ".", the working directory: refuse the text itself
        raise InputError(f"{name} must name a file, got an empty string")
    p = Path(path)
    _check_name(p, name)
    return p


def _looks(p: Path, name: str, test) -> bool:
    """``test(p)`` (``Path.is_file``, ``is_dir``, ``exists``), its OSError (a name the file system will not take,
    a directory that may not be searched) one sentence naming the option instead of a traceback."""
    try:
        return test(p)
    except OSError as exc:
        raise InputError(f"{name} {str(p)!r} cannot be looked up: {(exc.strerror or str(exc)).lower()}") from None


def in_sweep_directory(p: Path) -> bool:
    """Whether ``p`` lies in (or is) a directory a qcar sweep owns (recognised by its manifest)."""
    for d in (p, *p.parents):
        m = d / "manifest.json"
        try:
            if m.is_file() and m.stat().st_size < (1 << 24) and '"qcar-sweep/' in m.read_text("utf-8")[:400]:
                return True
        except (OSError, UnicodeDecodeError):
            continue
    return False


def writable_file(path, name: str = "output path") -> Path:
    """Check that ``path`` can be written before any work starts.

    Raises
    ------
    InputError
        If the name is empty or too long, the path is a directory or another
        non-regular file, the parent directory does not exist or cannot be
        written (tested by creating a file there, so a read-only or virtual file
        system is found out), or the file belongs to a qcar sweep directory.
    """
    p = check_path(path, name)
    parent = p.parent if str(p.parent) else Path(".")
    if _looks(p, name, Path.is_dir):
        raise InputError(f"{name} {str(p)!r} is a directory, not a file")
    if _looks(p, name, Path.exists) and not _looks(p, name, Path.is_file):
        raise InputError(f"{name} {str(p)!r} exists and is not a regular file")
    if not _looks(parent, name, Path.is_dir):
        raise InputError(f"{name} {str(p)!r} cannot be written: directory {str(parent)!r} does not exist")
    if in_sweep_directory(parent.resolve()):
        raise InputError(f"{name} {str(p)!r} lies in a qcar sweep directory (it has a sweep manifest); "
                         "write it elsewhere so the sweep can still resume")
    _probe(parent, name, str(p))
    return p


def _acceptable_dir(path, name: str, owned: bool, force: bool) -> Path:
    """The refusals of :func:`writable_dir` and :func:`checked_dir`, before either creates anything: no name, a
    file in the way, a directory of someone else's files (unless ``force``), a sweep directory."""
    if path is None:
        raise InputError(f"{name} must name a directory")
    p = Path(path)
    _check_name(p, name)
    if _looks(p, name, Path.exists) and not _looks(p, name, Path.is_dir):
        raise InputError(f"{name} {str(p)!r} exists and is not a directory")
    if owned and _looks(p, name, Path.is_dir) and not force and not _looks(p / OUT_MARK, name, Path.is_file):
        try:
            foreign = sorted(q.name for q in p.iterdir() if not is_leftover(q.name))[:3]
        except OSError as exc:
            raise InputError(f"{name} {str(p)!r} cannot be read: {exc.strerror}") from None
        if foreign:
            raise InputError(f"{name} {str(p)!r} already holds files qcar did not write ({', '.join(foreign)}); "
                             "choose an empty or new directory, or add --force to write there anyway")
    if owned and in_sweep_directory(p.resolve()):
        raise InputError(f"{name} {str(p)!r} is a qcar sweep directory; choose another one")
    return p


def writable_dir(path, name: str = "output directory", *, owned: bool = False, force: bool = False) -> Path:
    """Create ``path`` (and parents) if needed and check it can be written.

    Parameters
    ----------
    owned : bool
        The command will write many files of its own there (a report, figures):
        an existing directory that holds files qcar did not write (no ``OUT_MARK``
        file) is refused unless ``force``, so no user file is overwritten unasked.
        The mark is left in the directory.
    force : bool
        Write into a directory with foreign files anyway.
    """
    p = _acceptable_dir(path, name, owned, force)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{name} {str(p)!r} cannot be created: {exc.strerror}") from None
    _probe(p, name, str(p))
    if owned and not (p / OUT_MARK).is_file():
        write_text(p / OUT_MARK, "This directory holds output written by qcar; qcar may write here again.\n")
    return p


def _remove_stale_temporaries(directory: Path, target_name: str) -> None:
    """Remove qcar's own temporary files for ``target_name`` left by processes that no longer run (SIGKILL)."""
    prefix = f".{target_name}{TMP_MARK}"
    try:
        names = [n for n in os.listdir(directory) if n.startswith(prefix)]
    except OSError:
        return
    for n in names:
        pid_text = n[len(prefix):].split("-", 1)[0]
        if not pid_text.isdigit() or int(pid_text) == os.getpid():
            continue
        try:
            os.kill(int(pid_text), 0)
            continue                      # its writer still runs
        except ProcessLookupError:
            pass
        except PermissionError:          # another user's live process
            continue
        with contextlib.suppress(OSError):
            os.unlink(directory / n)


FULL_DISK = frozenset(getattr(errno, e) for e in ("ENOSPC", "EDQUOT", "EFBIG") if hasattr(errno, e))
"""The errors of a write that does not fit (no space, quota used up, file too large): the user's situation."""


def _refuse_if_full(exc: OSError, p: Path) -> None:
    """A write that hit a full disk or quota as one sentence naming the target (the temporary is gone by now)."""
    if exc.errno in FULL_DISK:
        raise InputError(f"cannot write {str(p)!r}: {(exc.strerror or os.strerror(exc.errno)).lower()}; "
                         "free some space (or write elsewhere) and run again") from None


@contextlib.contextmanager
def atomic_path(path, suffix=None):
    """Yield a temporary path beside ``path``; rename it onto ``path`` on success.

    On an exception the temporary file is removed and ``path`` is untouched; a write that found
    the disk or the quota full is then an ``InputError`` naming ``path`` (``FULL_DISK``).
    Temporaries of earlier writes to the same path whose process was killed
    are removed first.
    """
    p = Path(path)
    directory = p.parent if str(p.parent) else Path(".")
    _remove_stale_temporaries(directory, p.name)
    try:
        fd, tmp = tempfile.mkstemp(dir=directory, prefix=f".{p.name}{TMP_MARK}{os.getpid()}-",
                                   suffix=suffix if suffix is not None else p.suffix)
    except OSError as exc:
        _refuse_if_full(exc, p)
        raise
    os.close(fd)
    try:
        yield Path(tmp)
        # mkstemp makes the file private (0600); give it the mode a plain open() would.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, p)
    except BaseException as exc:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            _refuse_if_full(exc, p)
        raise


def write_text(path, text: str) -> Path:
    """Write text atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


class _WriteOnly:
    """A file seen through its ``write`` alone."""

    def __init__(self, fh):
        self.write = fh.write


def save_npy(path, array) -> Path:
    """Save a numpy array atomically."""
    import numpy as np

    with atomic_path(path, suffix=".npy") as tmp:
        with open(tmp, "wb") as fh:
            # not the file itself: numpy's tofile() reports a full disk as "4096 requested and 3968 written",
            # an OSError without errno; through write() (in 16 MB chunks) it is ENOSPC, which atomic_path names
            np.save(_WriteOnly(fh), array)
    return Path(path)


def write_csv(path, columns, rows) -> Path:
    """Write a table atomically as CSV: a header of ``columns``, then one line per row.

    ``rows`` holds sequences (in column order) or dicts (by column name).
    Floats are written in their shortest form that reads back exactly (``repr``),
    booleans as true/false, None and NaN as an empty cell.
    """
    import csv
    import math

    def cell(v):
        if v is None or (isinstance(v, float) and math.isnan(v)):
            return ""
        if isinstance(v, bool) or type(v).__name__ == "bool_":
            return "true" if v else "false"
        if isinstance(v, float) or type(v).__name__.startswith("float"):
            return repr(float(v))
        return str(v)

    with atomic_path(path, suffix=".csv") as tmp:
        with open(tmp, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(columns)
            for row in rows:
                vals = [row.get(c) for c in columns] if isinstance(row, dict) else list(row)
                w.writerow([cell(v) for v in vals])
    return Path(path)


MAX_TOML_DEPTH = 8
"""Deepest nesting of tables and arrays in a TOML file qcar reads (a vehicle file's is 2: a table of numbers)."""

MAX_DIGITS = 1000
"""Longest run of digits a TOML file qcar reads may hold: a float has 17 significant digits, and the TOML
reader would turn a longer integer into a Python int digit by digit (or refuse it past Python's 4300)."""


def _depth(value) -> int:
    """How deeply tables and arrays nest in ``value`` (0 for a number or a string), without recursion."""
    deepest, stack = 0, [(value, 0)]
    while stack:
        v, d = stack.pop()
        if isinstance(v, dict):
            stack.extend((w, d + 1) for w in v.values())
        elif isinstance(v, list):
            stack.extend((w, d + 1) for w in v)
        else:
            deepest = max(deepest, d)
            continue
        deepest = max(deepest, d + 1)
    return deepest


def read_toml(path, name: str = "file", max_bytes: int = 1 << 20, parse_float=float) -> dict:
    """A TOML file read with its size, nesting and number length bounded; one sentence if it is not what it should be.

    Raises
    ------
    InputError
        Not a readable regular file, larger than ``max_bytes``, not UTF-8, a run of more than
        ``MAX_DIGITS`` digits, not TOML, or tables and arrays nested deeper than ``MAX_TOML_DEPTH``.

    ``parse_float`` is ``tomllib``'s: ``decimal.Decimal`` keeps each float as written (so that a caller can
    refuse one that a double would not hold: an underflow, a subnormal).
    """
    import re
    import tomllib

    p = check_path(path, name)
    if not _looks(p, name, Path.is_file):
        raise InputError(f"{name} {str(p)!r} is not a readable file")
    try:
        size = p.stat().st_size
        if size > max_bytes:
            raise InputError(f"{name} {str(p)!r} is {size:,} bytes, larger than the {max_bytes // 1024} KiB "
                             "it may be")
        with open(p, "rb") as fh:
            data = fh.read(max_bytes + 1)
    except OSError as exc:
        raise InputError(f"{name} {str(p)!r} cannot be read ({(exc.strerror or str(exc)).lower()})") from None
    if len(data) > max_bytes:           # it grew since stat(), or is not what stat() said
        raise InputError(f"{name} {str(p)!r} is larger than the {max_bytes // 1024} KiB it may be")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError(f"{name} {str(p)!r} is not UTF-8 text") from None
    digits = re.search(r"[0-9][0-9_]{%d,}" % MAX_DIGITS, text)
    if digits:
        line = text.count("\n", 0, digits.start()) + 1
        raise InputError(f"{name} {str(p)!r} line {line}: a run of {len(digits.group()):,} digits, more than "
                         f"the {MAX_DIGITS:,} a number may have")
    try:
        doc = tomllib.loads(text, parse_float=parse_float)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{name} {str(p)!r} is not valid TOML ({exc})") from None
    except RecursionError:
        raise InputError(f"{name} {str(p)!r} nests tables or arrays too deeply to be read (at most "
                         f"{MAX_TOML_DEPTH} levels)") from None
    except ValueError:                  # an integer past Python's int_max_str_digits, if set below MAX_DIGITS
        raise InputError(f"{name} {str(p)!r} holds an integer with too many digits to read") from None
    depth = _depth(doc)
    if depth > MAX_TOML_DEPTH:
        raise InputError(f"{name} {str(p)!r} nests tables or arrays {depth} levels deep, more than the "
                         f"{MAX_TOML_DEPTH} it may")
    return doc


MAX_JSON_BYTES = 16 << 20
"""Largest JSON file qcar reads back (a sweep manifest of a 10^6-point grid is a few MB)."""


def read_json(path, name: str = "file", max_bytes: int = MAX_JSON_BYTES):
    """A JSON file read back with its size and nesting bounded; one sentence if it is not what it should be.

    Raises
    ------
    InputError
        Not a regular file, larger than ``max_bytes``, not UTF-8 JSON, or nested too deeply to parse.
    """
    import json

    p = check_path(path, name)
    if not _looks(p, name, Path.is_file):
        raise InputError(f"{name} {str(p)!r} is not a regular file")
    size = p.stat().st_size
    if size > max_bytes:
        raise InputError(f"{name} {str(p)!r} is {size:,} bytes, more than the {max_bytes:,} it may be")
    try:
        with open(p, "rb") as fh:
            data = fh.read(max_bytes + 1)
        return json.loads(data.decode("utf-8"))
    except RecursionError:
        raise InputError(f"{name} {str(p)!r} is nested too deeply to be a qcar file") from None
    except (UnicodeDecodeError, ValueError) as exc:
        raise InputError(f"{name} {str(p)!r} is not valid JSON ({exc})") from None


MAX_NPY_HEADER = 10_000
"""Longest .npy header qcar reads (numpy writes a 2-D array's in 128 bytes)."""


def npy_header(path, name: str = "--npy"):
    """(shape, dtype, data offset) of a .npy file, read from its header alone and checked against its size.

    Nothing is allocated: a header that claims more data than the file holds is refused, as is
    a structured or object dtype.
    """
    import numpy as np
    from numpy.lib import format as npf

    p = check_path(path, name)
    if not _looks(p, name, Path.is_file):
        raise InputError(f"{name} {str(p)!r} is not a regular file")
    size = p.stat().st_size
    try:
        with open(p, "rb") as fh:
            version = npf.read_magic(fh)
            # the header's length, read here: numpy's own refusal of a long one is three lines of advice
            # (allow_pickle=True) that do not apply to a file qcar reads
            length_bytes = fh.read(2 if version == (1, 0) else 4)
            if len(length_bytes) in (2, 4) and int.from_bytes(length_bytes, "little") > MAX_NPY_HEADER:
                raise InputError(f"{name} {str(p)!r} has a {int.from_bytes(length_bytes, 'little'):,}-byte "
                                 f"header, more than the {MAX_NPY_HEADER:,} of an array qcar writes")
            fh.seek(-len(length_bytes), os.SEEK_CUR)
            reader = npf.read_array_header_1_0 if version == (1, 0) else npf.read_array_header_2_0
            shape, fortran, dtype = reader(fh, max_header_size=MAX_NPY_HEADER)
            offset = fh.tell()
    except InputError:
        raise
    except (ValueError, OSError, EOFError, SyntaxError) as exc:
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        raise InputError(f"{name} {str(p)!r} is not a numpy .npy file ({first})") from None
    if dtype.hasobject or dtype.names is not None or dtype.subdtype is not None:
        raise InputError(f"{name} {str(p)!r} holds {dtype}, not a plain boolean or numeric array")
    count = 1
    for k in shape:
        count *= int(k)
    if offset + count * dtype.itemsize != size:
        raise InputError(f"{name} {str(p)!r}: its header claims a {shape} array of {dtype} "
                         f"({count * dtype.itemsize:,} bytes of data) but the file holds {size - offset:,}")
    return tuple(int(k) for k in shape), np.dtype(dtype), offset


def is_leftover(name: str) -> bool:
    """Whether a directory entry named ``name`` is one of qcar's own passing files (a temporary or a probe).

    Such a file exists only while a qcar process writes (or was left by one that was killed); it is never a
    user's file, so it does not make a directory "hold files" for the checks that protect user files.
    """
    return TMP_MARK in name or name.startswith(".qcar-probe-")


def checked_dir(path, name: str = "output directory", *, owned: bool = False, force: bool = False) -> Path:
    """Check that :func:`writable_dir` would accept ``path``, creating nothing.

    For a command that refuses before any work but writes only once its work is done (a report): the
    same refusals as :func:`writable_dir`, and the directory, or the nearest existing ancestor of one that
    does not exist yet, is tested for writability by creating and removing a file there.  Call
    :func:`writable_dir` afterwards to create it.

    Raises
    ------
    InputError
        As :func:`writable_dir`, or if the nearest existing ancestor is not a directory.
    """
    p = _acceptable_dir(path, name, owned, force)
    existing = p.absolute()
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        raise InputError(f"{name} {str(p)!r} cannot be created: {str(existing)!r} is not a directory")
    _probe(existing, name, str(p))
    return p


@contextlib.contextmanager
def output_dir(path, name: str = "output directory", *, owned: bool = False, force: bool = False):
    """:func:`writable_dir` for the length of a command's work, undone if the work is refused before it wrote.

    For a command whose requests are validated inside the work (each figure checks its own model): if the
    ``with`` block raises, the directories this call created are removed again as long as they hold
    nothing but qcar's mark, so a refused request leaves nothing behind. A directory that existed, or
    that holds a file by now, is left as it is.
    """
    p = Path(path).absolute()
    created = []
    for d in (p, *p.parents):
        try:
            if d.exists():
                break
        except OSError:
            break
        created.append(d)
    out = writable_dir(path, name, owned=owned, force=force)
    try:
        yield out
    except BaseException:
        for d in created:            # innermost first
            with contextlib.suppress(OSError):
                if d == p:
                    names = [q.name for q in d.iterdir()]
                    if names and names != [OUT_MARK]:
                        break
                    (d / OUT_MARK).unlink(missing_ok=True)
                d.rmdir()
        raise
