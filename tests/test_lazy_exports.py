"""Every public name resolves to what its module defines, whatever is loaded first."""

import subprocess
import sys

import pytest

import arap_gs
from conftest import ROOT


@pytest.mark.parametrize("first", sorted(arap_gs._EXPORTS))
def test_public_names_resolve_in_any_order(first):
    # A fresh interpreter: loading `first` must not shadow another public name with a submodule.
    code = ("import arap_gs, types\n"
            f"getattr(arap_gs, {first!r})\n"
            "bad = [n for n in arap_gs._EXPORTS if isinstance(getattr(arap_gs, n), types.ModuleType)]\n"
            "assert not bad, bad\n")
    proc = subprocess.run([sys.executable, "-c", code], cwd=str(ROOT / "addon"), capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
