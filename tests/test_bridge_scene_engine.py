"""The render engine a scene gets when a splat is imported into it (pure logic, no Blender)."""

import pytest

from arap_gs.bridge.scene_engine import SPLAT_ENGINE, engine_after_import, renders_geometry


@pytest.mark.parametrize("engine", ["BLENDER_EEVEE", "BLENDER_EEVEE_NEXT", "BLENDER_WORKBENCH"])
def test_a_scene_of_splats_alone_gets_the_splat_engine(engine):
    assert engine_after_import(engine, other_geometry=0, native=False) == SPLAT_ENGINE


@pytest.mark.parametrize("engine, others, native", [
    ("BLENDER_EEVEE", 1, False),        # the default cube: Gaussian Splat would drop it from F12
    ("CYCLES", 0, False),               # Cycles renders the display's points and shards in their colours
    (SPLAT_ENGINE, 0, False),           # already
    ("BLENDER_EEVEE", 0, True),         # Blender 5.3's own splats: every engine draws them
])
def test_other_scenes_keep_their_engine(engine, others, native):
    assert engine_after_import(engine, other_geometry=others, native=native) is None


def test_what_counts_as_other_geometry():
    assert renders_geometry("MESH", hide_render=False, is_splat=False)
    assert not renders_geometry("MESH", hide_render=False, is_splat=True)   # another splat
    assert not renders_geometry("MESH", hide_render=True, is_splat=False)   # left out of renders
    for kind in ("LIGHT", "CAMERA", "EMPTY", "SPEAKER", "LIGHT_PROBE"):     # handles are empties
        assert not renders_geometry(kind, hide_render=False, is_splat=False)
