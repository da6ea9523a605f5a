#!/bin/sh
# Blender integration tests: install build/radbake-addon.zip into a temporary user scripts
# folder (like a user would), run every test_*.py in `blender -b`, print "N passed, M failed".
# Usage: tests/blender/run_all.sh [ZIP] [test_name_filter]
set -u
HERE=$(cd "$(dirname "$0")" && pwd)
REPO=$(cd "$HERE/../.." && pwd)
ZIP=${1:-$REPO/build/radbake-addon.zip}
FILTER=${2:-}
BLENDER=${BLENDER:-blender}
if [ ! -f "$ZIP" ]; then
  echo "run_all: $ZIP not found (cmake --build build --target addon_zip)"; echo "0 passed, 1 failed"; exit 1
fi
TMP=$(mktemp -d "${TMPDIR:-/tmp}/radbake_blender_tests.XXXXXX")
trap 'rm -rf "$TMP"' EXIT
export BLENDER_USER_SCRIPTS="$TMP/scripts" BLENDER_USER_CONFIG="$TMP/config"
export RADBAKE_TEST_RESULTS="$TMP/results.txt" RADBAKE_TEST_TMP="$TMP/work"
mkdir -p "$BLENDER_USER_SCRIPTS" "$BLENDER_USER_CONFIG" "$RADBAKE_TEST_TMP"
: > "$RADBAKE_TEST_RESULTS"
if ! "$BLENDER" -b --factory-startup --python-exit-code 1 --python "$HERE/install_addon.py" -- "$ZIP" \
     > "$TMP/install.log" 2>&1; then
  cat "$TMP/install.log"; echo "run_all: installing the add-on failed"; echo "0 passed, 1 failed"; exit 1
fi
grep "install_addon:" "$TMP/install.log"
crashed=0
START=$(date +%s)
for t in "$HERE"/test_*.py; do
  case "$(basename "$t")" in *"$FILTER"*) ;; *) continue ;; esac
  echo "== $(basename "$t")"
  if ! "$BLENDER" -b --python-exit-code 1 --python "$t" > "$TMP/log.txt" 2>&1; then
    grep -q "$(basename "$t")::" "$RADBAKE_TEST_RESULTS" || crashed=$((crashed + 1))
  fi
  grep -E "^(PASS|FAIL) |^Traceback|Error|^radbake:|^UNITS|^CALC|^LUX|^LUXPREVIEW|^PAGES|^OWNUV|^SMARTUV|^SHADOWEDGE|^EDITMODE|^HOSTONLY|^  File|^    " "$TMP/log.txt" | grep -v "^Fra:" | tail -n 60
done
passed=$(grep -c "^PASS" "$RADBAKE_TEST_RESULTS")
failed=$(( $(grep -c "^FAIL" "$RADBAKE_TEST_RESULTS") + crashed ))
echo "blender tests took $(( $(date +%s) - START )) s"
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ] && [ "$passed" -gt 0 ]
