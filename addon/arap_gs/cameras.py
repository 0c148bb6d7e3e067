"""Cameras: the pinhole :class:`Camera` and (later) dataset loaders.

Conventions (docs/conventions.md): OpenCV camera axes (x right, y down, looking
along +z); pose stored world-to-camera (``p_cam = R_wc @ p + t_wc``); pixel
(i, j) has its centre at (i + 0.5, j + 0.5).
"""

from .native import core

__all__ = ["Camera"]


def __getattr__(name):
    if name == "Camera":
        return core().Camera
    raise AttributeError(name)
