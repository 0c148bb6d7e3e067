"""Every public name resolves to what its module defines, whatever is loaded first."""

import subprocess
import sys

from conftest import ROOT

# For each public name: a fresh import of the package (the compiled modules stay loaded), that
# name first, then no public name may be shadowed by a submodule of the same name.
CODE = """
import sys, types
import arap_gs
names = sorted(arap_gs._EXPORTS)
bad = {}
for first in names:
    for key in [k for k in sys.modules if k == "arap_gs" or (k.startswith("arap_gs.") and not k.startswith("arap_gs._"))]:
        del sys.modules[key]
    import arap_gs
    getattr(arap_gs, first)
    shadowed = [n for n in names if isinstance(getattr(arap_gs, n), types.ModuleType)]
    if shadowed:
        bad[first] = shadowed
assert not bad, bad
print(len(names))
"""


def test_public_names_resolve_in_any_order():
    proc = subprocess.run([sys.executable, "-c", CODE], cwd=str(ROOT / "addon"), capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert int(proc.stdout.strip()) >= 20
