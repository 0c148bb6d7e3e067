"""Shared pytest fixtures: paths to the third-party test scenes and helpers."""

import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "addon"))
# Third-party fixtures live beside the checkout, never inside it.
DATA = pathlib.Path(os.environ.get("ARAPGS_TEST_DATA", ROOT.parent / "shared" / "data"))


def data_file(relative):
    path = DATA / relative
    if not path.exists():
        pytest.fail(f"test data missing: {path} (set ARAPGS_TEST_DATA to the shared/data folder)")
    return path


def standard_data_files():
    """Every PLY in the shared data that is a standard (uncompressed) 3DGS file."""
    return sorted(p for p in DATA.glob("*/*.ply") if not p.name.endswith(".compressed.ply"))


@pytest.fixture
def tmp(tmp_path):
    return tmp_path


@pytest.fixture(scope="session")
def addon_zip():
    """The add-on zip as scripts/package.sh makes it from what is built (both Python ABIs)."""
    proc = subprocess.run(["bash", str(ROOT / "scripts" / "package.sh"), "--no-build"], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    return pathlib.Path(proc.stdout.strip().splitlines()[-1])
