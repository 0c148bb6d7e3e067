"""Builds the native modules with CMake for setuptools (``pip install --no-build-isolation .``).

Extra CMake arguments can be passed in the environment, e.g.
``ARAPGS_CMAKE_ARGS="-DARAPGS_WITH_TORCH=OFF"``.
"""

import os
import shlex
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    """One CMake build produces every compiled module straight into the package folder."""

    def run(self):
        package_dir = os.path.abspath(os.path.dirname(self.get_ext_fullpath(self.extensions[0].name)))
        build_dir = os.path.abspath(os.path.join(self.build_temp, "cmake"))
        os.makedirs(package_dir, exist_ok=True)
        args = [f"-DARAPGS_PACKAGE_DIR={package_dir}", f"-DPython3_EXECUTABLE={sys.executable}",
                "-DCMAKE_BUILD_TYPE=Release", "-DARAPGS_BUILD_TESTS=OFF"]
        args += shlex.split(os.environ.get("ARAPGS_CMAKE_ARGS", ""))
        subprocess.check_call(["cmake", "-S", ROOT, "-B", build_dir, *args])
        subprocess.check_call(["cmake", "--build", build_dir, "-j", str(os.cpu_count() or 2)])


setup(ext_modules=[CMakeExtension("arap_gs._core")], cmdclass={"build_ext": CMakeBuild})
