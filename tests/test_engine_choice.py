"""The engine's two builds: the baseline (x86-64-v2) and the AVX2 one (x86-64-v3), chosen at import.

addon/arap_gs/engine_choice.py picks the build with CPUID; here: the baseline build
holds no AVX instruction, both builds give the same results within the stated
tolerances, and the baseline runs, chosen by itself, on an emulated CPU without AVX
(Debian's qemu-user, -cpu Nehalem): the C++ tests and a deform, render and export.
"""

import json
import os
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

import arap_gs
from conftest import ROOT

PACKAGE = ROOT / "addon" / "arap_gs"
SESSION = ROOT / "tests" / "engine_path_session.py"
CPU_WITHOUT_AVX = "Nehalem"  # SSE4.2 and POPCNT: x86-64-v2, what official Blender needs
# Between the builds the arithmetic differs (Eigen's vector width sets the order of its sums; the
# AVX2 build fuses multiply-adds): 1e-6 for the scene's values (measured: 1.2e-7, one float ulp),
# 1e-5 for the render's (measured: 1.4e-6). The default interpolation (adaptive) ramps each node's
# stretch in over a band of singular values, whose slope turns a last-bit difference upstream into
# more in a few Gaussians' rotations: 1e-4 there (unit quaternions; measured 2.8e-5, about 0.003
# degrees); the rigid interpolation's export is held to SCENE_ATOL everywhere.
SCENE_ATOL, RENDER_ATOL, ADAPTIVE_ROTATION_ATOL = 1e-6, 1e-5, 1e-4
# VEX/EVEX-encoded instructions (AVX, AVX2, FMA, AVX-512) name a v-prefixed mnemonic or a ymm/zmm register.
AVX_INSTRUCTION = re.compile(r"^\s+[0-9a-f]+:\s+(v[a-z0-9]+\s|.*%[yz]mm)", re.M)
BMI_INSTRUCTION = re.compile(r"^\s+[0-9a-f]+:\s+(andn|bextr|blsi|blsmsk|blsr|lzcnt|bzhi|mulx|pdep|pext|rorx|sarx|"
                             r"shlx|shrx|movbe)\s", re.M)


def built(stem):
    return sorted(PACKAGE.glob(f"{stem}.cpython-*-x86_64-linux-gnu.so"))


def disassembly(path):
    return subprocess.run(["objdump", "-d", "--no-show-raw-insn", str(path)], check=True, capture_output=True,
                          text=True).stdout


def zstd_archive(core):
    """The libzstd.a the module was linked with: this machine's (cp311) or the Debian 13 root's (cp313)."""
    if ".cpython-313-" in core.name:
        sys.path.insert(0, str(ROOT / "scripts" / "lanes"))
        import build_cp313
        import table

        return table.root_path(build_cp313.BUILD_ROOT) / "usr" / "lib" / "x86_64-linux-gnu" / "libzstd.a"
    for line in (ROOT / "build" / "CMakeCache.txt").read_text().splitlines():
        if line.startswith("ARAPGS_ZSTD_STATIC:"):
            return line.split("=", 1)[1]
    pytest.fail("ARAPGS_ZSTD_STATIC is not in build/CMakeCache.txt", pytrace=False)


def test_each_abi_has_both_builds():
    assert [p.name.replace("_core_avx2", "_core") for p in built("_core_avx2")] == [p.name for p in built("_core")]
    assert len(built("_cpu_level")) == len(built("_core")) >= 1


@pytest.mark.parametrize("core", built("_core"), ids=lambda p: p.name)
def test_the_baseline_build_has_no_avx_instruction(core):
    code = disassembly(core)
    found = AVX_INSTRUCTION.findall(code)
    assert not found, f"{core.name} holds AVX instructions, e.g. {found[:3]}"
    # Its only BMI instructions are zstd's, in the functions zstd itself calls only where CPUID says BMI2.
    assert len(BMI_INSTRUCTION.findall(code)) <= len(BMI_INSTRUCTION.findall(disassembly(zstd_archive(core))))


@pytest.mark.parametrize("core", built("_core_avx2"), ids=lambda p: p.name)
def test_the_avx2_build_uses_avx2(core):
    assert len(AVX_INSTRUCTION.findall(disassembly(core))) > 1000


def run_session(out, engine=None, emulator=()):
    out.mkdir()
    env = dict(os.environ, PYTHONPATH=f"{ROOT / 'addon'}:{ROOT / 'tests'}")
    env.pop("ARAPGS_ENGINE", None)
    if engine:
        env["ARAPGS_ENGINE"] = engine
    if emulator:
        # Debian's OpenBLAS (numpy's) misdetects the CPU qemu emulates and runs an AVX kernel;
        # named, it runs the kernels a real Nehalem gets. The engine does not use BLAS.
        env["OPENBLAS_CORETYPE"] = "NEHALEM"
    proc = subprocess.run([*emulator, sys.executable, str(SESSION), str(out)], env=env, capture_output=True,
                          text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr[-3000:]
    return json.loads((out / "session.json").read_text())


def assert_same_results(a, b, scene_atol, render_atol, rotation_atol=ADAPTIVE_ROTATION_ATOL):
    for export, rotations in (("edited_rigid.ply", scene_atol), ("edited.ply", max(scene_atol, rotation_atol))):
        first, second = arap_gs.load_ply(a / export), arap_gs.load_ply(b / export)
        for name in ("means", "rotations", "log_scales", "f_dc", "f_rest", "opacity"):
            np.testing.assert_allclose(getattr(first, name), getattr(second, name), rtol=0,
                                       atol=rotations if name == "rotations" else scene_atol,
                                       err_msg=f"{export}: {name}")
    spz_a, spz_b = arap_gs.load_splats(a / "edited.spz"), arap_gs.load_splats(b / "edited.spz")
    np.testing.assert_allclose(spz_a.means, spz_b.means, rtol=0, atol=1e-3)  # SPZ's 12-bit fixed point
    np.testing.assert_allclose(np.load(a / "render.npy"), np.load(b / "render.npy"), rtol=0, atol=render_atol)


def test_both_builds_give_the_same_results(tmp_path):
    level = __import__("arap_gs._cpu_level", fromlist=["runs_x86_64_v3"])
    if not level.runs_x86_64_v3():
        pytest.fail("this CPU lacks x86-64-v3: the AVX2 build cannot be compared here", pytrace=False)
    baseline = run_session(tmp_path / "baseline", "baseline")
    avx2 = run_session(tmp_path / "avx2", "avx2")
    chosen = run_session(tmp_path / "chosen")
    assert (baseline["instruction_set"], avx2["instruction_set"], chosen["instruction_set"]) == \
        ("x86-64-v2", "x86-64-v3", "x86-64-v3")
    np.testing.assert_allclose(baseline["energy"], avx2["energy"], rtol=1e-12)
    assert_same_results(tmp_path / "baseline", tmp_path / "avx2", SCENE_ATOL, RENDER_ATOL)


def test_both_python_3_13_builds_give_the_same_results(tmp_path):
    """The cp313 builds (GCC 14, in the Debian 13 build root), each forced, against each other and
    against this machine's cp311 baseline build (GCC 12)."""
    sys.path.insert(0, str(ROOT / "scripts" / "lanes"))
    import build_cp313
    import roots
    import table

    problem = table.root_problem(build_cp313.BUILD_ROOT, table.load()["roots"][build_cp313.BUILD_ROOT])
    if problem:
        pytest.fail(problem, pytrace=False)
    script = ("set -e; for e in baseline avx2; do mkdir /out/$e; "
              "ARAPGS_ENGINE=$e PYTHONPATH=/src/addon:/src/tests python3 /src/tests/engine_path_session.py /out/$e; done")
    proc = roots.run_in_root(table.root_path(build_cp313.BUILD_ROOT), ["sh", "-c", script],
                             binds=[(str(ROOT), "/src", True), (str(tmp_path), "/out", False)],
                             capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr[-3000:]
    sessions = {e: json.loads((tmp_path / e / "session.json").read_text()) for e in ("baseline", "avx2")}
    assert [sessions[e]["instruction_set"] for e in ("baseline", "avx2")] == ["x86-64-v2", "x86-64-v3"]
    assert_same_results(tmp_path / "baseline", tmp_path / "avx2", SCENE_ATOL, RENDER_ATOL)
    run_session(tmp_path / "cp311", "baseline")
    assert_same_results(tmp_path / "baseline", tmp_path / "cp311", SCENE_ATOL, RENDER_ATOL)


def test_an_unknown_or_impossible_choice_is_refused(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "addon"), ARAPGS_ENGINE="sse9")
    code = "from arap_gs.native import native_error; print(native_error())"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout
    assert "ARAPGS_ENGINE='sse9': expected 'baseline' or 'avx2'" in out


def qemu():
    path = shutil.which("qemu-x86_64")
    if path is None:
        pytest.fail("qemu-x86_64 is not installed (qemu-user is in scripts/packages.txt: run bash scripts/setup.sh)",
                    pytrace=False)
    return [path, "-cpu", CPU_WITHOUT_AVX]


def test_the_cpp_tests_pass_on_a_cpu_without_avx():
    tests = ROOT / "build" / "native" / "arapgs_native_tests"
    proc = subprocess.run([*qemu(), str(tests)], capture_output=True, text=True)
    assert proc.returncode == 0 and "[  PASSED  ]" in proc.stdout, proc.stdout[-3000:] + proc.stderr[-2000:]
    assert "FAILED" not in proc.stdout


def test_a_cpu_without_avx_gets_the_baseline_and_its_results(tmp_path):
    emulated = run_session(tmp_path / "emulated", emulator=qemu())
    assert emulated["instruction_set"] == "x86-64-v2"
    native = run_session(tmp_path / "native", "baseline")
    # The same machine code: only glibc's libm may pick other variants of exp & co. on the emulated CPU
    # (measured: the rigid export and the render bit for bit but 1e-16 in 20 rotations; the adaptive
    # export's rotations 4.1e-6).
    np.testing.assert_allclose(emulated["energy"], native["energy"], rtol=1e-12)
    assert_same_results(tmp_path / "emulated", tmp_path / "native", 1e-12, 1e-12)
    # Asked for the AVX2 build there, the engine refuses with the reason instead of dying of SIGILL.
    env = dict(os.environ, PYTHONPATH=str(ROOT / "addon"), ARAPGS_ENGINE="avx2", OPENBLAS_CORETYPE="NEHALEM")
    code = "from arap_gs.native import native_error; print(native_error())"
    out = subprocess.run([*qemu(), sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout
    assert "this CPU lacks x86-64-v3" in out
