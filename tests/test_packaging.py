"""`pip install --no-build-isolation .` builds and installs a working package."""

import os
import pathlib
import shutil
import subprocess
import sys

from conftest import ROOT


def test_pip_install_builds_a_working_package(tmp_path):
    # A clean copy of the tracked sources, so nothing built in the checkout is reused.
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT, check=True,
                           capture_output=True, text=True).stdout.split()
    src = tmp_path / "src"
    for f in files:
        if f.endswith(".so") or not (ROOT / f).is_file():
            continue
        (src / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / f, src / f)
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)], check=True)
    # Unoptimised and without the optional areas or the AVX2 build of the engine (the baseline one then
    # loads): this checks packaging, not speed, and builds fast.
    env = dict(os.environ, ARAPGS_CMAKE_ARGS="-DARAPGS_WITH_TORCH=OFF -DARAPGS_WITH_IMAGES=OFF -DARAPGS_AVX2_ENGINE=OFF "
                                             "-DCMAKE_BUILD_TYPE=Debug",
               PIP_NO_INDEX="1", PIP_DISABLE_PIP_VERSION_CHECK="1")
    env.pop("PYTHONPATH", None)
    subprocess.run([str(venv / "bin" / "pip"), "install", "--no-build-isolation", "-q", str(src)], check=True,
                   env=env, cwd=tmp_path)
    code = ("import arap_gs, numpy as np; from arap_gs.samples import bar; s = bar(500); "
            "e, r = arap_gs.deform(s, {'nodes': 100}); print(arap_gs.__file__, r['nodes'])")
    out = subprocess.run([str(venv / "bin" / "python"), "-c", code], check=True, env=env, cwd=tmp_path,
                         capture_output=True, text=True).stdout
    assert str(venv) in out and out.strip().endswith(" 100")
    installed = pathlib.Path(out.split()[0]).parent
    for stub in ("_core.pyi", "_image.pyi", "_refine.pyi"):  # shipped even when the module is not built
        assert (installed / stub).is_file(), stub
    cli = subprocess.run([str(venv / "bin" / "arap-gs"), "--help"], check=True, env=env, capture_output=True,
                         text=True).stdout
    assert "deform" in cli
