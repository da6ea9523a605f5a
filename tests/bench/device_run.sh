#!/bin/sh
# One short, prepared run on a lent hardware GPU (issue 10, goal 4): builds where the machine
# has the build dependencies (else uses the module carried in build/python), picks the first
# EGL device that is not llvmpipe, runs the GPU tests there and the throughput and a short
# scaling bench, and leaves everything under $OUT (or ./device_out). ~6 min on an H100.
#   run: sh tests/bench/device_run.sh        (carry: build/python if it cannot build there)
set -u
cd "$(dirname "$0")/../.."
OUT=${OUT:-$PWD/device_out}
mkdir -p "$OUT"
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
log() { echo "device_run: $*" | tee -a "$OUT/summary.txt"; }
log "host $(hostname), $(nproc) cores, $(date -u +%FT%TZ)"
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv > "$OUT/nvidia-smi.csv" 2>&1 || true
cat "$OUT/nvidia-smi.csv" >> "$OUT/summary.txt"
if command -v cmake > /dev/null && [ -f /usr/include/glm/glm.hpp ] && [ -d /usr/include/OpenEXR ]; then
    sh .ci/build.sh > "$OUT/build.txt" 2>&1 && log "built here" || log "build failed (see build.txt); using the carried module"
else
    log "no build dependencies here; using the carried build/python"
fi
export PYTHONPATH=$PWD/build/python
# The first EGL device whose renderer is not a software one.
DEV=$($PY - <<'EOF'
import os, subprocess, sys, json
n = None
for i in range(8):
    out = subprocess.run([sys.executable, "-c", "import radbake_core as rb, json; print(json.dumps(rb.gpu_info()))"],
                         env=dict(os.environ, RADBAKE_EGL_DEVICE=str(i)), capture_output=True, text=True)
    if out.returncode != 0:
        break
    info = json.loads(out.stdout.strip().splitlines()[-1])
    if not info.get("software"):
        n = i
        break
print(-1 if n is None else n)
EOF
)
if [ "$DEV" -lt 0 ]; then log "no hardware EGL device found: nothing to measure"; exit 1; fi
export RADBAKE_EGL_DEVICE=$DEV
$PY -c "import radbake_core as rb; print('gpu_info', rb.gpu_info())" | tee -a "$OUT/summary.txt"
timeout 240 $PY -m pytest -q -p no:cacheprovider tests/python > "$OUT/pytest.txt" 2>&1
log "pytest on EGL device $DEV: $(tail -n 1 "$OUT/pytest.txt")"
timeout 120 $PY tests/bench/bench_throughput.py > "$OUT/throughput.txt" 2>&1
log "throughput: $(grep -c . "$OUT/throughput.txt") lines"
timeout 300 $PY tests/bench/bench_scaling.py --splits 3,7,16,32 --off-splits "" --cap 40 > "$OUT/scaling.txt" 2>&1
cp tests/bench/results/throughput.md tests/bench/results/scaling.md tests/bench/results/scaling.png "$OUT/" 2>/dev/null
log "done"
