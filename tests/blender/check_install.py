"""The add-on as installed: where it was loaded from, and what it registered."""

import os

import bpy


def test_loaded_from_the_user_folder_when_installed(addon):
    user_scripts = os.environ.get("BLENDER_USER_SCRIPTS")
    if os.environ.get("ARAPGS_EXPECT_INSTALLED") == "1":
        assert addon.__file__.startswith(os.path.join(user_scripts, "addons", "arap_gs"))
    assert addon.native_available(), addon.native_error()
    native_file = addon.native.core().__file__
    assert os.path.dirname(native_file) == os.path.dirname(addon.__file__)


def test_menus_operators_and_panel_are_registered(addon):
    assert hasattr(bpy.ops.arap_gs, "import_ply") and hasattr(bpy.ops.arap_gs, "export_ply")
    assert hasattr(bpy.types, "ARAPGS_PT_main")
    from arap_gs.blender.preferences import preferences
    prefs = preferences()
    assert prefs.handle_radius > 0


def test_optional_capabilities_are_available_where_their_libraries_are(addon):
    """Every lane but the clean one has OpenImageIO and libtorch: nothing is reported missing."""
    import importlib

    capabilities = importlib.import_module(addon.__name__ + ".capabilities")
    assert capabilities.problems() == {}
    # The engine build this CPU runs (engine_choice.py): _core_avx2 where it has x86-64-v3, else _core.
    level = importlib.import_module(capabilities.__name__.rsplit(".", 1)[0] + "._cpu_level")
    stem = "_core_avx2" if level.runs_x86_64_v3() else "_core"
    assert capabilities.module_file(stem) == addon.native.core().__file__


def test_every_property_callback_reaches_its_function_by_name(addon):
    """Blender holds property callbacks from C; one whose module imports bpy kept the bpy module
    alive through Python's shutdown and crashed Blender 4.2 at exit. Every callback of every
    registered class must be a bridge.callback_forwarding.forward (a list of items is not a callback)."""
    import importlib

    blender = importlib.import_module(addon.__name__ + ".blender")
    found = []
    for cls in blender.CLASSES:
        for name, deferred in getattr(cls, "__annotations__", {}).items():
            keywords = getattr(deferred, "keywords", {})
            for key in ("update", "get", "set", "items", "poll"):
                value = keywords.get(key)
                if callable(value):
                    found.append((cls.__name__, name, key))
                    assert getattr(value, "target", None), f"{cls.__name__}.{name} {key}= is not forwarded"
    assert len(found) >= 10, found  # the edit parameters, the display, live and the export format
