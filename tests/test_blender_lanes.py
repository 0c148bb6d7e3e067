"""The add-on zip in every Blender lane of scripts/lanes/lanes.json.

Each lane with ``checks: all`` installs the built zip into a fresh user folder
(as an extension in 4.2+, with the legacy installer in 3.4), enables it and runs
tests/blender/check_*.py inside that Blender (tests/blender/run.py's default set;
an SPZ file made with splat-transform is given as ARAPGS_TEST_SPZ). The lane
``bpy-5.3.1-clean`` runs tests/blender/portable_session.py in a Debian 13 root
without compilers, libtorch or OpenImageIO: the zip alone must deform there; so does
``bpy-4.5.18-bullseye``, in a Debian 11 root (glibc 2.31) with a CPython 3.11 built
there.
A lane that is not prepared fails with the reason (scripts/lanes/prepare.py,
which scripts/test.sh runs, prepares them). See docs/platforms.md.
"""

import json
import re
import shutil
import sys

import numpy as np
import pytest

from conftest import ROOT, data_file

sys.path.insert(0, str(ROOT / "scripts" / "lanes"))
import launch  # noqa: E402
import table  # noqa: E402

CHECKS = ROOT / "tests" / "blender"
RUN = CHECKS / "run.py"
LANES = table.lanes()


def ready(lane):
    problem = lane.problem()
    if problem:
        pytest.fail(f"lane {lane.id} cannot run: {problem}", pytrace=False)


def summary_of(output):
    """The inner pytest's last line ("3 failed, 39 passed in 20.1s") and its failing tests."""
    lines = [line for line in output.splitlines() if re.search(r"\d+ (passed|failed|error)", line)]
    failing = [name.rsplit("/", 1)[-1] for name in re.findall(r"^(?:FAILED|ERROR) (\S+)", output, re.M)]
    return (lines[-1].strip("= ") if lines else "no pytest summary"), failing


@pytest.mark.parametrize("lane", [lane for lane in LANES if lane.checks == "all"], ids=lambda lane: lane.id)
def test_in_blender_checks(lane, addon_zip, tmp_path):
    ready(lane)
    zip_copy = tmp_path / addon_zip.name  # inside the work folder, which a root lane sees at the same path
    shutil.copyfile(addon_zip, zip_copy)
    legacy = lane.install == "legacy"
    # No test named: run.py's default set (every check but check_no_native.py; check_native.py only
    # where Blender has its own splat objects).
    args = ["--install-zip" if legacy else "--install-extension", zip_copy, "--basetemp", tmp_path / "inner"]
    env = {**launch.check_inputs(tmp_path), **({"ARAPGS_EXPECT_INSTALLED": "1"} if legacy else {})}
    proc = launch.run(lane, RUN, args, tmp_path, env=env, timeout=1500)
    output = proc.stdout
    summary, failing = summary_of(output)
    print(f"lane {lane.id} (Blender {lane.blender}, Python {lane.python}): {summary}")
    assert proc.returncode == 0, (f"lane {lane.id}: {summary}; failing: {', '.join(failing) or '-'}\n"
                                  f"{output[-12000:]}")
    installed = launch.user_env(tmp_path)["BLENDER_USER_SCRIPTS"] + "/addons/arap_gs/" if legacy else \
        launch.user_env(tmp_path)["BLENDER_USER_EXTENSIONS"] + "/user_default/arap_gs/"
    assert f"run.py: add-on loaded from {installed}__init__.py" in output, output[-3000:]
    assert " passed" in summary and "failed" not in summary


PORTABLE = [lane for lane in LANES if lane.checks == "portable"]


# Blender 4.2's bpy module crashes (SIGSEGV) in bpy.ops.wm.read_userpref itself, also with no add-on
# installed and nothing but a saved default configuration, so that lane cannot take this check.
READS_USER_PREFERENCES = [lane for lane in LANES if lane.checks == "all" and lane.install != "legacy"
                          and not lane.blender.startswith("4.2.")]


@pytest.mark.parametrize("lane", READS_USER_PREFERENCES, ids=lambda lane: lane.id)
def test_an_enabled_extension_is_there_at_the_next_start_with_its_preferences(lane, addon_zip, tmp_path):
    """Installed as an extension and saved once, the add-on is enabled, registered and keeps the
    preferences the user changed when the user preferences are read again, as Blender's start reads
    them (the bpy module starts from factory settings; Debian's 3.4.1: tests/test_blender.py)."""
    ready(lane)
    zip_copy = tmp_path / addon_zip.name
    shutil.copyfile(addon_zip, zip_copy)
    first = launch.run(lane, CHECKS / "enable_and_save_prefs.py", [zip_copy, "--extension", "--set",
                                                                   "live_nodes=2345"], tmp_path, timeout=300)
    assert first.returncode == 0, first.stdout[-6000:]
    found_file = tmp_path / "second_start.json"
    second = launch.run(lane, CHECKS / "second_start.py", [found_file, "--read-userpref"], tmp_path, timeout=300)
    assert second.returncode == 0 and found_file.exists(), second.stdout[-6000:]
    found = json.loads(found_file.read_text())
    assert found["enabled"] and found["module"] == "bl_ext.user_default.arap_gs"
    assert found["preferences"]["live_nodes"] == 2345
    assert found["preferences"]["settle_delay"] == pytest.approx(0.3)  # untouched: the default
    assert found["operators"] and found["panel"]


@pytest.fixture(scope="module", params=PORTABLE, ids=lambda lane: lane.id)
def portable_run(request, addon_zip, tmp_path_factory):
    """portable_session.py's results in the lane, and its output folder."""
    lane = request.param
    ready(lane)
    work = tmp_path_factory.mktemp(lane.id)
    zip_copy = work / addon_zip.name
    shutil.copyfile(addon_zip, zip_copy)
    out = work / "out"
    proc = launch.run(lane, CHECKS / "portable_session.py", [zip_copy, out], work, timeout=600)
    results_file = out / "results.json"
    assert results_file.is_file(), f"lane {lane.id}: no results\n{proc.stdout[-8000:]}"
    results = json.loads(results_file.read_text())
    assert "error" not in results, f"lane {lane.id}: {results['error']}"
    return lane, results, out


def step(results, name):
    assert "error" not in results[name], f"step {name} failed:\n{results[name]['error']}"
    return results[name]


def test_clean_root_has_no_build_tools_or_optional_libraries(portable_run):
    lane = portable_run[0]
    for absent in ("usr/bin/g++", "usr/bin/cmake", "usr/include/torch", "usr/include/OpenImageIO"):
        assert not (lane.root / absent).exists(), f"{absent} in the clean root {lane.root}"
    for library in ("libtorch_cpu.so*", "libOpenImageIO.so*", "libgomp.so*"):
        assert not list((lane.root / "usr" / "lib" / "x86_64-linux-gnu").glob(library)), library


def test_engine_runs_from_the_zip_alone(portable_run):
    import arap_gs

    lane, results, out = portable_run
    engine = step(results, "engine")
    # The engine build this CPU runs (addon/arap_gs/engine_choice.py): the AVX2 one where it has x86-64-v3.
    from arap_gs import _cpu_level

    stem = "_core_avx2" if _cpu_level.runs_x86_64_v3() else "_core"
    # The root's own glibc: Debian 11's 2.31 is below the build machines' (2.36, 2.41).
    assert engine["glibc"] == {"bullseye": "glibc 2.31", "trixie": "glibc 2.41"}[lane.root_spec["suite"]]
    assert engine["core"].endswith(f"/arap_gs/{stem}.cpython-{lane.abi[2:]}-x86_64-linux-gnu.so")
    # OpenMP's runtime is the copy in the zip: the clean root has none of its own.
    assert engine["openmp"] == [engine["core"].rsplit("/", 1)[0] + "/libgomp.so.1"]
    recipe = arap_gs.load_recipe(out / "engine_recipe.json")
    expected, _ = arap_gs.deform(arap_gs.load_ply(data_file("playbot/playbot_lod5.ply")), recipe)
    edited = arap_gs.load_ply(out / "engine_edited.ply")
    # Another compiler (GCC 14 against GCC 12 here) may round differently: equal to float precision.
    np.testing.assert_allclose(edited.means, expected.means, rtol=0, atol=1e-5)
    np.testing.assert_allclose(edited.rotations, expected.rotations, rtol=0, atol=1e-5)


def test_addon_deforms_and_exports_from_the_zip_alone(portable_run):
    import arap_gs

    _, results, out = portable_run
    assert step(results, "addon")["moved_gaussians"] > 100
    recipe = arap_gs.load_recipe(out / "addon_recipe.json")
    expected, _ = arap_gs.deform(arap_gs.load_ply(data_file("playbot/playbot_lod5.ply")), recipe)
    np.testing.assert_allclose(arap_gs.load_ply(out / "addon_edited.ply").means, expected.means, rtol=0, atol=1e-5)


# The versions of OpenImageIO and libtorch each ABI's _image and _refine are built against (Debian 12, 13).
OPTIONAL_LIBRARY_VERSIONS = {"cp311": ("2.4", "1.13"), "cp313": ("2.5", "2.6")}


def test_missing_libraries_are_reported(portable_run):
    lane = portable_run[0]
    missing = step(portable_run[1], "missing")
    assert "libOpenImageIO" in missing["image_io_error"], missing
    assert missing["refine_error"] and "libtorch" in missing["refine_error"], missing
    # The panel's text, predicted from the ELF headers, names each library and its Debian package.
    predicted = missing["capabilities"]
    assert sorted(predicted) == ["image I/O", "refinement"], predicted
    oiio, torch = OPTIONAL_LIBRARY_VERSIONS[lane.abi]
    assert f"libOpenImageIO.so.{oiio}" in predicted["image I/O"] and f"libopenimageio{oiio}" in predicted["image I/O"]
    assert f"libtorch_cpu.so.{torch}" in predicted["refinement"] and f"libtorch{torch}" in predicted["refinement"]
