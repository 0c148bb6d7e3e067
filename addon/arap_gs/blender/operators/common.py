"""What the operators share: reporting errors the user can act on, the file browser's filter,
and making one object the selected, active one."""

from bpy.props import StringProperty

from ... import native
from ...bridge.line_breaks import report_lines, status_line


def report_failure(operator, exc):
    """Shows an engine or input error; returns CANCELLED. A message too long for the status bar
    (which shows the last report, cut to its width) is reported in lines (whole sentences, as
    Blender's report popup shows each line whole unless it is wider than the window; the Info editor
    keeps them), then a line that fits the status bar: the error's own ``short`` text, or the
    message's start."""
    if isinstance(exc, ImportError) or not native.native_available():
        message = native.native_error() or str(exc)
    else:
        message = str(exc)
    short = getattr(exc, "short", None) or status_line(message)
    if short == message:
        operator.report({"ERROR"}, message)
    else:
        operator.report({"ERROR"}, "\n".join(report_lines(message)))
        operator.report({"ERROR"}, short)
    return {"CANCELLED"}


# Errors an operator turns into a report (anything else is a bug and keeps its traceback).
USER_ERRORS = (ValueError, OSError, ImportError, RuntimeError)


def file_filter(pattern):
    """The hidden ``filter_glob`` property of a file-browser operator: the files it shows."""
    return StringProperty(default=pattern, options={"HIDDEN"}, name="Filter", description="Files shown in the browser")


def select_only(context, obj):
    """Deselects every other object and makes ``obj`` selected and active."""
    for other in context.selected_objects:
        other.select_set(False)
    obj.select_set(True)
    context.view_layer.objects.active = obj
