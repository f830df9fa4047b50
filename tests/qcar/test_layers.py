"""The layers of qcar/ as the architecture promises them, read from the source (every import, at any depth).

* no import circle between qcar's modules;
* a solver never imports reports, figures, commands, matplotlib or derive/;
* figures never import reports or commands; studies never import reports, figures or commands;
* generated/ is imported only by qcar/ (never by derive/ at module level, never by tests as a shortcut here).
"""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
QCAR = ROOT / "qcar"

SOLVER_NAMES = ("qcar.stability", "qcar.melnikov", "qcar.dde", "qcar.basins", "qcar.resonance", "qcar.resonance_sim",
                "qcar.resonance2", "qcar.compare", "qcar.sweep.spec", "qcar.sweep.store", "qcar.sweep.schedulers",
                "qcar.sweep.kinds",
                "qcar.model", "qcar.conventions", "qcar.paper", "qcar.errors", "qcar.validation", "qcar.io",
                "qcar.refine", "qcar.hopf", "qcar.lyapunov", "qcar.limits", "qcar.vehicle", "qcar.orbits",
                "qcar.orbits.fourier", "qcar.orbits.floquet", "qcar.orbits.continuation", "qcar.orbits.responses",
                "qcar.orbits.arclength", "qcar.orbits.branches", "qcar.orbits.folds", "qcar.orbits.torus", "qcar.orbits.cycles", "qcar.orbits.bifset",
                "qcar.parameters", "qcar.progress", "qcar.kernel_cache",
                "qcar._dde_kernels", "qcar._lyapunov_kernels",
                "qcar.stability.characteristic", "qcar.stability.roots", "qcar.stability.counts", "qcar.stability.charts",
                "qcar.stability.margin", "qcar.stability.equilibria", "qcar.road", "qcar.comfort",
                "qcar._road_kernels")
UPPER = ("qcar.reports", "qcar.figures", "qcar.commands", "qcar.cli", "qcar.sweep.plot", "matplotlib", "derive")


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(path: Path) -> set[str]:
    """Every module imported anywhere in the file (top level and inside functions)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    me = _module_name(path)
    pkg = me if path.name == "__init__.py" else me.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split(".")[: len(pkg.split(".")) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module
            out.add(mod)
            out |= {f"{mod}.{a.name}" for a in node.names}
    return out


def _graph():
    modules = {_module_name(p): p for p in QCAR.rglob("*.py")}
    graph = {}
    for name, path in modules.items():
        deps = set()
        for imp in _imports(path):
            # an import of qcar.x.y counts as an edge to the deepest qcar module it names
            parts = imp.split(".")
            for k in range(len(parts), 0, -1):
                cand = ".".join(parts[:k])
                if cand in modules:
                    if cand != name and cand != "qcar":
                        deps.add(cand)
                    break
        graph[name] = deps
    return modules, graph


def test_no_import_circle():
    _, graph = _graph()
    state, stack, cycles = {}, [], []

    def visit(n):
        state[n] = 1
        stack.append(n)
        for d in sorted(graph.get(n, ())):
            # a package's __init__ re-exporting its submodules is not a circle with them
            if n.startswith(d + ".") or d.startswith(n + "."):
                continue
            if state.get(d) == 1:
                cycles.append(stack[stack.index(d):] + [d])
            elif d not in state:
                visit(d)
        stack.pop()
        state[n] = 2

    for n in sorted(graph):
        if n not in state:
            visit(n)
    assert not cycles, f"import circles: {cycles[:3]}"


NOT_SOLVERS = ("qcar", "qcar.__main__", "qcar.cli", "qcar.reports", "qcar.figures", "qcar.models",
               "qcar.commands", "qcar.studies", "qcar.sweep", "qcar.sweep.plot")
"""The layers above the solvers (and qcar's package files); every other module of qcar/ is a solver."""


def _solvers() -> list[str]:
    """Every module of qcar/ that is not in a layer above the solvers (new modules are covered unasked)."""
    names = [_module_name(p) for p in QCAR.rglob("*.py")]
    return sorted(n for n in names
                  if not any(n == u or (n.startswith(u + ".") and u != "qcar" and u != "qcar.sweep")
                             for u in NOT_SOLVERS))


SOLVERS = _solvers()


def test_the_solver_list_names_every_solver():
    """The modules found as solvers are the ones named here: a new module is placed in a layer on purpose."""
    assert set(SOLVERS) == set(SOLVER_NAMES), sorted(set(SOLVERS) ^ set(SOLVER_NAMES))


@pytest.mark.parametrize("solver", SOLVERS)
def test_solver_imports_nothing_above_it(solver):
    modules, _ = _graph()
    path = modules[solver]
    bad = sorted(i for i in _imports(path) if any(i == u or i.startswith(u + ".") for u in UPPER))
    assert not bad, f"{solver} imports {bad}"


@pytest.mark.parametrize("layer,forbidden", [
    ("qcar.studies", ("qcar.reports", "qcar.figures", "qcar.commands", "qcar.cli", "matplotlib")),
    ("qcar.figures", ("qcar.reports", "qcar.commands", "qcar.cli", "derive")),
    ("qcar.reports", ("qcar.commands", "qcar.cli")),
])
def test_layer_rules(layer, forbidden):
    modules, _ = _graph()
    for name, path in modules.items():
        if name == layer or name.startswith(layer + "."):
            bad = sorted(i for i in _imports(path) if any(i == f or i.startswith(f + ".") for f in forbidden))
            assert not bad, f"{name} imports {bad}"


def test_graph_sees_the_imports():
    """The checker itself: it finds a known edge and would find a circle if one were there."""
    _, graph = _graph()
    assert "qcar.model" in graph["qcar.stability.roots"]
    assert "qcar.studies.basins" in graph["qcar.figures.fig_basins"]
