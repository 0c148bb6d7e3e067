"""Properties stored in the .blend: the edit of a splat object and the role of a
handle empty (the add-on preferences are in preferences.py). Every property has a
name and a description; update callbacks only forward to the adapter and live mode,
and Blender holds each one through bridge.callback_forwarding.forward (by name: see there).
"""

import bpy
from bpy.props import (BoolProperty, EnumProperty, FloatProperty, FloatVectorProperty, IntProperty,
                       PointerProperty, StringProperty)

from ..bridge.callback_forwarding import forward
from .adapter import display


def _display_changed(self, context):
    """The Geometry Nodes display of mesh splats (native splats are drawn by Blender)."""
    obj = self.id_data
    if self.is_splat and obj.type == "MESH":
        display.set_display(obj, self.display_quality, self.splat_size)


def _edit_changed(self, context):
    """Edit parameters changed: a cached live solver no longer matches."""
    from .adapter import splat_object

    splat_object.new_edit_token(self.id_data)


def _animate_changed(self, context):
    from . import timeline

    timeline.animate_changed(self)
    if self.animate and context is not None and context.scene is not None:
        # Frames are deformed in the frame handler; a render job runs it in its own thread, while
        # the interface could change the same data: lock the interface while rendering.
        context.scene.render.use_lock_interface = True


def _get_live(self):
    from . import live

    return live.is_enabled(self.id_data)


def _set_live(self, value):
    from . import live

    live.set_enabled(self.id_data, bool(value))


def _get_refine_progress(self):
    from .ui_state import REFINE_PROGRESS

    return 100.0 * REFINE_PROGRESS.get(self.id_data.name, (0.0, ""))[0]


class ARAPGS_SplatSettings(bpy.types.PropertyGroup):
    """Everything about one splat object: its source, display and edit parameters."""

    is_splat: BoolProperty(name="Is Splat", description="This object holds a Gaussian splat scene imported by "
                           "ARAP-GS (Blender's own splat point clouds are splat objects without it)", default=False)
    source_path: StringProperty(name="Source File", description="PLY file the splat was imported from",
                                subtype="FILE_PATH")
    layout_json: StringProperty(
        name="Source Layout",
        description="SH degree and the source file's property order and types (JSON), used by export")
    import_axis: EnumProperty(
        name="Import Axes",
        description="Axis conversion applied as the object's rotation at import; export undoes it",
        items=[("NONE", "None", "The file's axes are Blender's (Z up)"),
               ("Y_DOWN", "Y Down", "-Y is up (COLMAP / 3DGS captures): -90 degrees about X"),
               ("Y_UP", "Y Up", "+Y is up: +90 degrees about X")],
        default="NONE")
    edit_token: StringProperty(
        name="Edit Token", description="Changes whenever the rest state or the edit parameters change")
    display_quality: BoolProperty(
        name="Quality Display",
        description="Draw each Gaussian as a scaled, rotated ellipsoid (slower) instead of a round point",
        default=False, update=forward(__name__, "_display_changed"))
    splat_size: FloatProperty(name="Splat Size", description="Display size factor of every Gaussian",
                              default=1.0, min=0.01, soft_max=4.0, update=forward(__name__, "_display_changed"))

    nodes: IntProperty(name="Nodes", description="Number of deformation nodes sampled from the Gaussians",
                       default=16384, min=4, soft_max=65536, update=forward(__name__, "_edit_changed"))
    k: IntProperty(name="Graph Neighbours", description="Neighbours of each node in the ARAP graph",
                   default=32, min=2, max=128, update=forward(__name__, "_edit_changed"))
    k_interp: IntProperty(name="Skinning Neighbours",
                          description="Nodes that move each Gaussian (interpolation neighbours)",
                          default=8, min=1, max=64, update=forward(__name__, "_edit_changed"))
    iterations: IntProperty(name="Iterations", description="ARAP local/global iterations per solve",
                            default=16, min=1, max=500, update=forward(__name__, "_edit_changed"))
    seed: IntProperty(name="Seed", description="Seed of the node sampling (same seed, same nodes)",
                      default=0, min=0, update=forward(__name__, "_edit_changed"))
    weights: EnumProperty(
        name="Edge Weights", description="Weights of the ARAP graph's edges",
        items=[("gaussian", "Gaussian", "Edges weighted by a Gaussian of their rest length"),
               ("uniform", "Uniform", "Every edge counts the same")],
        default="gaussian", update=forward(__name__, "_edit_changed"))
    interpolation: EnumProperty(
        name="Interpolation", description="How the nodes' motion is carried to every Gaussian",
        # Explicit numbers: a .blend stores the number, and files saved before Adaptive existed hold
        # rigid = 0, affine = 1, paper = 2.
        items=[("adaptive", "Adaptive", "Rigid node motions, and the affine stretch only where the edit "
                                        "stretches or compresses: sharp bends and twists, closed stretches",
                "NONE", 3),
               ("rigid", "Rigid", "Blended rigid node motions: Gaussians rotate, sizes are kept", "NONE", 0),
               ("affine", "Affine", "Blended node affine motions: Gaussians stretch and shear with the edit "
                                    "everywhere", "NONE", 1),
               ("paper", "Paper", "The ARAP-GS paper's softmax blend of node motions", "NONE", 2)],
        default="adaptive", update=forward(__name__, "_edit_changed"))
    use_region: BoolProperty(name="Limit to Region",
                             description="Deform only the Gaussians inside a box (local frame)", default=False, update=forward(__name__, "_edit_changed"))
    region_min: FloatVectorProperty(name="Region Min", description="Box corner, in the splat's local frame",
                                    size=3, default=(-1.0, -1.0, -1.0), subtype="XYZ", update=forward(__name__, "_edit_changed"))
    region_max: FloatVectorProperty(name="Region Max", description="Box corner, in the splat's local frame",
                                    size=3, default=(1.0, 1.0, 1.0), subtype="XYZ", update=forward(__name__, "_edit_changed"))
    rest_mesh: PointerProperty(
        name="Rest State", description="Mesh holding the Gaussians as imported, while an edit exists",
        type=bpy.types.Mesh)
    rest_points: PointerProperty(
        name="Rest State (Points)",
        description="Point cloud holding the Gaussians as imported, while an edit of a native splat exists",
        type=bpy.types.PointCloud)
    # Stored by live mode, not in the .blend: Undo and Redo keep it as it is.
    live: BoolProperty(name="Live", description="Re-solve while a handle moves (uses the stored factorisation). "
                       "A mode of the session: not saved in the file, not changed by Undo",
                       get=forward(__name__, "_get_live", 1), set=forward(__name__, "_set_live"))
    last_report: StringProperty(name="Last Report", description="Summary of the last deformation (JSON)")
    # The timeline (blender/timeline.py)
    animate: BoolProperty(
        name="Animate", description="Every frame shows the deformation its handles give (keyframes, drivers, "
        "constraints, bones): exact on a frame change, coarse while the timeline plays, from the bake when it "
        "holds the frame. Turns on by itself when a handle is animated; renders lock the interface",
        default=False, update=forward(__name__, "_animate_changed"))
    animate_auto: BoolProperty(
        name="Animate Automatically", description="Animate turns on when a handle becomes animated (off once "
        "the artist switches Animate)", default=True, options={"HIDDEN"})
    bake_folder: StringProperty(
        name="Bake Folder", description="Where Bake Animation keeps the frames (empty: beside the .blend, "
        "<file>_<object>.arapgs_bake)", subtype="DIR_PATH")
    bake_step: IntProperty(name="Step", description="Bake every this many frames of the scene's frame range",
                           default=1, min=1, soft_max=10)
    # Read-only and not stored (a getter only): how far a running Refine is. Drawn as a slider it is
    # the progress bar of Blender versions without UILayout.progress (below 4.0).
    refine_progress: FloatProperty(name="Refine Progress", description="How far the running Refine of this "
                                   "splat is", get=forward(__name__, "_get_refine_progress", 1), subtype="PERCENTAGE", min=0.0, max=100.0,
                                   precision=0)


class ARAPGS_HandleSettings(bpy.types.PropertyGroup):
    """Marks an empty as a deformation handle of a splat object."""

    is_handle: BoolProperty(name="Is Handle", description="This empty is an ARAP-GS handle", default=False)
    kind: EnumProperty(
        name="Kind", description="What the handle does to the Gaussians within its radius",
        items=[("DRAG", "Drag", "Moves, rotates and scales the Gaussians near it with the empty"),
               ("ANCHOR", "Anchor", "Keeps the Gaussians near it in place")],
        default="DRAG")
    splat: PointerProperty(name="Splat", description="The splat object this handle deforms",
                           type=bpy.types.Object)
    rest_matrix: FloatVectorProperty(
        name="Rest Transform",
        description="The handle's transform in the splat's local frame when it was placed (row-major 4x4)",
        size=16, default=(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1))


CLASSES = (ARAPGS_SplatSettings, ARAPGS_HandleSettings)


def register_properties():
    bpy.types.Object.arap_gs = PointerProperty(type=ARAPGS_SplatSettings, name="ARAP-GS",
                                               description="Gaussian splat settings")
    bpy.types.Object.arap_gs_handle = PointerProperty(type=ARAPGS_HandleSettings, name="ARAP-GS Handle",
                                                      description="Deformation handle settings")


def unregister_properties():
    del bpy.types.Object.arap_gs_handle
    del bpy.types.Object.arap_gs
