#!/bin/sh
# The extension's wheels on an older glibc than the one they were built on (issue 12):
# every portable module (build-portable/cp*/) is loaded with dlopen(RTLD_NOW) inside a cached
# debootstrap chroot of Debian 11 (glibc 2.31, where libpthread and libdl are still separate
# libraries), so every glibc symbol and version it binds must resolve there and its static
# constructors run.  Python 3.9 does the dlopen; the CPython 3.11 / 3.13 symbols the module
# would get from Blender's interpreter come from a generated stub (never called: the check
# stops at the load).  Debian 10 (glibc 2.28) is no longer on Debian's mirror; make_wheel.py
# checks the 2.28 floor on the symbol versions themselves.
# Usage: sh .ci/old_glibc_check.sh   (after .ci/package.sh; root or sudo on the first run)
set -eu
cd "$(dirname "$0")/.."
ROOT=$(sh .ci/chroot_create.sh bullseye "python3 libegl1 libegl-mesa0 libgl1-mesa-dri" | tail -n 1)
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
W=$(mktemp -d)
trap 'rm -rf "$W"; $SUDO rm -rf "$ROOT/tmp/radbake-glibc"' EXIT
$SUDO rm -rf "$ROOT/tmp/radbake-glibc" && $SUDO mkdir -p "$ROOT/tmp/radbake-glibc"
status=0
for so in build-portable/cp*/radbake_core*.so; do
  name=$(basename "$so")
  # Every undefined symbol without a glibc version: the interpreter's API.
  objdump -T "$so" | awk '$3 == "*UND*" && $0 !~ /GLIBC_/ && $0 !~ /GCC_/ {print $NF}' \
    | sed 's/.*/char &[64];/' > "$W/stub.c"
  gcc -shared -nostdlib -o "$W/stub-$name" "$W/stub.c"
  $SUDO cp "$so" "$W/stub-$name" "$ROOT/tmp/radbake-glibc/"
  if $SUDO chroot "$ROOT" python3 -c "
import ctypes, os, platform
ctypes.CDLL('/tmp/radbake-glibc/stub-$name', mode=os.RTLD_NOW | os.RTLD_GLOBAL)
ctypes.CDLL('/tmp/radbake-glibc/$name', mode=os.RTLD_NOW | os.RTLD_LOCAL)
print('old_glibc_check: $name loads on glibc', platform.libc_ver()[1], '(Debian', open('/etc/debian_version').read().strip() + ')')
"; then :; else
    echo "old_glibc_check: $name does not load on Debian 11's glibc" >&2
    status=1
  fi
done
exit $status
