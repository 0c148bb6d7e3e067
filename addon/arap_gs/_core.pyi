"""Type stubs of the compiled engine ``arap_gs._core`` (native/bindings/).

The documented API is the Python package (arap_gs.*); these are the bindings it calls.
tests/test_stubs.py checks that every name, argument and property here matches the built module.
"""

from typing import Any, Callable, Optional, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

class SolverError(RuntimeError):
    """A numerical failure of a solve (arap_gs.SolverError)."""

class Cancelled(RuntimeError):
    """A progress callback asked to stop."""

class OutputError(OSError):
    """An output file could not be written."""

class Scene:
    """A 3DGS scene (attributes as stored in PLY); array properties are views of the engine's memory."""

    def __init__(self, count: int, sh_degree: int = 0, has_normals: bool = False) -> None: ...
    def __len__(self) -> int: ...
    @property
    def count(self) -> int: ...
    @property
    def sh_degree(self) -> int: ...
    @property
    def has_normals(self) -> bool: ...
    @property
    def memory_bytes(self) -> int: ...
    @property
    def means(self) -> NDArray[np.float32]:
        """(N, 3) centres; assigning copies the values in."""
    @means.setter
    def means(self, values: ArrayLike) -> None: ...
    @property
    def normals(self) -> Optional[NDArray[np.float32]]:
        """(N, 3) normals, or None."""
    @normals.setter
    def normals(self, values: ArrayLike) -> None: ...
    @property
    def f_dc(self) -> NDArray[np.float32]:
        """(N, 3) SH band 0 (RGB)."""
    @f_dc.setter
    def f_dc(self, values: ArrayLike) -> None: ...
    @property
    def f_rest(self) -> NDArray[np.float32]:
        """(N, 3M) SH bands 1..deg, channel-major."""
    @f_rest.setter
    def f_rest(self, values: ArrayLike) -> None: ...
    @property
    def opacity(self) -> NDArray[np.float32]:
        """(N,) opacity logits."""
    @opacity.setter
    def opacity(self, values: ArrayLike) -> None: ...
    @property
    def log_scales(self) -> NDArray[np.float32]:
        """(N, 3) log standard deviations."""
    @log_scales.setter
    def log_scales(self, values: ArrayLike) -> None: ...
    @property
    def rotations(self) -> NDArray[np.float32]:
        """(N, 4) quaternions w, x, y, z (as stored)."""
    @rotations.setter
    def rotations(self, values: ArrayLike) -> None: ...
    @property
    def extra_names(self) -> list[str]: ...
    def extra(self, name: str) -> np.ndarray:
        """(N,) view of an extra property, in its own dtype."""
    def set_extra(self, name: str, values: np.ndarray) -> None: ...
    def remove_extra(self, name: str) -> None: ...
    @property
    def source_layout(self) -> Optional[dict[str, Any]]:
        """{"header_lines": [str], "properties": [(name, ply type)]} of the source file, or None."""
    @source_layout.setter
    def source_layout(self, value: Optional[dict[str, Any]]) -> None: ...
    @property
    def has_source_layout(self) -> bool: ...
    def forget_source_layout(self) -> None: ...
    def copy(self) -> Scene: ...

class Camera:
    """OpenCV axes, world-to-camera pose (p_cam = R_wc p + t_wc); pinhole or orthographic."""

    def __init__(self, width: int, height: int, fx: float, fy: float, cx: float, cy: float,
                 R_wc: ArrayLike = ..., t_wc: ArrayLike = ..., name: str = "", *,
                 orthographic: bool = False) -> None: ...
    @property
    def width(self) -> int: ...
    @width.setter
    def width(self, value: int) -> None: ...
    @property
    def height(self) -> int: ...
    @height.setter
    def height(self, value: int) -> None: ...
    @property
    def fx(self) -> float: ...
    @fx.setter
    def fx(self, value: float) -> None: ...
    @property
    def fy(self) -> float: ...
    @fy.setter
    def fy(self, value: float) -> None: ...
    @property
    def cx(self) -> float: ...
    @cx.setter
    def cx(self, value: float) -> None: ...
    @property
    def cy(self) -> float: ...
    @cy.setter
    def cy(self, value: float) -> None: ...
    @property
    def R_wc(self) -> NDArray[np.float64]:
        """(3, 3) world-to-camera rotation."""
    @R_wc.setter
    def R_wc(self, value: ArrayLike) -> None: ...
    @property
    def t_wc(self) -> NDArray[np.float64]:
        """(3,) world-to-camera translation."""
    @t_wc.setter
    def t_wc(self, value: ArrayLike) -> None: ...
    @property
    def name(self) -> str: ...
    @name.setter
    def name(self, value: str) -> None: ...
    @property
    def orthographic(self) -> bool: ...
    @orthographic.setter
    def orthographic(self, value: bool) -> None: ...
    @property
    def center(self) -> NDArray[np.float64]:
        """(3,) camera centre in world coordinates."""
    def project(self, points: ArrayLike) -> NDArray[np.float64]:
        """(N, 3) world points -> (N, 3) of pixel u, v and camera depth z."""
    def __repr__(self) -> str: ...

class ArapSolver:
    """ARAP on an explicit weighted graph (positions in double)."""

    def __init__(self, rest: ArrayLike, edges: ArrayLike, weights: ArrayLike) -> None: ...
    @staticmethod
    def knn_graph(rest: ArrayLike, k: int = 32, weights: str = "gaussian") -> ArapSolver: ...
    @property
    def node_count(self) -> int: ...
    @property
    def edges(self) -> tuple[list[tuple[int, int]], list[float]]:
        """(edges (i, j) with i < j, weights)."""
    def set_fixed(self, nodes: Sequence[int]) -> bool:
        """Fixes these nodes; True when it (re)factorised."""
    def solve(self, targets: ArrayLike, iterations: int = 16, tolerance: float = 1e-4,
              rotation_fit: str = "iterative", start: str = "harmonic") -> dict[str, Any]:
        """{initial_energy, energy, iterations, converged, seconds}."""
    @property
    def positions(self) -> NDArray[np.float64]: ...
    @property
    def rotations(self) -> NDArray[np.float64]: ...
    def energy(self) -> float: ...
    def energy_of(self, positions: ArrayLike) -> float: ...

class Recipe:
    """A parsed and validated edit recipe (see arap_gs.deformation)."""

    def to_json(self) -> str:
        """The recipe with every field spelled out (rotations as quaternions)."""


class Track:
    """A parsed and validated animation track (see arap_gs.animation)."""

    @property
    def scene_sha256(self) -> str: ...
    @property
    def scene_count(self) -> Optional[int]: ...
    @property
    def frames(self) -> list[int]:
        """Frame numbers in the file's order."""
    @property
    def handle_names(self) -> list[str]: ...
    @property
    def edit(self) -> Recipe:
        """The edit: its handles at rest."""
    def frame_recipe(self, index: int) -> Recipe:
        """The recipe of frames[index] (the position in the file, not the frame number)."""

class Deformer:
    """The ARAP edit pipeline over a scene (precompute in the constructor; solve and apply reuse it)."""

    def __init__(self, scene: Scene, recipe: Recipe,
                 progress: Optional[Callable[[str, float], bool]] = None) -> None: ...
    def solve(self, handles_json: Optional[str | Recipe] = None, warm_start: bool = True) -> str:
        """Solves for the recipe's handles (or these: a JSON array, or a Recipe's handles); returns the
        report JSON. Without ``warm_start`` the result is a fresh Deformer's, whatever was solved before."""
    def apply(self, out: Scene, part: str = "all") -> None:
        """Writes the deformed scene into ``out``: part 'all', 'pose' or 'positions'."""
    def transform_points(self, points: ArrayLike) -> NDArray[np.float64]:
        """(n, 3) points moved by the last solve as a Gaussian at each place moves."""
    def report(self) -> str: ...
    @property
    def node_indices(self) -> NDArray[np.int64]: ...
    @property
    def region_indices(self) -> NDArray[np.int64]: ...
    @property
    def node_rest(self) -> NDArray[np.float64]: ...
    @property
    def node_positions(self) -> NDArray[np.float64]: ...
    @property
    def node_rotations(self) -> NDArray[np.float64]: ...
    @property
    def displacement(self) -> NDArray[np.float32]: ...

class Renderer:
    """CPU 3DGS rasterizer with a reusable workspace."""

    def __init__(self) -> None: ...
    def forward(self, scene: Scene, camera: Camera, background: Sequence[float] = ...,
                rect: Optional[Sequence[int]] = None, depth: bool = False, sh_degree: int = 3,
                subset: Optional[NDArray[np.int64]] = None, threads: int = 0,
                out: Optional[dict[str, np.ndarray]] = None) -> dict[str, NDArray[np.float32]]:
        """{'rgb': (h, w, 3), 'alpha': (h, w)[, 'depth': (h, w)]} over the rect."""
    def backward(self, v_rgb: NDArray[np.float32], v_alpha: Optional[NDArray[np.float32]] = None,
                 out: Optional[dict[str, np.ndarray]] = None) -> dict[str, NDArray[np.float32]]:
        """Gradients of the last forward, shaped like the scene's attributes."""
    @property
    def stats(self) -> dict[str, Any]: ...

def read_ply(path: str | bytes, drop_nonfinite: bool = False, max_gaussians: int = -1) -> tuple[Scene, dict[str, Any]]: ...
def write_ply(scene: Scene, path: str, ascii: bool = False, keep_source_layout: bool = True) -> None: ...
def detect_scene_format(path: str) -> str:
    """The format of an existing file or folder ("ply", "compressed-ply", "splat", "spz", "sog"), from its bytes."""
def scene_format_for_output(path: str) -> str:
    """The format an output name asks for."""
def read_scene(path: str | bytes, drop_nonfinite: bool = False, lod_level: int = -1,
               max_gaussians: int = -1) -> tuple[Scene, dict[str, Any]]: ...
def write_scene(scene: Scene, path: str, format: str = "", sh_degree: int = -1, ascii: bool = False,
                keep_source_layout: bool = True, spz_version: int = 4, gltf_short_rotation: bool = False,
                gltf_spz: bool = False) -> None: ...
def moved_rows(original: Scene, deformed: Scene, threshold: float = -1.0) -> NDArray[np.int64]:
    """Rows whose centre moved by more than ``threshold`` (negative: 1e-3 of the diagonal of the original's
    bounding box), ascending: the rows refinement trains."""
def knn(points: ArrayLike, queries: ArrayLike, k: int) -> tuple[NDArray[np.int32], NDArray[np.float32]]:
    """(indices (M, k), squared distances (M, k)), ascending; ties list the lower index first."""
def parse_recipe(recipe_json: str, source: str = "recipe") -> Recipe:
    """Parses and validates a recipe; an error starts with ``source`` and names the key."""
def parse_track(track_json: str, source: str = "track") -> Track:
    """Parses and validates a track; an error starts with ``source`` and says which frame and handle."""
def rotate_sh(coeffs: ArrayLike, R: ArrayLike) -> NDArray[np.float32]: ...
def transform_scene(scene: Scene, matrix: ArrayLike) -> None: ...
def load_cameras(path: str, images_dir: str = "", require_images: bool = False,
                 image_size: Optional[Callable[[str], tuple[int, int]]] = None
                 ) -> tuple[list[Camera], dict[str, Any]]: ...
def detect_camera_format(path: str) -> tuple[str, str]:
    """(format, the file or folder it was found in)."""
def read_colmap_model(folder: str, points: bool = True) -> dict[str, Any]: ...
def orbit_cameras(center: ArrayLike, radius: float, count: int, elevations_deg: Sequence[float], width: int,
                  height: int, fov_x_deg: float, up: ArrayLike, start_azimuth_deg: float) -> list[Camera]: ...
def look_at_camera(eye: ArrayLike, target: ArrayLike, up: ArrayLike, fallback_up: ArrayLike, width: int,
                   height: int, fov_x_deg: float) -> Camera: ...
def resized_camera(camera: Camera, width: int, height: int) -> Camera: ...
def mean_squared_error(a: np.ndarray, b: np.ndarray) -> float: ...
def psnr(a: np.ndarray, b: np.ndarray) -> float: ...
def ssim(a: np.ndarray, b: np.ndarray) -> float: ...
def ssim_chw(a: np.ndarray, b: np.ndarray, backward: bool = False) -> float | tuple[float, NDArray[np.float32]]:
    """SSIM of (C, H, W) arrays; with ``backward``, (value, gradient)."""
def ssim_backward(a: np.ndarray, b: np.ndarray) -> tuple[float, NDArray[np.float32]]: ...
def dai(originals: Sequence[np.ndarray], edited: Sequence[np.ndarray], handles: Sequence[np.ndarray],
        targets: Sequence[np.ndarray], gammas: Sequence[int], normalisation: str, border: str,
        outside: str) -> dict[str, Any]: ...
def dai_world_points(originals: Sequence[np.ndarray], edited: Sequence[np.ndarray], cameras: Sequence[Camera],
                     handles: np.ndarray, targets: np.ndarray, gammas: Sequence[int], normalisation: str,
                     border: str, outside: str) -> dict[str, Any]:
    """DAI of (n, 3) world handles and targets, projected through one camera per view."""
def scene_to_blender_splats(scene: Scene, *, position: Optional[np.ndarray] = None,
                            rotation: Optional[np.ndarray] = None, scale: Optional[np.ndarray] = None,
                            base: Optional[np.ndarray] = None, sh: Optional[np.ndarray] = None,
                            exact_rotation: Optional[np.ndarray] = None,
                            exact_log_scale: Optional[np.ndarray] = None,
                            exact_opacity: Optional[np.ndarray] = None, sh_first: Optional[int] = None) -> None:
    """Fills the given buffers (Blender 5.3's splat attributes, exact columns) from the scene; ``sh``
    holds every SH plane, or with ``sh_first`` the planes from there on (as many as its first dimension)."""
def blender_splats_to_scene(scene: Scene, *, position: Optional[np.ndarray] = None,
                            rotation: Optional[np.ndarray] = None, scale: Optional[np.ndarray] = None,
                            base: Optional[np.ndarray] = None, sh: Optional[np.ndarray] = None,
                            exact_rotation: Optional[np.ndarray] = None,
                            exact_log_scale: Optional[np.ndarray] = None,
                            exact_opacity: Optional[np.ndarray] = None, sh_first: Optional[int] = None) -> dict[str, int]:
    """Fills the scene from the buffers; {rotation, log_scale, opacity}: exact values ignored (changed in Blender)."""
def scene_columns_to_rows(scene: Scene, attribute: str, first: int, rows: np.ndarray) -> None:
    """rows[r] = component first + r of the attribute (a (count, N) float32 array), every Gaussian."""
def rows_to_scene_columns(scene: Scene, attribute: str, first: int, rows: np.ndarray) -> None:
    """The attribute's components first .. first + count - 1 from the rows of a (count, N) float32 array."""
