#!/usr/bin/env bash
# The shim's benchmark (issue 3; docs/performance.md "GL shim"). Never a CTest test.
#
#   tests/bench/shim_bench.sh BUILD_DIR [REPS] [SCENES...]
#
# For each glmark2 scene at 320x240 (default: build texture shading buffer terrain):
#  1. frame time, interleaved A,B,C,A,B,C,... REPS times (default 5), glmark2's own
#     FrameTime of a DURATION-second run (SHIM_BENCH_DURATION, default 2):
#       A  glmark2 alone
#       B  glmark2 under the shim streaming (GLCAVE_CODEC lz4) to 4 local headless
#          glcave-slave processes (s1..s4, GLCAVE_EXPECT=s1,s2,s3,s4)
#       C  glmark2 under `apitrace trace` (trace to a temp file)
#       D  as B with GLCAVE_CHEAP=1 (the cheap master: draws streamed, not run)
#       R  glmark2 under the shim recording to a temp file (GLCAVE_RECORD, lz4): the shim's own
#          cost without slaves competing for the cores (apitrace's situation)
#  2. bytes per frame over the first FRAMES frames (SHIM_BENCH_FRAMES, default 100; setup
#     included, both sides): the shim's wire bytes (its summary line) for each codec in
#     SHIM_BENCH_CODECS (default "none lz4 zlib:6 zstd:3"), streaming to the 4 slaves with
#     GLCAVE_MAX_FRAMES=FRAMES, against apitrace's trace of run C trimmed to the same frames
#     (`apitrace trim --frames=0-(FRAMES-1)`; file size and uncompressed size per frame).
#  3. the encoder (build/tests/bench/bench_encoder) under the shim (GLCAVE_STREAM=1,
#     GLCAVE_CODEC=none, no slave) and alone; memcpy in the same process.
# Prints medians and ratios. Needs DISPLAY (or starts Xvfb on SHIM_BENCH_DISPLAY, default
# :65), glmark2, apitrace. Network: SHIM_BENCH_GROUP (239.255.75.10), SHIM_BENCH_PORT (47510).
#  4. (part "steady", not in the default) after setup: each codec's NOGLP bytes per frame over
#     frames 3..FRAMES of a recording (GLCAVE_RECORD, no FDP headers), against apitrace's
#     trace of frames 2..FRAMES-1 (`apitrace trim --frames=2-(FRAMES-1)`, 0-based) per frame.
# SHIM_BENCH_PARTS (default "time bytes encoder"): the parts to run; "bytes" without "time"
# traces each scene with apitrace once for its figures. SHIM_BENCH_BEFORE=OTHER.so: parts 2
# and 3 also run with that shim (e.g. main's build), side by side in the same run: each bytes
# run of OTHER.so right before the same run of BUILD_DIR's; the encoder alternates
# OTHER, BUILD, OTHER, BUILD, ... SHIM_BENCH_ENCODER_ROUNDS times (default 3), with
# SHIM_BENCH_ENCODER_ENV added (e.g. "GLCAVE_JOURNAL=0"). SHIM_BENCH_VARIANTS="ENV ENV ...":
# part 2 also runs BUILD_DIR's shim with each ENV (e.g. GLCAVE_FILTERS=0 to leave the image
# pre-filters out, GLCAVE_SMALL_FRAMES=0 for the three-message frames; docs/noglp.md), right
# after the same run without, and prints a table per variant. With SHIM_BENCH_BEFORE, part 1
# also runs M: as B with that shim, right before each B, and prints M, M/A and B/M.
# SHIM_BENCH_TIME_CODEC: the codec of B, D and M (default lz4).
set -euo pipefail
build=${1:?usage: shim_bench.sh BUILD_DIR [REPS] [SCENES...]}
build=$(cd "$build" && pwd)
reps=${2:-5}
shift $(($# >= 2 ? 2 : 1))
scenes=("$@")
[ ${#scenes[@]} -gt 0 ] || scenes=(build texture shading buffer terrain)
dur=${SHIM_BENCH_DURATION:-2}
frames=${SHIM_BENCH_FRAMES:-100}
codecs=(${SHIM_BENCH_CODECS:-none lz4 zlib:6 zstd:3})
parts=" ${SHIM_BENCH_PARTS:-time bytes encoder} "
before=${SHIM_BENCH_BEFORE:-}
enc_rounds=${SHIM_BENCH_ENCODER_ROUNDS:-3}
enc_env=(${SHIM_BENCH_ENCODER_ENV:-})
variants=(${SHIM_BENCH_VARIANTS:-})
group=${SHIM_BENCH_GROUP:-239.255.75.10}
port=${SHIM_BENCH_PORT:-47510}
size=320x240
shim=$build/netdriver/libglcave_netdriver.so
slave=$build/slave/glcave-slave
encoder=$build/tests/bench/bench_encoder
for f in "$shim" "$slave" "$encoder" ${before:+"$before"}; do [ -e "$f" ] || { echo "shim_bench: $f is not built" >&2; exit 1; }; done
has() { [[ "$parts" == *" $1 "* ]]; }
command -v glmark2 >/dev/null || { echo "shim_bench: glmark2 (glmark2-x11) is not installed" >&2; exit 1; }
command -v apitrace >/dev/null || { echo "shim_bench: apitrace is not installed" >&2; exit 1; }

work=$(mktemp -d)
pids=()
xvfb=
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  [ -n "$xvfb" ] && kill "$xvfb" 2>/dev/null || true
  wait 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
if [ -z "${DISPLAY:-}" ]; then
  d=${SHIM_BENCH_DISPLAY:-:65}
  Xvfb "$d" -nolisten tcp -screen 0 1280x1024x24 >"$work/xvfb.log" 2>&1 &
  xvfb=$!
  for _ in $(seq 100); do [ -S "/tmp/.X11-unix/X${d#:}" ] && break; sleep 0.1; done
  export DISPLAY=$d
fi

net=(GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1
  GLCAVE_EXPECT=s1,s2,s3,s4 GLCAVE_WAIT_MS=10000)
start_slaves() {
  pids=()
  for s in s1 s2 s3 s4; do
    "$slave" --name "$s" --group "$group" --port "$port" --interface 127.0.0.1 \
      --timeout-ms 20000 >"$work/$s.out" 2>"$work/$s.err" &
    pids+=($!)
  done
}
wait_slaves() {
  for p in "${pids[@]}"; do wait "$p" || echo "shim_bench: a slave exited non-zero" >&2; done
  pids=()
}
frametime() { sed -n 's/.*FrameTime: \([0-9.]*\) ms.*/\1/p' "$1" | head -1; }
median() { sort -g | awk '{ v[NR] = $1 } END { if (NR) print v[int((NR + 1) / 2)]; else print "nan" }'; }

run_a() { timeout 120 glmark2 -s $size -b "$1:duration=$dur" >"$work/a.out" 2>&1; frametime "$work/a.out"; }
run_b() { # SCENE [CHEAP [LIB]]
  start_slaves
  env "${net[@]}" GLCAVE_CODEC="${SHIM_BENCH_TIME_CODEC:-lz4}" GLCAVE_CHEAP="${2:-0}" LD_PRELOAD="${3:-$shim}" \
    timeout 120 glmark2 -s $size -b "$1:duration=$dur" >"$work/b.out" 2>&1
  wait_slaves
  grep -q "joined within" "$work/b.out" && echo "shim_bench: a slave did not join" >&2
  # Did every slave replay every frame the master sent? (logged per run as "sent min_replayed")
  local sent low
  sent=$(sed -n 's/.*glcave: streamed \([0-9]*\) frames.*/\1/p' "$work/b.out")
  low=$(cat "$work"/s?.out | tr ' ' '\n' | sed -n 's/^frames=//p' | sort -n | head -1)
  echo "${sent:-0} ${low:-0}" >>"$work/kept${2:-0}"
  frametime "$work/b.out"
}
run_r() {
  rm -f "$work/r.glcs"
  GLCAVE_RECORD="$work/r.glcs" GLCAVE_CODEC=lz4 LD_PRELOAD="$shim" \
    timeout 120 glmark2 -s $size -b "$1:duration=$dur" >"$work/r.out" 2>&1
  frametime "$work/r.out"
}
run_c() {
  rm -f "$work/c.trace"
  timeout 120 apitrace trace -o "$work/c.trace" glmark2 -s $size -b "$1:duration=$dur" \
    >"$work/c.out" 2>&1
  frametime "$work/c.out"
}

echo "shim_bench: glmark2 $size, ${dur} s per run, $reps interleaved reps (A alone, B shim -> 4 slaves lz4, C apitrace trace, D as B with GLCAVE_CHEAP=1, R shim recording to a file)"
echo "host: $(nproc) cores, $(uname -r); slaves and glmark2 share them; parts:$parts${before:+; before: $before}"
has time && printf '\n%-10s %8s %8s %8s %8s %8s %7s %7s %7s %7s\n' scene A_ms B_ms C_ms D_ms R_ms B/A C/A D/B R/A
declare -A res
for sc in "${scenes[@]}"; do
  : >"$work/A" && : >"$work/B" && : >"$work/C" && : >"$work/D" && : >"$work/R"
  : >"$work/kept0" && : >"$work/kept1" && : >"$work/M"
  if ! has time; then
    { has bytes || has steady; } && run_c "$sc" >/dev/null
  fi
  for r in $(seq "$reps"); do
    has time || break
    run_a "$sc" >>"$work/A"
    [ -n "$before" ] && run_b "$sc" 0 "$before" >>"$work/M"
    run_b "$sc" >>"$work/B"
    run_c "$sc" >>"$work/C"
    run_b "$sc" 1 >>"$work/D"
    run_r "$sc" >>"$work/R"
  done
  ratio() { awk -v x="$1" -v y="$2" 'BEGIN{printf "%.3f", x/y}'; }
  all() { tr '\n' ' ' <"$work/$1" | sed 's/ $//'; }
  if has time; then
  a=$(median <"$work/A") b=$(median <"$work/B") c=$(median <"$work/C") d=$(median <"$work/D")
  rr=$(median <"$work/R")
  printf '%-10s %8s %8s %8s %8s %8s %7s %7s %7s %7s   (A: %s; B: %s; C: %s; D: %s; R: %s)\n' \
    "$sc" "$a" "$b" "$c" "$d" "$rr" "$(ratio "$b" "$a")" "$(ratio "$c" "$a")" "$(ratio "$d" "$b")" \
    "$(ratio "$rr" "$a")" "$(all A)" "$(all B)" "$(all C)" "$(all D)" "$(all R)"
  echo "           frames sent / fewest replayed by a slave: B${before:+ and M}: $(tr '\n' ',' <"$work/kept0" | sed 's/ /\//g; s/,$//'); D: $(tr '\n' ',' <"$work/kept1" | sed 's/ /\//g; s/,$//')"
  if [ -n "$before" ]; then
    m=$(median <"$work/M")
    printf '%-10s M (before'"'"'s shim -> 4 slaves) %s ms, M/A %s, B/M %s   (M: %s)\n' "$sc" "$m" \
      "$(ratio "$m" "$a")" "$(ratio "$b" "$m")" "$(all M)"
  fi
  fi
  if has steady; then
    apitrace trim --frames=2-$((frames - 1)) -o "$work/steady.trace" "$work/c.trace" >/dev/null 2>&1
    sf=$(apitrace info "$work/steady.trace" | sed -n 's/.*"FramesCount": \([0-9]*\).*/\1/p')
    res[$sc.steady.apitrace]=$(awk -v s="$(stat -c %s "$work/steady.trace")" -v f="$sf" 'BEGIN{printf "%.0f", s/f}')
    for cd in "${codecs[@]}"; do
      for lib in ${before:+"$before"} "$shim"; do
        rm -f "$work/s.glcs"
        GLCAVE_RECORD="$work/s.glcs" GLCAVE_CODEC="$cd" GLCAVE_MAX_FRAMES="$frames" LD_PRELOAD="$lib" \
          timeout 120 glmark2 -s $size -b "$sc:duration=60" >/dev/null 2>&1 || true
        # NOGLP bytes (FrameBegin, CmdBatch, FrameEnd) per frame of frames 3.. (.glcs: 16-byte
        # header, then u32 length + message; the frame number at message offset 8).
        v=$(python3 -c '
import struct, sys
d = open(sys.argv[1], "rb").read(); p = 16; n = 0; t = 0; seen = set()
while p + 4 <= len(d):
    k, = struct.unpack_from("<I", d, p); m = d[p + 4:p + 4 + k]; p += 4 + k
    if len(m) >= 16 and m[5] in (2, 3, 4, 8):
        f, = struct.unpack_from("<Q", m, 8)
        if f >= 3: t += k; seen.add(f)
print(round(t / max(1, len(seen))))' "$work/s.glcs")
        [ "$lib" = "$shim" ] && res[$sc.steady.$cd]=$v || res[$sc.steady.$cd.before]=$v
      done
    done
  fi
  has bytes || continue
  # Bytes per frame, the first $frames frames. apitrace: the last run C's trace, trimmed.
  apitrace trim --frames=0-$((frames - 1)) -o "$work/trim.trace" "$work/c.trace" >/dev/null 2>&1
  info=$(apitrace info "$work/trim.trace")
  tf=$(sed -n 's/.*"FramesCount": \([0-9]*\).*/\1/p' <<<"$info")
  ts=$(stat -c %s "$work/trim.trace")
  td=$(sed -n 's/.*"ActualDataSize": \([0-9]*\).*/\1/p' <<<"$info")
  res[$sc.apitrace]=$(awk -v s="$ts" -v f="$tf" 'BEGIN{printf "%.0f", s/f}')
  res[$sc.apitrace_raw]=$(awk -v s="$td" -v f="$tf" 'BEGIN{printf "%.0f", s/f}')
  res[$sc.frames]=$tf
  # One bytes run: LIB CODEC [ENV] -> res[$sc.CODEC] (or res[$sc.CODEC.before]); slaves checked.
  bytes_run() {
    start_slaves
    env "${net[@]}" GLCAVE_CODEC="$2" GLCAVE_MAX_FRAMES="$frames" ${3:+"$3"} LD_PRELOAD="$1" \
      timeout 120 glmark2 -s $size -b "$sc:duration=60" >"$work/k.out" 2>&1 || true
    wait_slaves
    local low
    low=$(cat "$work"/s?.out | tr ' ' '\n' | sed -n 's/^frames=//p' | sort -n | head -1)
    [ "${low:-0}" -ge "$frames" ] || echo "shim_bench: $sc $2 ($1): a slave replayed only ${low:-0} of $frames frames" >&2
    sed -n 's/.*bytes on the wire (\([0-9]*\) per frame).*/\1/p' "$work/k.out"
  }
  for cd in "${codecs[@]}"; do
    [ -n "$before" ] && res[$sc.$cd.before]=$(bytes_run "$before" "$cd")
    res[$sc.$cd]=$(bytes_run "$shim" "$cd")
    for v in "${variants[@]}"; do res[$sc.$cd.$v]=$(bytes_run "$shim" "$cd" "$v"); done
  done
done

if has bytes; then
for which in ${before:+before} after "${variants[@]}"; do
  suffix=; label=
  case $which in
    before) suffix=.before; label=" (before: $before)" ;;
    after) [ -n "$before$variants" ] && label=" (after: $shim)" ;;
    *) suffix=.$which; label=" (after with $which)" ;;
  esac
  printf '\nbytes per frame, first %s frames (setup included); apitrace: trace file (snappy) / uncompressed%s\n' "$frames" "$label"
  printf '%-10s' scene
  for cd in "${codecs[@]}"; do printf ' %10s' "$cd"; done
  printf ' %10s %10s %12s\n' apitrace at_raw best/apitrace
  for sc in "${scenes[@]}"; do
    printf '%-10s' "$sc"
    best=
    for cd in "${codecs[@]}"; do
      v=${res[$sc.$cd$suffix]:-nan}
      [ -n "$v" ] || v=nan
      printf ' %10s' "$v"
      [ "$v" != nan ] && { [ -z "$best" ] || [ "$v" -lt "$best" ]; } && best=$v
    done
    printf ' %10s %10s %12s  (apitrace frames: %s)\n' "${res[$sc.apitrace]}" "${res[$sc.apitrace_raw]}" \
      "$(awk -v b="${best:-0}" -v a="${res[$sc.apitrace]}" 'BEGIN{printf "%.3f", b/a}')" "${res[$sc.frames]}"
  done
done
fi

if has steady; then
  printf '\nafter setup: NOGLP bytes per frame of frames 3..%s (recordings, no FDP headers); apitrace: its trace of the same frames per frame\n' "$frames"
  printf '%-10s' scene
  for cd in "${codecs[@]}"; do printf ' %16s' "$cd${before:+ before/after}"; done
  printf ' %10s\n' apitrace
  for sc in "${scenes[@]}"; do
    printf '%-10s' "$sc"
    for cd in "${codecs[@]}"; do
      printf ' %16s' "${before:+${res[$sc.steady.$cd.before]}/}${res[$sc.steady.$cd]}"
    done
    printf ' %10s\n' "${res[$sc.steady.apitrace]}"
  done
fi

has encoder || exit 0
printf '\nencoder (bench_encoder; under the shim: GLCAVE_STREAM=1 GLCAVE_CODEC=none %s, no slave)\n' "${enc_env[*]}"
echo "alone:"
"$encoder" | sed 's/^/  /'
enc_run() { # LIB LABEL
  echo "under the shim ($2: $1):"
  env GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1 \
    GLCAVE_CODEC=none "${enc_env[@]}" LD_PRELOAD="$1" "$encoder" 2>"$work/enc.err" | tee -a "$work/enc.$2" | sed 's/^/  /'
  grep '^glcave:' "$work/enc.err" | sed 's/^/  /' || true
}
: >"$work/enc.before" && : >"$work/enc.after"
for r in $(seq "$enc_rounds"); do
  [ -n "$before" ] && enc_run "$before" before
  enc_run "$shim" after
done
for which in ${before:+before} after; do
  printf '%s: bulk_vs_memcpy median of %s rounds: %s (rounds: %s); small calls/s median: %s\n' "$which" "$enc_rounds" \
    "$(sed -n 's/^bulk_vs_memcpy=//p' "$work/enc.$which" | median)" \
    "$(sed -n 's/^bulk_vs_memcpy=//p' "$work/enc.$which" | tr '\n' ' ' | sed 's/ $//')" \
    "$(sed -n 's/^small_calls_per_s=\([0-9]*\).*/\1/p' "$work/enc.$which" | median)"
done
