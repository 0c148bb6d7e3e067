"""Loading of the compiled engine ``arap_gs._core``.

Importing this module never fails: when the compiled module is missing or was
built for another Python, :func:`native_available` is False and
:func:`native_error` says why and what to do. Code that needs the engine calls
:func:`core`, which raises :class:`ImportError` with that explanation.
"""

import os
import sys

from . import engine_choice

_core = None
_error = None

try:
    # The baseline build or the AVX2 one, whichever this CPU runs (engine_choice.py).
    _core = engine_choice.load_core(__package__, os.path.dirname(os.path.abspath(__file__)))
except ImportError as exc:  # pragma: no cover - exercised by the add-on test without the module
    _error = (
        f"The ARAP-GS native engine (arap_gs._core) could not be loaded: {exc}. "
        f"It must be built for Python {sys.version_info.major}.{sys.version_info.minor} "
        "(run 'bash scripts/setup.sh' to build it in the source tree, or install the add-on zip, which carries the engine for Python 3.11 and 3.13)."
    )


def native_available():
    """True when the compiled engine is loaded."""
    return _core is not None


def native_error():
    """Why the compiled engine is not available (None when it is)."""
    return _error


def core():
    """The compiled module; raises ImportError explaining how to get it."""
    if _core is None:
        raise ImportError(_error)
    return _core


_refine = None


def refine_core():
    """The compiled refinement module ``arap_gs._refine`` (libtorch), loaded on first use.

    It is a separate module so that the deformation path never loads libtorch;
    raises ImportError explaining how to build it when it is missing.
    """
    global _refine
    if _refine is None:
        try:
            from . import _refine as module
        except ImportError as exc:
            raise ImportError(
                f"The ARAP-GS refinement module (arap_gs._refine) could not be loaded: {exc}. "
                "It is built with libtorch (Debian: libtorch-dev) when CMake's ARAPGS_WITH_TORCH is ON "
                "(run 'bash scripts/setup.sh')."
            ) from exc
        _refine = module
    return _refine


if _core is not None:
    SolverError = _core.SolverError
    Cancelled = _core.Cancelled
else:

    class SolverError(RuntimeError):
        """A deformation solve that cannot proceed."""

    class Cancelled(RuntimeError):
        """An operation stopped at the caller's request."""
