"""The third-party reference for the splat formats: PlayCanvas splat-transform (npm,
pinned in scripts/setup.sh, installed into the model cache). It reads PLY, compressed
PLY, .splat, SPZ and SOG, and writes all of them but .splat; the format tests convert
through it in both directions and compare with the engine's own reader and writer.
"""

import os
import shutil
import subprocess

import pytest

from arap_gs.refinement import model_cache_dir
from conftest import ROOT

VERSION = "2.7.1"


def executable():
    tool = model_cache_dir() / "splat-transform" / "node_modules" / ".bin" / "splat-transform"
    if not tool.exists():
        pytest.fail(f"splat-transform missing at {tool}: run 'bash scripts/setup.sh' (installs "
                    f"@playcanvas/splat-transform {VERSION} with npm into the model cache)")
    if shutil.which("node") is None:
        pytest.fail("Node.js is not installed (scripts/packages.txt): splat-transform cannot run")
    return tool


def convert(source, target, *options, timeout=300):
    """Runs ``splat-transform -q -w [OPTIONS] SOURCE TARGET``; fails the test with its output if it fails."""
    proc = subprocess.run([str(executable()), "-q", "-w", *map(str, options), str(source), str(target)],
                          capture_output=True, text=True, timeout=timeout)
    if proc.returncode != 0:
        pytest.fail(f"splat-transform {source} -> {target} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}")
    return proc


def convert_seeded(source, target, seed, *options, timeout=300):
    """``convert`` with splat-transform's Math.random seeded (tests/tools/seeded_random.cjs) and its
    encoding done inline (``--max-workers 0``), so that its k-means is reproducible for a seed."""
    cli = executable().resolve()  # .bin/splat-transform links to the package's bin/cli.mjs
    preload = ROOT / "tests" / "tools" / "seeded_random.cjs"
    proc = subprocess.run(["node", "--require", str(preload), str(cli), "-q", "-w", "--max-workers", "0",
                           *map(str, options), str(source), str(target)], capture_output=True, text=True,
                          timeout=timeout, env=dict(os.environ, ARAPGS_JS_SEED=str(seed)))
    if proc.returncode != 0:
        pytest.fail(f"splat-transform (seed {seed}) {source} -> {target} failed ({proc.returncode}):\n"
                    f"{proc.stdout}\n{proc.stderr}")
    return proc
