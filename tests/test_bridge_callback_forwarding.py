"""bridge/callback_forwarding.forward: property callbacks that reach their function by name only.

Blender keeps property callbacks alive from C; a callback whose module imports bpy kept the bpy
module alive through Python's shutdown, and Blender 4.2's bpy module then crashed at exit
(tests/blender/check_install.py checks every registered callback in every lane; here the
forwarder itself and the add-on's sources)."""

import ast
import pathlib
import sys
import types

import pytest

from arap_gs.bridge import callback_forwarding
from arap_gs.bridge.callback_forwarding import forward
from conftest import ROOT

BLENDER = ROOT / "addon" / "arap_gs" / "blender"
PROPERTY_TYPES = {"BoolProperty", "BoolVectorProperty", "IntProperty", "IntVectorProperty", "FloatProperty",
                  "FloatVectorProperty", "StringProperty", "EnumProperty", "PointerProperty",
                  "CollectionProperty"}


def test_forward_calls_the_function_it_names_at_each_call():
    module = types.ModuleType("arapgs_forward_probe")
    module.first = lambda self, context: ("first", self, context)
    sys.modules[module.__name__] = module
    try:
        callback = forward(module.__name__, "first")
        assert callback("a", "b") == ("first", "a", "b")
        module.first = lambda self, context: ("replaced", self, context)  # looked up at the call
        assert callback(1, 2) == ("replaced", 1, 2)
        getter = forward(module.__name__, "get", 1)
        module.get = lambda self: self * 2
        assert getter(21) == 42
        assert callback.__code__.co_argcount == 2 and getter.__code__.co_argcount == 1  # Blender checks these
    finally:
        del sys.modules[module.__name__]
    assert callback(1, 2) is None  # its module gone (as during shutdown): nothing is called


def test_forward_holds_no_reference_to_its_target():
    callback = forward("arap_gs.blender.properties", "_edit_changed")
    referenced = set(callback.__code__.co_names) | set(callback.__globals__) & {"bpy"}
    assert "bpy" not in referenced and "bpy" not in vars(callback_forwarding)
    assert all(isinstance(cell.cell_contents, str) for cell in callback.__closure__)
    with pytest.raises(ValueError):
        forward("m", "f", 3)


def callbacks_in(path):
    """(line, property type, keyword, is forwarded) of every callable-looking callback keyword."""
    tree = ast.parse(path.read_text())
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and getattr(node.func, "id", getattr(node.func, "attr", None)) in PROPERTY_TYPES:
            for kw in node.keywords:
                if kw.arg in ("update", "get", "set", "poll") or (kw.arg == "items" and not isinstance(
                        kw.value, (ast.List, ast.Tuple, ast.Name))):
                    forwarded = isinstance(kw.value, ast.Call) and getattr(kw.value.func, "id", "") == "forward"
                    out.append((node.lineno, node.func.id if hasattr(node.func, "id") else node.func.attr, kw.arg,
                                forwarded))
    return out


def test_every_property_callback_in_the_addon_is_forwarded():
    found = [(path.relative_to(ROOT), *c) for path in BLENDER.rglob("*.py") for c in callbacks_in(path)]
    assert found, "no property callbacks found: the scan is broken"
    assert [f for f in found if not f[-1]] == []
    # items= given as a name must name a list, not a function
    for path in BLENDER.rglob("*.py"):
        tree = ast.parse(path.read_text())
        functions = {n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}
        for node in ast.walk(tree):
            if isinstance(node, ast.keyword) and node.arg == "items" and isinstance(node.value, ast.Name):
                assert node.value.id not in functions, f"{path}: items={node.value.id} is a function: forward it"


def test_every_timer_the_addon_registers_is_forwarded():
    """bpy.app.timers holds its functions from C as property callbacks are held (and Blender 4.2 lost
    one on a file load without releasing it): each registered timer is a module-level forward(...)."""
    registered = []
    for path in BLENDER.rglob("*.py"):
        tree = ast.parse(path.read_text())
        forwarded = {t.id for n in ast.walk(tree) if isinstance(n, ast.Assign) and isinstance(n.value, ast.Call)
                     and getattr(n.value.func, "id", "") == "forward" for t in n.targets if isinstance(t, ast.Name)}
        for node in ast.walk(tree):
            if (isinstance(node, ast.Call) and getattr(node.func, "attr", "") == "register"
                    and getattr(getattr(node.func, "value", None), "attr", "") == "timers"):
                name = getattr(node.args[0], "id", None)
                registered.append((path.name, name))
                assert name in forwarded, f"{path}: bpy.app.timers.register({name}) is not a forward(...)"
    assert len(registered) >= 2, registered
