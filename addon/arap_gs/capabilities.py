"""What this installation of ARAP-GS can do, and what is missing for the rest.

The engine (``_core``) needs nothing but glibc. Image I/O (``_image``) and refinement
(``_refine``) link the system's OpenImageIO and libtorch; whether those libraries are
there is read from the modules' ELF headers (their NEEDED libraries, looked up as the
dynamic loader would: the module's RUNPATH, LD_LIBRARY_PATH, the ld.so cache and the
standard folders, and what the process has loaded already), so asking never loads
libtorch into Blender. Used by the add-on's panel; bpy-free.
"""

import importlib.machinery
import os
import re
import subprocess
import sys

from .elf_info import GLIBC_LIBRARIES, ElfInfo

PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__))
OPTIONAL = {"image I/O": "_image", "refinement": "_refine"}
STANDARD_DIRS = ("/lib/x86_64-linux-gnu", "/usr/lib/x86_64-linux-gnu", "/lib64", "/usr/lib64", "/lib", "/usr/lib",
                 "/usr/local/lib")
# soname pattern -> (what it is, Debian/Ubuntu runtime package, from the version in the name)
_PACKAGES = [
    (re.compile(r"lib(?:torch|torch_cpu|c10)\.so\.(\d+\.\d+)"), "libtorch {v}", "libtorch{v}"),
    (re.compile(r"libOpenImageIO(?:_Util)?\.so\.(\d+\.\d+)"), "OpenImageIO {v}", "libopenimageio{v}"),
]

_cache = {}


def module_file(name):
    """The file of compiled module ``name`` (e.g. "_refine") built for this Python, or None."""
    for suffix in importlib.machinery.EXTENSION_SUFFIXES:
        path = os.path.join(PACKAGE_DIR, name + suffix)
        if os.path.isfile(path):
            return path
    return None


def _ld_cache():
    """Library names the ld.so cache knows (``ldconfig -p``; empty where there is none)."""
    if "ld_cache" not in _cache:
        names = set()
        for ldconfig in ("/sbin/ldconfig", "/usr/sbin/ldconfig"):
            if os.path.exists(ldconfig):
                try:
                    out = subprocess.run([ldconfig, "-p"], capture_output=True, text=True, timeout=10).stdout
                except (OSError, subprocess.SubprocessError):
                    continue
                names = {line.split()[0] for line in out.splitlines()[1:] if line.strip()}
                break
        _cache["ld_cache"] = names
    return _cache["ld_cache"]


def _loaded():
    """Base names of the shared libraries this process has mapped already."""
    try:
        with open("/proc/self/maps", encoding="utf-8", errors="replace") as f:
            return {os.path.basename(line.split()[-1]) for line in f if "/" in line}
    except OSError:
        return set()


def missing_libraries(path):
    """The NEEDED libraries of a shared object that the dynamic loader would not find."""
    info = ElfInfo(path)
    folders = [p.replace("$ORIGIN", os.path.dirname(path)) for p in info.runpath]
    folders += [p for p in os.environ.get("LD_LIBRARY_PATH", "").split(":") if p]
    folders += list(STANDARD_DIRS)
    loaded = _loaded()
    missing = []
    for library in info.needed:
        if library in GLIBC_LIBRARIES or library in loaded or library in _ld_cache():
            continue
        if not any(os.path.exists(os.path.join(folder, library)) for folder in folders):
            missing.append(library)
    return missing


def providers(libraries):
    """[(what, Debian/Ubuntu package)] providing the libraries, once each (package None: unknown)."""
    found = []
    for library in libraries:
        for pattern, what, package in _PACKAGES:
            match = pattern.fullmatch(library)
            if match:
                entry = (what.format(v=match.group(1)), package.format(v=match.group(1)))
                break
        else:
            entry = (library, None)
        if entry not in found:
            found.append(entry)
    return found


def how_to_get(libraries):
    """One line saying what provides the missing libraries (Debian/Ubuntu package names)."""
    parts = [what if package is None else f"{what} (Debian/Ubuntu: {package})" for what, package in providers(libraries)]
    return "install " + ", ".join(parts)


def problem(capability):
    """None when ``capability`` ("image I/O" or "refinement") can be used, else what is missing and how to get it."""
    if capability not in _cache:
        name = OPTIONAL[capability]
        path = module_file(name)
        version = f"{sys.version_info.major}.{sys.version_info.minor}"
        if path is None:
            _cache[capability] = (f"ARAP-GS {capability} is not built for Python {version} (arap_gs.{name}); "
                                  "build from source with bash scripts/setup.sh (docs/platforms.md)")
        else:
            missing = missing_libraries(path)
            _cache[capability] = None if not missing else (
                f"ARAP-GS {capability} needs {', '.join(missing)}, not found: {how_to_get(missing)} "
                "(docs/platforms.md)")
    return _cache[capability]


def short_problem(capability):
    """A few words for the panel (None when ``capability`` can be used): what is missing, what to install."""
    if problem(capability) is None:
        return None
    path = module_file(OPTIONAL[capability])
    if path is None:
        return f"{capability.capitalize()}: not built for this Python (see Preferences)"
    names = [package or what for what, package in providers(missing_libraries(path))]
    return f"{capability.capitalize()} needs {', '.join(names)} (see Preferences)"


def problems():
    """{capability: what is missing} for every optional capability that cannot be used."""
    return {c: p for c in OPTIONAL if (p := problem(c)) is not None}
