#!/bin/sh
# The main job: bake blend_samples/cornell_box.blend through Blender in background mode with
# the add-on installed from build/radbake-addon.zip (as a user would), writing the baked EXR
# images, the baked .blend, a PNG of the scene lit by the bake and one of its illuminance in false
# colour (with the per-object lux table beside the lightmaps) into out/cornell_box/; and
# the core's built-in demo room (no Blender) into out/demo_room/.
set -eu
cd "$(dirname "$0")/.."
OUT=${RADBAKE_OUT:-$PWD/out}
mkdir -p "$OUT/cornell_box" "$OUT/demo_room" "$OUT/blender_user/scripts" "$OUT/blender_user/config"
export BLENDER_USER_SCRIPTS="$OUT/blender_user/scripts" BLENDER_USER_CONFIG="$OUT/blender_user/config"
blender -b --factory-startup --python-exit-code 1 --python tests/blender/install_addon.py -- \
  build/radbake-addon.zip | grep "install_addon:"
blender -b blend_samples/cornell_box.blend --python-exit-code 1 \
  --python-expr "import radbake.cli; radbake.cli.main()" -- \
  --output "$OUT/cornell_box" --render "$OUT/cornell_box/cornell_box.png" \
  --lux-render "$OUT/cornell_box/cornell_box_lux.png" 2>&1 | grep -E "^radbake:|Error"
PYTHONPATH="$PWD/build/python" /usr/bin/python3 blend_samples/demo_room.py "$OUT/demo_room"
echo "main job done: look at $OUT/cornell_box/cornell_box.png (its lux view: cornell_box_lux.png," \
  "the table: radbake/cornell_box/RadBake_illuminance.csv) and $OUT/demo_room/demo_room.png"
