"""Lowers the glibc a prebuilt shared library asks for, where only libpthread's merge is why.

    python3 scripts/glibc_floor.py LIBRARY [FLOOR]      (rewrites LIBRARY in place; FLOOR default 2.28)

glibc 2.32 and 2.34 moved libpthread's and libdl's functions into libc.so.6 and gave
them new symbol versions (GLIBC_2.32, GLIBC_2.34) for the same functions, so a
library linked on Debian 12 (OpenMP's libgomp.so.1, bundled with _core) asks for
glibc 2.34 only for that. Here each such symbol's version requirement is cleared
(its .gnu.version entry set to 1, "unversioned": the dynamic linker then binds the
symbol's default version, pthread_create@GLIBC_2.34 in libc on new glibc,
pthread_create@GLIBC_2.2.5 in libpthread.so.0 on old glibc, which _core lists as
NEEDED), and the version entries no symbol uses any more are unlinked from the
library's version-needs list. Any other symbol above FLOOR (a function that really
changed) is refused with its name, and the file is left as it was.
"""

import os
import re
import struct
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "addon"))

from arap_gs.elf_info import DT_VERNEED, DT_VERNEEDNUM, DT_VERSYM, ElfInfo, version_key  # noqa: E402

# The functions libpthread and libdl had before the merge, with the versions the merge gave them.
MOVED = re.compile(r"^(__)?(pthread_\w+|sem_\w+|dl(open|sym|close|error|addr|addr1|info|mopen|vsym))$")
MOVE_VERSIONS = {"GLIBC_2.32", "GLIBC_2.34"}


class FloorError(ValueError):
    """A symbol above the floor that is not one of libpthread's or libdl's moved functions."""


def lowered(data, floor="2.28"):
    """The library's bytes with every moved symbol unversioned and the unused versions unlinked."""
    info = ElfInfo.__new__(ElfInfo)
    info.data = bytes(data)
    info._read_dynamic()
    out = bytearray(data)
    needs = info.version_need_entries()
    limit = version_key("GLIBC_" + floor)
    above = {index for index, (_, version, _) in needs.items()
             if version.startswith("GLIBC_") and version_key(version) > limit}
    if not above:
        return bytes(out)
    refused = []
    versym = info._offset(info.dynamic[DT_VERSYM])
    for n, (name, index, undefined) in enumerate(info.dynamic_symbols()):
        if index & 0x7FFF not in above:
            continue
        if undefined and MOVED.match(name) and needs[index & 0x7FFF][1] in MOVE_VERSIONS:
            struct.pack_into("<H", out, versym + 2 * n, 1)
        else:
            refused.append(f"{name} ({needs[index & 0x7FFF][1]})")
    if refused:
        raise FloorError(f"needs glibc above {floor} for {', '.join(refused)}, which are not libpthread's or "
                         "libdl's functions moved into libc")
    _unlink_version_needs(info, out, above)
    return bytes(out)


def _unlink_version_needs(info, out, drop):
    """Removes the Vernaux entries whose index is in drop from each Verneed's chain."""
    pos = info._offset(info.dynamic[DT_VERNEED])
    for _ in range(info.dynamic.get(DT_VERNEEDNUM, 0)):
        _, count, _, aux, next_need = struct.unpack_from("<HHIII", out, pos)
        kept, apos = [], pos + aux
        for _ in range(count):
            _, _, other, _, next_aux = struct.unpack_from("<IHHII", out, apos)
            if other not in drop:
                kept.append(apos)
            apos += next_aux
        if not kept:
            raise FloorError("every version a library needs from one file would go; left as it was")
        struct.pack_into("<H", out, pos + 2, len(kept))
        struct.pack_into("<I", out, pos + 8, kept[0] - pos)
        for this, following in zip(kept, kept[1:]):
            struct.pack_into("<I", out, this + 12, following - this)
        struct.pack_into("<I", out, kept[-1] + 12, 0)
        pos += next_need


def main(argv):
    path, floor = argv[0], (argv[1] if len(argv) > 1 else "2.28")
    with open(path, "rb") as f:
        data = f.read()
    try:
        result = lowered(data, floor)
    except FloorError as exc:
        sys.exit(f"glibc_floor: {path} {exc}")
    if result != data:
        temporary = path + ".tmp"
        with open(temporary, "wb") as f:
            f.write(result)
        os.chmod(temporary, os.stat(path).st_mode)
        os.replace(temporary, path)
    print(f"glibc_floor: {path} needs glibc >= {ElfInfo(path).glibc_minimum()}")


if __name__ == "__main__":
    main(sys.argv[1:])
