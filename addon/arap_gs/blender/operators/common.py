"""What the operators share: reporting errors the user can act on, the file browser's filter,
and making one object the selected, active one."""

from bpy.props import StringProperty

from ... import native
from ...bridge.line_breaks import status_line


def report_failure(operator, exc):
    """Shows an engine or input error; returns CANCELLED. The Info editor keeps the whole message;
    the status bar, which shows the last report cut to its width, gets a line that fits (the
    error's own ``short`` text, or the message's start), and a long message also opens a popup
    with all of it, so nothing the artist must read is cut off."""
    if isinstance(exc, ImportError) or not native.native_available():
        message = native.native_error() or str(exc)
    else:
        message = str(exc)
    operator.report({"ERROR"}, message)
    short = getattr(exc, "short", None) or status_line(message)
    if short != message:
        operator.report({"ERROR"}, short)
        show_message_popup(message)
    return {"CANCELLED"}


POPUP_CHARS = 72  # characters per line of the popup


def show_message_popup(message, title="ARAP-GS", icon="ERROR"):
    """A popup with the whole message, wrapped (only where a window can show one)."""
    import textwrap

    import bpy

    if bpy.app.background or bpy.context.window is None:
        return

    def draw(menu, _context):
        for line in textwrap.wrap(message, POPUP_CHARS) or [""]:
            menu.layout.label(text=line)

    bpy.context.window_manager.popup_menu(draw, title=title, icon=icon)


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
