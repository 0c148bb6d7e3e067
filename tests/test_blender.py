"""The Blender add-on in Debian's real Blender, run from plain pytest.

Each test starts Blender in background mode with a fresh user folder
(BLENDER_USER_SCRIPTS / BLENDER_USER_CONFIG in a temporary directory) and runs
tests/blender/run.py, which runs pytest inside Blender on tests/blender/check_*.py.
"""

import os
import pathlib
import shutil
import subprocess

import pytest

from conftest import DATA, ROOT

BLENDER = shutil.which("blender")
RUN = ROOT / "tests" / "blender" / "run.py"
CHECKS = ROOT / "tests" / "blender"
pytestmark = pytest.mark.skipif(BLENDER is None, reason="Blender is not installed (apt-get install blender)")


def blender_env(tmp_path, **extra):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env.update(BLENDER_USER_SCRIPTS=str(tmp_path / "user" / "scripts"),
               BLENDER_USER_CONFIG=str(tmp_path / "user" / "config"),
               ARAPGS_TEST_DATA=str(DATA), **extra)
    return env


def run_checks(tmp_path, loader, checks, timeout=300, **env):
    command = [BLENDER, "-b", "--factory-startup", "--python-exit-code", "1", "--python", str(RUN), "--",
               *loader, *[str(CHECKS / c) for c in checks], "--basetemp", str(tmp_path / "inner")]
    proc = subprocess.run(command, env=blender_env(tmp_path, **env), capture_output=True, text=True,
                          timeout=timeout, cwd=str(tmp_path))
    output = proc.stdout + proc.stderr
    assert proc.returncode == 0, output[-8000:]
    return output


@pytest.fixture(scope="module")
def addon_zip():
    proc = subprocess.run(["bash", str(ROOT / "scripts" / "package.sh"), "--no-build"], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    return pathlib.Path(proc.stdout.strip().splitlines()[-1])


# Every tests/blender/check_*.py but check_no_native.py (run.py's default set).
IN_BLENDER_CHECKS = sorted(p.name for p in CHECKS.glob("check_*.py") if p.name != "check_no_native.py")


def test_installed_zip_in_blender(tmp_path, addon_zip):
    output = run_checks(tmp_path, ["--install-zip", str(addon_zip)], IN_BLENDER_CHECKS,
                        ARAPGS_EXPECT_INSTALLED="1")
    assert " passed" in output and "failed" not in output


def test_addon_registers_without_native_module(tmp_path):
    package = tmp_path / "addons" / "arap_gs"
    shutil.copytree(ROOT / "addon" / "arap_gs", package,
                    ignore=shutil.ignore_patterns("_core*.so", "__pycache__"))
    output = run_checks(tmp_path, ["--module-path", str(package.parent)], ["check_no_native.py"])
    assert "3 passed" in output
