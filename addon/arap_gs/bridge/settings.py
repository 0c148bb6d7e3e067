"""Plain settings objects the add-on's operators fill from their properties.

Operators copy their properties into one of these and call
:mod:`arap_gs.blender.api`; scripts build them directly (or pass keywords).
"""

from dataclasses import dataclass

AXES = ("NONE", "Y_DOWN", "Y_UP")
LAYOUTS = ("SOURCE", "STANDARD")


@dataclass
class ImportSettings:
    filepath: str
    axis: str = "Y_DOWN"            # object rotation bringing the file's up axis to +Z (see AXES)
    quality: bool = False           # start in the ellipsoid display mode
    drop_nonfinite: bool = False    # drop Gaussians with NaN/Inf instead of failing
    standard_view: bool = True      # set the scene's view transform to Standard (exact 3DGS colours)

    def __post_init__(self):
        if self.axis not in AXES:
            raise ValueError(f"axis: expected one of {', '.join(AXES)}, got {self.axis!r}")


@dataclass
class ExportSettings:
    filepath: str
    apply_transform: bool = True    # bake the object's world transform into the Gaussians
    layout: str = "SOURCE"          # SOURCE: the source file's property order; STANDARD: the reference order
    ascii: bool = False
    overwrite_source: bool = False  # allow writing over the file the object was imported from

    def __post_init__(self):
        if self.layout not in LAYOUTS:
            raise ValueError(f"layout: expected one of {', '.join(LAYOUTS)}, got {self.layout!r}")
