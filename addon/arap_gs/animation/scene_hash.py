"""The rest scene's SHA-256, as a track and a bake record it.

It is the hash of what an edit reads, not of a file's bytes, so that the same splat gives the
same hash in every format and in memory (the add-on's rest scene comes from a .blend as often
as from a file): SHA-256 over ``b"arap_gs scene v1\\n"``, then the count and the SH degree as
little-endian int64, then ``means``, ``rotations``, ``log_scales``, ``opacity``, ``f_dc`` and
``f_rest`` as little-endian float32 in the engine's row-major layout (conventions.md). Normals
and extra columns are left out: the edit neither reads nor moves them.
"""

import hashlib
import struct

import numpy as np

from .. import _validate as check

SCENE_HASH_HEADER = b"arap_gs scene v1\n"
HASHED_ATTRIBUTES = ("means", "rotations", "log_scales", "opacity", "f_dc", "f_rest")


def scene_sha256(scene):
    """The rest scene's SHA-256 (64 lowercase hex digits) as defined above."""
    scene = check.scene(scene)
    digest = hashlib.sha256(SCENE_HASH_HEADER)
    digest.update(struct.pack("<qq", scene.count, scene.sh_degree))
    for name in HASHED_ATTRIBUTES:
        values = np.ascontiguousarray(getattr(scene, name), dtype="<f4")
        if values.size:  # SH degree 0 has no f_rest columns
            digest.update(values)
    return digest.hexdigest()
