#!/usr/bin/env bash
# vlf command line, end to end on small settings (seconds): bake, info, render on the GPU
# (headless EGL) and the CPU, compare, reference; and every bad input gives one line, no crash.
# usage: vlf_cli_test.sh VLF_BINARY SCENES_DIR
set -u
VLF=$1
SCENES=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$VLF" bake "$SCENES/vlf_cornell_box.obj" --directions 4 --resolution 48 --iterations 6 \
  -o "$T/cb.vlf" > "$T/bake.txt" 2> "$T/bake.err" || fail "bake: $(cat "$T/bake.err")"
grep -q "element-iterations/s" "$T/bake.txt" || fail "bake prints no throughput"
grep -q "dropped 4 duplicate" "$T/bake.err" || fail "bake does not warn about duplicate faces"
"$VLF" info "$T/cb.vlf" > "$T/info.txt" || fail "info"
grep -q "on the GPU:" "$T/info.txt" || fail "info prints no GPU memory"
grep -q "radiance tiles: 0 triangle sides" "$T/info.txt" || fail "diffuse scene has tiles"
"$VLF" render "$T/cb.vlf" --size 64x64 -o "$T/gpu" > /dev/null || fail "GPU render"
"$VLF" render "$T/cb.vlf" --size 64x64 --cpu -o "$T/cpu" > /dev/null || fail "CPU render"
[ -s "$T/gpu.pfm" ] && [ -s "$T/gpu.png" ] || fail "render wrote no PFM/PNG"
"$VLF" compare "$T/gpu.pfm" "$T/cpu.pfm" > "$T/cmp.txt" || fail "compare"
rmse=$(sed -n 's/compare: RMSE \([^,]*\),.*/\1/p' "$T/cmp.txt")
awk -v r="$rmse" 'BEGIN { exit !(r < 0.01) }' || fail "GPU vs CPU RMSE $rmse"
"$VLF" reference "$SCENES/vlf_cornell_box.obj" --size 16x16 --spp 4 -o "$T/ref" > "$T/ref.txt" 2>/dev/null \
  || fail "reference"
grep -q "RMS standard error" "$T/ref.txt" || fail "reference prints no noise level"
[ -s "$T/ref.stderr.pfm" ] || fail "reference wrote no standard-error image"

# Bad input: exit status non-zero, exactly one line on stderr, naming the problem.
expect_one_line() {  # WHAT PATTERN COMMAND...
  local what=$1 pattern=$2
  shift 2
  "$@" > /dev/null 2> "$T/err.txt"
  local rc=$?
  [ $rc -ne 0 ] && [ $rc -lt 128 ] || fail "$what: exit status $rc"
  [ "$(wc -l < "$T/err.txt")" -eq 1 ] || fail "$what: not one line: $(cat "$T/err.txt")"
  grep -q -- "$pattern" "$T/err.txt" || fail "$what: '$(cat "$T/err.txt")' lacks '$pattern'"
}
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' > "$T/dark.obj"
expect_one_line "scene without emitters" "no emitters" "$VLF" bake "$T/dark.obj" -o "$T/x.vlf"
expect_one_line "missing scene" "dark2.obj" "$VLF" bake "$T/dark2.obj" -o "$T/x.vlf"
head -c 100 "$T/cb.vlf" > "$T/short.vlf"
expect_one_line "truncated .vlf" "truncated" "$VLF" render "$T/short.vlf" -o "$T/x"
cp "$T/cb.vlf" "$T/flip.vlf"
old=$(od -An -tx1 -j200 -N1 "$T/flip.vlf")
printf "\\x$([ "$old" = " 55" ] && echo aa || echo 55)" | dd of="$T/flip.vlf" bs=1 seek=200 conv=notrunc 2>/dev/null
cmp -s "$T/cb.vlf" "$T/flip.vlf" && fail "byte flip did not change the file"
expect_one_line "corrupt .vlf" "corrupt" "$VLF" render "$T/flip.vlf" -o "$T/x"
expect_one_line "not a .vlf" "not a .vlf" "$VLF" info "$SCENES/vlf_cornell_box.obj"
expect_one_line "bad --size" "--size" "$VLF" render "$T/cb.vlf" --size 0x5 -o "$T/x"
expect_one_line "bad --eye" "--eye" "$VLF" render "$T/cb.vlf" --eye 1,2 -o "$T/x"
expect_one_line "eye on target" "coincide" "$VLF" render "$T/cb.vlf" --eye 0,1,0 -o "$T/x"
expect_one_line "up along view" "parallel" "$VLF" render "$T/cb.vlf" --up 0,0,1 -o "$T/x"
expect_one_line "bad --directions" "--directions" "$VLF" bake "$SCENES/vlf_cornell_box.obj" --directions 0 -o "$T/x.vlf"
expect_one_line "compare sizes" "sizes differ" "$VLF" compare "$T/gpu.pfm" "$T/ref.pfm"
expect_one_line "bad PFM" "PFM" "$VLF" compare "$T/cb.vlf" "$T/ref.pfm"
echo "vlf_cli_test: all passed"
