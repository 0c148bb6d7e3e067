"""libtorch stays out of the deformation path: importing the package, its scene API
and the refinement façade does not load libtorch; only using a prior does."""

import subprocess
import sys

from conftest import ROOT

PROBE = """
import sys
sys.path.insert(0, {addon!r})
import arap_gs, arap_gs.scene, arap_gs.refinement
arap_gs.scene_from_arrays([[0, 0, 0]], [[0, 0, 0]], [0], [[0, 0, 0]], [[1, 0, 0, 0]])
def torch_loaded():
    return any("libtorch" in line for line in open("/proc/self/maps"))
print(torch_loaded())
arap_gs.refinement.load_prior("none")
print(torch_loaded())
"""


def test_libtorch_is_loaded_only_by_refinement():
    out = subprocess.run([sys.executable, "-c", PROBE.format(addon=str(ROOT / "addon"))],
                         capture_output=True, text=True, timeout=60, check=True).stdout.split()
    assert out == ["False", "True"]
