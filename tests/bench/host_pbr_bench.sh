#!/usr/bin/env bash
# The host's "pbr" shading with all five glTF textures against base colour only, side by side
# (docs/performance.md "PBR textures"): ROUNDS rounds of the two runs, interleaved, each
# FRAMES frames of scripts/scenes/bench_pbr.js (a quad filling the frame); prints each run's
# median frame time (glcave-host --stats, wall clock) and its CPU time per frame (the process's
# user + system time, llvmpipe's threads included, less a 20-frame run's: start-up left out),
# the medians over the rounds and their ratios. On a shared machine the CPU figure is the
# steadier one (the wall clock includes waiting for a core).
# Usage: tests/bench/host_pbr_bench.sh GLCAVE_HOST [ROUNDS (5)] [FRAMES (200)] [WxH (640x480)]
set -euo pipefail
host=$1
rounds=${2:-5}
frames=${3:-200}
size=${4:-640x480}
root=$(cd "$(dirname "$0")/../.." && pwd)
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
# The models: 64x64 textures (smooth patterns), repeated 8 times across the quad, trilinear.
python3 - "$root/scripts/tests/assets" "$dir" <<'PY'
import json, math, os, sys
sys.path.insert(0, sys.argv[1])
import make_host_assets as m
n = 64
def image(f):
    return [[f(x / n, y / n) for x in range(n)] for y in range(n)]
def byte(v):
    return max(0, min(255, int(round(255 * v))))
wave = lambda x, y: 0.5 + 0.5 * math.sin(2 * math.pi * x) * math.cos(2 * math.pi * y)
base = image(lambda x, y: (byte(0.6 + 0.4 * x), byte(0.3 + 0.5 * y), byte(0.2 + 0.3 * wave(x, y))))
mr = image(lambda x, y: (0, byte(0.3 + 0.6 * wave(x, y)), byte(x)))
tilt = lambda x, y: (0.3 * math.cos(2 * math.pi * x), 0.3 * math.sin(2 * math.pi * y))
def normal(x, y):
    tx, ty = tilt(x, y)
    tz = math.sqrt(1 - tx * tx - ty * ty)
    return (byte(0.5 + 0.5 * tx), byte(0.5 + 0.5 * ty), byte(0.5 + 0.5 * tz))
ao = image(lambda x, y: (byte(0.5 + 0.5 * wave(x, y)),) * 3)
glow = image(lambda x, y: (byte(0.2 * wave(x, y)), byte(0.1 * x), 0))
tiles = [(0, 8), (8, 8), (8, 0), (0, 0)]
trilinear = [{"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497}]
factors = {"emissiveFactor": [1, 1, 1],
           "pbrMetallicRoughness": {"metallicFactor": 1, "roughnessFactor": 1}}
models = {
    "all": m.mapped(dict(factors, name="all"), tex=tiles, samplers=trilinear,
                    baseColorTexture=base, metallicRoughnessTexture=mr,
                    normalTexture=image(normal), occlusionTexture=ao, emissiveTexture=glow),
    "base": m.mapped(dict(factors, name="base", emissiveFactor=[0, 0, 0]), tex=tiles,
                     samplers=trilinear,
                     baseColorTexture=base),
}
for name, d in models.items():
    with open(os.path.join(sys.argv[2], name + ".gltf"), "w") as f:
        json.dump(d, f)
PY
median() { sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
# run VARIANT FRAMES: prints "FRAME_MEDIAN_MS CPU_SECONDS" (the process's user + system time,
# llvmpipe's rendering threads included).
run() {
  local out cpu ms
  TIMEFORMAT='%U %S'
  { time "$host" "$root/scripts/scenes/bench_pbr.js" --headless --size "$size" --frames "$2" \
      --stats --strict --set "model=$dir/$1.gltf" >"$dir/out" 2>&1; } 2>"$dir/time" ||
    { echo "host_pbr_bench: the $1 run failed:"; cat "$dir/out"; exit 1; }
  cpu=$(awk '{print $1 + $2}' "$dir/time")
  ms=$(sed -n 's/.* of \([0-9.]*\) ms (.*/\1/p' "$dir/out")
  [ -n "$ms" ] || { echo "host_pbr_bench: no stats line from the $1 run:"; cat "$dir/out"; exit 1; }
  echo "$ms $cpu"
}
short=20
for v in base all; do : >"$dir/$v.ms"; : >"$dir/$v.cpu"; done
for r in $(seq "$rounds"); do
  for v in base all; do
    read -r ms cpu_long <<<"$(run "$v" "$frames")"
    read -r _ cpu_short <<<"$(run "$v" "$short")"
    # CPU per frame without the start-up: the difference of a long and a short run.
    cpu=$(awk -v l="$cpu_long" -v s="$cpu_short" -v n=$((frames - short)) 'BEGIN {printf "%.3f", 1000 * (l - s) / n}')
    echo "$ms" >>"$dir/$v.ms"
    echo "$cpu" >>"$dir/$v.cpu"
    echo "round $r $v: frame median $ms ms (wall), $cpu ms CPU per frame"
  done
done
ratio() { awk -v a="$1" -v b="$2" 'BEGIN {printf "%.2f", a / b}'; }
b=$(median <"$dir/base.ms")
a=$(median <"$dir/all.ms")
bc=$(median <"$dir/base.cpu")
ac=$(median <"$dir/all.cpu")
echo "host_pbr_bench: $size, $frames frames x $rounds rounds (medians): base colour only $b ms wall, $bc ms CPU per frame; all five textures $a ms wall, $ac ms CPU per frame; all / base = $(ratio "$a" "$b") wall, $(ratio "$ac" "$bc") CPU"
