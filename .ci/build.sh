#!/bin/sh
# Configures and builds radcore, the radbake_core module, the tests and the add-on zip.
set -eu
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPython_EXECUTABLE=/usr/bin/python3 > build.log 2>&1 \
  || { cat build.log; exit 1; }
cmake --build build -j"$(nproc)" >> build.log 2>&1 || { tail -n 60 build.log; exit 1; }
echo "built: build/python/$(ls build/python) and build/radbake-addon.zip"
