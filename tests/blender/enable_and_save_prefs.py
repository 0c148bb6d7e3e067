"""Installs the add-on zip given after "--", enables it and saves the user preferences
(into BLENDER_USER_CONFIG), as a user does once; later Blender runs then load it."""

import sys

import addon_utils
import bpy

zip_path = sys.argv[sys.argv.index("--") + 1]
assert bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True) == {"FINISHED"}
assert addon_utils.enable("arap_gs", default_set=True) is not None
bpy.ops.wm.save_userpref()
