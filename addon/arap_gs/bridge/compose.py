"""Several scenes as one (to render every splat object of a Blender scene together)."""

import numpy as np


def concatenate_scenes(scenes):
    """One Scene holding every Gaussian of ``scenes`` (SH padded with zeros to the highest degree).

    Extras and normals are dropped (rendering does not use them).
    """
    from ..scene import scene_from_arrays

    scenes = list(scenes)
    if not scenes:
        raise ValueError("concatenate_scenes: no scenes")
    if len(scenes) == 1:
        return scenes[0]
    degree = max(s.sh_degree for s in scenes)
    per_channel = (degree + 1) ** 2 - 1
    rests = []
    for s in scenes:
        m = (s.sh_degree + 1) ** 2 - 1
        rest = np.zeros((s.count, 3, per_channel), dtype=np.float32)
        if m:
            rest[:, :, :m] = s.f_rest.reshape(s.count, 3, m)  # channel-major: [c * M + k]
        rests.append(rest.reshape(s.count, 3 * per_channel))
    stack = lambda field: np.concatenate([getattr(s, field) for s in scenes])  # noqa: E731
    return scene_from_arrays(stack("means"), stack("f_dc"), stack("opacity"), stack("log_scales"),
                             stack("rotations"), np.concatenate(rests) if per_channel else None)
