"""Run in a second Blender start with the user configuration a first start saved
(tests/blender/enable_and_save_prefs.py --set live_nodes=...): writes what that start
finds into the JSON file given as the first argument.

    blender -b --python second_start.py -- OUT.json                 (a normal start reads the preferences)
    python second_start.py OUT.json --read-userpref                 (the bpy module starts from factory
                                                                     settings: read them as Blender's start does)
"""

import json
import os
import sys

import bpy

args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:]
out = args[0]
if "--read-userpref" in args:
    assert bpy.ops.wm.read_userpref() == {"FINISHED"}


def registered(operator):
    """True when bpy.ops.arap_gs.<operator> is a registered operator (bpy.ops names any attribute)."""
    try:
        getattr(bpy.ops.arap_gs, operator).get_rna_type()
        return True
    except (KeyError, AttributeError, RuntimeError):
        return False


addons = bpy.context.preferences.addons
name = next((n for n in addons.keys() if n == "arap_gs" or n.endswith(".arap_gs")), None)
found = {"enabled": name is not None, "module": name}
if name is not None:
    prefs = addons[name].preferences
    found["preferences"] = {key: getattr(prefs, key) for key in ("live_nodes", "viewport_scale", "settle_delay")}
    found["operators"] = all(registered(op) for op in ("import_ply", "deform", "add_handle"))
    found["panel"] = hasattr(bpy.types, "ARAPGS_PT_main")
with open(out, "w") as f:
    json.dump(found, f)
if name is not None and getattr(bpy.app, "module", not bpy.app.binary_path):  # the bpy module: as the checks end
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import addon_install

    addon_install.finish(sys.modules[name], 0)
