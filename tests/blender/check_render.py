"""The render engine "Gaussian Splat" and the Blender-to-OpenCV camera conversion."""

import bpy
import numpy as np
import pytest
from bpy_extras.object_utils import world_to_camera_view
from mathutils import Vector

CAMERAS = [  # sensor fit, resolution, pixel aspect, lens shift
    ("AUTO", (1920, 1080), (1, 1), (0.1, -0.05)),
    ("AUTO", (500, 900), (1, 1), (0.0, 0.2)),
    ("HORIZONTAL", (600, 900), (1, 1), (-0.15, 0.0)),
    ("VERTICAL", (640, 480), (2, 1), (0.05, 0.1)),
    ("AUTO", (400, 300), (1, 3), (0.0, 0.0)),
]


def make_camera(location=(0.3, -4.0, 1.2), target=(0.0, 0.0, 0.0)):
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    bpy.context.scene.collection.objects.link(cam)
    cam.location = location
    cam.rotation_euler = (Vector(target) - Vector(location)).to_track_quat("-Z", "Y").to_euler()
    bpy.context.scene.camera = cam
    bpy.context.view_layer.update()
    return cam


@pytest.mark.parametrize("kind", ["PERSP", "ORTHO"])
@pytest.mark.parametrize("fit,resolution,aspect,shift", CAMERAS)
def test_camera_projects_like_blender(fresh, fit, resolution, aspect, shift, kind):
    from arap_gs.blender.adapter import render_view
    from arap_gs.bridge import camera as bc

    scene = bpy.context.scene
    scene.render.resolution_x, scene.render.resolution_y = resolution
    scene.render.resolution_percentage = 50
    scene.render.pixel_aspect_x, scene.render.pixel_aspect_y = aspect
    cam = make_camera()
    cam.data.type = kind
    cam.data.sensor_fit = fit
    cam.data.lens = 35.0
    cam.data.ortho_scale = 3.5
    cam.data.sensor_height = 20.0
    cam.data.shift_x, cam.data.shift_y = shift
    bpy.context.view_layer.update()
    camera = bc.opencv_camera(render_view.blender_camera(scene, cam))
    assert camera.orthographic == (kind == "ORTHO")
    w, h = camera.width, camera.height
    assert (w, h) == (resolution[0] // 2, resolution[1] // 2)

    rng = np.random.default_rng(0)
    points = rng.uniform(-1.5, 1.5, size=(200, 3))
    uvz = camera.project(points)
    for p, (u, v, z) in zip(points, uvz):
        ndc = world_to_camera_view(scene, cam, Vector(p))  # Blender's own: (0, 0) is the bottom-left corner
        assert z == pytest.approx(ndc.z, rel=1e-6)
        assert u == pytest.approx(ndc.x * w, abs=1e-3)
        assert v == pytest.approx((1.0 - ndc.y) * h, abs=1e-3)


def test_panoramic_camera_is_refused(fresh):
    from arap_gs.blender.adapter import render_view

    cam = make_camera()
    cam.data.type = "PANO"
    with pytest.raises(ValueError, match="perspective and orthographic cameras only"):
        render_view.blender_camera(bpy.context.scene, cam)


def read_png(path):
    image = bpy.data.images.load(str(path))
    w, h = image.size
    pixels = np.array(image.pixels[:], dtype=np.float32).reshape(h, w, 4)[::-1]  # row 0 at the top
    bpy.data.images.remove(image)
    return pixels


def setup_render(data, tmp_path, background=(0.2, 0.4, 0.1)):
    from arap_gs.blender import compat

    assert bpy.ops.arap_gs.import_ply(filepath=str(data("playbot/playbot_lod5.ply")), axis="Y_DOWN") == {"FINISHED"}
    obj = bpy.context.active_object
    obj.location = (0.6, 0.0, 0.0)
    scene = bpy.context.scene
    scene.world = bpy.data.worlds.new("World")
    scene.world.color = background
    if scene.world.node_tree is not None:  # 5.x worlds always use their nodes (use_nodes is gone)
        background_node = [n for n in scene.world.node_tree.nodes if n.type == "BACKGROUND"][0]
        background_node.inputs["Color"].default_value = (*background, 1.0)
        background_node.inputs["Strength"].default_value = 1.0
    else:
        scene.world.use_nodes = False
    scene.render.engine = "ARAPGS_SPLAT"
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = 160, 120, 100
    scene.render.image_settings.file_format = "PNG"
    scene.render.dither_intensity = 0.0  # Blender dithers 8-bit output by default
    scene.render.filepath = str(tmp_path / "f12.png")
    assert scene.view_settings.view_transform == "Standard"  # set by the import
    assert compat.eevee_engine_id() in bpy.types.RenderSettings.bl_rna.properties["engine"].enum_items.keys()
    cam = make_camera(location=(0.6, -4.5, 0.6), target=(0.6, 0.0, 0.6))
    return obj, cam, scene


@pytest.mark.parametrize("kind", ["PERSP", "ORTHO"])
def test_f12_renders_the_splat_over_the_world_colour(fresh, data, tmp_path, addon, kind):
    from arap_gs.blender.adapter import render_view
    from arap_gs.bridge import camera as bc
    from arap_gs.bridge import display as disp

    obj, cam, scene = setup_render(data, tmp_path)
    cam.data.type, cam.data.ortho_scale = kind, 4.0  # orthographic: the whole splat in the frame
    assert bpy.ops.render.render(write_still=True) == {"FINISHED"}
    png = read_png(tmp_path / "f12.png")
    assert png.shape == (120, 160, 4)

    expected_bg = disp.linear_to_srgb(np.array(scene.world.color))
    np.testing.assert_allclose(png[0, 0, :3], expected_bg, atol=1.5 / 255)
    np.testing.assert_allclose(png[-1, -1, :3], expected_bg, atol=1.5 / 255)
    covered = np.abs(png[..., :3] - expected_bg).max(axis=2) > 4 / 255
    assert 0.02 < covered.mean() < 0.6

    # Where the content is: around the projection of the splat's centre (image orientation and flips).
    world_centre = Vector(render_view.world_scene(obj).means.mean(axis=0).tolist())
    ndc = world_to_camera_view(scene, cam, world_centre)
    rows, cols = np.nonzero(covered)
    assert abs(cols.mean() - ndc.x * 160) < 16 and abs(rows.mean() - (1 - ndc.y) * 120) < 16

    # The same pixels as the rasterizer called directly (8-bit PNG rounding apart).
    camera = bc.opencv_camera(render_view.blender_camera(scene, cam))
    direct = addon.render(render_view.world_scene(obj), camera, background=expected_bg.tolist())
    np.testing.assert_allclose(png[..., :3], np.clip(direct["rgb"], 0, 1), atol=1.5 / 255)


def test_persistent_data_renders_the_splat_as_it_is_now(fresh, data, tmp_path, addon):
    """Persistent Data (scene.render.use_persistent_data) keeps the engine (and its rasterizer) between renders:
    a second F12 after the splat moved shows it where it is now, as the rasterizer called directly."""
    from arap_gs.blender.adapter import render_view
    from arap_gs.bridge import camera as bc
    from arap_gs.bridge import display as disp

    obj, cam, scene = setup_render(data, tmp_path)
    scene.render.use_persistent_data = True
    assert bpy.ops.render.render(write_still=True) == {"FINISHED"}
    first = read_png(tmp_path / "f12.png")
    obj.location.x -= 0.5
    bpy.context.view_layer.update()
    assert bpy.ops.render.render(write_still=True) == {"FINISHED"}
    second = read_png(tmp_path / "f12.png")
    assert np.abs(second - first).max() > 0.2  # the splat moved in the picture
    camera = bc.opencv_camera(render_view.blender_camera(scene, cam))
    background = disp.linear_to_srgb(np.array(scene.world.color)).tolist()
    direct = addon.render(render_view.world_scene(obj), camera, background=background)
    np.testing.assert_allclose(second[..., :3], np.clip(direct["rgb"], 0, 1), atol=1.5 / 255)


def test_transparent_film_keeps_alpha(fresh, data, tmp_path):
    obj, cam, scene = setup_render(data, tmp_path)
    scene.render.film_transparent = True
    scene.render.image_settings.color_mode = "RGBA"
    assert bpy.ops.render.render(write_still=True) == {"FINISHED"}
    png = read_png(tmp_path / "f12.png")
    assert png[0, 0, 3] == 0.0 and png[..., 3].max() > 0.9


def test_render_without_splats_reports(fresh, tmp_path):
    scene = bpy.context.scene
    scene.render.engine = "ARAPGS_SPLAT"
    make_camera()
    scene.render.resolution_x, scene.render.resolution_y = 32, 32
    from arap_gs.blender.render_engine import render_depsgraph

    with pytest.raises(ValueError, match="no visible Gaussian splat"):
        render_depsgraph(bpy.context.evaluated_depsgraph_get())


@pytest.mark.parametrize("quality", [False, True])
def test_eevee_draws_the_points_display_only_where_the_colour_overlay_rules_say(fresh, data, tmp_path, quality):
    """Which displays EEVEE draws (F12 with EEVEE as the scene's engine: the engine that draws
    Material Preview), as bridge.colour_overlay assumes: Quality's shards always, the Points
    display only from EEVEE Next (4.2) on; below that the colour overlay draws Points in Material
    Preview. Mesh splats only: from 5.3 on a splat is Blender's native object, without the display."""
    from arap_gs.blender import compat
    from arap_gs.bridge import colour_overlay as rules

    if compat.has_native_splats():
        pytest.skip("Blender draws native splats itself (5.3+): no Geometry Nodes display")
    obj, cam, scene = setup_render(data, tmp_path)
    obj.arap_gs.display_quality = quality
    scene.render.engine = compat.eevee_engine_id()
    scene.eevee.taa_render_samples = 1  # coverage only: one sample is enough
    scene.render.film_transparent = True
    scene.render.image_settings.color_mode = "RGBA"
    assert bpy.ops.render.render(write_still=True) == {"FINISHED"}
    alpha = read_png(tmp_path / "f12.png")[..., 3]
    drawn = (alpha > 0.1).mean()
    print(f"EEVEE {bpy.app.version_string}, {'Quality' if quality else 'Points'}: {drawn:.3f} of the image drawn")
    if quality or rules.eevee_draws_point_clouds(bpy.app.version):
        assert 0.02 < drawn < 0.6, drawn
    else:
        assert drawn == 0.0, drawn  # EEVEE Legacy: nothing of a point cloud
