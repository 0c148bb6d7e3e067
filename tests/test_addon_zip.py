"""The add-on zip that scripts/package.sh builds."""

import re
import subprocess
import zipfile

import arap_gs
from conftest import ROOT


def test_zip_holds_package_engine_and_both_manifests(tmp_path):
    proc = subprocess.run(["bash", str(ROOT / "scripts" / "package.sh"), "--no-build"], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    path = proc.stdout.strip().splitlines()[-1]
    assert path.endswith(f"dist/arap_gs-{arap_gs.__version__}-linux-x86_64.zip")
    names = zipfile.ZipFile(path).namelist()
    assert all(n.startswith("arap_gs/") for n in names)
    assert not any("__pycache__" in n or n.endswith(".pyc") for n in names)
    assert any(re.fullmatch(r"arap_gs/_core\.cpython-311-x86_64-linux-gnu\.so", n) for n in names)
    for built in (ROOT / "addon" / "arap_gs").glob("_refine*.so"):  # the refinement module, when built
        assert f"arap_gs/{built.name}" in names
    for required in ("arap_gs/__init__.py", "arap_gs/blender_manifest.toml", "arap_gs/blender/__init__.py"):
        assert required in names
    manifest = zipfile.ZipFile(path).read("arap_gs/blender_manifest.toml").decode()
    assert f'version = "{arap_gs.__version__}"' in manifest
    assert re.search(r'^blender_version_min = "4\.2\.0"', manifest, re.M)
    assert arap_gs.bl_info["blender"] == (3, 4, 0)
    assert arap_gs.bl_info["version"] == tuple(int(v) for v in arap_gs.__version__.split("."))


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
