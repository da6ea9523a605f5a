#!/bin/sh
# The add-on and the module on a newer Debian's Blender (issue 12): a debootstrap chroot of
# SUITE (trixie: Blender 4.3, Python 3.13, GCC 14; sid: Blender 5.x, Python 3.14), cached in
# $RADBAKE_CHROOTS (default /var/cache/radbake-chroots) under a name keyed by the suite and
# the package list, so a second run on the same machine reuses it. Inside: the module is
# built for that Python, ctest and pytest run, `extension validate` checks the zip, the
# Blender tests run with the add-on installed as a user installs it, and the zip installed
# as an extension (`extension install-file`) bakes through both batch paths.
# Usage: sh .ci/chroot_blender.sh [SUITE]   (root or sudo; non-zero exit on any failure)
set -u
SUITE=${1:-trixie}
REPO=$(cd "$(dirname "$0")/.." && pwd)
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
START=$(date +%s)
say() { echo "chroot_blender[$SUITE]: $*"; }
ROOT=$(sh "$REPO/.ci/chroot_create.sh" "$SUITE" | tail -n 1)
[ -f "$ROOT/.radbake-ready" ] || { say "no chroot"; exit 1; }

# The repository and the kernel's file systems, for the run only.
mounts=""
unmount() { for m in $mounts; do $SUDO umount -l "$m" 2>/dev/null; done; }
trap unmount EXIT INT TERM
for d in proc sys dev dev/pts; do
  $SUDO mount --bind "/$d" "$ROOT/$d" && mounts="$ROOT/$d $mounts"
done
$SUDO mkdir -p "$ROOT/repo"
$SUDO mount --bind "$REPO" "$ROOT/repo" && mounts="$ROOT/repo $mounts"
# The photometry corpus beside the clone, when there is one, as /repo/../shared: the corpus
# sweep then runs on this Python too (a clone without it skips those tests, saying so).
if [ -d "$REPO/../shared" ]; then
  $SUDO mkdir -p "$ROOT/shared"
  $SUDO mount --bind -o ro "$REPO/../shared" "$ROOT/shared" && mounts="$ROOT/shared $mounts"
fi

$SUDO chroot "$ROOT" sh -s "$SUITE" <<'EOF'
set -u
SUITE=$1
B=/tmp/radbake-build
status=0
T0=$(date +%s)
# Each line with the seconds since the chroot's run began: where its time goes.
say() { echo "chroot_blender[$SUITE] [$(( $(date +%s) - T0 )) s]: $*"; }
cd /repo
say "$(blender --version 2>/dev/null | head -n 1), $(python3 --version)"
cmake -S . -B $B -DCMAKE_BUILD_TYPE=Release -DPython_EXECUTABLE=/usr/bin/python3 > /tmp/build.log 2>&1 \
  && cmake --build $B -j"$(nproc)" >> /tmp/build.log 2>&1 || { tail -n 40 /tmp/build.log; say "build failed"; exit 1; }
say "built"
(cd $B && ctest -j1 > /tmp/ctest.log 2>&1) || { status=1; tail -n 40 /tmp/ctest.log; }
say "ctest: $(grep 'tests passed' /tmp/ctest.log)"
# The module built by this distribution's compiler, Python and libraries: the analytic physics,
# the hard cases, I/O, photometry and the bindings run here; the solver-strategy suites
# (clusters, receiver hierarchy and its world-size blocks, shot cache, density, emitter block
# budgets, batched selection, which shooters refine, memory and error estimates: ~3/4 of
# pytest's time, the same C++ as the host's build) run on the host only, to keep CI inside 20
# minutes.
# Pillow (a third PNG implementation for the HDR PNG check) is not in the chroots' package
# list, which keys their cache: that one test runs on the host, where install_deps.sh has it.
HOST_ONLY=""
for f in receiver_hierarchy texel_density shot_cache calculation_surface area_spread clusters \
         memory_estimate coarse_reshots cluster_refinement sky receiver_world_size disc_lamp_blocks \
         batched_selection subdivision_shooters estimated_error; do
  HOST_ONLY="$HOST_ONLY --ignore=tests/python/test_$f.py"
done
PYTHONPATH=$B/python python3 -m pytest -q -p no:cacheprovider tests/python $HOST_ONLY \
    --deselect tests/python/test_hdr_png.py::test_pillow_agrees_with_the_writer_and_the_reader > /tmp/pytest.log 2>&1 || { status=1; tail -n 40 /tmp/pytest.log; }
say "pytest: $(tail -n 1 /tmp/pytest.log)"
if ! blender --command extension validate $B/radbake-addon.zip > /tmp/validate.log 2>&1; then
  status=1; cat /tmp/validate.log
fi
say "extension validate: $(grep -c 'Success' /tmp/validate.log) success line(s)"
# The two longest bakes (72 s of the host's 295) test the solver's answer through the add-on;
# the export, file and preview code they use is also in faster tests here.
RADBAKE_HOST_ONLY_TESTS="test_calculation_surface_measures_without_shading test_every_sample_rebakes_the_same" \
  sh tests/blender/run_all.sh $B/radbake-addon.zip > /tmp/blender.log 2>&1 || { status=1; grep -E "^FAIL|Error" /tmp/blender.log | tail -n 40; }
say "blender tests ($(grep -c '^HOSTONLY' /tmp/blender.log) on the host only): $(tail -n 1 /tmp/blender.log)"
# Installed as an extension, exactly as a user would: both batch paths bake the sample.
T=$(mktemp -d /tmp/radbake-ext.XXXXXX)
export BLENDER_USER_CONFIG=$T/config BLENDER_USER_SCRIPTS=$T/scripts BLENDER_USER_EXTENSIONS=$T/ext
mkdir -p "$T/config" "$T/scripts" "$T/ext" "$T/a" "$T/b"
blender -b --command extension install-file -r user_default -e $B/radbake-addon.zip > "$T/install.log" 2>&1 \
  || { status=1; cat "$T/install.log"; }
cp blend_samples/cornell_box.blend "$T/in.blend"
blender -b -c radbake --preset fast --output "$T/a" "$T/in.blend" > "$T/cmd.log" 2>&1 || { status=1; tail -n 20 "$T/cmd.log"; }
blender -b "$T/in.blend" --python-exit-code 1 --python-expr "import radbake.cli; radbake.cli.main()" -- \
  --preset fast --output "$T/b" > "$T/expr.log" 2>&1 || { status=1; tail -n 20 "$T/expr.log"; }
for d in a b; do
  n=$(find "$T/$d/radbake" -name '*.exr' 2>/dev/null | wc -l)
  [ -f "$T/$d/in.blend" ] && [ "$n" -gt 0 ] || { status=1; say "extension install: nothing baked into $T/$d"; }
done
say "extension install: -c radbake and --python-expr each saved $(find "$T/a/radbake" -name '*.exr' | wc -l) lightmaps"
# The samples every Blender must bake alike (.ci/test compares them with the host's 3.4).
sh .ci/cross_bake.sh "/repo/build/cross/$SUITE" > "$T/cross.log" 2>&1 || { status=1; cat "$T/cross.log"; }
say "$(tail -n 1 "$T/cross.log")"
# The self-contained extension for blender.org's builds (.ci/package.sh), when it was built:
# installed the same way, it bakes what the chroot's own build baked; on a Python it has no
# wheel for, Blender refuses to install it and says why.
X=/repo/build-portable/radbake-extension.zip
if [ -f "$X" ]; then
  export BLENDER_USER_EXTENSIONS=$T/ext2 BLENDER_USER_CONFIG=$T/config2
  mkdir -p "$T/ext2" "$T/config2" "$T/c"
  blender --command extension validate "$X" > "$T/validate2.log" 2>&1 || { status=1; cat "$T/validate2.log"; }
  blender -b --command extension install-file -r user_default -e "$X" > "$T/install2.log" 2>&1
  irc=$?
  tag=$(python3 -c 'import sys; print("cp%d%d" % sys.version_info[:2])')
  blender -b -c radbake --preset fast --output "$T/c" "$T/in.blend" > "$T/portable.log" 2>&1
  rc=$?
  if python3 -m zipfile -l "$X" | grep -q -- "-$tag-"; then
    [ $irc -eq 0 ] || { status=1; cat "$T/install2.log"; }
    if [ $rc -ne 0 ]; then status=1; tail -n 20 "$T/portable.log"; fi
    # The module must be the wheel's (Blender unpacks it into the extensions' site-packages).
    find "$T/ext2" -name "radbake_core.cpython-${tag#cp}-*.so" | grep -q . \
      || { status=1; say "portable extension: the $tag wheel was not installed"; }
    same=$(PYTHONPATH=$B/python python3 .ci/compare_bakes.py "$T/a" "$T/c") || status=1
    say "portable extension validated, installed, baked with its $tag wheel: $same"
  elif [ $rc -ne 0 ] && grep -q "isn't compatible with (3.13, 3.11)" "$T/install2.log"; then
    # (Debian's own Python; blender.org's builds bundle 3.11 or 3.13.)
    say "portable extension: no $tag wheel, and Blender refuses it: $(grep -o 'This Python version[^)]*) [^)]*)' "$T/install2.log" | head -n 1)"
  else
    status=1; tail -n 20 "$T/portable.log"; say "portable extension: no $tag wheel, but no clear failure"
  fi
fi
rm -rf "$T"
exit $status
EOF
rc=$?
say "took $(( $(date +%s) - START )) s, $( [ $rc -eq 0 ] && echo 'all passed' || echo 'FAILED')"
exit $rc
