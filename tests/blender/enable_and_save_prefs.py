"""Installs the add-on zip given after "--", enables it and saves the user preferences
(into BLENDER_USER_CONFIG), as a user does once; later Blender runs then load it.
``--set NAME=VALUE`` (after the zip, repeatable) changes an add-on preference first."""

import sys

import addon_utils
import bpy

args = sys.argv[sys.argv.index("--") + 1:]
zip_path = args[0]
assert bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True) == {"FINISHED"}
assert addon_utils.enable("arap_gs", default_set=True) is not None
prefs = bpy.context.preferences.addons["arap_gs"].preferences
for i, arg in enumerate(args):
    if arg == "--set":
        key, value = args[i + 1].split("=", 1)
        setattr(prefs, key, type(getattr(prefs, key))(value))
bpy.ops.wm.save_userpref()
