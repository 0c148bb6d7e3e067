"""What a refinement of a splat object needs from Blender, and writing its result back.

Everything is in the splat's local frame (the file's axes), where the engine works:
the deformed scene is the object's current state, the original its rest state,
scene cameras are converted with the object's placement (which must be rigid).
"""

import numpy as np

from ...bridge import camera as bc
from . import render_view
from . import splat_object as so

CAMERA_SOURCES = ("ORBIT", "SCENE", "DATASET")


def scene_pair(obj):
    """(deformed, original) Scenes of an edited splat object; ValueError when it is not edited."""
    if not so.has_rest_copies(obj):
        raise ValueError(f"{obj.name!r} is not deformed: refinement adapts the appearance after a Deform")
    return so.scene_from_object(obj, keep_layout=False), so.scene_from_object(obj, rest=True, keep_layout=False)


def local_up(obj):
    """(3,) the data-frame direction that the object shows as Blender's up (+Z)."""
    rotation = np.array(obj.matrix_world, dtype=np.float64)[:3, :3]
    rotation /= np.linalg.norm(rotation, axis=0)
    return rotation.T @ np.array([0.0, 0.0, 1.0])


def scene_cameras(scene, obj, size):
    """Every camera object of ``scene`` as an arap_gs.Camera in the splat's frame, longest side ``size``."""
    from ...cameras import resize_camera

    cameras = []
    for camera_object in sorted((o for o in scene.objects if o.type == "CAMERA"), key=lambda o: o.name):
        cam = render_view.blender_camera(scene, camera_object)
        opencv = bc.opencv_camera(cam, data_to_world=np.array(obj.matrix_world), name=camera_object.name)
        longest = max(opencv.width, opencv.height)
        w = max(1, round(opencv.width * size / longest))
        h = max(1, round(opencv.height * size / longest))
        cameras.append(resize_camera(opencv, w, h))
    if not cameras:
        raise ValueError(f"scene {scene.name!r} has no cameras: add some, or refine from an automatic orbit")
    return cameras

