"""The attribute names of the Blender types the add-on subclasses, as this Blender has them.

A property an add-on class declares under one of these names hides Blender's own attribute
(an export operator's ``layout`` property once made ``self.layout`` a string, and its draw()
failed on every redraw). tests/test_addon_property_names.py checks the add-on's property names
against tests/blender_type_attributes.json, which holds these names per Blender version;
tests/blender/check_api.py checks in every lane that the file holds this Blender's names.
Run inside a Blender to print them, or to write them into the file:

    blender -b --factory-startup --python tests/blender/type_attributes.py -- [--update FILE]
"""

import json
import os
import sys

TYPES = ("Operator", "Panel", "Menu", "AddonPreferences", "PropertyGroup", "UIList")


def attribute_names(type_name):
    """Every name ``bpy.types.<type_name>`` answers to: Python attributes, RNA properties, functions."""
    import bpy

    cls = getattr(bpy.types, type_name)
    names = set(dir(cls))
    names.update(p.identifier for p in cls.bl_rna.properties)
    names.update(f.identifier for f in cls.bl_rna.functions)
    return sorted(n for n in names if not n.startswith("__"))


def this_blender():
    """{type name: sorted attribute names} of the running Blender."""
    return {name: attribute_names(name) for name in TYPES}


def version():
    import bpy

    return ".".join(str(v) for v in bpy.app.version)


def update(path):
    """Writes this Blender's names into the JSON file at ``path`` (other versions kept)."""
    table = json.load(open(path)) if os.path.exists(path) else {}
    table[version()] = this_blender()
    temporary = path + ".tmp"
    with open(temporary, "w") as f:
        json.dump(dict(sorted(table.items())), f, indent=1)
        f.write("\n")
    os.replace(temporary, path)


if __name__ == "__main__":
    import bpy  # noqa: F401  (the bpy module: first)

    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if "--update" in args:
        update(args[args.index("--update") + 1])
    else:
        print(json.dumps({version(): this_blender()}, indent=1))
