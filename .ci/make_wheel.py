"""Wrap one portable radbake_core module into a wheel (PEP 427) for the extension's wheels/.

The platform tag is read from the module itself: manylinux_2_<Y> with Y the newest glibc
symbol version it references, and the build fails if it needs a shared library beyond glibc
and libgcc_s (libEGL is opened at run time by libepoxy, so it is not a link dependency).
Usage: python3 make_wheel.py MODULE.so VERSION OUT_DIR   -> prints the wheel's path
"""
import base64
import hashlib
import os
import re
import subprocess
import sys
import zipfile

ALLOWED = {"libc.so.6", "libm.so.6", "libgcc_s.so.1", "ld-linux-x86-64.so.2"}


def needed(path):
    out = subprocess.run(["readelf", "-d", path], capture_output=True, text=True, check=True)
    return re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]", out.stdout)


def newest_glibc(path):
    out = subprocess.run(["objdump", "-T", path], capture_output=True, text=True, check=True)
    versions = {tuple(int(x) for x in v.split(".")) for v in re.findall(r"GLIBC_(\d+\.\d+)", out.stdout)}
    return max(versions)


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
    major, minor = newest_glibc(module)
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
