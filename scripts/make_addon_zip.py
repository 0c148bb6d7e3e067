"""Zips the add-on package (see scripts/package.sh); prints the zip's path.

    make_addon_zip.py PACKAGE DIST [--abis cp311,cp313] [--models CACHE | --without-models]

Includes every source file of the package (the .pyi stubs of the compiled
modules among them) and the compiled modules of the requested Python ABIs
(default both: cp311 for Blender 3.4 - 5.0, cp313 for 5.1+), never caches.
The default image prior's model (ESRGAN slim, MIT, 0.9 MB: the files of
arap_gs.bridge.prior_models.BUNDLED) goes in as arap_gs/models/, copied from
the model cache that scripts/setup.sh fills (CACHE; default $ARAPGS_MODEL_CACHE
or .cache/models) and checked against its sha256; a zip without it (Refine's
default then fails) is made only when asked for (--without-models).
Refuses a zip that lacks a requested ABI's engine (``_core``, its AVX2 build
``_core_avx2`` and ``_cpu_level``, which chooses between them); a zip for one
ABI only is made by naming it (``--abis cp311``), and the output says so.
Checks that the manifest's version equals ``__version__``, that every engine
module needs no system library but glibc and files bundled in the zip
(libgomp.so.1, libz.so.1), and that these and the bundled files need at most
glibc 2.28, naming the symbols that break it; writes the zip through a
temporary name. (``_image`` and ``_refine`` link the build system's
OpenImageIO and libtorch and need what those need: docs/platforms.md.)
"""

import argparse
import os
import re
import sys
import zipfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "addon"))

from arap_gs.bridge.prior_models import BUNDLED  # noqa: E402
from arap_gs.elf_info import GLIBC_LIBRARIES, ElfInfo  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

ABIS = {"cp311": "Python 3.11: Blender 3.4 (Debian 12) and the official 4.1 - 5.0",
        "cp313": "Python 3.13: the official Blender 5.1+"}
COMPILED = re.compile(r"^_\w+\.cpython-(\d+)-x86_64-linux-gnu\.so$")


def package_version(package):
    text = open(os.path.join(package, "__init__.py"), encoding="utf-8").read()
    return re.search(r'^__version__ = "([^"]+)"', text, re.M).group(1)


def manifest_version(package):
    text = open(os.path.join(package, "blender_manifest.toml"), encoding="utf-8").read()
    return re.search(r'^version = "([^"]+)"', text, re.M).group(1)


def package_files(package, abis):
    """Every file of the package but caches and the compiled modules of other ABIs."""
    for folder, dirs, files in os.walk(package):
        dirs[:] = sorted(d for d in dirs if d != "__pycache__")
        for name in sorted(files):
            compiled = COMPILED.match(name)
            if name.endswith((".pyc", ".pyo")) or (compiled and f"cp{compiled.group(1)}" not in abis):
                continue
            yield os.path.join(folder, name)


GLIBC_FLOOR = "2.28"  # official Blender's own (docs/platforms.md)
ENGINE_STEMS = ("_core", "_core_avx2", "_cpu_level")  # the baseline build, the AVX2 one, the CPU check
BUNDLED_LIBRARIES = ("libgomp.so.1", "libz.so.1")


def check_floor(path):
    """Exits naming the symbols when the binary needs a glibc above GLIBC_FLOOR."""
    above = ElfInfo(path).symbols_above("GLIBC_", GLIBC_FLOOR)
    if above:
        sys.exit(f"make_addon_zip: {os.path.basename(path)} needs glibc above {GLIBC_FLOOR} for "
                 + ", ".join(f"{symbol} ({version})" for symbol, _, version in above)
                 + " (docs/platforms.md, glibc 2.28)")


def check_engine(package, files, abis):
    """Exits unless each ABI has its engine builds, every one's libraries are glibc or in the zip and
    they and the bundled libraries need at most glibc 2.28."""
    names = {os.path.basename(f) for f in files if os.path.dirname(f) == package}
    for library in BUNDLED_LIBRARIES:
        if library in names:
            check_floor(os.path.join(package, library))
    for abi in abis:
        for stem in ENGINE_STEMS:
            module = f"{stem}.cpython-{abi[2:]}-x86_64-linux-gnu.so"
            if module not in names:
                how = "bash scripts/setup.sh" if abi == "cp311" else "/usr/bin/python3 scripts/lanes/build_cp313.py"
                sys.exit(f"make_addon_zip: no compiled {module} in {package} ({ABIS[abi]}); build it ({how}), "
                         f"or name the ABIs this zip is for (--abis {','.join(a for a in abis if a != abi) or 'cp311'})")
            info = ElfInfo(os.path.join(package, module))
            foreign = [lib for lib in info.needed if lib not in GLIBC_LIBRARIES and lib not in names]
            if foreign:
                sys.exit(f"make_addon_zip: {module} needs {', '.join(foreign)}, which is neither glibc nor in the "
                         f"package (bundled files must sit next to it; see docs/platforms.md)")
            check_floor(os.path.join(package, module))
        yield abi, ElfInfo(os.path.join(package, f"_core.cpython-{abi[2:]}-x86_64-linux-gnu.so")).glibc_minimum()


def model_files(cache):
    """[(path in the cache, path in the zip)] of the bundled model; exits when a file is missing or
    is not the pinned one."""
    import hashlib

    files = []
    for relative, sha256 in sorted(BUNDLED.items()):
        path = os.path.join(cache, relative)
        if not os.path.isfile(path):
            sys.exit(f"make_addon_zip: the default prior's model file {path} is missing; fetch it "
                     f"(bash scripts/setup.sh, or name the cache: --models CACHE), or make a zip without it "
                     f"(--without-models: Refine's default prior then fails)")
        with open(path, "rb") as f:
            got = hashlib.sha256(f.read()).hexdigest()
        if got != sha256:
            sys.exit(f"make_addon_zip: {path} has sha256 {got}, expected {sha256} (a different file than "
                     f"@upscalerjs/esrgan-slim 1.0.0's); fetch it again (bash scripts/setup.sh)")
        files.append((path, os.path.join("arap_gs", "models", relative)))
    return files


def main(argv):
    parser = argparse.ArgumentParser(description="Zips the ARAP-GS add-on package.")
    parser.add_argument("package")
    parser.add_argument("dist")
    parser.add_argument("--abis", default="cp311,cp313",
                        help="comma-separated Python ABIs the zip is for (default: cp311,cp313)")
    parser.add_argument("--models", help="the model cache the default prior's model is copied from (default: "
                             "$ARAPGS_MODEL_CACHE or .cache/models)")
    parser.add_argument("--without-models", action="store_true",
                        help="leave the default prior's model out (Refine's default then fails)")
    options = parser.parse_args(argv)
    abis = [a for a in options.abis.split(",") if a]
    unknown = [a for a in abis if a not in ABIS]
    if unknown or not abis:
        sys.exit(f"make_addon_zip: unknown ABI {', '.join(unknown) or '(none)'}; known: {', '.join(ABIS)}")
    package, dist = options.package, options.dist
    version = package_version(package)
    if manifest_version(package) != version:
        sys.exit(f"make_addon_zip: blender_manifest.toml has version {manifest_version(package)}, "
                 f"__init__.py has {version}")
    files = list(package_files(package, abis))
    minimums = dict(check_engine(package, files, abis))
    cache = options.models or os.environ.get("ARAPGS_MODEL_CACHE") or os.path.join(ROOT, ".cache", "models")
    models = [] if options.without_models else model_files(cache)
    os.makedirs(dist, exist_ok=True)
    target = os.path.join(dist, f"arap_gs-{version}-linux-x86_64.zip")
    temporary = target + ".tmp"
    with zipfile.ZipFile(temporary, "w", zipfile.ZIP_DEFLATED) as z:
        for path in files:
            z.write(path, os.path.join("arap_gs", os.path.relpath(path, package)))
        for path, name in models:
            z.write(path, name)
    os.replace(temporary, target)
    for abi in abis:
        print(f"make_addon_zip: {abi} ({ABIS[abi]}), _core needs glibc >= {minimums[abi]}", file=sys.stderr)
    if options.without_models:
        print("make_addon_zip: note: this zip carries no prior model (asked for with --without-models)",
              file=sys.stderr)
    if len(abis) < len(ABIS):
        print(f"make_addon_zip: note: this zip carries only {', '.join(abis)} (asked for with --abis)",
              file=sys.stderr)
    print(target)


if __name__ == "__main__":
    main(sys.argv[1:])
