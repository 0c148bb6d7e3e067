"""What a shared library asks of the system: its NEEDED libraries, its RUNPATH and the
symbol versions it requires (e.g. GLIBC_2.35), read from the ELF file itself.

Only 64-bit little-endian ELF files (x86-64 Linux) are read. Used by
arap_gs.capabilities (which libraries an optional module lacks), by
scripts/make_addon_zip.py (a zip whose _core needs more than glibc is refused) and by
tests/test_portable_core.py. ``python3 -m arap_gs.elf_info FILE...`` prints them.
"""

import struct
import sys

GLIBC_LIBRARIES = {"libc.so.6", "libm.so.6", "libpthread.so.0", "libdl.so.2", "librt.so.1",
                   "ld-linux-x86-64.so.2"}
DT_NULL, DT_NEEDED, DT_STRTAB, DT_SONAME, DT_RPATH, DT_RUNPATH = 0, 1, 5, 14, 15, 29
DT_VERDEF, DT_VERDEFNUM, DT_VERNEED, DT_VERNEEDNUM = 0x6ffffffc, 0x6ffffffd, 0x6ffffffe, 0x6fffffff
DT_VERSYM = 0x6ffffff0


class ElfInfo:
    """needed: [library names]; soname; runpath: [folders] (DT_RUNPATH or DT_RPATH);
    version_needs: {library: sorted versions}, e.g. {"libc.so.6": ["GLIBC_2.14", ...]};
    version_defs: the versions this library defines (e.g. libgomp's "GOMP_4.0")."""

    def __init__(self, path):
        with open(path, "rb") as f:
            self.data = f.read()
        if self.data[:4] != b"\x7fELF" or self.data[4] != 2 or self.data[5] != 1:
            raise ValueError(f"{path}: not a 64-bit little-endian ELF file")
        self._read_dynamic()

    def _segments(self):
        phoff, = struct.unpack_from("<Q", self.data, 0x20)
        phentsize, phnum = struct.unpack_from("<HH", self.data, 0x36)
        for i in range(phnum):
            yield struct.unpack_from("<IIQQQQQQ", self.data, phoff + i * phentsize)

    def _offset(self, address):
        """File offset of a virtual address (through the PT_LOAD segments)."""
        for kind, _, offset, vaddr, _, filesz, _, _ in self._segments():
            if kind == 1 and vaddr <= address < vaddr + filesz:
                return offset + address - vaddr
        raise ValueError(f"address {address:#x} is in no loaded segment")

    def _string(self, strtab, index):
        start = strtab + index
        return self.data[start:self.data.index(b"\0", start)].decode()

    def _read_dynamic(self):
        dynamic = next((seg for seg in self._segments() if seg[0] == 2), None)  # PT_DYNAMIC
        entries = []
        if dynamic is not None:
            offset, size = dynamic[2], dynamic[5]
            for pos in range(offset, offset + size, 16):
                tag, value = struct.unpack_from("<qQ", self.data, pos)
                if tag == DT_NULL:
                    break
                entries.append((tag, value))
        values = dict(entries)
        self.dynamic = values
        strtab = self._offset(values[DT_STRTAB]) if DT_STRTAB in values else None
        self.needed = [self._string(strtab, v) for t, v in entries if t == DT_NEEDED]
        self.soname = self._string(strtab, values[DT_SONAME]) if DT_SONAME in values else None
        paths = [self._string(strtab, v) for t, v in entries if t in (DT_RUNPATH, DT_RPATH)]
        self.runpath = [p for path in paths for p in path.split(":") if p]
        self.version_needs = {}
        if DT_VERNEED in values:
            pos = self._offset(values[DT_VERNEED])
            for _ in range(values.get(DT_VERNEEDNUM, 0)):
                _, count, file_name, aux, next_need = struct.unpack_from("<HHIII", self.data, pos)
                versions, apos = [], pos + aux
                for _ in range(count):
                    _, _, _, name, next_aux = struct.unpack_from("<IHHII", self.data, apos)
                    versions.append(self._string(strtab, name))
                    apos += next_aux
                self.version_needs[self._string(strtab, file_name)] = sorted(versions, key=version_key)
                pos += next_need
        self.version_defs = []
        if DT_VERDEF in values:
            pos = self._offset(values[DT_VERDEF])
            for _ in range(values.get(DT_VERDEFNUM, 0)):
                _, flags, _, _, _, aux, next_def = struct.unpack_from("<HHHHIII", self.data, pos)
                if not flags & 1:  # VER_FLG_BASE names the file itself
                    self.version_defs.append(self._string(strtab, struct.unpack_from("<I", self.data, pos + aux)[0]))
                pos += next_def

    def dynamic_symbols(self):
        """[(name, version index, undefined)] of .dynsym, in table order (from the section headers)."""
        shoff, = struct.unpack_from("<Q", self.data, 0x28)
        shentsize, shnum = struct.unpack_from("<HH", self.data, 0x3A)
        for i in range(shnum):
            _, kind, _, _, offset, size, link, _, _, entsize = struct.unpack_from("<IIQQQQIIQQ", self.data,
                                                                                 shoff + i * shentsize)
            if kind == 11:  # SHT_DYNSYM; its sh_link is the string table's section
                strtab = struct.unpack_from("<Q", self.data, shoff + link * shentsize + 0x18)[0]
                versym = self._offset(self.dynamic[DT_VERSYM]) if DT_VERSYM in self.dynamic else None
                symbols = []
                for n in range(size // entsize):
                    name, _, _, section = struct.unpack_from("<IBBH", self.data, offset + n * entsize)
                    index = struct.unpack_from("<H", self.data, versym + 2 * n)[0] if versym is not None else 1
                    symbols.append((self._string(strtab, name), index, section == 0))
                return symbols
        return []

    def version_need_entries(self):
        """{version index: (library, version, file offset of its Vernaux entry)}."""
        entries = {}
        if DT_VERNEED in self.dynamic:
            strtab = self._offset(self.dynamic[DT_STRTAB])
            pos = self._offset(self.dynamic[DT_VERNEED])
            for _ in range(self.dynamic.get(DT_VERNEEDNUM, 0)):
                _, count, file_name, aux, next_need = struct.unpack_from("<HHIII", self.data, pos)
                apos = pos + aux
                for _ in range(count):
                    _, _, other, name, next_aux = struct.unpack_from("<IHHII", self.data, apos)
                    entries[other] = (self._string(strtab, file_name), self._string(strtab, name), apos)
                    apos += next_aux
                pos += next_need
        return entries

    def symbols_above(self, prefix, floor):
        """[(symbol, library, version)] of the undefined symbols bound to a version above floor,
        e.g. symbols_above("GLIBC_", "2.28") -> [("hypot", "libm.so.6", "GLIBC_2.35"), ...]."""
        needs = self.version_need_entries()
        limit = version_key(prefix + floor)
        found = []
        for name, index, undefined in self.dynamic_symbols():
            library, version, _ = needs.get(index & 0x7FFF, (None, "", None))
            if undefined and version.startswith(prefix) and version_key(version) > limit:
                found.append((name, library, version))
        return sorted(found)

    def glibc_minimum(self):
        """The highest GLIBC_x.y version required ("2.35"), or None."""
        versions = [v for vs in self.version_needs.values() for v in vs if v.startswith("GLIBC_")]
        return max(versions, key=version_key)[len("GLIBC_"):] if versions else None


def version_key(version):
    """Sort key of "GLIBC_2.35" / "GOMP_4.0" / "2.35": by name, then numerically."""
    name, _, number = version.rpartition("_")
    return name, tuple(int(p) if p.isdigit() else 0 for p in number.split("."))


def main(paths):
    for path in paths:
        info = ElfInfo(path)
        print(f"{path}\n  NEEDED  {' '.join(info.needed)}\n  RUNPATH {':'.join(info.runpath) or '-'}\n"
              f"  glibc   >= {info.glibc_minimum()}")
        for library, versions in sorted(info.version_needs.items()):
            print(f"  {library}: {' '.join(versions)}")
        for symbol, library, version in info.symbols_above("GLIBC_", "2.28"):
            print(f"  above GLIBC_2.28: {symbol} ({library}, {version})")


if __name__ == "__main__":
    main(sys.argv[1:])
