"""Installs the add-on zip given as the first argument, enables it and saves the user
preferences (into BLENDER_USER_CONFIG), as a user does once; later Blender runs then load it.

    blender -b --factory-startup --python enable_and_save_prefs.py -- ZIP [--set NAME=VALUE]...
    python enable_and_save_prefs.py ZIP --extension [--set NAME=VALUE]...     (the bpy module)

``--set NAME=VALUE`` (repeatable) changes an add-on preference first; ``--extension``
installs the zip as a Blender 4.2+ extension instead of with the legacy installer."""

import os
import sys

import bpy  # first: with the bpy module it puts addon_utils on sys.path
import addon_utils

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:]
zip_path = args[0]
if "--extension" in args:
    import addon_install

    package = addon_install.install_extension(zip_path).__name__
else:
    assert bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True) == {"FINISHED"}
    package = "arap_gs"
    assert addon_utils.enable(package, default_set=True) is not None
prefs = bpy.context.preferences.addons[package].preferences
for i, arg in enumerate(args):
    if arg == "--set":
        key, value = args[i + 1].split("=", 1)
        setattr(prefs, key, type(getattr(prefs, key))(value))
assert bpy.ops.wm.save_userpref() == {"FINISHED"}
if getattr(bpy.app, "module", not bpy.app.binary_path):  # the bpy module: end as the checks do (4.2 crashes at exit)
    import addon_install

    addon_install.finish(sys.modules[package], 0)
