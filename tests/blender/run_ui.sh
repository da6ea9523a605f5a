#!/bin/sh
# The modal Bake operator in Blender's window (tests/blender/ui/modal_bake.py) under Xvfb:
# the add-on installed as a user installs it, the scene made in `blender -b`, then Blender
# started with a window on a virtual display. Prints "N passed, M failed".
# Usage: tests/blender/run_ui.sh [ZIP]
set -u
HERE=$(cd "$(dirname "$0")" && pwd)
REPO=$(cd "$HERE/../.." && pwd)
ZIP=${1:-$REPO/build/radbake-addon.zip}
BLENDER=${BLENDER:-blender}
TMP=$(mktemp -d "${TMPDIR:-/tmp}/radbake_ui_tests.XXXXXX")
trap 'rm -rf "$TMP"' EXIT
export BLENDER_USER_SCRIPTS="$TMP/scripts" BLENDER_USER_CONFIG="$TMP/config" RADBAKE_TEST_TMP="$TMP/work"
export RADBAKE_TEST_RESULTS="$TMP/results.txt"
mkdir -p "$BLENDER_USER_SCRIPTS" "$BLENDER_USER_CONFIG" "$RADBAKE_TEST_TMP"
: > "$RADBAKE_TEST_RESULTS"
"$BLENDER" -b --factory-startup --python-exit-code 1 --python "$HERE/install_addon.py" -- "$ZIP" > "$TMP/install.log" 2>&1 \
  || { cat "$TMP/install.log"; echo "0 passed, 1 failed"; exit 1; }
"$BLENDER" -b --python-exit-code 1 --python "$HERE/ui/modal_bake.py" -- make "$TMP/work/modal.blend" > "$TMP/make.log" 2>&1 \
  || { tail -n 30 "$TMP/make.log"; echo "0 passed, 1 failed"; exit 1; }
timeout 600 xvfb-run -a -s "-screen 0 1280x1024x24" "$BLENDER" "$TMP/work/modal.blend" \
    --python "$HERE/ui/modal_bake.py" > "$TMP/ui.log" 2>&1
grep -E "^(PASS|FAIL) |^UI |Traceback|Error" "$TMP/ui.log" | tail -n 60
passed=$(grep -c "^PASS" "$RADBAKE_TEST_RESULTS")
failed=$(grep -c "^FAIL" "$RADBAKE_TEST_RESULTS")
[ "$passed" -eq 0 ] && [ "$failed" -eq 0 ] && failed=1     # crashed or timed out before a verdict
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
