#!/usr/bin/env bash
# Chained batches in recordings (docs/noglp.md "Chained batches"): glxgears recorded for 60
# frames with GLCAVE_CHAIN_FRAMES=0 (every batch on its own, the format from before chaining),
# with the default (chained, a fresh context every 60 frames) and with GLCAVE_CHAIN_FRAMES=7;
# each file replays to the master's own frames (GLCAVE_DUMP_MASTER; RGB max difference 0), the
# chained files are smaller and carry chained batches (the codec byte's bit 7), the unchained
# one none. A bad value is refused with one line and the default used.
# Usage: chain_frames.sh GLCAVE GLCAVE_COMPARE
set -euo pipefail
glcave=$1
compare=$2
here=$(dirname "$0")
source "$here/lib.sh"
command -v glxgears >/dev/null || skip "glxgears (mesa-utils) is not installed"
start_xvfb
frames=60

# batches FILE: "chained_batches unchained_batches" of a .glcs file (16-byte header, then
# u32 length + NOGLP message; a CmdBatch's codec byte at message offset 20).
batches() {
  python3 -c '
import struct, sys
d = open(sys.argv[1], "rb").read(); p = 16; c = u = 0
while p + 4 <= len(d):
    k, = struct.unpack_from("<I", d, p); m = d[p + 4:p + 4 + k]; p += 4 + k
    if len(m) > 20 and m[5] == 3:
        if m[20] & 0x80: c += 1
        else: u += 1
print(c, u)' "$1"
}

record() { # NAME CHAIN_FRAMES (empty: unset)
  local env=()
  [ -n "$2" ] && env=(GLCAVE_CHAIN_FRAMES="$2")
  mkdir -p "$work/$1.master"
  env "${env[@]}" GLCAVE_DUMP_MASTER="$work/$1.master" timeout 120 "$glcave" record -o "$work/$1.glcs" --frames "$frames" -- glxgears \
    >"$work/$1.out" 2>"$work/$1.err" || { cat "$work/$1.err" >&2; fail "glcave record ($1) failed"; }
  mkdir -p "$work/$1"
  timeout 120 "$glcave" replay "$work/$1.glcs" --dump "$work/$1" >"$work/$1.replay" 2>&1 ||
    { cat "$work/$1.replay" >&2; fail "glcave replay of $1 failed"; }
  local n
  n=$(ls "$work/$1" | grep -c '^frame_.*\.png$' || true)
  [ "$n" -eq "$frames" ] || fail "$1: the replay dumped $n of $frames frames"
  "$compare" "$work/$1.master" "$work/$1" --max-diff 0 --ignore-alpha >"$work/$1.compare" ||
    { cat "$work/$1.compare"; fail "$1: the replayed frames differ from the master's"; }
  echo "$1: $(stat -c %s "$work/$1.glcs") bytes, chained/unchained batches: $(batches "$work/$1.glcs")"
}

record unchained 0
record chained ""
record chained7 7
record bad "12x"

read -r c u <<<"$(batches "$work/unchained.glcs")"
[ "$c" -eq 0 ] && [ "$u" -gt 0 ] || fail "GLCAVE_CHAIN_FRAMES=0 wrote $c chained batches"
for f in chained chained7 bad; do
  read -r c u <<<"$(batches "$work/$f.glcs")"
  [ "$c" -gt 0 ] && [ "$u" -eq 0 ] || fail "$f: $c chained and $u unchained batches"
  [ "$(stat -c %s "$work/$f.glcs")" -lt "$(stat -c %s "$work/unchained.glcs")" ] ||
    fail "$f is not smaller than the unchained recording"
done
grep -qx "glcave: GLCAVE_CHAIN_FRAMES=12x: not a number 0..1000000; using 60" "$work/bad.err" ||
  { cat "$work/bad.err" >&2; fail "no one-line error for GLCAVE_CHAIN_FRAMES=12x"; }
[ "$(grep -c 'GLCAVE_CHAIN_FRAMES' "$work/bad.err")" -eq 1 ] || fail "the error is not said once"
echo "chain_frames: unchained and chained (60, 7, the default after a bad value) recordings replay to the master's $frames frames"
