"""Callbacks Blender holds from C (property ``update=``, ``items=``, ``get=``, ``set=``; timers) that
reach their function by name.

Blender 4.2's ``bpy`` module shuts Blender down when the ``bpy`` module object is freed at Python's
finalisation. A function Blender still holds (a property's callback, also after the class was
unregistered; a timer a file load dropped without releasing it) keeps its module's globals alive,
and with them ``bpy``: Blender's own data then outlived Python, and the process crashed (SIGSEGV in
its static destructors) after the user's script had ended. :func:`forward` returns a callback whose
only reference to its target is the module's and the function's names, looked up in
``sys.modules`` at each call (which finalisation empties first). This module must not import
``bpy`` (tests/test_bridge_callback_forwarding.py; tests/blender/check_install.py checks every
registered property's callbacks in each lane).
"""

import sys


def _target(module_name, function_name):
    module = sys.modules.get(module_name)
    return getattr(module, function_name, None) if module is not None else None


def forward(module_name, function_name, arguments=2):
    """A callback calling ``module_name.function_name`` (None when it is gone).

    ``arguments``: how many the callback takes, which Blender checks: 2 for ``update`` and
    ``items`` (self, context) and ``set`` (self, value), 1 for ``get`` (self), 0 for a timer.
    """
    if arguments == 0:
        def forwarded():
            target = _target(module_name, function_name)
            return None if target is None else target()
    elif arguments == 1:
        def forwarded(self):
            target = _target(module_name, function_name)
            return None if target is None else target(self)
    elif arguments == 2:
        def forwarded(self, second):
            target = _target(module_name, function_name)
            return None if target is None else target(self, second)
    else:
        raise ValueError(f"arguments: expected 0, 1 or 2, got {arguments!r}")
    forwarded.__qualname__ = forwarded.__name__ = f"forwarded{function_name}"
    forwarded.target = (module_name, function_name)
    return forwarded
