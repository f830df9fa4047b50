"""Running a sweep: tiles evaluated serially, on Dask's local schedulers or on a dask.distributed cluster.

Every grid point is evaluated by the same scalar function whatever the
scheduler, so the assembled result is bit-identical between serial and
parallel runs.  Dask is imported only when a parallel scheduler is asked for.
"""

from __future__ import annotations

import json
import os
import sys
import time
from typing import Callable

import numpy as np

from qcar import limits
from qcar import validation as check
from qcar.errors import InputError
from qcar.io import save_npy, write_text
from qcar.sweep.spec import SweepSpec, get_kind
from qcar.sweep.store import SweepResult, _read_tile, _write_tile, assemble, open_store

INSTALL_HINT = "pip install 'dask[distributed]'"
"""A command that installs Dask wherever qcar is installed (qcar itself is not on PyPI)."""

SCHEDULERS = ("serial", "threads", "local")
"""Named schedulers; anything else is taken as a ``dask.distributed`` scheduler address."""


def compute_tile(value: Callable, fixed: dict, x_name: str, y_name: str, xs, ys, outputs) -> np.ndarray:
    """Evaluate ``value`` at every point of a tile.

    Returns an array ``(len(outputs), len(ys), len(xs))``; point ``(i, j)`` gets
    ``fixed`` with ``y_name = ys[i]`` and ``x_name = xs[j]``.  An ``InputError``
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
            except InputError as exc:
                raise InputError(f"at {x_name} = {float(xv):g}, {y_name} = {float(yv):g}: {exc}") from None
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


def _need_dask(scheduler: str):
    try:
        import dask  # noqa: F401
        if scheduler not in ("threads", "local"):
            import distributed  # noqa: F401
    except ImportError:
        raise InputError(f"--scheduler {scheduler} needs Dask, which is not installed; install it with "
                         f"{INSTALL_HINT} (or use --scheduler serial)") from None


CONNECT_SECONDS = 10
"""How long to try to reach a dask.distributed scheduler."""

WORKER_WAIT_SECONDS = 30
"""How long to wait for a reached scheduler to have a worker."""


def _is_address(scheduler: str) -> bool:
    return "://" in scheduler or (":" in scheduler and scheduler.rsplit(":", 1)[1].isdigit())


def check_address(address: str) -> str:
    """A dask.distributed scheduler address ``[tcp://]host:port``, checked before connecting."""
    scheme, rest = address.split("://", 1) if "://" in address else ("tcp", address)
    if scheme == "tls":
        raise InputError(f"--scheduler {address}: tls:// needs certificates (a security configuration) that qcar "
                         "does not take; use the scheduler's tcp:// address")
    if scheme == "inproc":
        raise InputError(f"--scheduler {address}: inproc:// addresses exist only inside one Python process; start "
                         "a scheduler (dask scheduler) and give its tcp://host:port")
    if scheme != "tcp":
        raise InputError(f"--scheduler {address}: the scheme must be tcp://, got {scheme}://")
    host, sep, port = rest.rpartition(":")
    if not sep or not host or not port.isdigit():
        raise InputError(f"--scheduler {address} must be tcp://host:port, e.g. tcp://10.0.0.5:8786")
    if not 1 <= int(port) <= 65535:
        raise InputError(f"--scheduler {address}: the port must be 1-65535, got {port}")
    return f"tcp://{host}:{int(port)}"


def check_scheduler(scheduler: str) -> str:
    """``serial``, ``threads``, ``local`` or a dask.distributed address; ``InputError`` otherwise."""
    scheduler = str(scheduler).strip()
    if scheduler in SCHEDULERS:
        return scheduler
    if _is_address(scheduler):
        return check_address(scheduler)
    raise InputError(f"--scheduler must be serial, threads, local or a dask.distributed address "
                     f"such as tcp://host:8786, got {scheduler!r}")


def default_scheduler() -> str:
    """``local`` when Dask can be imported, else ``serial`` (Dask itself is not imported to find out)."""
    import importlib.util

    if "dask" in sys.modules:
        return "local" if sys.modules["dask"] is not None else "serial"
    return "local" if importlib.util.find_spec("dask") is not None else "serial"


def run_sweep(spec: SweepSpec, out, scheduler: str | None = None, workers: int | None = None,
              progress: bool = True, force: bool = False, scheduler_note: str = "") -> SweepResult:
    """Evaluate the missing tiles of ``spec`` into ``out`` and return the assembled result.

    Parameters
    ----------
    spec : SweepSpec
        From :func:`make_spec`.
    out : path
        Output directory (created if needed). If it already holds this sweep's
        manifest, finished tiles are kept and only missing ones are computed;
        if it holds a different sweep, nothing is done (``InputError``).
    scheduler : str, optional
        Default :func:`default_scheduler`. ``serial`` (no Dask), ``threads`` or ``local`` (Dask's local threaded or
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
    scheduler_note : str
        A line on stderr (with ``progress``) about the scheduler chosen, once ``out`` is accepted.
    force : bool
        Write into an existing directory that holds other files but no sweep
        manifest (refused otherwise, so no user file is overwritten unasked).

    Returns
    -------
    SweepResult
    """
    scheduler = check_scheduler(default_scheduler() if scheduler is None else scheduler)
    if scheduler != "serial":
        _need_dask(scheduler)
    if workers is not None:
        workers = check.integer_at_least("workers", workers, 1)
        cores = os.cpu_count() or 1
        if scheduler in ("threads", "local") and workers > cores:
            raise InputError(f"--workers {workers} is more than this machine's {cores} cores: a sweep's points are "
                             "CPU-bound, so more workers only slow it down (and every worker process of the local "
                             f"scheduler holds its own qcar, about {limits.WORKER_PROCESS_BYTES / 1e9:g} GB)")
    if scheduler == "local":
        n = workers or (os.cpu_count() or 1)
        limits.check(f"a local sweep of {n} worker processes", nbytes=n * limits.WORKER_PROCESS_BYTES)
    client = None
    if scheduler not in ("serial", "threads", "local"):
        client = _connect(scheduler)      # a scheduler that cannot be reached is refused before --out is made
    try:
        out = open_store(out, spec, force)
    except BaseException:
        if client is not None:
            client.close()
        raise
    if scheduler_note:                  # said once the request is accepted: a refusal stays one sentence
        _say(progress, scheduler_note)
    kind = get_kind(spec.kind)
    digest = spec.digest()
    xs_all, ys_all = spec.x.values(), spec.y.values()
    tiles = spec.tiles()
    todo = [t for t in tiles if _read_tile(out, t, digest, len(kind.outputs)) is None]
    skipped = len(tiles) - len(todo)
    _say(progress, f"sweep {kind.name}: {spec.y.n} {spec.y.name} x {spec.x.n} {spec.x.name} points in "
                   f"{len(tiles)} tiles of up to {spec.tile}x{spec.tile}; {skipped} already done, "
                   f"{len(todo)} to compute ({scheduler}) into {out}")
    by_id = {t.id: t for t in todo}
    args = {t.id: (kind.value, spec.point_fixed(), spec.x.name, spec.y.name,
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
            _run_distributed(args, client, scheduler, digest, done)
    finally:
        bar.close()
        if client is not None:
            client.close()
    result = assemble(out, spec)
    result.computed, result.skipped = len(todo), skipped
    obj = result.to_json()
    write_text(out / "result.json", json.dumps(obj, indent=1, allow_nan=False) + "\n")
    for name, arr in result.arrays.items():
        save_npy(out / f"result-{name}.npy", arr)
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

    if get == "processes":
        kw["chunksize"] = 1    # one tile per task, so tiles land on disk one by one (dask batches 5 by default)
    try:
        with Callback(posttask=posttask):
            dask.compute(*tasks, scheduler=get, **kw)
    except BrokenProcessPool:
        # The local process pool cannot replace a dead worker; what was
        # written stays valid, so the sweep resumes from there.
        raise InputError(f"a worker process died during the sweep; the {len(finished)} tiles finished "
                         "are kept, so run the same command again to compute the rest") from None


def _connect(address: str):
    """A client of the dask.distributed scheduler at ``address`` that has at least one worker, or one sentence."""
    from distributed import Client

    try:
        client = Client(address, timeout=f"{CONNECT_SECONDS}s", set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise InputError(f"cannot reach the dask scheduler at {address} within {CONNECT_SECONDS} s: {exc}") from None
    try:
        client.wait_for_workers(1, timeout=WORKER_WAIT_SECONDS)
    except TimeoutError:
        client.close()
        raise InputError(f"the dask scheduler at {address} has no workers (waited {WORKER_WAIT_SECONDS} s); "
                         f"start some with: dask worker {address}") from None
    return client


def _run_distributed(args: dict, client, address: str, digest: str, done) -> None:
    from distributed import KilledWorker, as_completed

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
            raise InputError(f"the dask scheduler gave up on {tile} after the workers running it died; "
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
    from qcar.progress import progress_bar

    return progress_bar(total=total, desc=f"sweep {name}", unit="tile")
