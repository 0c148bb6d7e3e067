"""The add-on zip that scripts/package.sh builds."""

import hashlib
import re
import shutil
import subprocess
import sys
import zipfile

import arap_gs
from arap_gs.bridge.prior_models import BUNDLED, MODEL_FILES
from conftest import ROOT

sys.path.insert(0, str(ROOT / "scripts" / "lanes"))


def package(*args):
    return subprocess.run(["bash", str(ROOT / "scripts" / "package.sh"), "--no-build", *args], capture_output=True,
                          text=True, timeout=120)


def test_zip_holds_package_engine_and_both_manifests(tmp_path):
    proc = package()
    assert proc.returncode == 0, proc.stderr
    path = proc.stdout.strip().splitlines()[-1]
    assert path.endswith(f"dist/arap_gs-{arap_gs.__version__}-linux-x86_64.zip")
    names = zipfile.ZipFile(path).namelist()
    assert all(n.startswith("arap_gs/") for n in names)
    assert not any("__pycache__" in n or n.endswith(".pyc") for n in names)
    # Both Python ABIs side by side (3.11: Blender 3.4 - 5.0; 3.13: 5.1+), each with its baseline and
    # AVX2 engine and the CPU check that picks one, OpenMP's runtime and zlib.
    for abi in ("311", "313"):
        for stem in ("_core", "_core_avx2", "_cpu_level"):
            assert f"arap_gs/{stem}.cpython-{abi}-x86_64-linux-gnu.so" in names
        assert re.search(rf"cp{abi} .*_core needs glibc >= 2\.\d+", proc.stderr), proc.stderr
    assert "arap_gs/libgomp.so.1" in names and "arap_gs/libz.so.1" in names
    for built in (ROOT / "addon" / "arap_gs").glob("_*.cpython-*.so"):  # _image and _refine, when built
        assert f"arap_gs/{built.name}" in names
    for required in ("arap_gs/__init__.py", "arap_gs/blender_manifest.toml", "arap_gs/blender/__init__.py",
                     "arap_gs/_core.pyi", "arap_gs/_image.pyi", "arap_gs/_refine.pyi"):
        assert required in names
    # The default prior's model (ESRGAN slim, MIT): the pinned files, its licence among them, so that
    # Refine works from the zip alone (tests/blender/check_refine.py refines with it from the zip).
    with zipfile.ZipFile(path) as z:
        for relative, sha256 in BUNDLED.items():
            assert hashlib.sha256(z.read(f"arap_gs/models/{relative}")).hexdigest() == sha256, relative
        assert "MIT License" in z.read("arap_gs/models/esrgan-slim/LICENSE").decode()
    manifest = zipfile.ZipFile(path).read("arap_gs/blender_manifest.toml").decode()
    assert f'version = "{arap_gs.__version__}"' in manifest
    assert re.search(r'^blender_version_min = "4\.2\.0"', manifest, re.M)
    # No maximum: 5.2+ must not refuse the extension (the engine for 3.13 is inside).
    assert not re.search(r"^blender_version_max", manifest, re.M)
    assert arap_gs.bl_info["blender"] == (3, 4, 0)
    assert arap_gs.bl_info["version"] == tuple(int(v) for v in arap_gs.__version__.split("."))


def fake_package(tmp_path, abis):
    package = tmp_path / "arap_gs"
    package.mkdir()
    (package / "__init__.py").write_text('__version__ = "1.2.3"\n')
    (package / "blender_manifest.toml").write_text('version = "1.2.3"\n')
    for abi in abis:  # a real module, so that its libraries can be read
        for source in (ROOT / "addon" / "arap_gs").glob(f"_*.cpython-{abi}-x86_64-linux-gnu.so"):
            shutil.copyfile(source, package / source.name)
    for bundled in ("libgomp.so.1", "libz.so.1"):
        shutil.copyfile(ROOT / "addon" / "arap_gs" / bundled, package / bundled)
    return package


def make_zip(package, *args):
    return subprocess.run(["/usr/bin/python3", str(ROOT / "scripts" / "make_addon_zip.py"), str(package),
                           str(package.parent / "dist"), *args], capture_output=True, text=True)


def test_a_zip_missing_an_abi_is_refused_unless_asked_for(tmp_path):
    package = fake_package(tmp_path, ["311"])
    proc = make_zip(package)
    assert proc.returncode != 0 and "no compiled _core.cpython-313" in proc.stderr and "--abis cp311" in proc.stderr
    proc = make_zip(package, "--abis", "cp311")
    assert proc.returncode == 0, proc.stderr
    assert "carries only cp311" in proc.stderr
    names = zipfile.ZipFile(proc.stdout.strip()).namelist()
    assert "arap_gs/_core.cpython-311-x86_64-linux-gnu.so" in names


def test_a_one_abi_zip_leaves_the_other_abi_out(tmp_path):
    package = fake_package(tmp_path, ["311", "313"])
    proc = make_zip(package, "--abis", "cp313")
    assert proc.returncode == 0, proc.stderr
    names = zipfile.ZipFile(proc.stdout.strip()).namelist()
    assert not any("cpython-311" in n for n in names) and "arap_gs/_core.cpython-313-x86_64-linux-gnu.so" in names


def test_a_core_needing_an_unbundled_library_is_refused(tmp_path):
    package = fake_package(tmp_path, ["311", "313"])
    (package / "libgomp.so.1").unlink()
    proc = make_zip(package)
    assert proc.returncode != 0 and "needs libgomp.so.1" in proc.stderr


def test_a_bundled_library_above_the_glibc_floor_is_refused_by_symbol(tmp_path):
    """Debian 12's own libgomp, not lowered (scripts/glibc_floor.py), asks GLIBC_2.34 for pthread_create."""
    package = fake_package(tmp_path, ["311", "313"])
    system_gomp = subprocess.run(["g++", "-print-file-name=libgomp.so.1"], capture_output=True, text=True,
                                 check=True).stdout.strip()
    shutil.copyfile(system_gomp, package / "libgomp.so.1")
    proc = make_zip(package, "--without-models")
    assert proc.returncode != 0, proc.stderr
    assert "libgomp.so.1 needs glibc above 2.28 for" in proc.stderr and "pthread_create (GLIBC_2.34)" in proc.stderr


def newest_lane():
    import table

    return max((lane for lane in table.lanes() if lane.runner != "blender"),
               key=lambda lane: tuple(int(p) for p in lane.blender.split(".")))


def test_the_zip_passes_blenders_own_extension_validate(addon_zip):
    """`blender --command extension validate` of the newest Blender: its blender_ext.py, run by its Python."""
    import roots

    lane = newest_lane()
    problem = lane.problem()
    assert problem is None, problem
    tools = sorted(lane.env_dir.glob("lib/python3*/site-packages/bpy/*/scripts/addons_core/bl_pkg/cli/blender_ext.py"))
    assert len(tools) == 1, tools
    inside = "/" + str(tools[0].relative_to(lane.root)) if lane.root else str(tools[0])
    argv = [lane.python_in_lane, inside, "validate", f"/zip/{addon_zip.name}"]
    binds = [(str(addon_zip.parent), "/zip", True)]
    if lane.root:
        proc = roots.run_in_root(lane.root, argv, binds=binds, capture_output=True, text=True)
    else:
        proc = subprocess.run([*argv[:3], str(addon_zip)], capture_output=True, text=True)
    assert proc.returncode == 0 and "Success parsing TOML" in proc.stdout, proc.stdout + proc.stderr
    manifest = zipfile.ZipFile(addon_zip).read("arap_gs/blender_manifest.toml").decode()
    assert re.search(r'^platforms = \["linux-x64"\]', manifest, re.M)
    print(f"zip {addon_zip.name}: {addon_zip.stat().st_size / 1e6:.1f} MB")


def test_version_mismatch_is_refused(tmp_path):
    package = tmp_path / "arap_gs"
    package.mkdir()
    (package / "__init__.py").write_text('__version__ = "1.2.3"\n')
    (package / "blender_manifest.toml").write_text('version = "1.2.4"\n')
    (package / "_core.cpython-311-x86_64-linux-gnu.so").write_bytes(b"")
    proc = subprocess.run(["/usr/bin/python3", str(ROOT / "scripts" / "make_addon_zip.py"), str(package),
                           str(tmp_path / "dist")], capture_output=True, text=True)
    assert proc.returncode != 0 and "1.2.4" in proc.stderr and "1.2.3" in proc.stderr
    assert not (tmp_path / "dist").exists() or not list((tmp_path / "dist").iterdir())


def test_missing_engine_is_refused(tmp_path):
    package = tmp_path / "arap_gs"
    package.mkdir()
    (package / "__init__.py").write_text('__version__ = "1.2.3"\n')
    (package / "blender_manifest.toml").write_text('version = "1.2.3"\n')
    proc = subprocess.run(["/usr/bin/python3", str(ROOT / "scripts" / "make_addon_zip.py"), str(package),
                           str(tmp_path / "dist")], capture_output=True, text=True)
    assert proc.returncode != 0 and "no compiled _core" in proc.stderr


def model_cache(tmp_path, change=None):
    """A copy of the bundled model's files in a cache of their own; ``change(files)`` may alter it."""
    cache = tmp_path / "models"
    for relative in BUNDLED:
        (cache / relative).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(ROOT / ".cache" / "models" / relative, cache / relative)
    if change:
        change(cache)
    return cache


def test_the_default_prior_is_what_the_bundle_holds():
    """The bundle is the default prior's every file: Refine with its defaults needs no other."""
    assert set(MODEL_FILES["esrgan:slim"]) <= set(BUNDLED)


def test_a_zip_without_the_default_prior_is_refused_unless_asked_for(tmp_path):
    package = fake_package(tmp_path, ["311", "313"])
    missing = model_cache(tmp_path, lambda c: (c / "esrgan-slim/models/x2/group1-shard1of1.bin").unlink())
    proc = make_zip(package, "--models", str(missing))
    assert proc.returncode != 0 and "group1-shard1of1.bin is missing" in proc.stderr and "--without-models" in proc.stderr
    proc = make_zip(package, "--without-models")
    assert proc.returncode == 0, proc.stderr
    assert "carries no prior model" in proc.stderr
    assert not any("/models/" in n for n in zipfile.ZipFile(proc.stdout.strip()).namelist())


def test_a_changed_model_file_is_refused(tmp_path):
    package = fake_package(tmp_path, ["311", "313"])
    changed = model_cache(tmp_path, lambda c: (c / "esrgan-slim/models/x2/model.json").write_text("{}"))
    proc = make_zip(package, "--models", str(changed))
    assert proc.returncode != 0 and "model.json has sha256" in proc.stderr
