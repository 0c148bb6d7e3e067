"""Cameras: the :class:`Camera` (pinhole, or orthographic), dataset loaders and orbit cameras.

Conventions (docs/cameras_and_images.md): OpenCV camera axes (x right, y down,
looking along +z); pose stored world-to-camera (``p_cam = R_wc @ p + t_wc``);
pixel (i, j) has its centre at (i + 0.5, j + 0.5), as in COLMAP. A pinhole
projects u = fx x/z + cx; ``Camera(..., orthographic=True)`` projects
u = fx x + cx (fx, fy in pixels per world unit) and must be placed behind what
it should see (the renderer culls camera z <= 0.2). Every loader, orbit and
look-at camera is a pinhole.

Supported camera files (:func:`load_cameras` detects which):

- a COLMAP sparse model (``cameras``/``images`` ``.txt`` or ``.bin``; the folder,
  a dataset folder with ``sparse/0``, or one of the model's files);
- a NeRF / instant-ngp / nerfstudio ``transforms.json`` (OpenGL camera axes,
  converted to OpenCV by flipping the camera's y and z axes);
- the ``cameras.json`` written by 3DGS training.

Only the pinhole projection is modelled: cameras with lens distortion are
replaced by their pinhole part, and the returned warnings say so.
"""


import numpy as np

from . import _validate as check
from .native import core

__all__ = [
    "Camera",
    "load_cameras",
    "read_colmap",
    "orbit_cameras",
    "orbit_radius",
    "look_at",
    "resize_camera",
    "estimate_up",
]


def __getattr__(name):
    if name == "Camera":
        return core().Camera
    raise AttributeError(name)


def load_cameras(path, images_dir=None, require_images=False):
    """Loads the cameras of a dataset; returns ``(cameras, info)``.

    ``cameras`` is a list of :class:`Camera` in file order, each with ``name``
    set to the image name the file gives. ``info`` is a dict:

    - ``format``: ``"colmap-text"``, ``"colmap-binary"``, ``"nerf-transforms"``
      or ``"3dgs-cameras"``; ``source``: the model folder or file read;
    - ``warnings``: list of str, everything approximated (distortion) or ignored;
    - ``image_paths``: list of str, the image file of each camera, ``""`` where
      none was found in ``images_dir`` (default: the format's usual place:
      ``<model>/../../images`` for COLMAP, the JSON file's folder otherwise).

    With ``require_images`` a missing image, or one whose size differs from its
    camera's, raises ValueError. Bad files raise ValueError naming the file (and
    line, for COLMAP text) and the problem.
    """
    images_dir = b"" if images_dir is None else check.path(images_dir, "images_dir")
    return core().load_cameras(check.path(path), images_dir, bool(require_images), _image_size_reader())


def _image_size_reader():
    """path -> (width, height) from the image header, or None without image support
    (then a transforms.json without w/h, and the size check, cannot use images).
    The image module is loaded only if the reader is called."""
    from . import images

    if not images.image_module_built():
        return None

    def size(path):
        info = images.read_image_info(path)
        return info["width"], info["height"]

    return size


def read_colmap(folder, points=True):
    """Reads a COLMAP sparse model (text or binary) as stored; returns a dict.

    Keys: ``cameras`` (list of dicts: id, model, width, height, params),
    ``images`` (list of dicts: id, qvec (4,) w x y z world-to-camera, tvec (3,),
    camera_id, name, points2d_xy (K, 2) pixels, points2d_point3d_id (K,) int64,
    -1 for none), ``pinhole_cameras`` (one :class:`Camera` per image),
    ``warnings``, ``binary``, ``folder`` and ``points``: ids (N,), xyz (N, 3)
    float64 world, rgb (N, 3) uint8, error (N,) pixels, and the tracks as
    track_offsets (N+1,), track_image_ids, track_point2d_index (point i is seen
    at [track_offsets[i], track_offsets[i+1])).
    """
    return core().read_colmap_model(check.path(folder, "folder"), bool(points))


def orbit_cameras(
    center,
    radius,
    count=8,
    elevations_deg=(15.0,),
    width=512,
    height=512,
    fov_x_deg=50.0,
    up=(0.0, -1.0, 0.0),
    start_azimuth_deg=0.0,
):
    """Cameras on circles around ``center`` that all look at it.

    One ring of ``count`` cameras per elevation (degrees above the plane normal
    to ``up``), ring after ring. ``up`` is the scene's up direction in world
    coordinates: (0, -1, 0) for the usual y-down COLMAP/3DGS capture, (0, 1, 0)
    for y-up scenes, (0, 0, 1) for z-up (Blender). Every camera has no roll (the
    image's up points along ``up``), fx = fy from the horizontal field of view,
    and the principal point at the image centre, so ``center`` lands on it.
    """
    elevations = [float(e) for e in np.atleast_1d(np.asarray(elevations_deg, dtype=np.float64))]
    return core().orbit_cameras(
        check.vector3(center, "center"),
        check.number(radius, "radius"),
        check.positive_int(count, "count"),
        elevations,
        check.positive_int(width, "width"),
        check.positive_int(height, "height"),
        check.number(fov_x_deg, "fov_x_deg"),
        check.vector3(up, "up"),
        check.number(start_azimuth_deg, "start_azimuth_deg"),
    )


def orbit_radius(box_min, box_max, fov_x_deg=50.0, width=512, height=512, margin=1.1):
    """Orbit radius at which the bounding sphere of the box fills the narrower
    field of view, times ``margin``."""
    lo, hi = check.vector3(box_min, "box_min"), check.vector3(box_max, "box_max")
    if np.any(hi < lo):
        check.refuse("box_max", f"a corner not below box_min {lo.tolist()}", hi)
    fov_x_deg = check.number_between(fov_x_deg, "fov_x_deg", 0, 180)
    w, h = check.positive_int(width, "width"), check.positive_int(height, "height")
    margin = check.number(margin, "margin")
    half_x = np.radians(fov_x_deg) / 2
    half_y = np.arctan(np.tan(half_x) * h / w)
    sphere = max(0.5 * float(np.linalg.norm(hi - lo)), 1e-9)
    return margin * sphere / np.sin(min(half_x, half_y))


def look_at(eye, target, up=(0.0, -1.0, 0.0), width=512, height=512, fov_x_deg=50.0):
    """A camera at ``eye`` looking at ``target``, image up along ``up`` (no roll)."""
    eye, target, up = check.vector3(eye, "eye"), check.vector3(target, "target"), check.vector3(up, "up")
    if np.linalg.norm(target - eye) == 0:
        check.refuse("target", "a point other than eye", target)
    if np.linalg.norm(up) == 0:
        check.refuse("up", "a non-zero vector", up)
    fov_x_deg = check.number_between(fov_x_deg, "fov_x_deg", 0, 180)
    # Looking straight along `up`, any horizontal direction orients the image.
    fallback = np.roll(np.abs(up), 1)
    return core().look_at_camera(
        eye, target, up, fallback, check.positive_int(width, "width"), check.positive_int(height, "height"), fov_x_deg
    )


def resize_camera(camera, width, height):
    """The same camera for an image of another size (intrinsics scaled per axis; an orthographic
    camera stays orthographic, its pixels per unit scaled likewise)."""
    width, height = check.positive_int(width, "width"), check.positive_int(height, "height")
    return core().resized_camera(check.camera(camera), width, height)


def estimate_up(cameras):
    """The scene's likely up direction: the normalised mean of the cameras' image
    up vectors (-y camera axis) in world coordinates; (3,) float64."""
    if len(cameras) == 0:
        check.refuse("cameras", "at least one camera", got="none")
    ups = np.array([-np.asarray(c.R_wc)[1] for c in cameras])
    mean = ups.mean(axis=0)
    norm = np.linalg.norm(mean)
    if norm < 1e-6:
        raise ValueError("estimate_up: the cameras' up vectors cancel out; give up explicitly")
    return mean / norm
