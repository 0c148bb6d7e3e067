"""The compiled engine ``_core`` needs nothing of the system but glibc (docs/platforms.md).

It links the C++ runtime statically, exports only its init function, finds OpenMP's
runtime next to itself ($ORIGIN) and asks for no glibc newer than 2.35 (Ubuntu
22.04), also when built on Debian 13 (glibc 2.41; the C23 strtol family is defined
inside the module: native/bindings/portable/glibc_c23_strtol.cpp).
"""

import os
import subprocess
import sys
import zipfile

import pytest

from conftest import ROOT

sys.path.insert(0, str(ROOT / "scripts" / "lanes"))
from arap_gs.elf_info import GLIBC_LIBRARIES, ElfInfo, version_key  # noqa: E402

PACKAGE = ROOT / "addon" / "arap_gs"
CORES = sorted(PACKAGE.glob("_core.cpython-*.so"))
GLIBC_FLOOR = "2.35"


@pytest.mark.parametrize("core", CORES, ids=lambda p: p.name)
def test_core_needs_only_glibc_and_its_bundled_openmp_and_zlib(core):
    info = ElfInfo(core)
    assert set(info.needed) - GLIBC_LIBRARIES == {"libgomp.so.1", "libz.so.1"}, info.needed
    assert info.runpath == ["$ORIGIN"]
    assert version_key(info.glibc_minimum()) <= version_key(GLIBC_FLOOR), info.version_needs
    # The bundled libgomp provides every OpenMP version the module asks for, and is no newer in glibc.
    gomp = ElfInfo(PACKAGE / "libgomp.so.1")
    assert gomp.soname == "libgomp.so.1"
    assert set(info.version_needs["libgomp.so.1"]) <= set(gomp.version_defs)
    assert set(gomp.needed) <= GLIBC_LIBRARIES
    assert version_key(gomp.glibc_minimum()) <= version_key(GLIBC_FLOOR)
    # zlib (the splat formats' gzip and zip streams): bundled the same way, asking glibc only.
    zlib = ElfInfo(PACKAGE / "libz.so.1")
    assert zlib.soname == "libz.so.1"
    assert set(zlib.needed) <= GLIBC_LIBRARIES
    assert version_key(zlib.glibc_minimum()) <= version_key(GLIBC_FLOOR)


@pytest.mark.parametrize("core", CORES, ids=lambda p: p.name)
def test_core_exports_only_its_init_function(core):
    table = subprocess.run(["objdump", "-T", str(core)], check=True, capture_output=True, text=True).stdout
    defined = [line.split()[-1] for line in table.splitlines() if " g " in line and "*UND*" not in line]
    assert defined == ["PyInit__core"]


def test_both_abis_are_built():
    assert [p.name for p in CORES] == ["_core.cpython-311-x86_64-linux-gnu.so",
                                       "_core.cpython-313-x86_64-linux-gnu.so"]


def test_every_library_a_core_in_the_zip_needs_is_glibc_or_in_the_zip(addon_zip, tmp_path):
    with zipfile.ZipFile(addon_zip) as z:
        names = set(z.namelist())
        cores = [n for n in names if os.path.basename(n).startswith("_core.") and n.endswith(".so")]
        assert len(cores) == 2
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
