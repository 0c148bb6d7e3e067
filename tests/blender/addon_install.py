"""Installs and enables the add-on in the running Blender, as the in-Blender tests need it.

Each function returns the enabled package module and raises RuntimeError saying what
failed. Works in Blender and in the bpy module (where ``import bpy`` must come first:
it puts Blender's own modules such as addon_utils on sys.path).
"""

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
EXTENSION_PACKAGE = "bl_ext.user_default.arap_gs"


def _enable(name="arap_gs"):
    import bpy  # noqa: F401  (first: see the module docstring)
    import addon_utils

    module = addon_utils.enable(name, default_set=True, handle_error=None)
    if module is None:
        raise RuntimeError(f"enabling the add-on {name} failed")
    return module


def install_zip(zip_path):
    """The legacy installer (Edit > Preferences > Add-ons > Install), into BLENDER_USER_SCRIPTS."""
    import bpy

    result = bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
    if result != {"FINISHED"}:
        raise RuntimeError(f"installing {zip_path} failed: {result}")
    return _enable()


def install_extension(zip_path):
    """Blender 4.2+: the zip as an extension of the "user_default" repository
    (BLENDER_USER_EXTENSIONS), i.e. the package bl_ext.user_default.arap_gs; ``arap_gs``
    and its submodules are then aliases of the same module objects (module_alias.py)."""
    import bpy

    result = bpy.ops.extensions.package_install_files(filepath=zip_path, repo="user_default",
                                                      enable_on_install=True)
    module = sys.modules.get(EXTENSION_PACKAGE)
    if result != {"FINISHED"} or module is None:
        raise RuntimeError(f"installing {zip_path} as an extension failed: {result}")
    sys.path.insert(0, HERE)
    from module_alias import alias_package

    alias_package("arap_gs", EXTENSION_PACKAGE)
    return module


def enable_from(folder):
    """The arap_gs package found in folder (a source tree), without installing it."""
    sys.path.insert(0, folder)
    return _enable()



def finish(module, status):
    """Disables the add-on (its unregister runs; a failure there makes status 1) and ends the
    process with status through sys.exit, so that Blender and the bpy module shut down as they do
    for a user's script: a crash at exit (Blender 4.2's bpy module crashed there while a property
    callback kept ``bpy`` alive: bridge/callback_forwarding.py) shows in the exit status."""
    import addon_utils

    try:
        addon_utils.disable(module.__name__, default_set=False, handle_error=None)
    except Exception as exc:  # noqa: BLE001 - reported through the exit status
        print(f"disabling the add-on {module.__name__} failed: {exc!r}", flush=True)
        status = status or 1
    sys.stdout.flush()
    sys.stderr.flush()
    sys.exit(status)
