"""generated/resonance2.py against the live SymPy expressions of derive/multiple_scales2.py, and its form."""

import ast
from pathlib import Path

import numpy as np
import pytest

from generated import resonance2 as gen

SRC = Path(gen.__file__)


def test_module_is_numpy_only_and_documented():
    tree = ast.parse(SRC.read_text())
    imported = {a.name for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom)) for a in n.names}
    assert imported == {"numpy"}
    assert gen.ORDER == 2 and set(gen.ORDERING.values()) == {1} and gen.ORDERING_HARD["F0"] == 0
    for name in gen.__all__:
        if callable(getattr(gen, name)):
            assert "Returns" in getattr(gen, name).__doc__


@pytest.mark.slow
def test_generated_functions_are_the_derived_expressions():
    # every emitted function against lambdify of its FunctionSpec's outputs at random points of a box
    import sympy as sp

    from derive import multiple_scales2

    rng = np.random.default_rng(22)
    for spec in multiple_scales2.generated_functions():
        syms = [s for s, _ in spec.args]
        live = sp.lambdify(syms, spec.outputs, "numpy")
        fn = getattr(gen, spec.name)
        for _ in range(5):
            vals = [float(rng.choice([-1.0, 1.0])) if name == "feedback_sign" else
                    (rng.uniform(0.1, 1.0) if name in ("r", "tau", "F0") else rng.uniform(-1.0, 1.0))
                    for _, name in spec.args]
            a = np.atleast_1d(np.asarray(fn(*vals), dtype=float)).ravel()
            b = np.atleast_1d(np.asarray(live(*vals), dtype=float)).ravel()
            assert np.allclose(a, b, rtol=1e-9, atol=1e-12 * (1 + np.max(np.abs(b)))), spec.name
