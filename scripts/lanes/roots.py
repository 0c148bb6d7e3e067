"""Debian roots in the cache: made with debootstrap, entered with unshare + chroot.

A root is ``$ARAPGS_CACHE/roots/<name>``, a ``debootstrap --variant=minbase`` of
the suite with the packages of its lanes.json entry installed by apt. Its stamp
file ``.arapgs-root.json`` records what it was made from; a root whose stamp
differs is extended (packages added) or made again (anything else changed).

Commands run inside a root in a private mount namespace (``unshare -m
--propagation private``): /proc, /dev and the requested folders are mounted
there and vanish with the process, so nothing stays mounted on this machine.
Needs root (debootstrap, unshare, mount, chroot).
"""

import json
import os
import shlex
import shutil
import subprocess
import sys

# The floor plan of scripts/lanes/: table.py (lanes.json, where everything is, whether a
# lane or root matches the table) imports nothing of the others; this module (making and
# entering roots) builds on it; prepare.py, build_cp313.py, launch.py and run_checks.py
# build on both. Never the other way round.
from table import STAMP, root_path, root_problem, stamp_content  # noqa: F401 (used here and by callers)

PATH = "/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin"


def mounts_under(path):
    """Mount points at or below path (from /proc/self/mountinfo)."""
    prefix = os.path.realpath(path)
    found = []
    with open("/proc/self/mountinfo") as f:
        for line in f:
            point = line.split()[4].encode().decode("unicode_escape")
            if point == prefix or point.startswith(prefix + "/"):
                found.append(point)
    return found


def remove_root(path):
    """Deletes a root folder, refusing when anything is mounted inside it."""
    if not path.exists():
        return
    mounted = mounts_under(path)
    if mounted:
        raise RuntimeError(f"refusing to delete {path}: mounted inside it: {', '.join(mounted)}")
    shutil.rmtree(path)


def run_in_root(root, argv, binds=(), env=None, cwd="/", network=False, **run_kwargs):
    """Runs argv inside root; returns subprocess.run's result.

    binds: (host path, path inside the root, read_only) tuples, mounted in order;
    env: the whole environment inside (plus PATH, HOME, LANG); network: binds
    /etc/resolv.conf so that apt can resolve names. Other keyword arguments go
    to subprocess.run.
    """
    root = os.fspath(root)
    lines = ["set -e", f"mount -t proc proc {shlex.quote(root + '/proc')}",
             f"mount --rbind /dev {shlex.quote(root + '/dev')}"]
    binds = list(binds)
    if network:
        binds.append(("/etc/resolv.conf", "/etc/resolv.conf", True))
    for host, inside, read_only in binds:
        target = shlex.quote(root + inside)
        if os.path.isdir(host):
            lines.append(f"mkdir -p {target}")
        else:
            lines.append(f"[ -e {target} ] || touch {target}")
        lines.append(f"mount --bind {shlex.quote(os.fspath(host))} {target}")
        if read_only:
            lines.append(f"mount -o remount,bind,ro {target}")
    inner_env = {"PATH": PATH, "HOME": "/root", "LANG": "C.UTF-8", **(env or {})}
    assignments = " ".join(shlex.quote(f"{k}={v}") for k, v in inner_env.items())
    command = " ".join(shlex.quote(a) for a in argv)
    lines.append(f"exec chroot {shlex.quote(root)} /usr/bin/env -i {assignments} "
                 f"/bin/sh -c {shlex.quote(f'cd {shlex.quote(cwd)} && exec {command}')}")
    return subprocess.run(["unshare", "--mount", "--propagation", "private", "/bin/sh", "-c", "\n".join(lines)],
                          **run_kwargs)


def log(message):
    print(f"lanes: {message}", file=sys.stderr, flush=True)


def apt_install(root, packages):
    env = {"DEBIAN_FRONTEND": "noninteractive"}
    for argv in (["apt-get", "update", "-qq"],
                 ["apt-get", "install", "-y", "-qq", "--no-install-recommends", *packages],
                 ["apt-get", "clean"]):
        proc = run_in_root(root, argv, env=env, network=True, capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(f"{' '.join(argv[:2])} in {root} failed:\n{(proc.stdout + proc.stderr)[-4000:]}")


def debootstrap(path, spec):
    """A fresh minbase root at path (made under a temporary name, renamed when complete)."""
    if shutil.which("debootstrap") is None:
        raise RuntimeError("debootstrap is not installed (it is in scripts/packages.txt: run bash scripts/setup.sh)")
    partial = path.with_name(path.name + ".partial")
    remove_root(partial)
    log(f"debootstrap {spec['suite']} into {path} (about a minute)")
    # In a private mount namespace too: what debootstrap mounts inside the root cannot outlive it.
    proc = subprocess.run(["unshare", "--mount", "--propagation", "private", "debootstrap", "--variant=minbase",
                           spec["suite"], os.fspath(partial), spec["mirror"]], capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"debootstrap {spec['suite']} failed:\n{(proc.stdout + proc.stderr)[-4000:]}")
    partial.rename(path)


def ensure_root(name, spec):
    """Makes or updates the root so that it matches its lanes.json entry; returns its path."""
    path = root_path(name)
    stamp = path / STAMP
    want = stamp_content(spec)
    have = json.loads(stamp.read_text()) if stamp.is_file() else None
    if have == want:
        return path
    extendable = have is not None and {k: v for k, v in have.items() if k != "packages"} == \
        {k: v for k, v in want.items() if k != "packages"} and set(have["packages"]) <= set(want["packages"])
    if not extendable:
        remove_root(path)
        debootstrap(path, spec)
    log(f"apt-get install in {name}: {' '.join(want['packages'])}")
    apt_install(path, want["packages"])
    stamp.write_text(json.dumps(want, indent=1) + "\n")
    return path
