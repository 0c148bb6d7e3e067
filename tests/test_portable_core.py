"""The compiled engine needs nothing of the system but glibc 2.28 (docs/platforms.md).

Both builds of ``_core`` (the baseline and ``_core_avx2``, engine_choice.py) link the
C++ runtime statically, export only their init function, find OpenMP's runtime and zlib
next to themselves ($ORIGIN) and ask for no glibc newer than 2.28 (Rocky / Alma 8, what
official Blender needs), also when built on Debian 13 (glibc 2.41): the functions whose
newest version is newer are pinned to an old one or defined inside the module
(native/bindings/portable/), and the bundled libgomp's pthread symbols are unversioned
(scripts/glibc_floor.py). A failure names every symbol above the floor.
"""

import os
import subprocess
import sys
import zipfile

import pytest

from conftest import ROOT

sys.path.insert(0, str(ROOT / "scripts" / "lanes"))
sys.path.insert(0, str(ROOT / "scripts"))
from arap_gs.elf_info import GLIBC_LIBRARIES, ElfInfo, version_key  # noqa: E402

PACKAGE = ROOT / "addon" / "arap_gs"
CORES = sorted(PACKAGE.glob("_core.cpython-*.so")) + sorted(PACKAGE.glob("_core_avx2.cpython-*.so"))
PORTABLE = CORES + sorted(PACKAGE.glob("_cpu_level.cpython-*.so")) + [PACKAGE / "libgomp.so.1", PACKAGE / "libz.so.1"]
GLIBC_FLOOR = "2.28"


def assert_within_glibc_floor(info, name):
    above = info.symbols_above("GLIBC_", GLIBC_FLOOR)
    assert not above, f"{name} needs glibc above {GLIBC_FLOOR} for " + ", ".join(
        f"{symbol} ({version}, {library})" for symbol, library, version in above)
    assert version_key("GLIBC_" + (info.glibc_minimum() or "0")) <= version_key("GLIBC_" + GLIBC_FLOOR), \
        info.version_needs


@pytest.mark.parametrize("binary", PORTABLE, ids=lambda p: p.name)
def test_every_portable_binary_needs_at_most_glibc_2_28_and_no_system_cxx_runtime(binary):
    info = ElfInfo(binary)
    assert_within_glibc_floor(info, binary.name)
    # The C++ runtime is inside (static): no GLIBCXX_ / CXXABI_ versions asked of a system libstdc++.
    assert not [v for vs in info.version_needs.values() for v in vs if v.startswith(("GLIBCXX_", "CXXABI_"))]
    assert set(info.needed) <= GLIBC_LIBRARIES | {"libgomp.so.1", "libz.so.1"}, info.needed


@pytest.mark.parametrize("core", CORES, ids=lambda p: p.name)
def test_core_needs_only_glibc_and_its_bundled_openmp_and_zlib(core):
    info = ElfInfo(core)
    assert set(info.needed) - GLIBC_LIBRARIES == {"libgomp.so.1", "libz.so.1"}, info.needed
    # Before glibc 2.34 the pinned pthread functions and libgomp's dlopen live in these two.
    assert {"libpthread.so.0", "libdl.so.2"} <= set(info.needed)
    assert info.runpath == ["$ORIGIN"]
    # The bundled libgomp provides every OpenMP version the module asks for.
    gomp = ElfInfo(PACKAGE / "libgomp.so.1")
    assert gomp.soname == "libgomp.so.1"
    assert set(info.version_needs["libgomp.so.1"]) <= set(gomp.version_defs)
    assert set(gomp.needed) <= GLIBC_LIBRARIES
    zlib = ElfInfo(PACKAGE / "libz.so.1")
    assert zlib.soname == "libz.so.1"
    assert set(zlib.needed) <= GLIBC_LIBRARIES


def test_the_floor_check_names_the_symbols_above_it():
    """The check reads the symbols themselves: Debian 12's own libgomp is above the floor for its
    pthread functions (what glibc_floor.py unversions in the bundled copy)."""
    import glibc_floor

    system_gomp = subprocess.run(["g++", "-print-file-name=libgomp.so.1"], capture_output=True, text=True,
                                 check=True).stdout.strip()
    above = ElfInfo(os.path.realpath(system_gomp)).symbols_above("GLIBC_", GLIBC_FLOOR)
    assert ("pthread_create", "libc.so.6", "GLIBC_2.34") in above
    with open(os.path.realpath(system_gomp), "rb") as f:
        data = f.read()
    lowered = ElfInfo.__new__(ElfInfo)
    lowered.data = glibc_floor.lowered(data)
    lowered._read_dynamic()
    assert lowered.symbols_above("GLIBC_", GLIBC_FLOOR) == []
    # A changed function (not a moved one) is refused by name; the module's own pins are not applied to
    # prebuilt libraries.
    core = (PACKAGE / "_core.cpython-311-x86_64-linux-gnu.so").read_bytes()
    with pytest.raises(glibc_floor.FloorError):
        glibc_floor.lowered(core, "2.20")


def test_exceptions_unwind_through_the_engine(tmp_path):
    """C++ exceptions are found by the unwinder through the module's own _dl_find_object
    (native/bindings/portable/glibc_2_28_pins.cpp) and reach Python as the engine's errors."""
    bad = tmp_path / "bad.ply"
    bad.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nend_header\n\0")
    code = ("import sys, arap_gs\n"
            "try:\n    arap_gs.load_ply(sys.argv[1])\nexcept Exception as e:\n    print(type(e).__name__, e)\n")
    for engine in ("baseline", "avx2"):
        env = dict(os.environ, PYTHONPATH=str(ROOT / "addon"), ARAPGS_ENGINE=engine)
        out = subprocess.run([sys.executable, "-c", code, str(bad)], env=env, capture_output=True, text=True)
        assert out.returncode == 0 and str(bad) in out.stdout, out.stdout + out.stderr


@pytest.mark.parametrize("core", CORES, ids=lambda p: p.name)
def test_core_exports_only_its_init_function(core):
    table = subprocess.run(["objdump", "-T", str(core)], check=True, capture_output=True, text=True).stdout
    defined = [line.split()[-1] for line in table.splitlines() if " g " in line and "*UND*" not in line]
    assert defined == ["PyInit__core"]


def test_both_abis_are_built():
    assert [p.name for p in CORES] == ["_core.cpython-311-x86_64-linux-gnu.so",
                                       "_core.cpython-313-x86_64-linux-gnu.so",
                                       "_core_avx2.cpython-311-x86_64-linux-gnu.so",
                                       "_core_avx2.cpython-313-x86_64-linux-gnu.so"]


def test_every_library_a_core_in_the_zip_needs_is_glibc_or_in_the_zip(addon_zip, tmp_path):
    with zipfile.ZipFile(addon_zip) as z:
        names = set(z.namelist())
        cores = [n for n in names if os.path.basename(n).startswith(("_core.", "_core_avx2.")) and n.endswith(".so")]
        assert len(cores) == 4
        for name in cores:
            info = ElfInfo(z.extract(name, tmp_path))
            folder = os.path.dirname(name)
            for library in info.needed:
                assert library in GLIBC_LIBRARIES or f"{folder}/{library}" in names, (name, library)


def test_openmp_is_loaded_from_the_package():
    code = ("import arap_gs._core, sys; maps = open('/proc/self/maps').read().splitlines(); "
            "print(sorted({l.split()[-1] for l in maps if 'libgomp' in l}))")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    out = subprocess.run(["/usr/bin/python3", "-c", code], cwd=ROOT / "addon", env=env, check=True,
                         capture_output=True, text=True).stdout
    assert out.strip() == repr([str(PACKAGE / "libgomp.so.1")])


C23_CHECK = r"""
#include <cerrno>
#include <cstdio>
#include <cstdlib>
extern "C" long shim_strtol(const char*, char**, int);
extern "C" unsigned long shim_strtoul(const char*, char**, int);
extern "C" long long shim_strtoll(const char*, char**, int);
extern "C" unsigned long long shim_strtoull(const char*, char**, int);
int main() {
  const char* inputs[] = {"0b101", " -0b11x", "+0B1", "0b", "0b2", "0x1f", "017", "-42", "  9z",
      "0b1111111111111111111111111111111111111111111111111111111111111111",
      "0b10000000000000000000000000000000000000000000000000000000000000000",
      "-0b1000000000000000000000000000000000000000000000000000000000000000",
      "-0b1000000000000000000000000000000000000000000000000000000000000001",
      "0b0111111111111111111111111111111111111111111111111111111111111111", "", "b1", "-", "0b1 1"};
  int bases[] = {0, 2, 8, 10, 16};
  int bad = 0;
  for (const char* s : inputs) for (int b : bases) {
    char *e1, *e2; long r1, r2; unsigned long u1, u2; int n1, n2;
    errno = 0; r1 = strtol(s, &e1, b); n1 = errno; errno = 0; r2 = shim_strtol(s, &e2, b); n2 = errno;
    if (r1 != r2 || e1 != e2 || n1 != n2) { printf("strtol %s %d\n", s, b); ++bad; }
    errno = 0; r1 = strtoll(s, &e1, b); n1 = errno; errno = 0; r2 = shim_strtoll(s, &e2, b); n2 = errno;
    if (r1 != r2 || e1 != e2 || n1 != n2) { printf("strtoll %s %d\n", s, b); ++bad; }
    errno = 0; u1 = strtoul(s, &e1, b); n1 = errno; errno = 0; u2 = shim_strtoul(s, &e2, b); n2 = errno;
    if (u1 != u2 || e1 != e2 || n1 != n2) { printf("strtoul %s %d\n", s, b); ++bad; }
    errno = 0; u1 = strtoull(s, &e1, b); n1 = errno; errno = 0; u2 = shim_strtoull(s, &e2, b); n2 = errno;
    if (u1 != u2 || e1 != e2 || n1 != n2) { printf("strtoull %s %d\n", s, b); ++bad; }
  }
  printf("mismatches %d\n", bad);
  return bad != 0;
}
"""


def test_c23_strtol_family_matches_glibc(tmp_path):
    """The module's own __isoc23_strtol & co. against glibc 2.41's, in the Debian 13 build root."""
    import build_cp313
    import roots
    import table

    spec = table.load()["roots"][build_cp313.BUILD_ROOT]
    problem = roots.root_problem(build_cp313.BUILD_ROOT, spec)
    if problem:
        pytest.fail(problem, pytrace=False)
    (tmp_path / "check.cpp").write_text(C23_CHECK)
    redefine = " ".join(f"--redefine-sym __isoc23_{f}=shim_{f}" for f in ("strtol", "strtoul", "strtoll", "strtoull"))
    script = ("set -e; cd /work; g++ -O1 -c /src/native/bindings/portable/glibc_c23_strtol.cpp -o shim.o; "
              "objcopy " + redefine + " shim.o; g++ -O1 check.cpp shim.o -o check; ./check")
    proc = roots.run_in_root(roots.root_path(build_cp313.BUILD_ROOT), ["sh", "-c", script],
                             binds=[(str(ROOT), "/src", True), (str(tmp_path), "/work", False)],
                             capture_output=True, text=True)
    assert proc.returncode == 0 and "mismatches 0" in proc.stdout, proc.stdout + proc.stderr
