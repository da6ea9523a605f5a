"""Why the native module does not load, in words (issue 12).

The add-on's core_loader (bpy-free) is loaded from a temporary package holding the files a
user's install might hold: nothing, a module built for another Python, a module whose system
library is missing, a module built against other library versions. Each real import failure
must give its real reason, never "not installed" when the user just installed it."""
import importlib
import importlib.machinery
import os
import shutil
import subprocess
import sys

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SUFFIX = importlib.machinery.EXTENSION_SUFFIXES[0]
PY = f"{sys.version_info.major}.{sys.version_info.minor}"


def _status(tmp_path, monkeypatch, name, files=()):
    pkg = tmp_path / name
    pkg.mkdir(exist_ok=True)
    (pkg / "__init__.py").write_text("")
    shutil.copy(os.path.join(REPO, "addon", "core_loader.py"), pkg / "core_loader.py")
    for f in files:
        shutil.move(str(f), str(pkg / os.path.basename(f)))
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setitem(sys.modules, "radbake_core", None)  # no developer build to fall back on
    loader = importlib.import_module(f"{name}.core_loader")
    ok, message = loader.status()
    print(message)
    assert not ok
    return message


def _cc(tmp_path, out, source, *args):
    src = tmp_path / (os.path.basename(out) + ".c")
    src.write_text(source)
    subprocess.run(["cc", "-shared", "-fPIC", "-o", str(out), str(src), *args], check=True)


def test_no_module_says_it_is_not_in_the_addon(tmp_path, monkeypatch):
    msg = _status(tmp_path, monkeypatch, "rb_loader_empty")
    assert "not in the add-on's folder" in msg and PY in msg


def test_extension_without_a_wheel_for_this_python_names_the_wheels(tmp_path, monkeypatch):
    # The 4.2+ extension carries wheels, not a module beside the add-on; on a Blender whose
    # Python has no wheel among them, the panel names both sides.
    (tmp_path / "rb_loader_wheels" / "wheels").mkdir(parents=True)
    for tag in ("cp39", "cp38"):
        (tmp_path / "rb_loader_wheels" / "wheels" /
         f"radbake_core-0.1.0-{tag}-{tag}-manylinux_2_34_x86_64.whl").write_bytes(b"")
    msg = _status(tmp_path, monkeypatch, "rb_loader_wheels")
    assert f"runs Python {PY}" in msg and "only for Python 3.8, 3.9" in msg, msg
    assert "not in the add-on" not in msg


def test_module_for_another_python_names_both_versions(tmp_path, monkeypatch):
    other = tmp_path / "radbake_core.cpython-39-x86_64-linux-gnu.so"
    other.write_bytes(b"\x7fELF")
    msg = _status(tmp_path, monkeypatch, "rb_loader_abi", [other])
    assert "built for Python 3.9" in msg and f"runs Python {PY}" in msg and SUFFIX in msg
    assert "not in the add-on" not in msg


def test_missing_system_library_is_named(tmp_path, monkeypatch):
    dep = tmp_path / "libradbake_test_dep.so"
    _cc(tmp_path, dep, "int radbake_test_dep(void) { return 1; }\n")
    mod = tmp_path / ("radbake_core" + SUFFIX)
    _cc(tmp_path, mod, "int radbake_test_dep(void);\nint f(void) { return radbake_test_dep(); }\n",
        f"-L{tmp_path}", "-lradbake_test_dep")
    dep.unlink()  # installed without the library it was linked against
    msg = _status(tmp_path, monkeypatch, "rb_loader_lib", [mod])
    assert "needs the system library libradbake_test_dep.so" in msg


def test_undefined_symbol_says_other_library_versions(tmp_path, monkeypatch):
    mod = tmp_path / ("radbake_core" + SUFFIX)
    _cc(tmp_path, mod, "int symbol_of_another_openexr(void);\nint f(void) { return symbol_of_another_openexr(); }\n")
    msg = _status(tmp_path, monkeypatch, "rb_loader_sym", [mod])
    assert "other versions of its libraries" in msg and "symbol_of_another_openexr" in msg


def test_old_glibc_is_named_with_the_version_seen():
    # The loader's message as glibc writes it (a module built on a newer distribution).
    spec = importlib.util.spec_from_file_location("rb_loader_glibc", os.path.join(REPO, "addon", "core_loader.py"))
    loader = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(loader)
    import radbake_core                      # the built module: a folder that holds one
    folder = os.path.dirname(radbake_core.__file__)
    err = ImportError("/lib/x86_64-linux-gnu/libc.so.6: version `GLIBC_2.38' not found "
                      "(required by radbake_core.so)")
    msg = loader.explain(err, folder)
    assert "needs GLIBC_2.38 or newer" in msg and "glibc" in msg
