#!/usr/bin/env bash
# The cheap master (GLCAVE_CHEAP=1, docs/gl-stream.md): cave_lines (fixed function, glBegin/
# glEnd) and cave_lines_glsl (buffer objects, glDrawArrays) stream FRAMES frames to one headless
# slave twice, once normally and once with GLCAVE_CHEAP=1. Both programs animate by frame
# number only, so the slave's frames of the two runs must be equal (RGB max difference 0).
# The cheap master must really have skipped its drawing: its own frames (GLCAVE_DUMP_MASTER)
# must differ from its slave's, while the normal master's equal them. Prints both masters'
# wall-clock time (informative only; the measured saving is in docs/performance.md).
# Usage: cheap_master.sh SHIM_SO GLCAVE_SLAVE GLCAVE CAVE_LINES CAVE_LINES_GLSL
set -euo pipefail
shim=$1
slave=$2
glcave=$3
apps=("$4" "$5 proj")
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
frames=40
group=$(run_group 75)
port=$(run_port 47520)

# run NAME CHEAP APP...: the app under the shim streaming to one slave "s"; dumps of both
# sides into $work/NAME/{master,slave}.
run() {
  local name=$1 cheap=$2
  shift 2
  mkdir -p "$work/$name/master" "$work/$name/slave"
  timeout 120 "$slave" --name s --group "$group" --port "$port" --interface 127.0.0.1 \
    --dump "$work/$name/slave" --timeout-ms 20000 >"$work/$name/slave.out" 2>"$work/$name/slave.err" &
  local sp=$!
  pids+=($sp)
  local t0 t1
  t0=$(date +%s.%N)
  GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1 \
    GLCAVE_EXPECT=s GLCAVE_WAIT_MS=10000 GLCAVE_CHEAP="$cheap" GLCAVE_MAX_FRAMES="$frames" \
    GLCAVE_DUMP_MASTER="$work/$name/master" LD_PRELOAD="$shim" \
    timeout 120 "$@" "$frames" >"$work/$name/master.out" 2>"$work/$name/master.err" ||
    { cat "$work/$name/master.err" >&2; fail "$name: the master failed"; }
  t1=$(date +%s.%N)
  wait "$sp" || { cat "$work/$name/slave.err" >&2; fail "$name: the slave failed"; }
  local line
  line=$(grep '^slave ' "$work/$name/slave.out") || fail "$name: the slave printed no summary"
  [ "$(field "$line" frames)" -ge "$frames" ] || fail "$name: the slave replayed $(field "$line" frames) of $frames frames"
  [ "$(field "$line" failed)" -eq 0 ] || fail "$name: frames failed to replay on the slave"
  awk -v n="$name" -v a="$t0" -v b="$t1" 'BEGIN { printf "%s: master %.2f s wall clock\n", n, b - a }'
}

i=0
for app in "${apps[@]}"; do
  i=$((i + 1))
  # shellcheck disable=SC2086 # app holds the program and its arguments
  run "normal$i" 0 $app
  # shellcheck disable=SC2086
  run "cheap$i" 1 $app
  grep -q "cheap master:" "$work/cheap$i/master.err" || fail "cheap$i: the shim did not enter cheap mode"
  grep -q "cheap master:" "$work/normal$i/master.err" && fail "normal$i: cheap mode without GLCAVE_CHEAP"
  "$glcave" compare "$work/normal$i/master" "$work/normal$i/slave" --max-diff 0 --ignore-alpha \
    >"$work/cmp-normal$i.out" || { cat "$work/cmp-normal$i.out"; fail "$app: the normal slave differs from its master"; }
  "$glcave" compare "$work/normal$i/slave" "$work/cheap$i/slave" --max-diff 0 --ignore-alpha \
    >"$work/cmp$i.out" || { cat "$work/cmp$i.out"; fail "$app: the cheap master's slave frames differ from a normal run's"; }
  echo "$app: slave frames equal with and without GLCAVE_CHEAP: $(tail -1 "$work/cmp$i.out")"
  if "$glcave" compare "$work/cheap$i/master" "$work/cheap$i/slave" --max-diff 0 --ignore-alpha \
    >"$work/cmp-cheap$i.out"; then
    fail "$app: the cheap master's own frames equal the slave's: it still draws"
  fi
  echo "$app: the cheap master's own frames are not drawn (they differ from the slave's)"
done
echo "cheap master: ${#apps[@]} programs x $frames frames, slave frames equal to normal runs (RGB max diff 0)"
