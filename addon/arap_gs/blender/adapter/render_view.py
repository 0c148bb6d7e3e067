"""What the render engine needs from a Blender scene: the splat objects in
world space, the scene camera as an OpenCV camera, and the background."""

import numpy as np

from ...bridge import camera as bc
from ...bridge import compose
from ...bridge.render_pixels import to_render_pixels  # noqa: F401 (the render engine's and the viewport's)
from . import splat_object as so

IDENTITY_TOLERANCE = 1e-6


def blender_camera(scene, camera_object):
    """The scene camera's numbers (bridge.camera.BlenderCamera); ValueError for unsupported cameras."""
    if camera_object is None or camera_object.type != "CAMERA":
        raise ValueError(f"scene {scene.name!r} has no camera: add one and make it the scene camera")
    data = camera_object.data
    if data.type not in ("PERSP", "ORTHO"):
        raise ValueError(f"camera {camera_object.name!r} is {data.type.lower()}: the splat renderer supports "
                         "perspective and orthographic cameras only")
    render = scene.render
    scale = render.resolution_percentage / 100.0
    return bc.BlenderCamera(
        matrix_world=np.array(camera_object.matrix_world, dtype=np.float64), lens=data.lens,
        sensor_width=data.sensor_width, sensor_height=data.sensor_height, sensor_fit=data.sensor_fit,
        shift_x=data.shift_x, shift_y=data.shift_y,
        width=max(1, int(render.resolution_x * scale)), height=max(1, int(render.resolution_y * scale)),
        pixel_aspect_x=render.pixel_aspect_x, pixel_aspect_y=render.pixel_aspect_y,
        type=data.type, ortho_scale=data.ortho_scale)


def world_scene(obj, matrix_world=None, depsgraph=None):
    """A splat object's current Gaussians in world space (arap_gs.Scene).

    With a depsgraph the Gaussians come from its evaluated copy of the object's data.
    """
    from ... import transform_scene

    data = depsgraph.id_eval_get(obj.data) if depsgraph is not None else None
    scene = so.scene_from_object(obj, rest=False, keep_layout=False, data=data)
    matrix = np.array(obj.matrix_world if matrix_world is None else matrix_world, dtype=np.float64)
    if not np.allclose(matrix, np.eye(4), atol=IDENTITY_TOLERANCE):
        transform_scene(scene, matrix)
    return scene


def visible_splats(depsgraph):
    """[(original object, world matrix)] of the splat objects this depsgraph renders."""
    found = []
    for instance in depsgraph.object_instances:
        obj = instance.object.original
        if not instance.is_instance and so.is_splat(obj):
            found.append((obj, np.array(instance.matrix_world, dtype=np.float64)))
    return found


def scene_for_render(depsgraph):
    """Every visible splat of the depsgraph as one world-space Scene."""
    splats = visible_splats(depsgraph)
    if not splats:
        raise ValueError("nothing to render: the scene has no visible Gaussian splat objects")
    return compose.concatenate_scenes([world_scene(obj, matrix, depsgraph) for obj, matrix in splats])


def world_background(scene):
    """(3,) linear RGB of the world: its Background node colour times strength, or world.color."""
    world = scene.world
    if world is None:
        return np.zeros(3)
    if getattr(world, "use_nodes", True) and world.node_tree is not None:  # 5.x: always nodes
        for node in world.node_tree.nodes:
            if node.type == "BACKGROUND" and not node.inputs["Color"].is_linked:
                color = np.array(node.inputs["Color"].default_value[:3], dtype=np.float64)
                return color * node.inputs["Strength"].default_value
    return np.array(world.color[:3], dtype=np.float64)
