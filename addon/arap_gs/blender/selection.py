"""What the user has selected: the splat object an operator or panel acts on."""

from .adapter import splat_object as so


def active_splat(context):
    """The active splat object, or the splat of the active handle."""
    obj = context.active_object
    if obj is None:
        return None
    if so.is_splat(obj):
        return obj
    handle = getattr(obj, "arap_gs_handle", None)
    if handle is not None and handle.is_handle and so.is_splat(handle.splat):
        return handle.splat
    return None
