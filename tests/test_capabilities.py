"""arap_gs.capabilities: what image I/O and refinement lack, from the modules' ELF headers
(the clean-root lane checks the missing case for real: tests/test_blender_lanes.py)."""

import importlib

from arap_gs import capabilities
from arap_gs.elf_info import ElfInfo


def test_everything_is_available_on_the_build_machine():
    assert capabilities.problems() == {}
    assert capabilities.short_problem("refinement") is None
    from arap_gs import native

    # The engine build this CPU runs (engine_choice.py): _core_avx2 where it has x86-64-v3, else _core.
    level = importlib.import_module(capabilities.__name__.rsplit(".", 1)[0] + "._cpu_level")
    stem = "_core_avx2" if level.runs_x86_64_v3() else "_core"
    assert capabilities.module_file(stem) == native.core().__file__
    assert capabilities.module_file("_no_such_module") is None


def test_the_libraries_checked_are_the_modules_own():
    refine = capabilities.module_file("_refine")
    needed = ElfInfo(refine).needed
    assert any(n.startswith("libtorch_cpu.so.") for n in needed) and any(n.startswith("libc10.so.") for n in needed)
    assert capabilities.missing_libraries(refine) == []


def test_missing_libraries_are_named_with_their_packages():
    text = capabilities.how_to_get(["libtorch_cpu.so.2.6", "libc10.so.2.6", "libtorch.so.2.6",
                                    "libOpenImageIO.so.2.5", "libOpenImageIO_Util.so.2.5", "libfoo.so.3"])
    assert text == ("install libtorch 2.6 (Debian/Ubuntu: libtorch2.6), OpenImageIO 2.5 (Debian/Ubuntu: "
                    "libopenimageio2.5), libfoo.so.3")
    assert capabilities.providers(["libtorch_cpu.so.1.13"]) == [("libtorch 1.13", "libtorch1.13")]
