"""Lazy import of the native module radbake_core.  bpy-free.

Loaded on first use (not at register time), so the add-on registers and its panel can say in
words why baking is unavailable: no module in the add-on, a module built for another Python,
a system library it needs that is missing or too old (issue 12).
"""
import importlib.machinery
import os
import platform
import re
import sys

_core = None
_error = None
HERE = os.path.dirname(os.path.abspath(__file__))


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
            _error = explain(first, HERE)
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


def _python_of(filename):
    """'3.11' for radbake_core.cpython-311-x86_64-linux-gnu.so; None when the name says none."""
    m = re.search(r"\.cpython-(\d)(\d+)", filename)
    return f"{m.group(1)}.{m.group(2)}" if m else None


def _wheel_pythons(folder):
    """['3.11', '3.13'] from the extension's wheels/ radbake_core-*-cp311-*.whl names."""
    try:
        names = os.listdir(os.path.join(folder, "wheels"))
    except OSError:
        return []
    found = {m.group(1) + "." + m.group(2) for n in names
             for m in [re.match(r"radbake_core-[^-]+-cp(\d)(\d+)-", n)] if m}
    return sorted(found, key=lambda v: tuple(int(x) for x in v.split(".")))


def explain(err, folder):
    """Why `import radbake_core` failed, from the files in `folder` and the loader's message."""
    py = f"{sys.version_info.major}.{sys.version_info.minor}"
    suffixes = importlib.machinery.EXTENSION_SUFFIXES
    try:
        present = sorted(f for f in os.listdir(folder)
                         if f.startswith("radbake_core.") and f.endswith((".so", ".pyd")))
    except OSError:
        present = []
    # '.so' is among the suffixes, so a file tagged for another CPython also "ends right".
    loadable = [f for f in present if any(f.endswith(s) for s in suffixes)
                and _python_of(f) in (None, py)]
    text = " ".join(str(err).split())
    wheels = _wheel_pythons(folder)
    if not present and wheels:
        # The 4.2+ extension: Blender installs the wheel matching its Python at enable time.
        have = ", ".join(wheels)
        if py not in wheels:
            return (f"this Blender runs Python {py}, but the RadBake extension has native "
                    f"modules only for Python {have} (Blender 4.2-5.0 bundle 3.11, 5.1 on "
                    f"3.13). Install a RadBake package built for Python {py}")
        bpy = sys.modules.get("bpy")
        version = tuple(getattr(getattr(bpy, "app", None), "version", (4, 2, 0)))
        if version < (4, 2, 0):
            return (f"this is the Blender 4.2+ extension package, whose native module comes "
                    f"in wheels that Blender {version[0]}.{version[1]} does not install: use "
                    f"the add-on package radbake-addon.zip built for Python {py} instead")
        return (f"the RadBake extension's wheel for Python {py} was not installed by Blender "
                f"({text}). Disable and enable the extension, or reinstall it")
    if not present:
        return (f"the native module radbake_core is not in the add-on's folder ({folder}). "
                f"Install the RadBake package built for this platform and Python {py}; it "
                f"contains the module")
    if not loadable:
        built = ", ".join(f"Python {_python_of(f) or '?'} ({f})" for f in present)
        return (f"the add-on's native module was built for {built}, but this Blender runs "
                f"Python {py} (it loads files ending {suffixes[0]}). Install the RadBake "
                f"package built for Python {py}")
    missing = re.search(r"(\S+\.so[\w.]*): cannot open shared object file", text)
    if missing:
        return (f"the native module {loadable[0]} needs the system library {missing.group(1)}, "
                f"which is not installed on this system (or not the version it was built "
                f"against). Install it, or a RadBake package that bundles its libraries")
    glibc = re.search(r"version [`']?(GLIBC_[\d.]+)'? not found", text)
    if glibc:
        have = "-".join(platform.libc_ver()) or "unknown"
        return (f"the native module {loadable[0]} needs {glibc.group(1)} or newer; this system "
                f"has {have}. Install a RadBake package built for an older glibc")
    symbol = re.search(r"undefined symbol: (\S+)", text)
    if symbol:
        return (f"the native module {loadable[0]} was built against other versions of its "
                f"libraries (undefined symbol {symbol.group(1)}). Install the RadBake package "
                f"built for this system")
    return f"the native module {loadable[0]} failed to load for Python {py}: {text}"
