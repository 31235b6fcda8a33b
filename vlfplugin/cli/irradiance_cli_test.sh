#!/usr/bin/env bash
# vlf irradiance end to end on small settings (seconds): build, print the figures, write, load
# back; and every bad argument or bad .irv file gives one line, no crash (docs/vlf.md).
# usage: irradiance_cli_test.sh VLF_BINARY SCENES_DIR
set -u
VLF=$1
SCENES=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$VLF" bake "$SCENES/vlf_cornell_box.obj" --directions 4 --resolution 48 --iterations 6 \
  -o "$T/cb.vlf" > /dev/null 2>&1 || fail "bake"
SMALL=(--points 200 --reference-points 2 --reference-directions 256 --gather 8 --threads 2)
"$VLF" irradiance "$T/cb.vlf" "$SCENES/vlf_cornell_box.obj" --resolution 5,4,6 "${SMALL[@]}" \
  -o "$T/cb.irv" > "$T/irr.txt" 2> "$T/irr.err" || fail "irradiance: $(cat "$T/irr.err")"
grep -q "built 5x4x6 voxels (120," "$T/irr.txt" || fail "no build line: $(cat "$T/irr.txt")"
grep -q "memory 16320 bytes" "$T/irr.txt" || fail "memory is not 120 x 34 x 4 bytes"
grep -q "vs the VLF's own gather at 200 points: mean" "$T/irr.txt" || fail "no gather error"
grep -q "vs the path tracer at 2 points: mean" "$T/irr.txt" || fail "no reference error"
[ "$(stat -c %s "$T/cb.irv")" -eq $((88 + 16320 + 4)) ] || fail ".irv size"
"$VLF" irradiance "$T/cb.vlf" --load "$T/cb.irv" "${SMALL[@]}" > "$T/load.txt" 2>&1 \
  || fail "load: $(cat "$T/load.txt")"
grep -q "loaded .*5x4x6 voxels" "$T/load.txt" || fail "no load line"
# The loaded volume gives the same figures as the one built.
[ "$(grep "own gather" "$T/irr.txt")" = "$(grep "own gather" "$T/load.txt")" ] \
  || fail "loaded volume's errors differ from the built one's"
"$VLF" irradiance "$T/cb.vlf" --load "$T/cb.irv" --wall-test --visibility "${SMALL[@]}" \
  > "$T/wall.txt" 2>&1 || fail "--wall-test --visibility: $(cat "$T/wall.txt")"
grep -q "own gather at 200 points: mean" "$T/wall.txt" || fail "no figures with the leak tests"
"$VLF" irradiance "$T/cb.vlf" --voxel 0.5 "${SMALL[@]}" > "$T/vox.txt" 2>&1 || fail "--voxel"
grep -q "built 5x4x5 voxels" "$T/vox.txt" || fail "--voxel 0.5: $(grep built "$T/vox.txt")"
"$VLF" irradiance "$T/cb.vlf" --sweep 2,3 "${SMALL[@]}" > "$T/sweep.txt" 2>&1 || fail "--sweep"
grep -q "^| 3^3 | 27 |" "$T/sweep.txt" || fail "sweep table: $(cat "$T/sweep.txt")"

expect_one_line() {  # WHAT PATTERN COMMAND...
  local what=$1 pattern=$2
  shift 2
  "$@" > /dev/null 2> "$T/err.txt"
  local rc=$?
  [ $rc -ne 0 ] && [ $rc -lt 128 ] || fail "$what: exit status $rc"
  [ "$(wc -l < "$T/err.txt")" -eq 1 ] || fail "$what: not one line: $(cat "$T/err.txt")"
  grep -q -- "$pattern" "$T/err.txt" || fail "$what: '$(cat "$T/err.txt")' lacks '$pattern'"
}
I=("$VLF" irradiance)
expect_one_line "no file" "takes FILE.vlf" "${I[@]}"
expect_one_line "missing .vlf" "nothere.vlf" "${I[@]}" "$T/nothere.vlf"
expect_one_line "zero resolution" "--resolution" "${I[@]}" "$T/cb.vlf" --resolution 0,4,4
expect_one_line "two numbers" "--resolution" "${I[@]}" "$T/cb.vlf" --resolution 4,4
expect_one_line "fractional" "--resolution" "${I[@]}" "$T/cb.vlf" --resolution 4,4.5,4
expect_one_line "both sizes" "choose one" "${I[@]}" "$T/cb.vlf" --resolution 4,4,4 --voxel 0.2
expect_one_line "bad voxel" "--voxel" "${I[@]}" "$T/cb.vlf" --voxel 0
expect_one_line "bad window" "--window" "${I[@]}" "$T/cb.vlf" --window box
expect_one_line "bad sweep" "--sweep" "${I[@]}" "$T/cb.vlf" --sweep 4,x
expect_one_line "sweep and -o" "no --load or -o" "${I[@]}" "$T/cb.vlf" --sweep 4 -o "$T/x.irv"
expect_one_line "load and resolution" "--load reads" "${I[@]}" "$T/cb.vlf" --load "$T/cb.irv" --resolution 2,2,2
expect_one_line "unknown option" "unknown option --res" "${I[@]}" "$T/cb.vlf" --res 4
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl light\nf 1 2 3\n' > "$T/other.obj"
printf 'newmtl light\nKe 1 1 1\n' > "$T/other.mtl"
printf 'mtllib other.mtl\n' | cat - "$T/other.obj" > "$T/o2.obj" && mv "$T/o2.obj" "$T/other.obj"
expect_one_line "other scene" "not the scene that was baked" "${I[@]}" "$T/cb.vlf" "$T/other.obj"
# Bad volume files: each one line naming the file and the problem.
head -c 60 "$T/cb.irv" > "$T/short.irv"
expect_one_line "truncated header" "short.irv: truncated" "${I[@]}" "$T/cb.vlf" --load "$T/short.irv"
head -c 5000 "$T/cb.irv" > "$T/cut.irv"
expect_one_line "truncated payload" "cut.irv: truncated" "${I[@]}" "$T/cb.vlf" --load "$T/cut.irv"
cp "$T/cb.irv" "$T/flip.irv"
printf '\x55' | dd of="$T/flip.irv" bs=1 seek=1000 conv=notrunc 2>/dev/null
cmp -s "$T/cb.irv" "$T/flip.irv" && printf '\xaa' | dd of="$T/flip.irv" bs=1 seek=1000 conv=notrunc 2>/dev/null
expect_one_line "corrupt" "flip.irv: checksum mismatch" "${I[@]}" "$T/cb.vlf" --load "$T/flip.irv"
cp "$T/cb.irv" "$T/ver.irv"
printf '\x09' | dd of="$T/ver.irv" bs=1 seek=8 conv=notrunc 2>/dev/null
expect_one_line "wrong version" "ver.irv: irradiance volume version 9" "${I[@]}" "$T/cb.vlf" --load "$T/ver.irv"
expect_one_line "a .vlf as volume" "not an irradiance volume" "${I[@]}" "$T/cb.vlf" --load "$T/cb.vlf"
echo "irradiance_cli_test: all passed"
