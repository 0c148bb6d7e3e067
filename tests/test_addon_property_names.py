"""No property the add-on declares hides an attribute Blender gives the class it is declared on.

An operator property named ``layout`` once made File > Export's options blank: Blender's
``Operator.__getattribute__`` answers a declared property before the operator's own
attributes, so ``self.layout`` in draw() was the property's string. Checked without Blender,
on the add-on's source, against the names real Blender builds list for each type
(tests/blender_type_attributes.json, written by tests/blender/type_attributes.py in each lane
and checked there to be current by tests/blender/check_api.py).
"""

import ast
import json

import pytest

from conftest import ROOT

ADDON = ROOT / "addon" / "arap_gs" / "blender"
TABLE = json.loads((ROOT / "tests" / "blender_type_attributes.json").read_text())
BLENDER_TYPES = ("Operator", "Panel", "Menu", "AddonPreferences", "PropertyGroup", "UIList")


def blender_names(type_name):
    """The attribute names of bpy.types.<type_name> in any Blender the table holds."""
    return set().union(*(set(per_version[type_name]) for per_version in TABLE.values()))


def base_names(node):
    """The names of a class's bases: ``bpy.types.Operator`` -> "Operator", ``Mixin`` -> "Mixin"."""
    names = []
    for base in node.bases:
        if isinstance(base, ast.Attribute):
            names.append(base.attr)
        elif isinstance(base, ast.Name):
            names.append(base.id)
    return names


def declared_properties(node):
    """(name, line) of each ``name: SomethingProperty(...)`` annotation in a class body."""
    for statement in node.body:
        if (isinstance(statement, ast.AnnAssign) and isinstance(statement.target, ast.Name)
                and isinstance(statement.annotation, ast.Call)):
            function = statement.annotation.func
            called = function.attr if isinstance(function, ast.Attribute) else getattr(function, "id", "")
            if called.endswith("Property") or called == "file_filter":
                yield statement.target.id, statement.lineno


def blender_type_of(name, classes, seen=()):
    """The Blender type a class of the module derives from, through the module's own mixins."""
    if name in BLENDER_TYPES:
        return name
    node = classes.get(name)
    if node is None or name in seen:
        return None
    for base in base_names(node):
        found = blender_type_of(base, classes, seen + (name,))
        if found:
            return found
    return None


def properties_by_blender_type():
    """[(file:line, class, property, Blender type)] for every property declared on a class that
    is (or is mixed into) a subclass of a Blender type."""
    found = []
    for path in sorted(ADDON.rglob("*.py")):
        tree = ast.parse(path.read_text(), str(path))
        classes = {node.name: node for node in ast.walk(tree) if isinstance(node, ast.ClassDef)}
        users = {}  # mixin name -> the Blender type of a class that uses it
        for node in classes.values():
            kind = blender_type_of(node.name, classes)
            for base in base_names(node):
                if kind and base in classes:
                    users.setdefault(base, kind)
        for node in classes.values():
            kind = blender_type_of(node.name, classes) or users.get(node.name)
            if kind is None:
                continue
            for prop, line in declared_properties(node):
                found.append((f"{path.relative_to(ROOT)}:{line}", node.name, prop, kind))
    return found


def test_the_table_comes_from_blender_builds():
    assert "3.4.1" in TABLE  # Debian's Blender, the window lane
    for per_version in TABLE.values():
        assert set(per_version) == set(BLENDER_TYPES)
        assert {"layout", "report", "properties", "name", "bl_idname"} <= set(per_version["Operator"])


def test_the_scan_finds_the_operator_properties():
    """The check sees what it checks: the export operator's settings, a mixin's handle name."""
    found = {(cls, prop): kind for _, cls, prop, kind in properties_by_blender_type()}
    assert found[("ARAPGS_OT_export_ply", "file_format")] == "Operator"
    assert found[("ARAPGS_OT_export_ply", "ply_layout")] == "Operator"
    assert found[("HandleOperator", "handle_name")] == "Operator"
    assert found[("ARAPGS_Preferences", "prior")] == "AddonPreferences"


@pytest.mark.parametrize("where, cls, prop, kind", properties_by_blender_type())
def test_no_property_hides_a_blender_attribute(where, cls, prop, kind):
    assert prop not in blender_names(kind), (
        f"{where}: {cls}.{prop} hides bpy.types.{kind}.{prop}; give the property another name")
