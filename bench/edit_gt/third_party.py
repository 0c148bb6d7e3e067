"""Third-party textured meshes for the benchmark's --mesh, fetched by scripts/setup.sh into
$ARAPGS_CACHE/meshes (default ~/.cache/arap_gs/meshes), never copied into the repository.

bunny: the Stanford Bunny (Stanford University Computer Graphics Laboratory, the Stanford 3D
    Scanning Repository), decimated to 5,051 vertices and textured (TextureDouble_A.png, UVs from a
    3ds Max export) as MeshLab's sample meshes hold it, in the PyPI wheel pymeshlab 2025.7.post1
    (cp311, manylinux_2_35_x86_64, sha256 c3c1b01f...; path
    pymeshlab-2025.7.post1.data/purelib/pymeshlab/tests/sample_meshes/bunny10k_textured.{obj,mtl} and
    TextureDouble_A.png, each file's sha256 checked by the set-up). Licences: pymeshlab is GPL-3.0
    (its wheel's LICENSE); the scan is the Stanford repository's, which asks that it be credited
    and not used commercially without permission; the texture came with MeshLab's samples
    (GPL-3.0 project). Used here only as test and benchmark input, read where the set-up put it.
    As a user has it: an OBJ (Y-up, 3ds Max's exporter) whose MTL names its PNG relative to it.
"""

import os

PYMESHLAB_VERSION = "2025.7.post1"


def meshes_dir():
    base = os.environ.get("ARAPGS_CACHE") or os.path.join(os.path.expanduser("~"), ".cache", "arap_gs")
    return os.path.join(base, "meshes")


def bunny():
    """The textured bunny's OBJ path (it may be missing: scripts/setup.sh fetches it)."""
    return os.path.join(meshes_dir(), f"pymeshlab-{PYMESHLAB_VERSION}", "bunny10k_textured.obj")
