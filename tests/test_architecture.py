"""The package's import graph: no import cycle, and layers that import downward only (README "Layout").

The graph is read from the source with ``ast`` (module-level and function-local imports alike), so the
test imports nothing and runs in well under a second.
"""
import ast
import os
from collections import defaultdict

ROOT = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "rotorjax")

# Layer of each module, lowest first: a module may import its own layer and the ones below. The analysis
# families are layers of their own: linear (frequency domain) -> time (time domain, which uses the unbalance
# and the state space of linear) -> base (moving base, which runs transients and Campbell diagrams).
LAYERS = [
    ("ground floor", ("_config", "_pytree", "_validate", "_limits", "_results", "_banded", "_blocktri", "_extended",
                      "_excitation", "_whirl", "_deprecate", "_autodiff", "units", "linalg", "progress")),
    ("model", ("model",)),
    ("forces, reduction", ("forces", "reduction")),
    ("analysis.linear", ("analysis.linear",)),
    ("analysis.time", ("analysis.time",)),
    ("analysis.base", ("analysis.base",)),
    ("analysis", ("analysis",)),
    ("io", ("io",)),
    ("design, uq, signal", ("design", "uq", "signal")),
    ("plot", ("plot",)),
    ("cli", ("cli", "_cli_figures", "_report")),
]
# The one sanctioned upward import: a result's ``.plot()`` convenience method imports ``rotorjax.plot``
# inside the method (deferring matplotlib); ``plot`` itself never imports ``analysis`` or ``design``.
UPWARD_OK = ("plot",)
DEFERRED_TAG = "# deferred:"      # every function-local import of a rotorjax module says why it is deferred


def _modules():
    mods = {}
    for d, _, files in os.walk(ROOT):
        for f in files:
            if f.endswith(".py"):
                path = os.path.join(d, f)
                rel = os.path.relpath(path, ROOT)[:-3].replace(os.sep, ".")
                name = rel[:-len("__init__")].rstrip(".") if rel.endswith("__init__") else rel
                mods[name] = path
    return mods


def _graph():
    """{module: [(target, lineno, local, source line)]} over rotorjax modules ('' is the package itself)."""
    mods = _modules()
    edges = defaultdict(list)
    for m, path in mods.items():
        src = open(path, encoding="utf-8").read()
        lines = src.splitlines()
        is_pkg = path.endswith("__init__.py")
        parts = m.split(".") if m else []
        pkg = parts if is_pkg else parts[:-1]
        for node in ast.walk(ast.parse(src)):
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = pkg[:len(pkg) - (node.level - 1)] + (node.module.split(".") if node.module else [])
                elif node.module and node.module.split(".")[0] == "rotorjax":
                    base = node.module.split(".")[1:]
                else:
                    continue
                base = ".".join(base)
                targets = [f"{base}.{a.name}".lstrip(".") if f"{base}.{a.name}".lstrip(".") in mods else base
                           for a in node.names]
            elif isinstance(node, ast.Import):
                targets = [a.name.split(".", 1)[1] if "." in a.name else "" for a in node.names
                           if a.name.split(".")[0] == "rotorjax"]
            else:
                continue
            for t in set(targets):
                if t in mods and t != m and not (m + ".").startswith(t + ".") and t != "":
                    edges[m].append((t, node.lineno, node.col_offset > 0, lines[node.lineno - 1]))
    return mods, edges


def _layer(module):
    best = None
    for rank, (_, prefixes) in enumerate(LAYERS):
        for p in prefixes:
            if module == p or module.startswith(p + "."):
                if best is None or len(p) > best[1]:
                    best = (rank, len(p))
    if best is None:
        raise AssertionError(f"rotorjax.{module} is in no layer: add it to LAYERS and to the README layout")
    return best[0]


MODS, EDGES = _graph()


def test_no_import_cycle():
    index, low, stack, on, cycles = {}, {}, [], set(), []

    def visit(v):                                        # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w, *_ in EDGES[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                cycles.append(sorted(comp))

    for v in MODS:
        if v not in index:
            visit(v)
    assert not cycles, "import cycles: " + "; ".join(" <-> ".join(c) for c in cycles)


def test_layers_import_downward_only():
    bad = []
    for m, out in EDGES.items():
        if m == "":
            continue
        for t, line, local, _ in out:
            if _layer(t) > _layer(m) and not (local and t.split(".")[0] in UPWARD_OK):
                bad.append(f"rotorjax.{m}:{line} ({LAYERS[_layer(m)][0]}) imports rotorjax.{t} "
                           f"({LAYERS[_layer(t)][0]})")
    assert not bad, "upward imports:\n" + "\n".join(bad)


def test_plot_never_imports_analysis():
    bad = [f"rotorjax.{m}:{line} imports rotorjax.{t}" for m, out in EDGES.items() if m.split(".")[0] == "plot"
           for t, line, _, _ in out if t.split(".")[0] in ("analysis", "design", "uq")]
    assert not bad, "\n".join(bad)


def test_function_local_imports_say_why():
    bad = [f"rotorjax.{m}:{line}: {src.strip()}" for m, out in EDGES.items() for t, line, local, src in out
           if local and DEFERRED_TAG not in src]
    assert not bad, (f"function-local imports of rotorjax modules without a '{DEFERRED_TAG} ...' comment "
                     "(move them to the top of the module):\n" + "\n".join(bad))


def test_the_graph_sees_the_package():
    """The checks above cannot pass vacuously: the graph holds the modules and their known imports."""
    assert {"model", "analysis.linear.modal", "plot._style", "cli"} <= set(MODS)
    assert any(t == "_config" and not local for t, _, local, _ in EDGES["analysis.linear.modal"])
    assert any(t == "plot" and local for t, _, local, _ in EDGES["analysis.linear.campbell"])   # the .plot() method
    assert _layer("analysis.linear.modal") < _layer("analysis.time.transient") < _layer("cli")
