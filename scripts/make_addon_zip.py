"""Zips the add-on package (see scripts/package.sh); prints the zip's path.

Includes every source file of the package and the compiled ``_core`` modules,
never caches; checks that the manifest's version equals ``__version__`` and that
a compiled module is there, and writes the zip through a temporary name.
"""

import os
import re
import sys
import zipfile


def package_version(package):
    text = open(os.path.join(package, "__init__.py"), encoding="utf-8").read()
    return re.search(r'^__version__ = "([^"]+)"', text, re.M).group(1)


def manifest_version(package):
    text = open(os.path.join(package, "blender_manifest.toml"), encoding="utf-8").read()
    return re.search(r'^version = "([^"]+)"', text, re.M).group(1)


def package_files(package):
    for folder, dirs, files in os.walk(package):
        dirs[:] = sorted(d for d in dirs if d != "__pycache__")
        for name in sorted(files):
            if not name.endswith((".pyc", ".pyo")):
                yield os.path.join(folder, name)


def main(package, dist):
    version = package_version(package)
    if manifest_version(package) != version:
        sys.exit(f"make_addon_zip: blender_manifest.toml has version {manifest_version(package)}, "
                 f"__init__.py has {version}")
    files = list(package_files(package))
    if not any(re.match(r"_core\..*\.so$", os.path.basename(f)) for f in files):
        sys.exit(f"make_addon_zip: no compiled _core*.so in {package}; build first (bash scripts/setup.sh)")
    os.makedirs(dist, exist_ok=True)
    target = os.path.join(dist, f"arap_gs-{version}-linux-x86_64.zip")
    temporary = target + ".tmp"
    with zipfile.ZipFile(temporary, "w", zipfile.ZIP_DEFLATED) as z:
        for path in files:
            z.write(path, os.path.join("arap_gs", os.path.relpath(path, package)))
    os.replace(temporary, target)
    print(target)


if __name__ == "__main__":
    main(*sys.argv[1:3])
