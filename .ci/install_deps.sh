#!/bin/sh
# Installs every Debian package RadBake needs to build, test and bake (idempotent).
set -eu
PKGS="cmake g++ make pkg-config libegl-dev libegl-mesa0 libgl1-mesa-dri libepoxy-dev libglm-dev
pybind11-dev libopenexr-dev libgtest-dev libpng-dev python3-dev python3-numpy python3-pytest
python3-matplotlib python3-pil blender meson ninja-build wget patch xz-utils bzip2 xvfb xauth ccache"
missing=""
for p in $PKGS; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  echo "installing:$missing"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $missing
fi
