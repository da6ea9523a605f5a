#!/bin/sh
# Both packages from one command (issue 12):
#   build/radbake-addon.zip               the add-on with the module for this machine's
#                                         Python and libraries (Blender 3.x, Debian's Blenders)
#   build-portable/radbake-extension.zip  the Blender 4.2+ extension for blender.org's builds:
#                                         self-contained wheels for Python 3.11 (Blender
#                                         4.2–5.0) and 3.13 (5.1 on), glibc 2.28 or newer
# The wheels' modules are built here (Debian 12: glibc 2.36, GCC 12) against static libraries
# (.ci/portable_deps.sh); Python 3.13's headers and pybind11 2.13 come from the trixie chroot.
# Usage: sh .ci/package.sh   (root or sudo on the first run: it creates caches in /var/cache)
set -eu
cd "$(dirname "$0")/.."
REPO=$PWD
# .ci/test has built already when it runs this beside its own tests (RADBAKE_BUILT=1): building
# again would rewrite build/radbake-addon.zip while they install it. Without that zip it builds.
[ -n "${RADBAKE_BUILT:-}" ] && [ -f build/radbake-addon.zip ] || sh .ci/build.sh
DEPS=$(sh .ci/portable_deps.sh | tail -n 1)
TRIXIE=$(sh .ci/chroot_create.sh trixie | tail -n 1)
B=$REPO/build-portable
H=$B/headers/include
rm -rf "$B/headers" && mkdir -p "$H/x86_64-linux-gnu"
cp -r "$TRIXIE/usr/include/pybind11" "$TRIXIE/usr/include/python3.13" "$H/"
cp -r "$TRIXIE/usr/include/x86_64-linux-gnu/python3.13" "$H/x86_64-linux-gnu/"
cmake -S . -B "$B" -DRADBAKE_PORTABLE=ON -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$DEPS" \
  "-DRADBAKE_PYTHON_INCLUDES=311=/usr/include/python3.11;313=$H/python3.13" \
  -DRADBAKE_PYBIND11_INCLUDE="$H" > "$B.log" 2>&1 || { tail -n 40 "$B.log"; exit 1; }
cmake --build "$B" -j"$(nproc)" >> "$B.log" 2>&1 || { tail -n 60 "$B.log"; exit 1; }

VERSION=$(sed -n 's/^version = "\(.*\)"/\1/p' addon/blender_manifest.toml)
STAGE=$B/stage/radbake
rm -rf "$B/stage" "$B/wheels" && mkdir -p "$B/stage"
cp -r addon "$STAGE" && rm -rf "$STAGE/__pycache__" "$STAGE"/*/__pycache__
mkdir -p "$STAGE/wheels"
list=""
for so in "$B"/cp311/radbake_core*.so "$B"/cp313/radbake_core*.so; do
  whl=$(/usr/bin/python3 .ci/make_wheel.py "$so" "$VERSION" "$STAGE/wheels")
  list="$list\"./wheels/$(basename "$whl")\", "
done
# The wheels key is top-level TOML: it goes before the [permissions] table.
sed -i "s|^\[permissions\]|wheels = [${list%, }]\n\n[permissions]|" "$STAGE/blender_manifest.toml"
rm -f "$B/radbake-extension.zip"
(cd "$B/stage" && /usr/bin/python3 -m zipfile -c "$B/radbake-extension.zip" radbake)
echo "built: build/radbake-addon.zip and build-portable/radbake-extension.zip ($(ls "$STAGE/wheels" | tr '\n' ' '))"
