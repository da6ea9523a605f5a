"""Wrap one portable radbake_core module into a wheel (PEP 427) for the extension's wheels/.

The platform tag is read from the module itself: manylinux_2_<Y> with Y the newest glibc
symbol version it references.  The build fails if that is newer than blender.org's floor,
glibc 2.28 (native/python/portable/glibc_shims.cpp binds what is newer to older versions), if
a wrapped symbol has no wrapper, or if the module needs a shared library beyond glibc and
libgcc_s (libEGL is opened at run time by libepoxy, so it is not a link dependency).
Usage: python3 make_wheel.py MODULE.so VERSION OUT_DIR   -> prints the wheel's path
"""
import base64
import hashlib
import os
import re
import subprocess
import sys
import zipfile

ALLOWED = {"libc.so.6", "libm.so.6", "libgcc_s.so.1", "ld-linux-x86-64.so.2",
           "libpthread.so.0", "libdl.so.2"}  # glibc's own: before 2.34 its pthread and dl functions
GLIBC_FLOOR = (2, 28)  # blender.org's Linux builds: RHEL/Rocky 8, Ubuntu 20.04, Debian 10 on


def needed(path):
    out = subprocess.run(["readelf", "-d", path], capture_output=True, text=True, check=True)
    return re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]", out.stdout)


def dynamic_symbols(path):
    return subprocess.run(["objdump", "-T", path], capture_output=True, text=True, check=True).stdout


def newest_glibc(table):
    """The newest GLIBC_x.y version referenced, and the symbols that need it."""
    found = {}
    for line in table.splitlines():
        m = re.search(r"\(?GLIBC_(\d+)\.(\d+)(?:\.\d+)?\)?\s+(\S+)$", line)
        if m:
            found.setdefault((int(m.group(1)), int(m.group(2))), []).append(m.group(3))
    newest = max(found)
    return newest, sorted(found[newest])


def unwrapped(table):
    """Undefined __wrap_ symbols: a name in the link's --wrap list that glibc_shims.cpp lacks."""
    return sorted(set(re.findall(r"\*UND\*.*\s(__wrap_\S+)$", table, re.M)))


def record_line(name, data):
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return f"{name},sha256={digest},{len(data)}"


def main(module, version, out_dir):
    extra = sorted(set(needed(module)) - ALLOWED)
    if extra:
        sys.exit(f"make_wheel: {module} needs {', '.join(extra)}: not self-contained")
    m = re.search(r"\.cpython-(\d+)-", os.path.basename(module))
    if not m:
        sys.exit(f"make_wheel: {module}: no cpython tag in the name")
    py = f"cp{m.group(1)}"
    table = dynamic_symbols(module)
    missing = unwrapped(table)
    if missing:
        sys.exit(f"make_wheel: {module} calls {', '.join(missing)}: no such wrapper in glibc_shims.cpp")
    (major, minor), needs = newest_glibc(table)
    if (major, minor) > GLIBC_FLOOR:
        sys.exit(f"make_wheel: {module} needs glibc {major}.{minor} for {', '.join(needs)}; blender.org's "
                 f"Blender runs on {GLIBC_FLOOR[0]}.{GLIBC_FLOOR[1]}: bind them in glibc_shims.cpp")
    tag = f"{py}-{py}-manylinux_{major}_{minor}_x86_64"
    dist = f"radbake_core-{version}"
    files = {
        os.path.basename(module): open(module, "rb").read(),
        f"{dist}.dist-info/METADATA": (
            f"Metadata-Version: 2.1\nName: radbake-core\nVersion: {version}\n"
            "Summary: RadBake's GPU progressive radiosity core (self-contained build)\n"
            "License: GPL-3.0-or-later\n").encode(),
        f"{dist}.dist-info/WHEEL": (
            f"Wheel-Version: 1.0\nGenerator: radbake make_wheel.py\nRoot-Is-Purelib: false\n"
            f"Tag: {tag}\n").encode(),
    }
    record = f"{dist}.dist-info/RECORD"
    lines = [record_line(n, d) for n, d in files.items()] + [f"{record},,"]
    files[record] = ("\n".join(lines) + "\n").encode()
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, f"{dist}-{tag}.whl")
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in files.items():
            z.writestr(name, data)
    print(path)


if __name__ == "__main__":
    main(*sys.argv[1:4])
