"""Builds the compiled modules for Python 3.13 (``*.cpython-313-x86_64-linux-gnu.so``).

    /usr/bin/python3 scripts/lanes/build_cp313.py

Debian 12 has no Python 3.13, so the build runs inside the Debian 13 root
``trixie-build`` (made first when missing, see roots.py): the checkout is mounted
at /src and the CMake build folder, ``$ARAPGS_CACHE/build/cp313``, at /build, so
the build folder stays valid wherever the checkout is. The modules are written
straight into the package, next to the cp311 ones that scripts/setup.sh builds.
Debian 13's libgomp.so.1 replaces the package's copy only when there is none:
Debian 12's needs an older glibc (scripts/bundle_library.py, docs/platforms.md).
The build log is shown only when something goes wrong.
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import roots  # noqa: E402
import table  # noqa: E402

BUILD_ROOT = "trixie-build"
CONFIGURE = ["cmake", "-S", "/src", "-B", "/build", "-DPython3_EXECUTABLE=/usr/bin/python3",
             "-DCMAKE_BUILD_TYPE=Release", "-DARAPGS_BUILD_TESTS=OFF",
             "-DARAPGS_PACKAGE_DIR=/src/addon/arap_gs"]


def build_dir():
    return table.cache_dir() / "build" / "cp313"


def build():
    """Configures and builds (quick when nothing changed); raises RuntimeError with the log's end on failure."""
    root = roots.ensure_root(BUILD_ROOT, table.load()["roots"][BUILD_ROOT])
    folder = build_dir()
    folder.mkdir(parents=True, exist_ok=True)
    binds = [(str(table.ROOT), "/src", False), (str(folder), "/build", False)]
    log_path = folder / "build.log"
    steps = [CONFIGURE, ["cmake", "--build", "/build", "-j", str(os.cpu_count() or 2)]]
    with open(log_path, "w") as log:
        for argv in steps:
            proc = roots.run_in_root(root, argv, binds=binds, stdout=log, stderr=log)
            if proc.returncode != 0:
                break
    if proc.returncode != 0:
        raise RuntimeError(f"the cp313 build failed (log: {log_path}):\n{log_path.read_text()[-6000:]}")
    return folder


def main():
    try:
        build()
    except RuntimeError as exc:
        sys.exit(f"build_cp313: {exc}")
    built = sorted(p.name for p in (table.ROOT / "addon" / "arap_gs").glob("*.cpython-313-*.so"))
    print(f"build_cp313: built {', '.join(built)}", file=sys.stderr)


if __name__ == "__main__":
    main()
