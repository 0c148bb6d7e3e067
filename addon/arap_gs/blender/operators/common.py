"""What every operator shares: reporting errors the user can act on."""

from ... import native


def report_failure(operator, exc):
    """Shows an engine or input error in Blender's status bar; returns CANCELLED."""
    if isinstance(exc, ImportError) or not native.native_available():
        message = native.native_error() or str(exc)
    else:
        message = str(exc)
    operator.report({"ERROR"}, message)
    return {"CANCELLED"}


# Errors an operator turns into a report (anything else is a bug and keeps its traceback).
USER_ERRORS = (ValueError, OSError, ImportError, RuntimeError)
