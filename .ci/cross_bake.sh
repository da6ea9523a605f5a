#!/bin/sh
# The sample bakes every Blender in CI must agree on (issue 12: within 1% between Blender
# 3.4, 4.3 and 5.2): the Cornell box and the museum (its EULUMDAT wall washer, calculation
# surface and lux table) baked with the installed add-on through the batch CLI at the
# "fast" preset into OUT/<sample>/. The caller has installed the add-on (legacy or
# extension) for this Blender; .ci/compare_bakes.py compares two OUT folders.
# Usage: sh .ci/cross_bake.sh OUT
set -u
OUT=$1
REPO=$(cd "$(dirname "$0")/.." && pwd)
status=0
rm -rf "$OUT"
for s in cornell_box museum; do
  mkdir -p "$OUT/$s"
  blender -b "$REPO/blend_samples/$s.blend" --python-exit-code 1 \
    --python-expr "import radbake.cli; radbake.cli.main()" -- --preset fast --output "$OUT/$s" \
    > "$OUT/$s.log" 2>&1 || { status=1; tail -n 20 "$OUT/$s.log"; }
  n=$(find "$OUT/$s/radbake" -name '*.exr' 2>/dev/null | wc -l)
  [ "$n" -gt 0 ] || { status=1; echo "cross_bake: $s baked nothing"; }
done
echo "cross_bake: $(blender --version 2>/dev/null | head -n 1): $(find "$OUT" -name '*.exr' | wc -l) lightmaps in $OUT"
exit $status
