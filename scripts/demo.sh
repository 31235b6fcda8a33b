#!/usr/bin/env bash
# The glcave demo: a local 4-wall CAVE (front, left, right, floor) on loopback multicast.
#
# Today (the protocol milestone) the master streams synthetic GL command frames — the shape
# of a real program's stream: thousands of small calls per frame, animated mesh and texture
# uploads — compressed with NOGLP over FDP to four wall processes, which decode every frame
# and swap together through the swap barrier. It prints frame, bandwidth and sync figures
# and writes the per-node swap logs and summaries under out/. When the netdriver and the
# replaying slave land (issues 3 and 4), the same command runs a real GL scene and writes
# the walls' images and the unfolded CAVE picture there too.
#
# Usage: scripts/demo.sh [--frames N] [--codec none|lz4|zlib:N|zstd:N] [--fps F]
set -euo pipefail
cd "$(dirname "$0")/.."

frames=600
codec=lz4
fps=0
while [ $# -gt 0 ]; do
  case "$1" in
    --frames) frames=$2; shift 2 ;;
    --codec) codec=$2; shift 2 ;;
    --fps) fps=$2; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) echo "demo.sh: unknown option '$1' (try --help)" >&2; exit 2 ;;
  esac
done

scripts/setup.sh --no-asan --no-fuzz

tool=build/tools/glcave-stream
out=out
rm -rf "$out"
mkdir -p "$out"
walls=(front left right floor)
net=(--group 239.255.60.1 --port 44600 --interface 127.0.0.1)
pids=()
trap 'for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done' EXIT

echo "glcave demo: master + ${#walls[*]} walls on loopback multicast ${net[1]}:${net[3]}, $frames frames, codec $codec"
for w in "${walls[@]}"; do
  timeout 300 "$tool" wall "${net[@]}" --name "$w" --nodes master,front,left,right,floor \
    --swap-log "$out/swap-$w.log" >"$out/$w.txt" 2>"$out/$w.log" &
  pids+=($!)
done
timeout 300 "$tool" master "${net[@]}" --walls front,left,right,floor --frames "$frames" \
  --codec "$codec" --fps "$fps" --swap-log "$out/swap-master.log" >"$out/master.txt" 2>"$out/master.log"
for p in "${pids[@]}"; do wait "$p"; done
pids=()
"$tool" spread "$out"/swap-*.log >"$out/sync.txt"

kv() { tr ' ' '\n' <"$1" | sed -n "s/^$2=//p" | head -1; }
m=$out/master.txt
echo
echo "frames:     $(kv $m frames) in $(kv $m seconds) s = $(kv $m fps) frames/s, $(kv $m commands) GL commands"
echo "bandwidth:  $(kv $m raw_MB) MB of commands -> $(kv $m compressed_MB) MB with $(kv $m codec) (ratio $(kv $m ratio));"
echo "            $(kv $m wire_MB) MB on the wire, $(kv $m wire_MBps) MB/s, one multicast copy for all walls; $(kv $m retransmits) repairs"
for w in "${walls[@]}"; do
  echo "wall $(printf '%-6s' "$w") $(kv "$out/$w.txt" frames) frames decoded, $(kv "$out/$w.txt" decode_errors) errors, $(kv "$out/$w.txt" MBps) MB/s in"
done
s=$out/sync.txt
echo "sync:       swap-time spread across the 5 nodes: median $(kv $s median_ms) ms, p99 $(kv $s p99_ms) ms, max $(kv $s max_ms) ms"
echo "            barrier wait at the master: median $(kv $m barrier_wait_ms_p50) ms, p99 $(kv $m barrier_wait_ms_p99) ms"
echo
echo "written: $out/ (per-node summaries *.txt, logs *.log, swap times swap-*.log, sync.txt)"
