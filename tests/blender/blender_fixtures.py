"""Fixtures of the in-Blender tests (loaded by run.py as a pytest plugin)."""

import os
import pathlib
import shutil

import pytest

DATA = pathlib.Path(os.environ.get("ARAPGS_TEST_DATA", pathlib.Path(__file__).resolve().parents[2].parent
                                   / "shared" / "data"))


def data_file(relative):
    path = DATA / relative
    if not path.exists():
        pytest.fail(f"test data missing: {path} (set ARAPGS_TEST_DATA to the shared/data folder)")
    return path


@pytest.fixture
def fresh():
    """An empty scene, with the add-on still enabled."""
    import bpy

    bpy.ops.wm.read_homefile(use_empty=True)
    return bpy.context


@pytest.fixture
def data():
    return data_file


@pytest.fixture
def copy_of(tmp_path):
    """Copies a data file into the test's folder (tests never touch the shared originals)."""
    def copy(relative):
        target = tmp_path / pathlib.Path(relative).name
        shutil.copyfile(data_file(relative), target)
        return target
    return copy


@pytest.fixture
def addon():
    """The enabled add-on package (arap_gs, from the zip or the source tree)."""
    import importlib

    return importlib.import_module("arap_gs")
