#!/usr/bin/env bash
# The avatar through the shim: glcave-host runs scripts/scenes/avatar_cylinder.js (a Cal3D
# cylinder of 8 bones bending through CalMixer, skinned on the GPU) under the shim with
# GLCAVE_STREAM=1 to one glcave-slave over loopback multicast, at ~1K and ~10K vertices, LBS
# and DQS. Each run is done at two lengths (F and 2F frames): the difference of the wire
# bytes over F frames is the steady per-frame figure, without frame 1's mesh upload. Checks:
# the per-frame bytes at 10K vertices are at most 1.05 x those at 1K (the stream carries bones,
# not vertices), and the slave's frames equal the master's pixel for pixel (RGB max diff 0).
# Usage: avatar_stream.sh SHIM_SO GLCAVE_SLAVE GLCAVE GLCAVE_HOST PLUGIN_DIR SCENE
# Ports 47100-47199 and groups 239.255.71.x (this area's range); GLCAVE_KEEP=1 keeps $work.
set -euo pipefail
shim=$1
slave=$2
glcave=$3
host=$4
plugins=$5
scene=$6
here=$(dirname "$0")
source "$here/lib.sh"
frames=${AVATAR_FRAMES:-20}
slot=$(($$ % 90))
group="239.255.71.$((slot + 10))"
port=$((47100 + slot))
net=(--group "$group" --port "$port" --interface 127.0.0.1)

# run NAME N EXTRA-SETTINGS...: streams N frames to one slave; writes "datagram-bytes
# raw-bytes message-bytes" to $work/NAME/bytes.
run() {
  local name=$1 n=$2
  shift 2
  mkdir -p "$work/$name/master" "$work/$name/slave"
  timeout 120 "$slave" --name front "${net[@]}" --dump "$work/$name/slave" --timeout-ms 60000 \
    >"$work/$name/slave.out" 2>"$work/$name/slave.err" &
  local sp=$!
  pids+=($sp)
  # GLCAVE_CHAIN_FRAMES=0: batches compressed on their own. Chained batches start a fresh
  # context after 1 s of master time too, so on a loaded machine the two runs of a size
  # would restart at different frames and their per-frame difference would not be the
  # skinning's bytes alone.
  GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1 \
    GLCAVE_CHAIN_FRAMES=0 \
    GLCAVE_EXPECT=front GLCAVE_WAIT_MS=30000 GLCAVE_DUMP_MASTER="$work/$name/master" \
    LD_PRELOAD="$shim" timeout 120 "$host" "$scene" --headless --frames "$n" --strict \
    --plugin-path "$plugins" "$@" >"$work/$name/master.out" 2>"$work/$name/master.err" ||
    { local rc=$?; cat "$work/$name/master.out" "$work/$name/master.err" "$work/$name/slave.out" \
        "$work/$name/slave.err" >&2
      fail "$name: glcave-host under the shim failed (exit $rc)"; }
  wait "$sp" || { local rc=$?; cat "$work/$name/slave.out" "$work/$name/slave.err" >&2
    fail "$name: the slave failed (exit $rc)"; }
  grep -q "joined within" "$work/$name/master.err" && fail "$name: the slave did not join in time"
  pids=()
  local line
  line=$(grep 'glcave: streamed' "$work/$name/master.err") || fail "$name: no stream summary"
  local raw msg
  raw=$(grep -o '[0-9]* raw bytes' "$work/$name/master.err" | head -1 | cut -d' ' -f1)
  msg=$(field "$(grep '^slave ' "$work/$name/slave.out")" message_bytes)
  echo "$(sed -n 's/.*: \([0-9]*\) bytes on the wire.*/\1/p' <<<"$line") $raw $msg" >"$work/$name/bytes"
}

declare -A per_frame
for mode in lbs dqs; do
  for size in 1k 10k; do
    if [ $size = 1k ]; then geo=(--set around=32 --set rings=31); else geo=(--set around=64 --set rings=159); fi
    run "$mode-$size-a" "$frames" --set skinning=$mode "${geo[@]}"
    run "$mode-$size-b" $((2 * frames)) --set skinning=$mode "${geo[@]}"
    read -r a araw amsg <"$work/$mode-$size-a/bytes"
    read -r b braw bmsg <"$work/$mode-$size-b/bytes"
    per_frame[$mode-$size]=$(((bmsg - amsg) / frames))
    verts=$(grep -o '[0-9]* vertices' "$work/$mode-$size-a/master.out" | head -1)
    echo "$mode $size ($verts, 8 bones), steady per frame: ${per_frame[$mode-$size]} B of NOGLP messages received (LZ4), $(((braw - araw) / frames)) B raw, $(((b - a) / frames)) B of datagrams sent (with FDP headers and control traffic); frame 1 (the mesh upload) $((amsg - ${per_frame[$mode-$size]} * (frames - 1))) B"
    # Pixel-equal replay of the longer run. The shim closes one more frame at exit (the
    # plugin's glDelete* calls at shutdown): the slave replays it, the master dumps only at
    # swaps, so the slave's frames past the master's last are dropped before comparing.
    m=$(ls "$work/$mode-$size-b/master" | grep -c '^frame_.*\.png$' || true)
    [ "$m" -eq $((2 * frames)) ] || fail "$mode $size: the master dumped $m of $((2 * frames)) frames"
    for f in "$work/$mode-$size-b/slave"/frame_*.png; do
      k=$(basename "$f" .png)
      k=$((10#${k#frame_}))
      [ "$k" -gt "$m" ] && rm "$f"
    done
    n=$(ls "$work/$mode-$size-b/slave" | grep -c '^frame_.*\.png$' || true)
    [ "$n" -eq "$m" ] || fail "$mode $size: the slave replayed $n of $m frames"
    "$glcave" compare "$work/$mode-$size-b/master" "$work/$mode-$size-b/slave" --max-diff 0 \
      --ignore-alpha >"$work/$mode-$size.compare" ||
      { cat "$work/$mode-$size.compare"; fail "$mode $size: the slave's frames differ from the master's"; }
    echo "  slave vs master: $(tail -1 "$work/$mode-$size.compare")"
  done
  ratio=$(awk -v a="${per_frame[$mode-1k]}" -v b="${per_frame[$mode-10k]}" 'BEGIN { printf "%.3f", b / a }')
  echo "$mode: 10K / 1K per-frame bytes = $ratio"
  awk -v r="$ratio" 'BEGIN { exit !(r <= 1.05) }' || fail "$mode: per-frame bytes grow with the vertex count ($ratio > 1.05)"
done
echo "avatar stream: per-frame bytes independent of the vertex count (LBS ${per_frame[lbs-1k]}/${per_frame[lbs-10k]} B, DQS ${per_frame[dqs-1k]}/${per_frame[dqs-10k]} B at 1K/10K); slave frames equal to the master's"
