"""Which build of the compiled engine this process loads as ``arap_gs._core``.

The engine is built twice from the same sources (native/CMakeLists.txt): the
baseline ``_core.<abi>.so`` for x86-64-v2 (SSE4.2: every CPU official Blender runs
on) and ``_core_avx2.<abi>.so`` for x86-64-v3 (AVX2, FMA, BMI2). Both define
``PyInit__core``, so either loads under the name ``arap_gs._core``; only one may be
loaded in a process (they register the same pybind11 types). The CPU is asked with
CPUID through the tiny module ``_cpu_level`` (never /proc/cpuinfo, which an emulator
such as qemu-user passes through from the host).

``ARAPGS_ENGINE=baseline`` or ``=avx2`` forces a build (tests compare the two; a
forced ``avx2`` on a CPU without it is refused, not run into SIGILL). A direct
``import arap_gs._core`` always loads the baseline build; :func:`load_core` returns
whichever build is loaded already.
"""

import importlib.machinery
import importlib.util
import os
import sys

BASELINE, AVX2 = "baseline", "avx2"
FILE_STEMS = {BASELINE: "_core", AVX2: "_core_avx2"}


def module_file(folder, stem):
    """The compiled module ``stem`` for this Python in folder (None when absent)."""
    for suffix in importlib.machinery.EXTENSION_SUFFIXES:
        path = os.path.join(folder, stem + suffix)
        if os.path.isfile(path):
            return path
    return None


def cpu_runs_avx2_build(package):
    """True when this CPU runs the x86-64-v3 build (False also when _cpu_level is missing)."""
    try:
        level = importlib.import_module(package + "._cpu_level")
    except ImportError:
        return False
    return bool(level.runs_x86_64_v3())


def chosen_build(package, folder):
    """BASELINE or AVX2: ARAPGS_ENGINE when set, else AVX2 where the CPU runs it and it is built."""
    forced = os.environ.get("ARAPGS_ENGINE", "")
    if forced not in ("", BASELINE, AVX2):
        raise ImportError(f"ARAPGS_ENGINE={forced!r}: expected {BASELINE!r} or {AVX2!r} (or unset: chosen by the CPU)")
    if forced == AVX2 and not cpu_runs_avx2_build(package):
        raise ImportError("ARAPGS_ENGINE=avx2, but this CPU lacks x86-64-v3 (AVX2, FMA, BMI2): the avx2 build "
                          "would stop the process with SIGILL; unset ARAPGS_ENGINE to use the baseline build")
    if forced:
        return forced
    if module_file(folder, FILE_STEMS[AVX2]) and cpu_runs_avx2_build(package):
        return AVX2
    return BASELINE


def load_core(package, folder):
    """The engine module registered as ``<package>._core``, loading the chosen build if none is loaded.

    Raises ImportError (as ``from . import _core`` would) when the chosen build is missing.
    """
    name = package + "._core"
    if name in sys.modules:
        return sys.modules[name]
    build = chosen_build(package, folder)
    path = module_file(folder, FILE_STEMS[build])
    if path is None:
        raise ImportError(f"no compiled {FILE_STEMS[build]} module for Python "
                          f"{sys.version_info.major}.{sys.version_info.minor} in {folder}", name=name)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)  # an extension module's init function runs here
    spec.loader.exec_module(module)
    sys.modules[name] = module
    setattr(sys.modules[package], "_core", module)
    return module
