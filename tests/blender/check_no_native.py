"""Run with a copy of the package that has no compiled module (see test_blender.py)."""

import bpy


def test_registers_and_explains_without_the_engine(addon):
    assert not addon.native_available()
    message = addon.native_error()
    assert "could not be loaded" in message and "build" in message
    assert hasattr(bpy.types, "ARAPGS_PT_main")


def test_panel_draws_the_reason(addon):
    """Draws the panel into a recording layout stand-in and reads what it says."""
    from arap_gs.blender import panels

    lines = []

    class Recorder:
        alert = False

        def box(self):
            return self

        def row(self, **kwargs):
            return self

        def label(self, text="", icon="NONE"):
            lines.append(text)

        def operator(self, *args, **kwargs):
            return self

        def prop(self, *args, **kwargs):
            pass

    panels.draw_native_missing(Recorder(), bpy.context)
    text = " ".join(lines)
    assert "Native engine not loaded" in text and "could not be loaded" in text


def test_import_reports_the_reason(addon, data):
    import pytest

    with pytest.raises(RuntimeError, match="could not be loaded"):
        bpy.ops.arap_gs.import_ply(filepath=str(data("playbot/playbot_lod5.ply")))
