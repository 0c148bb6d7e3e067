"""The .pyi stubs of the compiled modules describe exactly what the built modules hold.

Each stub (addon/arap_gs/_core.pyi, _image.pyi, _refine.pyi) is parsed with ``ast`` and compared
with the module: every public function and class of the module is stubbed and every stubbed one
exists; so are the methods, properties (read-only or settable) and static methods of each class,
and the base of each exception. Functions and methods also keep the arguments the bindings
declare (names, order, keyword-only, which have defaults) and whether they return None, read from
pybind11's signature line.
"""

import ast
import importlib
import inspect

import pytest

from conftest import ROOT

PACKAGE = ROOT / "addon" / "arap_gs"
MODULES = ["_core", "_image", "_refine"]


def load(name):
    try:
        return importlib.import_module(f"arap_gs.{name}")
    except ImportError as exc:  # _image and _refine are optional at build time
        pytest.skip(f"arap_gs.{name} is not built: {exc}")


def stub(name):
    path = PACKAGE / f"{name}.pyi"
    return ast.parse(path.read_text(), str(path))


def stub_definitions(body):
    """{name: node} of the classes and functions defined in a stub body (imports left out)."""
    found = {}
    for node in body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            found.setdefault(node.name, []).append(node)
    return found


def decorator_names(node):
    return [ast.unparse(d) for d in node.decorator_list]


def top_level(text):
    """(index, character, bracket depth) of each character of ``text`` outside quotes (a closing
    bracket has the depth outside it)."""
    depth, quote = 0, None
    for i, ch in enumerate(text):
        if quote or ch in "'\"":
            quote = None if ch == quote else (quote or ch)
            continue
        depth -= ch in ")]}"
        yield i, ch, depth
        depth += ch in "([{"


def split_top_level(text):
    """Splits ``text`` at the commas outside brackets and quotes."""
    cuts = [i for i, ch, depth in top_level(text) if ch == "," and depth == 0]
    return [part.strip() for part in (text[a + 1:b] for a, b in zip([-1, *cuts], [*cuts, len(text)])) if part.strip()]


def bound_signature(obj, name):
    """([(argument, keyword_only, has_default)], returns_none) from pybind11's docstring signature."""
    doc = obj.__doc__ or ""
    assert doc.startswith(f"{name}("), f"{name}: no pybind11 signature in its docstring: {doc[:80]!r}"
    start = len(name) + 1
    end = next(i for i, ch, depth in top_level(doc[start:]) if ch == ")" and depth == -1) + start
    arguments, keyword_only = [], False
    for part in split_top_level(doc[start:end]):
        if part == "*":
            keyword_only = True
            continue
        arguments.append((part.split(":")[0].strip(), keyword_only, "=" in part))
    if arguments and arguments[0][0] == "self":
        arguments = arguments[1:]
    returns_none = doc[end + 1:].lstrip().startswith("-> None")
    return arguments, returns_none


def stub_signature(node, method):
    args = node.args
    positional = args.posonlyargs + args.args
    if method and "staticmethod" not in decorator_names(node):
        positional = positional[1:]
    first_default = len(positional) - len(args.defaults)
    arguments = [(a.arg, False, i >= first_default) for i, a in enumerate(positional)]
    arguments += [(a.arg, True, d is not None) for a, d in zip(args.kwonlyargs, args.kw_defaults)]
    returns_none = isinstance(node.returns, ast.Constant) and node.returns.value is None
    return arguments, returns_none


def public_names(module):
    return {n for n, v in vars(module).items()
            if not n.startswith("_") and (inspect.isclass(v) or callable(v)) and not inspect.ismodule(v)}


@pytest.mark.parametrize("name", MODULES)
def test_the_stub_names_exactly_the_modules_functions_and_classes(name):
    module = load(name)
    defined = stub_definitions(stub(name).body)
    assert sorted(public_names(module) - defined.keys()) == [], f"{name}.pyi lacks these"
    assert sorted(defined.keys() - public_names(module)) == [], f"{name}.pyi stubs what {name} does not have"


@pytest.mark.parametrize("name", MODULES)
def test_functions_keep_their_arguments(name):
    module = load(name)
    for fname, nodes in stub_definitions(stub(name).body).items():
        if isinstance(nodes[0], ast.FunctionDef):
            assert stub_signature(nodes[0], method=False) == bound_signature(getattr(module, fname), fname), fname


@pytest.mark.parametrize("name", MODULES)
def test_classes_keep_their_members(name):
    module = load(name)
    for cname, (node,) in stub_definitions(stub(name).body).items():
        if not isinstance(node, ast.ClassDef):
            continue
        cls = getattr(module, cname)
        if issubclass(cls, BaseException):
            assert [ast.unparse(b) for b in node.bases] == [cls.__mro__[1].__name__], cname
        members = stub_definitions(node.body)
        actual = {n for n, v in vars(cls).items()
                  if not n.startswith("_") or (n.startswith("__") and type(v).__name__ == "instancemethod")}
        assert sorted(actual - members.keys()) == [], f"{name}.pyi: {cname} lacks these"
        assert sorted(members.keys() - actual) == [], f"{name}.pyi: {cname} stubs what it does not have"
        for member, defs in members.items():
            where = f"{cname}.{member}"
            value = vars(cls)[member]
            if isinstance(value, property):
                assert "property" in decorator_names(defs[0]), f"{where} is a property"
                setters = [d for d in defs[1:] if f"{member}.setter" in decorator_names(d)]
                assert len(setters) == (value.fset is not None), f"{where}: settable is {value.fset is not None}"
                continue
            assert len(defs) == 1, f"{where}: stubbed {len(defs)} times"
            assert ("staticmethod" in decorator_names(defs[0])) == isinstance(value, staticmethod), where
            assert stub_signature(defs[0], method=True) == bound_signature(getattr(cls, member), member), where


@pytest.mark.parametrize("name", MODULES)
def test_what_a_stub_imports_from_a_sibling_module_exists(name):
    for node in ast.walk(stub(name)):
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            sibling = load(node.module)
            for alias in node.names:
                assert hasattr(sibling, alias.name), f"{name}.pyi imports {node.module}.{alias.name}"
