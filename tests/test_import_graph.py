"""No import cycles between the modules of the package arap_gs (the engine's Python side and the
Blender add-on in addon/arap_gs/blender/).

A static check: the sources are parsed with ``ast``, nothing is imported (so no ``bpy``). Imports
within the package (relative, or absolute ``arap_gs.blender...``) are edges between its modules,
of two kinds:

- module level: run when the module is imported (the module body, including ``if``/``try``
  blocks and class bodies);
- function level: run when a function is called (inside ``def``/``lambda``).

``from P import name`` is an edge to the module ``P.name`` when that is a module of the package,
otherwise to ``P``; importing from a package ``P`` that is not an ancestor of the importer also
runs ``P/__init__.py``, so that is an edge to ``P`` as well (ancestors are already being imported).

A cycle of module-level edges breaks (or orders) the import itself; a cycle that needs a
function-level edge works only because the import is deferred, which hides the dependency. Both
must be absent.
"""

import ast
import pathlib
import textwrap

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
BLENDER = ROOT / "addon" / "arap_gs" / "blender"
PACKAGE = "arap_gs.blender"
# Every package checked: (its folder, its dotted name).
PACKAGES = [(ROOT / "addon" / "arap_gs", "arap_gs")]


def module_names(root, package):
    """{dotted module name: (path, is_package)} for every .py file under ``root``."""
    names = {}
    for path in sorted(root.rglob("*.py")):
        parts = list(path.relative_to(root).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        if is_package:
            parts = parts[:-1]
        names[".".join([package, *parts])] = (path, is_package)
    return names


def _imports(tree):
    """(node, function_level) for every Import/ImportFrom in ``tree``."""
    found = []

    def visit(node, in_function):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.Import, ast.ImportFrom)):
                found.append((child, in_function))
            visit(child, in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)))

    visit(tree, False)
    return found


def _is_ancestor_or_self(candidate, module):
    return module == candidate or module.startswith(candidate + ".")


def import_edges(root=BLENDER, package=PACKAGE):
    """[(importer, imported, function_level, "file:line")] between the package's modules."""
    modules = module_names(root, package)
    edges = []
    for importer, (path, is_package) in modules.items():
        own_package = importer if is_package else importer.rpartition(".")[0]
        for node, function_level in _imports(ast.parse(path.read_text(), str(path))):
            where = f"{path.relative_to(root)}:{node.lineno}"
            targets = []
            if isinstance(node, ast.Import):
                for alias in node.names:
                    parts = alias.name.split(".")
                    # `import a.b.c` runs a, a.b and a.b.c.
                    targets += [".".join(parts[:i]) for i in range(1, len(parts) + 1)]
            else:
                if node.level:
                    base = own_package.split(".")
                    base = base[:len(base) - (node.level - 1)]
                    source = ".".join(base + ([node.module] if node.module else []))
                else:
                    source = node.module or ""
                for alias in node.names:
                    sub = f"{source}.{alias.name}"
                    targets.append(sub if sub in modules else source)
                if source in modules and modules[source][1] and not _is_ancestor_or_self(source, importer):
                    targets.append(source)
            for target in dict.fromkeys(targets):
                if target in modules and target != importer and not _is_ancestor_or_self(target, importer):
                    edges.append((importer, target, function_level, where))
    return edges


def elementary_cycles(graph):
    """Every elementary cycle of {node: set(successors)}, each once, starting at its smallest node."""
    cycles = []
    for start in sorted(graph):
        stack = [(start, [start])]
        while stack:
            node, path = stack.pop()
            for succ in sorted(graph.get(node, ()), reverse=True):
                if succ == start:
                    cycles.append(path + [start])
                elif succ > start and succ not in path:
                    stack.append((succ, path + [succ]))
    return sorted(cycles)


def cycles_by_kind(edges):
    """(module-level cycles, cycles that need a function-level edge), with each edge's import sites."""
    module_graph, all_graph, sites = {}, {}, {}
    for a, b, function_level, where in edges:
        all_graph.setdefault(a, set()).add(b)
        if not function_level:
            module_graph.setdefault(a, set()).add(b)
        sites.setdefault((a, b), []).append((function_level, where))
    module_cycles = elementary_cycles(module_graph)
    function_cycles = [c for c in elementary_cycles(all_graph)
                       if any(b not in module_graph.get(a, ()) for a, b in zip(c, c[1:]))]
    return module_cycles, function_cycles, sites


def describe(cycles, sites, package=PACKAGE):
    def short(name):
        return name[len(package) + 1:] if name.startswith(package + ".") else name

    lines = []
    for cycle in cycles:
        lines.append("  " + " -> ".join(short(m) for m in cycle))
        for a, b in zip(cycle, cycle[1:]):
            where = ", ".join(f"{'function' if f else 'module'} level at {w}" for f, w in sites[(a, b)])
            lines.append(f"      {short(a)} -> {short(b)}: {where}")
    return "\n".join(lines) or "  (none)"


def report(edges, package=PACKAGE):
    module_cycles, function_cycles, sites = cycles_by_kind(edges)
    return (module_cycles, function_cycles,
            f"{len(module_cycles)} module-level import cycle(s):\n{describe(module_cycles, sites, package)}\n"
            f"{len(function_cycles)} cycle(s) through function-level imports:\n"
            f"{describe(function_cycles, sites, package)}")


@pytest.mark.parametrize("root, package", PACKAGES, ids=[p for _, p in PACKAGES])
def test_module_level_imports_have_no_cycles(root, package):
    module_cycles, _, message = report(import_edges(root, package), package)
    assert not module_cycles, message


@pytest.mark.parametrize("root, package", PACKAGES, ids=[p for _, p in PACKAGES])
def test_function_level_imports_have_no_cycles(root, package):
    _, function_cycles, message = report(import_edges(root, package), package)
    assert not function_cycles, message


# ---------------------------------------------------------------- the check itself


def test_the_graph_sees_the_add_on():
    modules = module_names(BLENDER, PACKAGE)
    assert {"arap_gs.blender", "arap_gs.blender.live", "arap_gs.blender.adapter.edit",
            "arap_gs.blender.operators.refine"} <= set(modules)
    edges = {(a, b, f) for a, b, f, _ in import_edges()}
    # Known imports of each kind (a module-level one in a package __init__, a function-level one in a method).
    assert ("arap_gs.blender", "arap_gs.blender.live", False) in edges
    assert ("arap_gs.blender", "arap_gs.blender.operators.refine", False) in edges
    assert ("arap_gs.blender.live", "arap_gs.blender.adapter.edit", False) in edges
    assert ("arap_gs.blender.render_engine", "arap_gs.blender.viewport_draw", True) in edges
    # Imports of the rest of arap_gs (bridge, native) are not edges of this graph.
    assert all(b.startswith(PACKAGE) for _, b, _ in edges)


def _package(tmp_path, files):
    for name, text in files.items():
        path = tmp_path / "pkg" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text))
    return tmp_path / "pkg"


def test_the_check_finds_cycles_of_each_kind(tmp_path):
    root = _package(tmp_path, {
        "__init__.py": "from . import a, b\n",
        "a.py": "from . import b\nimport os\n",
        "b.py": "from .sub import c\n",
        "sub/__init__.py": "",
        "sub/c.py": "from .. import a\n\nclass K:\n    def f(self):\n        from ..d import thing\n",
        "d.py": "def g():\n    from .sub.c import K\n\nfrom .e import x\n",
        "e.py": "from pkg import d\n",
    })
    edges = import_edges(root, "pkg")
    module_cycles, function_cycles, message = report(edges, "pkg")
    assert module_cycles == [["pkg.a", "pkg.b", "pkg.sub.c", "pkg.a"], ["pkg.d", "pkg.e", "pkg.d"]]
    assert function_cycles == [["pkg.d", "pkg.sub.c", "pkg.d"]]
    assert "a -> b -> sub.c -> a" in message and "d -> sub.c -> d" in message
    assert "sub.c -> d: function level at sub/c.py:5" in message
    # b imports from the package pkg.sub (not an ancestor of b): its __init__ runs too.
    assert ("pkg.b", "pkg.sub", False) in {(a, b, f) for a, b, f, _ in edges}
