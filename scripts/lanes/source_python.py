"""A CPython built from source inside a Debian root, for a root whose Debian has no such Python.

Debian 11 (glibc 2.31) has Python 3.9 only, and the official ``bpy`` module of Blender
4.2 - 5.0 is a cp311 wheel. Its lanes.json root entry then names ``"python_source"``:
the upstream tarball as Debian ships it (``<package>_<version>.orig.tar.gz``, fetched
with ``apt-get source --download-only`` from the named suite's source index and checked
against its sha256; Debian's own patches are not applied), configured with
``--prefix`` and built inside the root with the root's compiler. A stamp in the prefix
records what it was built from; a changed entry builds it again.

Floor 2 of scripts/lanes/ (tests/test_lanes_floor_plan.py): builds on table.py and roots.py.
"""

import hashlib
import json
import os
import shlex

import shutil

import roots
import table
from roots import log


def interpreter(spec):
    return f"{spec['prefix']}/bin/python{'.'.join(spec['version'].split('.')[:2])}"


def root_python(name, roots_table):
    """The interpreter lanes in root ``name`` use: "python3" (Debian's), or a source-built one, built
    (python_source) or copied from the root that builds it (python_from) first when needed."""
    spec = roots_table[name]
    python = table.root_python_spec(name, roots_table)
    if python is None:
        return "python3"
    if table.python_problem(name, roots_table) is None:
        return interpreter(python)
    root = roots.ensure_root(name, spec)
    if "python_source" in spec:
        return ensure_python(root, python)
    source_name = spec["python_from"]
    source = roots.ensure_root(source_name, roots_table[source_name])
    ensure_python(source, python)
    prefix = python["prefix"].lstrip("/")
    log(f"copying Python {python['version']} from {source_name} into {name}")
    target = root / prefix
    partial = target.with_name(target.name + ".partial")
    shutil.rmtree(partial, ignore_errors=True)
    shutil.copytree(source / prefix, partial, symlinks=True)
    shutil.rmtree(target, ignore_errors=True)
    partial.rename(target)
    return interpreter(python)


def ensure_python(root, spec):
    """Builds spec's CPython into spec["prefix"] inside root unless its stamp matches; returns the interpreter."""
    prefix = spec["prefix"]
    stamp = root / prefix.lstrip("/") / table.PYTHON_STAMP
    if stamp.is_file() and json.loads(stamp.read_text()) == spec:
        return interpreter(spec)
    tarball = f"{spec['package']}_{spec['version']}.orig.tar.gz"
    work = "/var/tmp/arapgs-python"
    sources = f"deb-src {spec['mirror']} {spec['suite']} main"
    log(f"building Python {spec['version']} in {root.name} (a few minutes)")
    script = "; ".join([
        "set -e",
        f"echo {shlex.quote(sources)} > /etc/apt/sources.list.d/arapgs-python-source.list",
        "apt-get update -qq",
        f"rm -rf {work}", f"mkdir -p {work}", f"cd {work}",
        f"apt-get source --download-only -qq {shlex.quote(spec['package'])}",
        "rm /etc/apt/sources.list.d/arapgs-python-source.list", "apt-get update -qq",
    ])
    proc = roots.run_in_root(root, ["sh", "-c", script], network=True, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"fetching {tarball} in {root.name} failed:\n{(proc.stdout + proc.stderr)[-4000:]}")
    path = root / work.lstrip("/") / tarball
    digest = hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() else None
    if digest != spec["sha256"]:
        raise RuntimeError(f"{tarball} in {root.name}: sha256 {digest}, expected {spec['sha256']}")
    jobs = str(os.cpu_count() or 2)
    build = "; ".join([
        "set -e", f"cd {work}", f"tar xf {tarball}", f"cd Python-{spec['version']}",
        f"./configure --prefix={prefix} --without-static-libpython > ../configure.log 2>&1",
        f"make -j{jobs} > ../make.log 2>&1", "make altinstall > ../install.log 2>&1",
        "cd /", f"rm -rf {work}",
    ])
    proc = roots.run_in_root(root, ["sh", "-c", build], capture_output=True, text=True)
    if proc.returncode != 0:
        logs = "".join((root / work.lstrip("/") / name).read_text()[-3000:]
                       for name in ("configure.log", "make.log", "install.log")
                       if (root / work.lstrip("/") / name).is_file())
        raise RuntimeError(f"building Python {spec['version']} in {root.name} failed:\n{logs}")
    stamp.write_text(json.dumps(spec, indent=1) + "\n")
    return interpreter(spec)
