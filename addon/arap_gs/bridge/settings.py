"""Plain settings objects the add-on's operators fill from their properties.

Operators copy their properties into one of these and call
:mod:`arap_gs.blender.api`; scripts build them directly (or pass keywords).
"""

from dataclasses import dataclass

AXES = ("NONE", "Y_DOWN", "Y_UP")
LAYOUTS = ("SOURCE", "STANDARD")
# The splat formats export writes (arap_gs.scene.FORMATS) and the name ending each one takes.
FILE_FORMATS = {"ply": ".ply", "compressed-ply": ".compressed.ply", "spz": ".spz", "sog": ".sog", "splat": ".splat",
                "gltf": ".glb"}
# Further endings a format's files take ("x.gltf": glTF as JSON with a .bin beside it).
OTHER_ENDINGS = {".gltf": "gltf"}
# What the import file browser shows: every format load_splats reads. Blender matches each pattern
# against the file's whole path (fnmatch without FNM_PATHNAME: "*" crosses "/"), so a SOG folder's
# meta.json needs "*/meta.json"; the bare names are kept for matchers that see the name alone.
# Blender copies each pattern into 16 bytes: none may be longer than 15 characters.
IMPORT_PATTERNS = "*.ply;*.spz;*.sog;*.splat;*.glb;*.gltf;*/meta.json;*/lod-meta.json;meta.json;lod-meta.json"


@dataclass
class ImportSettings:
    filepath: str
    axis: str = "Y_DOWN"            # object rotation bringing the file's up axis to +Z (see AXES)
    quality: bool = False           # start in the ellipsoid display mode
    drop_nonfinite: bool = False    # drop Gaussians with NaN/Inf instead of failing
    standard_view: bool = True      # set the scene's view transform to Standard (exact 3DGS colours)
    lod_level: int = -1             # SOG level-of-detail sets: the level to read; -1 = the finest
    splat_engine: bool = True       # set the scene's engine to Gaussian Splat when nothing else renders

    def __post_init__(self):
        if self.axis not in AXES:
            raise ValueError(f"axis: expected one of {', '.join(AXES)}, got {self.axis!r}")
        if not isinstance(self.lod_level, int) or isinstance(self.lod_level, bool) or self.lod_level < -1:
            raise ValueError(f"lod_level: expected -1 (finest) or a level number >= 0, got {self.lod_level!r}")


@dataclass
class ExportSettings:
    filepath: str
    apply_transform: bool = True    # bake the object's world transform into the Gaussians
    layout: str = "SOURCE"          # SOURCE: the source file's property order; STANDARD: the reference order
    ascii: bool = False
    overwrite_source: bool = False  # allow writing over the file the object was imported from
    file_format: str = ""           # one of FILE_FORMATS; "" = from the file name
    sh_degree: int = -1             # write at most this SH degree; -1 = the splat's own
    spz_version: int = 4            # SPZ: 3 (gzip) or 4 (zstd streams)
    gltf_compression: str = "none"  # glTF: "none" (float attributes) or "spz" (the draft SPZ extension)

    def __post_init__(self):
        if self.layout not in LAYOUTS:
            raise ValueError(f"layout: expected one of {', '.join(LAYOUTS)}, got {self.layout!r}")
        if self.file_format and self.file_format not in FILE_FORMATS:
            raise ValueError(f"file_format: expected one of {', '.join(FILE_FORMATS)}, got {self.file_format!r}")
        if self.sh_degree not in (-1, 0, 1, 2, 3):
            raise ValueError(f"sh_degree: expected -1 (keep) or 0 to 3, got {self.sh_degree!r}")
        if self.spz_version not in (3, 4):
            raise ValueError(f"spz_version: expected 3 or 4, got {self.spz_version!r}")
        if self.gltf_compression not in ("none", "spz"):
            raise ValueError(f"gltf_compression: expected 'none' or 'spz', got {self.gltf_compression!r}")
