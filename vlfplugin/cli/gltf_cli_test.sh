#!/usr/bin/env bash
# glTF input and textured emitters through the vlf command (docs/vlf.md "glTF input"): the
# Cornell box converted to .glb by obj_to_gltf.py bakes, its .vlf has the OBJ bake's size and
# figures, a textured-emitter .gltf bakes and renders (GPU-free: --cpu) and the path tracer reads
# it; each bad glTF gives one line on stderr and a non-zero exit.
# usage: gltf_cli_test.sh VLF_BINARY SCENES_DIR OBJ_TO_GLTF
set -u
VLF=$1
SCENES=$2
CONVERT=$3
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
SMALL=(--directions 4 --resolution 48 --iterations 6 --threads 2)
OBJ="$SCENES/vlf_cornell_box.obj"

python3 "$CONVERT" "$OBJ" "$T/cb.glb" || fail "convert to .glb"
"$VLF" bake "$OBJ" "${SMALL[@]}" -o "$T/obj.vlf" > "$T/obj.txt" 2>&1 || fail "bake obj"
"$VLF" bake "$T/cb.glb" "${SMALL[@]}" -o "$T/glb.vlf" > "$T/glb.txt" 2>&1 \
  || fail "bake glb: $(cat "$T/glb.txt")"
# Same crossings, texels and emitted/absorbed power as the OBJ's bake.
for pat in "rasterised" "emitted" "texels"; do
  [ "$(grep "$pat" "$T/obj.txt" | sed 's/in [0-9.]* s//')" = "$(grep "$pat" "$T/glb.txt" | sed 's/in [0-9.]* s//')" ] \
    || fail "'$pat' differs: $(grep "$pat" "$T/obj.txt") / $(grep "$pat" "$T/glb.txt")"
done
"$VLF" info "$T/glb.vlf" > "$T/info.txt" 2>&1 || fail "info: $(cat "$T/info.txt")"

python3 "$CONVERT" "$OBJ" "$T/split.gltf" --light-texture split || fail "convert split"
"$VLF" bake "$T/split.gltf" "${SMALL[@]}" -o "$T/split.vlf" > "$T/split.txt" 2>&1 \
  || fail "bake split: $(cat "$T/split.txt")"
"$VLF" render "$T/split.vlf" --cpu --size 32x32 -o "$T/split" > /dev/null 2>&1 || fail "render split"
[ -s "$T/split.pfm" ] || fail "no split.pfm"
"$VLF" info "$T/split.vlf" > "$T/sinfo.txt" 2>&1 || fail "info split"
grep -q "emission: per texel (textured emitters)" "$T/sinfo.txt" || fail "info: no emission line"
grep -q "emission: per texel" "$T/info.txt" && fail "info: emission line for an untextured bake"
"$VLF" reference "$T/split.gltf" --spp 2 --size 16x16 --threads 2 -o "$T/ref" > "$T/ref.txt" 2>&1 \
  || fail "reference split: $(cat "$T/ref.txt")"

# A base-colour texture on the floor: per-texel albedo in the .vlf (vlf info says so), renders.
python3 "$CONVERT" "$OBJ" "$T/checker.gltf" --albedo-texture floor=checker:4 || fail "convert checker"
"$VLF" bake "$T/checker.gltf" "${SMALL[@]}" -o "$T/checker.vlf" > "$T/checker.txt" 2>&1 \
  || fail "bake checker: $(cat "$T/checker.txt")"
"$VLF" info "$T/checker.vlf" > "$T/cinfo.txt" 2>&1 || fail "info checker"
grep -q "albedo: per texel (albedo textures)" "$T/cinfo.txt" || fail "info: no albedo line"
grep -q "albedo: per texel" "$T/info.txt" && fail "info: albedo line for an untextured bake"
"$VLF" render "$T/checker.vlf" --cpu --size 32x32 -o "$T/checker" > /dev/null 2>&1 \
  || fail "render checker"
[ -s "$T/checker.pfm" ] || fail "no checker.pfm"

IRR=(--resolution 3,3,3 --points 50 --reference-points 1 --reference-directions 64 --gather 4 --threads 2)
"$VLF" irradiance "$T/split.vlf" "$T/split.gltf" "${IRR[@]}" > "$T/irr.txt" 2> "$T/irr.err" \
  || fail "irradiance with the glTF scene: $(cat "$T/irr.err")"
grep -q "vs the path tracer at 1 points" "$T/irr.txt" || fail "irradiance: $(cat "$T/irr.txt")"
"$VLF" irradiance "$T/split.vlf" "${IRR[@]}" > /dev/null 2> "$T/irr.err" || fail "irradiance"
grep -q "path tracer sees them uniform" "$T/irr.err" || fail "no textured-emitter warning"

expect_one_line() {  # WHAT PATTERN COMMAND...
  local what=$1 pattern=$2
  shift 2
  "$@" > /dev/null 2> "$T/err.txt"
  local rc=$?
  [ $rc -ne 0 ] && [ $rc -lt 128 ] || fail "$what: exit status $rc"
  [ "$(wc -l < "$T/err.txt")" -eq 1 ] || fail "$what: not one line: $(cat "$T/err.txt")"
  grep -q -- "$pattern" "$T/err.txt" || fail "$what: '$(cat "$T/err.txt")' lacks '$pattern'"
}
B=("$VLF" bake)
head -c 3000 "$T/cb.glb" > "$T/cut.glb"
expect_one_line "truncated .glb" "cut.glb" "${B[@]}" "$T/cut.glb" -o "$T/x.vlf"
head -c 2000 "$T/split.gltf" > "$T/cut.gltf"
expect_one_line "truncated .gltf" "cut.gltf" "${B[@]}" "$T/cut.gltf" -o "$T/x.vlf"
python3 "$CONVERT" "$OBJ" "$T/nobin.gltf" && rm "$T/nobin.bin"
expect_one_line "missing buffer" "nobin.bin" "${B[@]}" "$T/nobin.gltf" -o "$T/x.vlf"
python3 "$CONVERT" "$OBJ" "$T/noimg.gltf" --light-texture split && rm "$T/noimg_light.png"
expect_one_line "missing emissive image" "noimg_light.png' cannot be read" "${B[@]}" "$T/noimg.gltf" -o "$T/x.vlf"
python3 "$CONVERT" "$OBJ" "$T/noalb.gltf" --albedo-texture floor=split && rm "$T/noalb_albedo.png"
expect_one_line "missing base-colour image" "baseColorTexture: texture image 'noalb_albedo.png' cannot be read" "${B[@]}" "$T/noalb.gltf" -o "$T/x.vlf"
python3 "$CONVERT" "$OBJ" "$T/points.glb" --mode 0
expect_one_line "points primitive" "only triangle primitives" "${B[@]}" "$T/points.glb" -o "$T/x.vlf"
expect_one_line "missing .glb" "absent.glb" "${B[@]}" "$T/absent.glb" -o "$T/x.vlf"
expect_one_line "reference, bad glb" "cut.glb" "$VLF" reference "$T/cut.glb" -o "$T/r"
echo "gltf_cli_test: all passed"
