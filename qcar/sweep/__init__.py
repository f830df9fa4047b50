"""Parameter sweeps over a two-parameter grid, tiled and run serially or with Dask.

The package, by job:

* :mod:`qcar.sweep.spec`: sweep kinds (a pure point function, its parameters,
  which may be swept), the registry, grids and :func:`make_spec`;
* :mod:`qcar.sweep.store`: the output directory (manifest, tiles with
  receipts, resume, assembly into a :class:`SweepResult`);
* :mod:`qcar.sweep.schedulers`: :func:`run_sweep` on the serial scheduler,
  Dask's local schedulers or a dask.distributed cluster;
* :mod:`qcar.sweep.kinds`: the kinds qcar registers (melnikov, stability, basin);
* :mod:`qcar.sweep.plot`: heat maps (drawing only; nothing else here imports it).

Dask is imported only when a parallel scheduler runs; solvers only when a
point is evaluated.
"""

from qcar.sweep.spec import (FORMAT, KINDS, Axis, Param, SweepKind, SweepSpec, Tile, get_kind, make_spec,
                             register_kind, unregister_kind)
from qcar.sweep.store import SweepResult, assemble, check_manifest
from qcar.sweep.schedulers import (INSTALL_HINT, SCHEDULERS, check_scheduler, compute_tile, default_scheduler,
                                   run_sweep)
from qcar.sweep import kinds as _kinds  # noqa: F401  (registers melnikov, stability, basin)

__all__ = ["FORMAT", "KINDS", "Axis", "Param", "SweepKind", "SweepSpec", "Tile", "get_kind", "make_spec",
           "register_kind", "unregister_kind", "SweepResult", "assemble", "check_manifest", "INSTALL_HINT",
           "SCHEDULERS", "check_scheduler", "compute_tile", "default_scheduler", "run_sweep"]
