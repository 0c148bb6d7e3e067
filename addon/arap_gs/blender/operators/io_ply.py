"""File > Import / Export > Gaussian Splat (.ply, .spz, .sog, .splat, .glb / .gltf).

The operators keep their first names (arap_gs.import_ply / export_ply) so that scripts
and key maps made for the PLY-only versions keep working.
"""

import bpy
from bpy.props import BoolProperty, EnumProperty, IntProperty
from bpy_extras.io_utils import ExportHelper, ImportHelper

from ...bridge.format_names import format_of_name, with_format_ending
from ...bridge.callback_forwarding import forward
from ...bridge.settings import IMPORT_PATTERNS, ExportSettings, ImportSettings
from .. import api
from ..adapter import splat_object as so
from ..selection import active_splat
from .common import USER_ERRORS, file_filter, report_failure

AXIS_ITEMS = [
    ("Y_DOWN", "Y Down (COLMAP / 3DGS)", "-Y is up in the file: the object is rotated -90 degrees about X"),
    ("Y_UP", "Y Up", "+Y is up in the file: the object is rotated +90 degrees about X"),
    ("NONE", "Z Up (none)", "The file's axes are used as they are"),
]


FORMAT_ITEMS = [
    ("auto", "From File Name", "The format the file name's ending names (.ply, .compressed.ply, .spz, .sog, .splat, .glb, .gltf); "
     "PLY when it names none"),
    ("ply", "PLY", "The standard 3DGS PLY: every attribute as trained, lossless"),
    ("compressed-ply", "Compressed PLY", "PlayCanvas / SuperSplat compressed.ply: about 4x smaller, quantised"),
    ("spz", "SPZ", "Niantic SPZ (Scaniverse; Blender 5.3 imports it): about 10x smaller, quantised"),
    ("sog", "SOG", "PlayCanvas SOG (SuperSplat): WebP images in a .sog zip, codebook-quantised"),
    ("splat", ".splat", "antimatter15 .splat: 32 bytes per splat, no SH (view-dependent colour dropped)"),
    ("gltf", "glTF", "glTF 2.0 with KHR_gaussian_splatting (.glb; a name ending .gltf writes JSON and a .bin): "
     "float attributes, for three.js, PlayCanvas, CesiumJS"),
]
SH_ITEMS = [("KEEP", "Keep", "Every SH band the splat has (as far as the format holds)"),
            ("0", "0 (Diffuse)", "Colour only"), ("1", "1", "SH degree 1"), ("2", "2", "SH degree 2"),
            ("3", "3", "SH degree 3")]


class ARAPGS_OT_import_ply(bpy.types.Operator, ImportHelper):
    """Import a Gaussian splat scene (PLY, compressed PLY, SPZ, SOG, .splat or glTF) as a splat object"""

    bl_idname = "arap_gs.import_ply"
    bl_label = "Import Gaussian Splat"
    bl_options = {"REGISTER", "UNDO", "PRESET"}

    filename_ext = ".ply"
    filter_glob: file_filter(IMPORT_PATTERNS)
    lod_level: IntProperty(name="LOD Level", description="SOG level-of-detail sets (lod-meta.json): the level to "
                           "import; -1 imports the finest", default=-1, min=-1, soft_max=16)
    axis: EnumProperty(name="Up Axis", description="Which way is up in the file (set as the object's rotation; "
                       "the data keep the file's axes)", items=AXIS_ITEMS, default="Y_DOWN")
    quality: BoolProperty(name="Quality Display", description="Start in the ellipsoid display mode",
                          default=False)
    drop_nonfinite: BoolProperty(name="Drop Invalid Gaussians",
                                 description="Skip Gaussians with NaN or infinite values instead of failing",
                                 default=False)
    standard_view: BoolProperty(
        name="Standard View Transform",
        description="Set the scene's view transform to Standard so that colours show as the splat was trained",
        default=True)
    splat_engine: BoolProperty(
        name="Gaussian Splat Engine",
        description="When the scene's engine is EEVEE or Workbench and nothing but splats would render, set it to "
                    "Gaussian Splat, which draws the real splat image in Rendered shading and F12 (below "
                    "Blender 5.3 EEVEE draws no Points display)", default=True)

    def invoke(self, context, event):
        from ..preferences import preferences

        prefs = preferences(context)
        if prefs is not None:
            self.quality = prefs.default_quality
        return ImportHelper.invoke(self, context, event)

    def execute(self, context):
        settings = ImportSettings(filepath=self.filepath, axis=self.axis, quality=self.quality,
                                  drop_nonfinite=self.drop_nonfinite, standard_view=self.standard_view,
                                  lod_level=self.lod_level, splat_engine=self.splat_engine)
        engine = context.scene.render.engine
        try:
            obj = api.import_ply(settings.filepath, settings)
        except USER_ERRORS as exc:
            return report_failure(self, exc)
        switched = "; render engine set to Gaussian Splat" if context.scene.render.engine != engine else ""
        self.report({"INFO"}, f"Imported {so.count(obj):,} Gaussians as {obj.name!r}{switched}")
        return {"FINISHED"}


def _format_changed(self, context):
    self.filepath = with_format_ending(self.filepath, self.file_format)


class ARAPGS_OT_export_ply(bpy.types.Operator, ExportHelper):
    """Export the active splat object as PLY, compressed PLY, SPZ, SOG, .splat or glTF"""

    bl_idname = "arap_gs.export_ply"
    bl_label = "Export Gaussian Splat"
    bl_options = {"REGISTER"}

    # The ending follows File Format (check() below), so ExportHelper's own is empty.
    filename_ext = ""
    filter_glob: file_filter("*.ply;*.spz;*.sog;*.splat;*.glb;*.gltf")
    file_format: EnumProperty(name="File Format", description="The format written", items=FORMAT_ITEMS,
                              default="auto", update=forward(__name__, "_format_changed"))
    sh_degree: EnumProperty(name="SH Degree", description="The spherical-harmonic bands written (view-dependent "
                            "colour); fewer bands, smaller file", items=SH_ITEMS, default="KEEP")
    spz_version: EnumProperty(name="SPZ Version", description="Version of the SPZ file",
                              items=[("4", "4", "zstd streams (current; splat-transform's default)"),
                                     ("3", "3", "one gzip stream (older readers, Blender 5.3)")], default="4")
    gltf_compression: EnumProperty(
        name="Compression", description="How the glTF file stores the splats",
        items=[("none", "None", "Float attributes: exact (three.js, PlayCanvas)"),
               ("spz", "SPZ", "One SPZ blob (draft KHR_gaussian_splatting_compression_spz_2, CesiumJS): about "
                "10x smaller, quantised")], default="none")
    apply_transform: BoolProperty(
        name="Apply Transform",
        description="Bake the object's placement since import (location, rotation, uniform scale) into "
                    "positions, orientations, scales and SH", default=True)
    # Not "layout": an operator property of that name hides Blender's own Operator.layout, and
    # draw() then gets the string (tests/test_addon_property_names.py checks every name).
    ply_layout: EnumProperty(
        name="Layout", description="Property order of the written PLY file",
        items=[("SOURCE", "Source", "The source file's properties, order and comments (same bytes if unedited)"),
               ("STANDARD", "Standard", "The reference 3DGS order, then any extra properties")],
        default="SOURCE")
    ascii: BoolProperty(name="ASCII", description="Write text instead of binary (large files)", default=False)
    overwrite_source: BoolProperty(
        name="Overwrite Source",
        description="Allow replacing the file this splat was imported from", default=False)
    frame_range: BoolProperty(
        name="Frame Range", description="Write every frame of the scene's range as numbered files "
        "(NAME_0001.ply ...), each frame's deformation, and the track beside them (NAME.track.json, for "
        "python3 -m arap_gs animate)", default=False)

    @classmethod
    def poll(cls, context):
        return active_splat(context) is not None

    def invoke(self, context, event):
        obj = active_splat(context)
        if not self.filepath and obj is not None:
            self.filepath = with_format_ending(f"{obj.name}_edited", self.file_format)
        return ExportHelper.invoke(self, context, event)

    def check(self, context):
        wanted = with_format_ending(self.filepath, self.file_format)
        if wanted != self.filepath:
            self.filepath = wanted
            return True
        return False

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.prop(self, "file_format")
        layout.prop(self, "apply_transform")
        layout.prop(self, "sh_degree")
        chosen = format_of_name(self.filepath) if self.file_format == "auto" else self.file_format
        if chosen in ("ply", None):
            layout.prop(self, "ply_layout")
            layout.prop(self, "ascii")
        elif chosen == "spz":
            layout.prop(self, "spz_version")
        elif chosen == "gltf":
            layout.prop(self, "gltf_compression")
        layout.prop(self, "overwrite_source")
        layout.prop(self, "frame_range")
        if self.frame_range:
            scene = context.scene
            layout.label(text=f"Frames {scene.frame_start}-{scene.frame_end}")

    def execute(self, context):
        try:
            filepath = with_format_ending(self.filepath, self.file_format)
            settings = ExportSettings(filepath=filepath, apply_transform=self.apply_transform, layout=self.ply_layout,
                                      ascii=self.ascii, overwrite_source=self.overwrite_source,
                                      file_format=format_of_name(filepath),
                                      sh_degree=-1 if self.sh_degree == "KEEP" else int(self.sh_degree),
                                      spz_version=int(self.spz_version), gltf_compression=self.gltf_compression)
            if self.frame_range:
                written = api.export_sequence(active_splat(context), settings.filepath, settings=settings)
            else:
                written = [api.export_ply(active_splat(context), settings.filepath, settings)]
        except USER_ERRORS as exc:
            return report_failure(self, exc)
        self.report({"INFO"}, f"Wrote {written[0]}" if len(written) == 1 else
                    f"Wrote {len(written)} frames: {written[0]} ... {written[-1]}")
        return {"FINISHED"}


def menu_import(self, context):
    self.layout.operator(ARAPGS_OT_import_ply.bl_idname, text="Gaussian Splat (.ply, .spz, .sog, .splat, .glb)")


def menu_export(self, context):
    self.layout.operator(ARAPGS_OT_export_ply.bl_idname, text="Gaussian Splat (.ply, .spz, .sog, .splat, .glb)")


CLASSES = (ARAPGS_OT_import_ply, ARAPGS_OT_export_ply)
MENUS = ((bpy.types.TOPBAR_MT_file_import, menu_import), (bpy.types.TOPBAR_MT_file_export, menu_export))
