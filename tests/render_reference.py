"""A brute-force 3DGS reference renderer in float64 numpy, and helpers for the render tests.

Written from the conventions in docs/rendering.md, independently of native/render: no tile lists,
no per-tile sorting, no alpha boxes. Gaussians are composited one at a time in a single global order
(float32 camera depth, ties by index) over every pixel of every 16x16 tile their 3-sigma square
overlaps; that tile rule is the only trace of tiles, because the standard rasterizer evaluates a
Gaussian at every pixel of each tile it is binned into (so pixels a little beyond 3 sigma do count).

Cameras are pinholes (u = fx x/z + cx) or orthographic (u = fx x + cx, fx in pixels per world unit:
parallel rays along the camera's +z, a constant Jacobian, every Gaussian's colour seen along that axis).

Scenes here are plain dicts of float64 arrays so that finite differences can perturb them:
means (N,3), log_scales (N,3), rotations (N,4) wxyz, opacity (N,) logits, f_dc (N,3),
f_rest (N,3M) channel-major, sh_degree.
"""

import os
import struct
import zlib
from dataclasses import dataclass

import numpy as np

TILE = 16
SH_C0 = 0.28209479177387814
SH_C1 = 0.4886025119029199
SH_C2 = (1.0925484305920792, -1.0925484305920792, 0.31539156525252005, -1.0925484305920792, 0.5462742152960396)
SH_C3 = (-0.5900435899266435, 2.890611442640554, -0.4570457994644658, 0.3731763325901154,
         -0.4570457994644658, 1.445305721320277, -0.5900435899266435)


@dataclass
class RefCamera:
    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    R: np.ndarray  # (3,3) world-to-camera
    t: np.ndarray  # (3,)
    orthographic: bool = False

    def to_camera(self, arap_gs):
        return arap_gs.Camera(self.width, self.height, self.fx, self.fy, self.cx, self.cy, self.R, self.t,
                              orthographic=self.orthographic)


def scene_dict(scene):
    """The attributes of an arap_gs.Scene as float64 arrays."""
    return {
        "means": np.array(scene.means, np.float64),
        "log_scales": np.array(scene.log_scales, np.float64),
        "rotations": np.array(scene.rotations, np.float64),
        "opacity": np.array(scene.opacity, np.float64),
        "f_dc": np.array(scene.f_dc, np.float64),
        "f_rest": np.array(scene.f_rest, np.float64).reshape(scene.count, -1),
        "sh_degree": int(scene.sh_degree),
    }


def to_scene(arap_gs, d):
    """An arap_gs.Scene from a scene dict (values rounded to float32)."""
    f_rest = d["f_rest"] if d["sh_degree"] > 0 else None
    return arap_gs.scene_from_arrays(d["means"], d["f_dc"], d["opacity"], d["log_scales"], d["rotations"], f_rest)


def rounded(d):
    """The scene dict with every value rounded to float32 (what a Scene stores), kept in float64."""
    return {k: (v.astype(np.float32).astype(np.float64) if isinstance(v, np.ndarray) else v) for k, v in d.items()}


def rotation_matrices(q):
    """(N,4) wxyz, any norm -> (N,3,3)."""
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], 1)


def sh_colour(d, dirs, degree):
    """(N,3) colour + 0.5 before the clamp, straight from the standard 3DGS SH formulas."""
    m = (d["sh_degree"] + 1) ** 2 - 1
    rest = d["f_rest"].reshape(len(dirs), 3, m) if m else None
    x, y, z = dirs.T
    terms = [SH_C0 * np.ones_like(x)]
    if degree >= 1:
        terms += [-SH_C1 * y, SH_C1 * z, -SH_C1 * x]
    if degree >= 2:
        terms += [SH_C2[0] * x * y, SH_C2[1] * y * z, SH_C2[2] * (2 * z * z - x * x - y * y), SH_C2[3] * x * z,
                  SH_C2[4] * (x * x - y * y)]
    if degree >= 3:
        terms += [SH_C3[0] * y * (3 * x * x - y * y), SH_C3[1] * x * y * z,
                  SH_C3[2] * y * (4 * z * z - x * x - y * y), SH_C3[3] * z * (2 * z * z - 3 * x * x - 3 * y * y),
                  SH_C3[4] * x * (4 * z * z - x * x - y * y), SH_C3[5] * z * (x * x - y * y),
                  SH_C3[6] * x * (x * x - 3 * y * y)]
    colour = terms[0][:, None] * d["f_dc"]
    for k, basis in enumerate(terms[1:]):
        colour = colour + basis[:, None] * rest[:, :, k]
    return colour + 0.5


def pinhole_projection(t, zs, cam):
    """(N,2,3) Jacobians of (fx x/z, fy y/z) and the pixel centres u, v of camera-space points t."""
    # graphdeco clamps x/z to 1.3 tan(fov/2); with an off-centre principal point (gsplat's form):
    # (W - cx)/fx + 0.3 tan(fovx/2) to the right and cx/fx + 0.3 tan(fovx/2) to the left.
    tanx, tany = 0.5 * cam.width / cam.fx, 0.5 * cam.height / cam.fy
    xz = np.clip(t[:, 0] / zs, -(cam.cx / cam.fx + 0.3 * tanx), (cam.width - cam.cx) / cam.fx + 0.3 * tanx)
    yz = np.clip(t[:, 1] / zs, -(cam.cy / cam.fy + 0.3 * tany), (cam.height - cam.cy) / cam.fy + 0.3 * tany)
    J = np.zeros((len(t), 2, 3))
    J[:, 0, 0] = cam.fx / zs
    J[:, 0, 2] = -cam.fx * xz / zs
    J[:, 1, 1] = cam.fy / zs
    J[:, 1, 2] = -cam.fy * yz / zs
    return J, cam.fx * t[:, 0] / zs + cam.cx, cam.fy * t[:, 1] / zs + cam.cy


def orthographic_projection(t, zs, cam):
    """The same for the parallel projection (fx x + cx, fy y + cy): J = [[fx, 0, 0], [0, fy, 0]] everywhere,
    depth does not enter (nothing to clamp)."""
    J = np.zeros((len(t), 2, 3))
    J[:, 0, 0] = cam.fx
    J[:, 1, 1] = cam.fy
    return J, cam.fx * t[:, 0] + cam.cx, cam.fy * t[:, 1] + cam.cy


def view_directions(means, cam):
    """(N,3) unit directions the SH are evaluated along: from the camera centre to each mean (pinhole),
    or the camera's +z axis in world coordinates for all of them (orthographic: parallel rays)."""
    if cam.orthographic:
        axis = cam.R.T @ np.array([0.0, 0.0, 1.0])
        return np.tile(axis / np.linalg.norm(axis), (len(means), 1))
    dirs = means - (-cam.R.T @ cam.t)
    return dirs / np.linalg.norm(dirs, axis=1, keepdims=True)


def project(d, cam, sh_degree=3):
    """Per-Gaussian screen-space quantities (dict of arrays) and the visibility mask."""
    means = d["means"]
    t = means @ cam.R.T + cam.t
    z = t[:, 2]
    front = z > 0.2
    zs = np.where(front, z, 1.0)
    rot = rotation_matrices(d["rotations"])
    s2 = np.exp(2 * d["log_scales"])
    cov = np.einsum("nij,nj,nkj->nik", rot, s2, rot)
    cov_c = cam.R @ cov @ cam.R.T
    J, u, v = (orthographic_projection if cam.orthographic else pinhole_projection)(t, zs, cam)
    cov2 = J @ cov_c @ J.transpose(0, 2, 1) + 0.3 * np.eye(2)
    a, b, c = cov2[:, 0, 0], cov2[:, 0, 1], cov2[:, 1, 1]
    det = a * c - b * b
    ok = front & (det > 0)
    det = np.where(ok, det, 1.0)
    mid = 0.5 * (a + c)
    radius = np.ceil(3 * np.sqrt(mid + np.sqrt(np.maximum(0.1, mid * mid - det))))
    gx, gy = -(-cam.width // TILE), -(-cam.height // TILE)
    # graphdeco's getRect works on the pixel-index centre (u - 0.5, v - 0.5).
    tx0 = np.clip(np.floor((u - 0.5 - radius) / TILE), 0, gx)
    tx1 = np.clip(np.floor((u - 0.5 + radius + TILE - 1) / TILE), 0, gx)
    ty0 = np.clip(np.floor((v - 0.5 - radius) / TILE), 0, gy)
    ty1 = np.clip(np.floor((v - 0.5 + radius + TILE - 1) / TILE), 0, gy)
    ok &= (tx1 > tx0) & (ty1 > ty0)
    raw = sh_colour(d, view_directions(means, cam), min(sh_degree, d["sh_degree"]))
    return {
        "ok": ok, "u": u, "v": v, "z": z, "A": c / det, "B": -b / det, "C": a / det,
        "opacity": 1 / (1 + np.exp(-d["opacity"])), "colour": np.maximum(raw, 0), "clamped": raw < 0,
        "tiles": np.stack([tx0, ty0, tx1, ty1], 1).astype(int),
    }


def render(d, cam, background=(0, 0, 0), rect=None, sh_degree=3, record=False):
    """Reference render over rect (x0, y0, x1, y1) (default: whole image).

    Returns dict rgb (h,w,3), alpha (h,w), depth (h,w); with ``record`` also 'signature' (bytes that
    change whenever any discrete decision changes: which Gaussian-pixel pairs composite, which pixels
    stop where, which colours clamp) and 'margin' (h,w): the smallest relative distance of any
    alpha or transmittance test of the pixel to its threshold (small margins are decisions float32
    may take the other way).
    """
    x0, y0, x1, y1 = rect if rect is not None else (0, 0, cam.width, cam.height)
    h, w = y1 - y0, x1 - x0
    p = project(d, cam, sh_degree)
    idx = np.nonzero(p["ok"])[0]
    order = idx[np.lexsort((idx, p["z"][idx].astype(np.float32)))]
    T = np.ones((h, w))
    C = np.zeros((h, w, 3))
    D = np.zeros((h, w))
    done = np.zeros((h, w), bool)
    margin = np.full((h, w), np.inf)
    sig = [p["clamped"][p["ok"]].tobytes(), order.tobytes()]
    bg = np.asarray(background, np.float64)
    for g in order:
        tx0, ty0, tx1, ty1 = p["tiles"][g]
        # pixels of the tiles it overlaps, inside the rect, as slices of the rect
        ra, rb = max(ty0 * TILE, y0), min(ty1 * TILE, y1)
        ca, cb = max(tx0 * TILE, x0), min(tx1 * TILE, x1)
        if ra >= rb or ca >= cb:
            continue
        sl = (slice(ra - y0, rb - y0), slice(ca - x0, cb - x0))
        dx = (np.arange(ca, cb) + 0.5 - p["u"][g])[None, :]
        dy = (np.arange(ra, rb) + 0.5 - p["v"][g])[:, None]
        power = -0.5 * (p["A"][g] * dx * dx + p["C"][g] * dy * dy) - p["B"][g] * dx * dy
        raw_alpha = p["opacity"][g] * np.exp(power)
        alpha = np.minimum(0.99, raw_alpha)
        cand = ~done[sl] & (power <= 0)
        live = cand & (alpha >= 1 / 255)
        test = T[sl] * (1 - alpha)
        stop = live & (test < 1e-4)
        take = live & ~stop
        if record:
            m_alpha = np.where(cand, np.abs(raw_alpha * 255 - 1), np.inf)
            m_t = np.where(live, np.abs(test / 1e-4 - 1), np.inf)
            margin[sl] = np.minimum(margin[sl], np.minimum(m_alpha, m_t))
            sig.append(np.packbits(take).tobytes() + np.packbits(stop).tobytes())
        wgt = np.where(take, alpha * T[sl], 0.0)
        C[sl] += wgt[..., None] * p["colour"][g]
        D[sl] += wgt * p["z"][g]
        T[sl] = np.where(take, test, T[sl])
        done[sl] |= stop
    alpha_out = 1 - T
    out = {
        "rgb": C + T[..., None] * bg,
        "alpha": alpha_out,
        "depth": np.where(alpha_out > 0, D / np.where(alpha_out > 0, alpha_out, 1), 0.0),
    }
    if record:
        out["signature"] = b"".join(sig)
        out["margin"] = margin
    return out


# --------------------------------------------------------------------------------------------------
# scenes and cameras for the tests


def look_at(eye, target, up, width, height, fov_x_deg):
    """A RefCamera at ``eye`` looking at ``target``; ``up`` is the world's up direction."""
    eye, target, up = (np.asarray(v, np.float64) for v in (eye, target, up))
    fwd = target - eye
    fwd /= np.linalg.norm(fwd)
    right = np.cross(fwd, up)
    right /= np.linalg.norm(right)
    down = np.cross(fwd, right)
    R = np.stack([right, down, fwd])
    fx = 0.5 * width / np.tan(np.radians(fov_x_deg) / 2)
    return RefCamera(width, height, fx, fx, width / 2, height / 2, R, -R @ eye)


def ortho_look_at(eye, target, up, width, height, pixels_per_unit):
    """An orthographic RefCamera at ``eye`` looking at ``target`` (which lands on the image centre)."""
    cam = look_at(eye, target, up, width, height, 90.0)
    cam.fx = cam.fy = float(pixels_per_unit)
    cam.orthographic = True
    return cam


def ortho_framing_camera(means, width, height, direction, up, fill=1.0):
    """An orthographic camera looking along ``direction`` at the bulk of ``means`` so that it fills the
    view, placed 1 unit behind the farthest Gaussian (orthographic cameras cull z <= 0.2 like pinholes)."""
    centre = np.median(means, axis=0)
    radius = np.percentile(np.linalg.norm(means - centre, axis=1), 90)
    behind = np.linalg.norm(means - centre, axis=1).max() + 1.0
    direction = np.asarray(direction, np.float64)
    eye = centre - behind * direction / np.linalg.norm(direction)
    return ortho_look_at(eye, centre, up, width, height, fill * 0.5 * min(width, height) / radius)


def framing_camera(means, width, height, direction, up, fov_x_deg=50.0, fill=1.0):
    """A camera looking along ``direction`` at the bulk of ``means`` so that it fills the view."""
    centre = np.median(means, axis=0)
    radius = np.percentile(np.linalg.norm(means - centre, axis=1), 90)
    half = np.radians(fov_x_deg) / 2 * min(1.0, height / width)
    dist = radius / np.tan(half) / fill
    direction = np.asarray(direction, np.float64)
    eye = centre - dist * direction / np.linalg.norm(direction)
    return look_at(eye, centre, up, width, height, fov_x_deg)


def random_scene(rng, n, sh_degree, centre=(0, 0, 4), spread=1.0, log_scale=(-3.0, -1.5), opacity=(-2.0, 3.0)):
    """Random Gaussians around ``centre``: anisotropic, random rotations, SH up to ``sh_degree``."""
    m = (sh_degree + 1) ** 2 - 1
    return {
        "means": np.asarray(centre) + rng.uniform(-spread, spread, (n, 3)),
        "log_scales": rng.uniform(*log_scale, (n, 3)),
        "rotations": rng.normal(size=(n, 4)) * rng.uniform(0.5, 2.0, (n, 1)),
        "opacity": rng.uniform(*opacity, n),
        "f_dc": rng.normal(0.3, 0.6, (n, 3)),
        "f_rest": rng.normal(0, 0.25, (n, 3 * m)),
        "sh_degree": sh_degree,
    }


def write_png(path, rgb):
    """Writes an (H,W,3) float image in [0,1] (clipped) as an 8-bit PNG (numpy + zlib only)."""
    img = (np.clip(np.asarray(rgb, np.float64), 0, 1) * 255 + 0.5).astype(np.uint8)
    h, w = img.shape[:2]
    raw = b"".join(b"\x00" + img[y].tobytes() for y in range(h))

    def chunk(tag, data):
        body = tag + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b"")
    tmp = f"{path}.tmp"
    with open(tmp, "wb") as f:
        f.write(png)
    os.replace(tmp, path)
