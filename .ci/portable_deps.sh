#!/bin/sh
# Static, position-independent builds of the libraries radbake_core links (zlib, libpng,
# Imath, OpenEXR, libepoxy) for the self-contained Blender extension (issue 12): Debian 12's
# own source packages (the upstream tarball checked against the sha256 Debian publishes, then
# Debian's patch series, which carries its security fixes), built once and cached in
# $RADBAKE_DEPS (default /var/cache/radbake-deps) under a name keyed by this script.
# Prints the install prefix on its last line.  Usage: sh .ci/portable_deps.sh
set -eu
HERE=$(cd "$(dirname "$0")" && pwd)
KEY=$(sha1sum "$HERE/portable_deps.sh" | cut -c1-12)
CACHE=${RADBAKE_DEPS:-/var/cache/radbake-deps}
PREFIX=$CACHE/$KEY
POOL=http://deb.debian.org/debian/pool/main
say() { echo "portable_deps: $*" >&2; }

if [ -f "$PREFIX/.ready" ]; then echo "$PREFIX"; exit 0; fi
say "building into $PREFIX (first run on this machine: ~25 MB download, a few minutes)"
rm -rf "$PREFIX" && mkdir -p "$PREFIX/src"
cd "$PREFIX/src"
# name | pool path of the upstream tarball | its sha256 | Debian's packaging tarball | sha256
fetch() {
  tarball=$(basename "$2")
  wget -q -O "$tarball" "$POOL/$2" || { say "download of $2 failed"; exit 1; }
  echo "$3  $tarball" | sha256sum -c --quiet || { say "$tarball: wrong sha256"; exit 1; }
  mkdir "$1" && tar xf "$tarball" -C "$1" --strip-components=1
  [ "$4" = "-" ] && return 0
  wget -q -O "$1.debian.tar.xz" "$POOL/$4" || { say "download of $4 failed"; exit 1; }
  echo "$5  $1.debian.tar.xz" | sha256sum -c --quiet || { say "$4: wrong sha256"; exit 1; }
  tar xf "$1.debian.tar.xz" -C "$1"
  if [ -f "$1/debian/patches/series" ]; then
    grep -v '^#' "$1/debian/patches/series" | while read -r p _; do
      [ -z "$p" ] || patch -s -d "$1" -p1 < "$1/debian/patches/$p" \
        || { say "$1: Debian patch $p does not apply"; exit 1; }
    done
  fi
}
fetch zlib z/zlib/zlib_1.2.13.dfsg.orig.tar.bz2 \
  71feb7947e3c00ef125f83b79a4e529bde31171e5babe48b391f06758d1ab0a1 \
  z/zlib/zlib_1.2.13.dfsg-1.debian.tar.xz \
  f66cf3d4f2d7defcd4d1fd1fb0a11ee39f1e01b42ec7d059c9dc5c1695133c44
fetch libpng libp/libpng1.6/libpng1.6_1.6.39.orig.tar.gz \
  a00e9d2f2f664186e4202db9299397f851aea71b36a35e74910b8820e380d441 \
  libp/libpng1.6/libpng1.6_1.6.39-2%2bdeb12u5.debian.tar.xz \
  ab14906eda9fddf14cbb1e589b9ba7439c22e233dc3c5e3cf9356c9625565a82
fetch imath i/imath/imath_3.1.6.orig.tar.gz \
  ea5592230f5ab917bea3ceab266cf38eb4aa4a523078d46eac0f5a89c52304db \
  i/imath/imath_3.1.6-1.debian.tar.xz \
  415b2d4612ac17d2afc1d29614b826e1c1c4c118087f198dd11571920cd7f64b
fetch openexr o/openexr/openexr_3.1.5.orig.tar.gz \
  93925805c1fc4f8162b35f0ae109c4a75344e6decae5a240afdfce25f8a433ec \
  o/openexr/openexr_3.1.5-5.debian.tar.xz \
  e5f9ac594255c35fac27e12c5b8af5d175c8f5fed90dd5b4530fe3437777d54f
# (Debian carries no patches for libepoxy 1.5.10, and the mirror no longer has its tarball.)
fetch epoxy libe/libepoxy/libepoxy_1.5.10.orig.tar.gz \
  a7ced37f4102b745ac86d6a70a9da399cc139ff168ba6b8002b4d8d43c900c15 - -

J=$(nproc)
# Hidden symbols inside the libraries too: the module exports only PyInit_radbake_core, so
# Blender's own OpenEXR/Imath/zlib can never bind to ours or ours to theirs.
FLAGS="-O2 -fPIC -fvisibility=hidden"
cm() {  # source dir, extra cmake arguments
  src=$1; shift
  cmake -S "$src" -B "$src/_build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX="$PREFIX" \
    -DCMAKE_PREFIX_PATH="$PREFIX" -DCMAKE_POSITION_INDEPENDENT_CODE=ON -DBUILD_SHARED_LIBS=OFF \
    -DCMAKE_C_FLAGS="$FLAGS" -DCMAKE_CXX_FLAGS="$FLAGS" -DBUILD_TESTING=OFF "$@" > "$src.log" 2>&1 \
  && cmake --build "$src/_build" -j"$J" >> "$src.log" 2>&1 \
  && cmake --install "$src/_build" >> "$src.log" 2>&1 || { tail -n 30 "$src.log" >&2; exit 1; }
}
say "zlib"      # its own configure: Debian's dfsg tarball lacks files zlib's CMake lists
(cd zlib && CFLAGS="$FLAGS" ./configure --static --prefix="$PREFIX" > ../zlib.log 2>&1 \
   && make -j"$J" install >> ../zlib.log 2>&1) || { tail -n 30 zlib.log >&2; exit 1; }
say "libpng";  cm libpng -DPNG_SHARED=OFF -DPNG_TESTS=OFF -DPNG_EXECUTABLES=OFF \
  -DZLIB_ROOT="$PREFIX"
say "Imath";   cm imath
say "OpenEXR"; cm openexr -DOPENEXR_BUILD_TOOLS=OFF -DOPENEXR_INSTALL_EXAMPLES=OFF \
  -DOPENEXR_INSTALL_TOOLS=OFF -DZLIB_ROOT="$PREFIX"
say "libepoxy"
(CFLAGS="$FLAGS" meson setup epoxy/_build epoxy --prefix="$PREFIX" --libdir=lib \
   --default-library=static -Dglx=no -Dx11=false -Degl=yes -Dtests=false -Ddocs=false \
   --buildtype=release > epoxy.log 2>&1 && ninja -C epoxy/_build install >> epoxy.log 2>&1) \
  || { tail -n 30 epoxy.log >&2; exit 1; }
rm -rf "$PREFIX/src"
touch "$PREFIX/.ready"
say "done"
echo "$PREFIX"
