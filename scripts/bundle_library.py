"""Copies a shared library into the package, next to the modules that load it through $ORIGIN.

    python3 scripts/bundle_library.py LIBRARY PACKAGE_DIR      (run by CMake after linking _core)

Several builds share one package folder (cp311 on Debian 12, cp313 on Debian 13), and
each would bundle its own compiler's libgomp.so.1 under the same name. The copy kept
is the one that asks the least of glibc, so that the package runs wherever its modules
do: a library needing a newer glibc than the one already there is not copied (Debian
13's libgomp needs GLIBC_2.38, Debian 12's 2.17 once glibc_floor.py has lowered it; docs/platforms.md).
"""

import os
import shutil
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "addon"))

from arap_gs.elf_info import ElfInfo, version_key  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import glibc_floor  # noqa: E402


def glibc_key(path):
    return version_key(ElfInfo(path).glibc_minimum() or "0")


def bundle(library, package_dir):
    """Copies library to PACKAGE_DIR/<its SONAME> (libgomp.so.1), unless the rule above keeps the copy there.

    The copy first has its glibc floor lowered where only libpthread's merge into libc raised it
    (glibc_floor.py: Debian 12's libgomp then needs glibc 2.17 instead of 2.34)."""
    target = os.path.join(package_dir, ElfInfo(library).soname or os.path.basename(library))
    temporary = target + ".tmp"
    with open(library, "rb") as f:
        data = f.read()
    try:
        data = glibc_floor.lowered(data)
    except glibc_floor.FloorError as exc:
        print(f"bundle_library: {library} keeps its glibc floor: it {exc}")
    with open(temporary, "wb") as f:
        f.write(data)
    shutil.copymode(library, temporary)
    if os.path.exists(target):
        with open(target, "rb") as f:
            same = f.read() == data
        if same or glibc_key(temporary) > glibc_key(target):
            if not same:
                print(f"bundle_library: kept {target} (needs glibc >= {ElfInfo(target).glibc_minimum()}; "
                      f"{library} needs {ElfInfo(temporary).glibc_minimum()})")
            os.remove(temporary)
            return
    os.replace(temporary, target)
    print(f"bundle_library: {library} -> {target} (needs glibc >= {ElfInfo(target).glibc_minimum()})")


if __name__ == "__main__":
    bundle(os.path.realpath(sys.argv[1]), sys.argv[2])
