"""Every section module's products, derived in forked worker processes.

A cold ``qcar derive --check`` or ``qcar verify`` spends nearly all its time
deriving the section modules, and the sections are independent: each worker
process imports and derives the modules it is given and sends back what the
callers need, as text and pickles:

* the source of the section's generated module (``derive.emit.render_module``),
* its part of ``docs/derivations.md`` (``derive.render.section_markdown``),
* its re-derived registry entries (``rederived()``, for the verifier).

The longest sections are submitted first, so two workers finish together.
What a worker returns is what the same function returns in the parent: the
derivations are deterministic and nothing depends on the process (tested in
tests/derive/test_parallel.py against the serial path); each section is derived
from one fixed seed of SymPy's random generator, which its factorisations draw
from, so not even its running time depends on what ran before it.  Without ``fork``
(or with ``workers=1``) everything is derived in this process.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import sys
from dataclasses import dataclass

from derive.rederived import SECTION_MODULES

# Longest first (cold derivation times measured on this machine: multiple_scales about 12 s, multiple_scales2
# about 25 (it requires the first-order engine's result, so it also waits for it),
# melnikov 9, hopf 7, model 2, stability 1); a module not named here goes last.
COST_ORDER = ("derive.multiple_scales", "derive.multiple_scales2", "derive.melnikov", "derive.hopf", "derive.model",
              "derive.stability")


SYMPY_SEED = 2011
"""The seed of SymPy's random generator at the start of each section's derivation and of each of the
verifier's simplifications (any fixed value: what matters is that it does not depend on what ran before)."""


@contextlib.contextmanager
def fixed_sympy_seed():
    """SymPy's generator seeded with ``SYMPY_SEED`` inside the block, its previous state restored after."""
    from sympy.core import random as sympy_random

    saved = sympy_random.rng.getstate()
    sympy_random.rng.seed(SYMPY_SEED)
    try:
        yield
    finally:
        sympy_random.rng.setstate(saved)


@dataclass(frozen=True)
class SectionProducts:
    """What one section module gives the emitter, the document and the verifier."""

    module: str
    generated_name: str | None  # None: the module emits no numeric code
    source: str | None
    markdown: str
    rederived: dict


def section_products(name: str) -> SectionProducts:
    """Derive section module ``name`` (in this process, from SymPy's fixed seed) and return its products."""
    import importlib

    from derive import emit, render

    with fixed_sympy_seed():
        mod = importlib.import_module(name)
        specs = mod.generated_functions()
        source = None
        if specs:
            first_line = (mod.__doc__ or mod.__name__).strip().splitlines()[0]
            source = emit.render_module(mod.GENERATED_NAME, mod.__name__, f"Numeric evaluators for {first_line}",
                                        list(specs), tables=emit.module_tables(mod))
        return SectionProducts(name, mod.GENERATED_NAME if specs else None, source, render.section_markdown(name),
                               dict(mod.rederived()))


def default_workers() -> int:
    """Two workers (or one on a one-CPU machine); ``QCAR_DERIVE_WORKERS`` overrides."""
    env = os.environ.get("QCAR_DERIVE_WORKERS", "")
    if env.strip():
        try:
            return max(1, int(env))
        except ValueError:
            pass
    return max(1, min(2, os.cpu_count() or 1))


def all_products(workers: int | None = None, progress: bool = True, names=SECTION_MODULES
                 ) -> dict[str, SectionProducts]:
    """``{module: SectionProducts}`` of every section module (or of ``names``), in ``SECTION_MODULES`` order.

    ``progress``: a bar on stderr, one step per section (tqdm, only if stderr is a terminal).
    """
    workers = default_workers() if workers is None else max(1, int(workers))
    order = sorted(names, key=lambda n: COST_ORDER.index(n) if n in COST_ORDER else len(COST_ORDER))
    bar = None
    if progress and sys.stderr.isatty():
        from tqdm import tqdm

        bar = tqdm(total=len(order), desc="derive", unit="section", file=sys.stderr, leave=False)
    out: dict[str, SectionProducts] = {}
    try:
        if workers == 1 or "fork" not in multiprocessing.get_all_start_methods():
            for name in order:
                out[name] = section_products(name)
                if bar is not None:
                    bar.set_postfix_str(name)
                    bar.update(1)
        else:
            from concurrent.futures import ProcessPoolExecutor, as_completed

            with ProcessPoolExecutor(max_workers=min(workers, len(order)),
                                     mp_context=multiprocessing.get_context("fork")) as pool:
                futures = {pool.submit(section_products, name): name for name in order}
                for fut in as_completed(futures):
                    out[futures[fut]] = fut.result()
                    if bar is not None:
                        bar.set_postfix_str(futures[fut])
                        bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return {name: out[name] for name in SECTION_MODULES if name in out}
