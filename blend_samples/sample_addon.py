"""Enables the ARAP-GS add-on for the sample scripts: the one installed in the user's Blender,
or, when none is, this source tree's."""

import os
import sys

import addon_utils

HERE = os.path.dirname(os.path.abspath(__file__))


def enable_addon(script):
    """Enables the add-on; exits naming ``script`` when it cannot be enabled."""
    try:
        import arap_gs  # noqa: F401  (installed add-on)
    except ImportError:
        sys.path.insert(0, os.path.join(os.path.dirname(HERE), "addon"))
    if addon_utils.enable("arap_gs", default_set=True) is None:
        sys.exit(f"{script}: cannot enable the arap_gs add-on")
