#!/bin/sh
# The debootstrap chroot of Debian SUITE with Blender and RadBake's build dependencies, created
# on the first call and cached in $RADBAKE_CHROOTS (default /var/cache/radbake-chroots) under a
# name keyed by the suite and the package list.  Prints its path on the last line.  Used by
# chroot_blender.sh (tests on that Blender) and package.sh (trixie's Python 3.13 headers).
# PACKAGES replaces that list (old_glibc_check.sh: a bare runtime without Blender).
# Usage: sh .ci/chroot_create.sh SUITE [PACKAGES]   (root or sudo)
set -u
SUITE=${1:-trixie}
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
PKGS=${2:-"blender python3 cmake g++ make pkg-config libegl-dev libegl-mesa0 libgl1-mesa-dri libepoxy-dev
libglm-dev pybind11-dev libopenexr-dev libgtest-dev libpng-dev python3-dev python3-numpy python3-pytest ccache"}
KEY=$(echo "$SUITE $PKGS" | sha1sum | cut -c1-12)
CACHE=${RADBAKE_CHROOTS:-/var/cache/radbake-chroots}
ROOT=$CACHE/$SUITE-$KEY
START=$(date +%s)
say() { echo "chroot_create[$SUITE]: $*" >&2; }

if [ ! -f "$ROOT/.radbake-ready" ]; then
  say "creating $ROOT (first run on this machine: downloads ~700 MB, writes ~2.3 GB)"
  command -v debootstrap > /dev/null || $SUDO apt-get install -y -qq debootstrap > /dev/null
  $SUDO rm -rf "$ROOT"
  $SUDO mkdir -p "$ROOT"
  # Blender itself comes from apt below: debootstrap's own resolver cannot take alternative
  # dependencies, which sid's Blender has during library transitions (libopenexr-3-4-33-...).
  $SUDO debootstrap --variant=minbase --include=python3 "$SUITE" "$ROOT" \
      http://deb.debian.org/debian > "$CACHE/$SUITE-$KEY.log" 2>&1 \
    || { tail -n 20 "$CACHE/$SUITE-$KEY.log" >&2; say "debootstrap failed"; exit 1; }
  $SUDO cp /etc/resolv.conf "$ROOT/etc/resolv.conf"
  # Check-Valid-Until off: a mirror frozen in time (as on the build machines here) serves a
  # sid Release file past its expiry date, which apt otherwise refuses.
  $SUDO chroot "$ROOT" sh -c "apt-get -o Acquire::Check-Valid-Until=false update -qq && \
      DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
      --no-install-recommends $(echo $PKGS)" >> "$CACHE/$SUITE-$KEY.log" 2>&1 \
    || { tail -n 20 "$CACHE/$SUITE-$KEY.log" >&2; say "installing the packages failed"; exit 1; }
  $SUDO touch "$ROOT/.radbake-ready"
  say "created in $(( $(date +%s) - START )) s"
fi

echo "$ROOT"
