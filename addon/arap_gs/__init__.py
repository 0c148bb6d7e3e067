"""ARAP-GS: drag-based As-Rigid-As-Possible editing of 3D Gaussian Splatting scenes.

This package is both a plain Python library (``import arap_gs``; it never imports
``bpy``) and a Blender add-on (Blender calls :func:`register`).

Python API (numpy in, numpy out; see docs/python_api.md)::

    import arap_gs
    scene = arap_gs.load_ply("scene.ply")
    edited, report = arap_gs.deform(scene, recipe)
    arap_gs.save_ply(edited, "edited.ply")

Every public name is loaded lazily, so the add-on registers (and explains what is
wrong) even when the compiled engine cannot be loaded.
"""

bl_info = {
    "name": "ARAP-GS: Gaussian Splat Deformation",
    "author": "ARAP-GS developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > ARAP-GS; File > Import/Export > Gaussian Splat (.ply, .spz, .sog, .splat, .glb)",
    "description": "Drag empties to deform 3D Gaussian Splatting scenes as rigidly as possible",
    "category": "Object",
}

__version__ = "0.1.0"

# Public name -> submodule that defines it.
_EXPORTS = {
    "Scene": "scene",
    "load_splats": "scene",
    "save_splats": "scene",
    "splat_format": "scene",
    "load_ply": "scene",
    "save_ply": "scene",
    "scene_info": "scene",
    "scene_from_arrays": "scene",
    "Camera": "cameras",
    "deform": "deformation",
    "Deformer": "deformation",
    "load_recipe": "deformation",
    "validate_recipe": "deformation",
    "transform_scene": "deformation",
    "rotate_sh": "deformation",
    "knn": "deformation",
    "ArapSolver": "deformation",
    "Track": "animation",
    "load_track": "animation",
    "scene_sha256": "animation",
    "FrameSolver": "animation",
    "BakeCache": "animation",
    "animate": "animation",
    "bake": "animation",
    "load_cameras": "cameras",
    "read_colmap": "cameras",
    "orbit_cameras": "cameras",
    "orbit_radius": "cameras",
    "look_at": "cameras",
    "resize_camera": "cameras",
    "estimate_up": "cameras",
    "read_image": "images",
    "write_image": "images",
    "read_image_info": "images",
    "image_io_available": "images",
    "image_io_error": "images",
    "psnr": "metrics",
    "mse": "metrics",
    "ssim": "metrics",
    "ssim_backward": "metrics",
    "dai": "metrics",
    "Renderer": "rendering",
    "render": "rendering",
    "render_backward": "rendering",
    "refine": "refinement",
    "load_prior": "refinement",
    "model_cache_dir": "refinement",
    "orbit_around_edit": "refinement",
    "moved_mask": "moved_gaussians",
    "split_spread": "densify",
    "fit_splats": "fitting",
    "surface_splats": "fitting",
    "native_available": "native",
    "native_error": "native",
    "SolverError": "native",
    "Cancelled": "native",
}

__all__ = sorted(_EXPORTS) + ["register", "unregister", "__version__"]


def __getattr__(name):
    module_name = _EXPORTS.get(name)
    if module_name is None:
        raise AttributeError(f"module 'arap_gs' has no attribute {name!r}")
    import importlib

    module = importlib.import_module(f".{module_name}", __name__)
    # Importing a submodule binds it as a package attribute, which would shadow a function of the
    # same name (arap_gs.render, arap_gs.refine): bind every name the submodule exports instead.
    for export, home in _EXPORTS.items():
        if home == module_name:
            globals()[export] = getattr(module, export)
    return globals()[name]


def __dir__():
    return __all__


def register():
    """Blender entry point: registers the add-on's classes."""
    from .blender import register as _register

    _register()


def unregister():
    from .blender import unregister as _unregister

    _unregister()
