"""Lazy import of the native module radbake_core.  bpy-free.

Loaded on first use (not at register time), so the add-on registers and its panel can say in
words why baking is unavailable when the module is missing or built for another Python.
"""
import sys

_core = None
_error = None


class CoreUnavailable(RuntimeError):
    pass


def load():
    """The radbake_core module; raises CoreUnavailable with a readable reason."""
    global _core, _error
    if _core is not None:
        return _core
    try:
        from . import radbake_core as core       # installed add-on: the .so sits beside us
    except ImportError as first:
        try:
            import radbake_core as core          # developer: build/python on sys.path
        except ImportError:
            _error = _explain(first)
            raise CoreUnavailable(_error) from None
    _core = core
    return core


def status():
    """(ok, message) for the panel; never raises."""
    try:
        load()
        return True, "native module loaded"
    except CoreUnavailable as e:
        return False, str(e)


def _explain(err):
    py = f"{sys.version_info.major}.{sys.version_info.minor}"
    text = str(err)
    if "No module named" in text or "cannot import name" in text:
        why = ("the native module radbake_core is not installed next to the add-on. "
               "Install build/radbake-addon.zip (Preferences ▸ Add-ons ▸ Install); it "
               "contains the module")
    else:
        why = f"the native module radbake_core failed to load ({text})"
    return f"{why}. It must be built for this Blender's Python {py}."
