"""Run in a second Blender start with the user configuration a first start saved
(tests/blender/enable_and_save_prefs.py --set live_nodes=...): writes what that start
finds into the JSON file given after "--"."""

import json
import sys

import bpy

out = sys.argv[sys.argv.index("--") + 1]
addons = bpy.context.preferences.addons
name = next((n for n in addons.keys() if n == "arap_gs" or n.endswith(".arap_gs")), None)
found = {"enabled": name is not None, "module": name}
if name is not None:
    prefs = addons[name].preferences
    found["preferences"] = {key: getattr(prefs, key) for key in ("live_nodes", "viewport_scale", "settle_delay")}
    found["operators"] = all(hasattr(bpy.ops.arap_gs, op) for op in ("import_ply", "deform", "add_handle"))
    found["panel"] = hasattr(bpy.types, "ARAPGS_PT_main")
with open(out, "w") as f:
    json.dump(found, f)
