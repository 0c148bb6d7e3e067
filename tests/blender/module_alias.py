"""Makes ``arap_gs`` and ``arap_gs.*`` name the modules of an installed extension.

Blender 4.2+ imports an extension as ``bl_ext.<repository>.arap_gs``; the checks
import ``arap_gs``. :func:`alias_package` installs a meta-path finder that
answers an import of ``arap_gs.x.y`` with the module object
``bl_ext.<repository>.arap_gs.x.y`` (importing it under its real name first),
so both names are the same objects and the checks see the add-on's own state.
The module keeps its real ``__name__`` and ``__spec__``.
"""

import importlib
import importlib.abc
import importlib.machinery
import sys


class _AliasLoader(importlib.abc.Loader):
    def __init__(self, target):
        self.target = target
        self.spec = None

    def create_module(self, spec):
        module = importlib.import_module(self.target)
        self.spec = module.__spec__  # the import machinery replaces __spec__; exec_module puts it back
        return module

    def exec_module(self, module):
        module.__spec__ = self.spec


class AliasFinder(importlib.abc.MetaPathFinder):
    def __init__(self, alias, target):
        self.alias, self.target = alias, target

    def find_spec(self, fullname, path=None, target=None):
        if fullname != self.alias and not fullname.startswith(self.alias + "."):
            return None
        real = self.target + fullname[len(self.alias):]
        return importlib.machinery.ModuleSpec(fullname, _AliasLoader(real))


def alias_package(alias, target):
    """Imports of ``alias`` and its submodules give the modules of ``target`` (already imported)."""
    for name, module in list(sys.modules.items()):
        if name == target or name.startswith(target + "."):
            sys.modules[alias + name[len(target):]] = module
    sys.meta_path.insert(0, AliasFinder(alias, target))
