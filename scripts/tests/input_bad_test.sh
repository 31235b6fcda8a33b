#!/usr/bin/env bash
# Bad input to glcave-host's input, lights and textures (base colour and PBR) (js.host_input_bad): each case one clear
# line naming the file (and line) with the expected exit code; never a crash.
# Usage: input_bad_test.sh GLCAVE_HOST
set -uo pipefail
host=$1
here=$(cd "$(dirname "$0")" && pwd)
assets=$here/assets
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
status=0

expect() {  # name, want-rc, want-substring, args...
  local name=$1 want_rc=$2 want=$3
  shift 3
  local out rc
  out=$(timeout 30 "$host" "$@" --headless 2>&1)
  rc=$?
  if [ $rc -ne "$want_rc" ] || [[ "$out" != *"$want"* ]] || [ $rc -gt 2 ]; then
    echo "FAIL $name: rc=$rc (want $want_rc), output:"; echo "$out" | sed 's/^/  /'
    status=1
  else
    echo "ok $name: $(grep -m1 -F -- "$want" <<<"$out")"
  fi
}

printf 'function OnFrame() {}\n' >"$dir/empty.js"
printf '{"t": 0, "type": "keydown", "key": "A"}\n{"t": 0.1, "type": "keydown" "key": "B"}\n' >"$dir/syntax.jsonl"
expect events-json 2 "--events $dir/syntax.jsonl:2: not a JSON object" "$dir/empty.js" --frames 1 --events "$dir/syntax.jsonl"
printf '{"t": 0, "type": "keydown", "key": "Hyper"}\n' >"$dir/key.jsonl"
expect events-key 2 "key.jsonl:1: 'Hyper' is not a key name" "$dir/empty.js" --frames 1 --events "$dir/key.jsonl"
printf '{"t": 0.5, "type": "keyup", "key": "A"}\n{"t": 0.2, "type": "keyup", "key": "A"}\n' >"$dir/order.jsonl"
expect events-order 2 "order.jsonl:2: \"t\" goes back in time" "$dir/empty.js" --frames 1 --events "$dir/order.jsonl"
printf '{"t": 0, "type": "touch"}\n' >"$dir/type.jsonl"
expect events-type 2 "type.jsonl:1: unknown event type 'touch'" "$dir/empty.js" --frames 1 --events "$dir/type.jsonl"
expect events-missing 2 "nothere.jsonl: cannot open the events file" "$dir/empty.js" --frames 1 --events "$dir/nothere.jsonl"

expect tracker-name 2 "--tracker nose=circle: 'nose' is not head, left or right" "$dir/empty.js" --frames 1 --tracker nose=circle
expect tracker-log 2 "--tracker log:$dir/none.csv: $dir/none.csv" "$dir/empty.js" --frames 1 --tracker "log:$dir/none.csv"
printf 't,x,y,z,qx,qy,qz,qw\n0,1,2\n' >"$dir/short.csv"
expect tracker-log-line 2 "short.csv:2" "$dir/empty.js" --frames 1 --tracker "log:$dir/short.csv"
expect tracker-twice 2 "'head' is tracked twice" "$dir/empty.js" --frames 1 --tracker circle --tracker head=fixed:0,1,0

printf 'function OnInit() { LoadGltf("%s"); }\n' "$assets/bad_light.gltf" >"$dir/light.js"
expect gltf-light-type 1 "bad_light.gltf: light 0 ('bulb'): unknown type 'area' (expected directional, point or spot)" "$dir/light.js" --frames 1 --strict
printf 'function OnInit() { CreateNode("l").setLight({type: "area"}); }\n' >"$dir/jslight.js"
expect js-light-type 1 "jslight.js:1: TypeError: Node.setLight: unknown light type 'area'" "$dir/jslight.js" --frames 1 --strict
printf 'function OnInit() { LoadGltf("%s"); }\n' "$assets/missing_texture.gltf" >"$dir/notex.js"
expect texture-missing 1 "missing_texture.gltf: image 0 (no_such_texture.png): the file cannot be read" "$dir/notex.js" --frames 1 --strict
printf 'function OnInit() { LoadGltf("%s"); }\n' "$assets/corrupt_texture.gltf" >"$dir/badtex.js"
expect texture-corrupt 1 "corrupt_texture.gltf: image 0 (embedded): cannot decode it" "$dir/badtex.js" --frames 1 --strict
# PBR textures: a texture index past the file's textures; a normal map without texture coordinates.
printf 'function OnInit() { LoadGltf("%s"); }\n' "$assets/bad_texture_index.gltf" >"$dir/texindex.js"
expect texture-index 1 "bad_texture_index.gltf: material 0 ('bad_index'): normalTexture names texture 7, but the file has 1 texture" "$dir/texindex.js" --frames 1 --strict
printf 'function OnInit() { LoadGltf("%s"); }\n' "$assets/bad_normal_uv.gltf" >"$dir/normaluv.js"
expect normal-no-uv 1 "bad_normal_uv.gltf: material 0 ('no_uv'): normalTexture reads TEXCOORD_0, but mesh 0 primitive 0 has no TEXCOORD_0" "$dir/normaluv.js" --frames 1 --strict
printf 'function OnInit() { LoadGltf("%s"); }\n' "$assets/bad_three_uv_sets.gltf" >"$dir/threeuv.js"
expect three-uv-sets 1 "bad_three_uv_sets.gltf: material 0 ('three_sets'): its textures use three texture-coordinate sets (TEXCOORD_0, _1, _2); the host reads two per primitive" "$dir/threeuv.js" --frames 1 --strict
# Not strict: the error is reported and the scene runs on.
expect texture-corrupt-goes-on 0 "3 frames, 0 asserts passed, 0 failed, 1 script errors" "$dir/badtex.js" --frames 3
exit $status
