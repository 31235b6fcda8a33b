#!/usr/bin/env bash
# The state journal stays bounded by the live state, not by the run's length (issue 9):
# tests/apps/gl_features churn (every frame 4 new textures and 2 new buffers, those of 8
# frames ago deleted, a program rebuilt every 100 frames) under the shim for FRAMES frames,
# the journal's size logged every second (GLCAVE_JOURNAL_LOG, after a compaction). Checks:
# the state records seen grow with the run; the journal's records, bytes and live objects at
# the end are those after the first second (within 5 %); the process's RSS stays within
# 5 MiB of its value after the first second. The 10-minute run: docs/reliability.md.
# Usage: journal_size.sh SHIM_SO GL_FEATURES [FRAMES (60000)]
set -euo pipefail
shim=$1
features=$2
frames=${3:-60000}
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
GLCAVE_RECORD="$work/s.glcs" GLCAVE_JOURNAL_LOG="$work/journal.log" LD_PRELOAD="$shim" \
  timeout 300 "$features" churn "$frames" >"$work/run.out" 2>"$work/run.err" ||
  { cat "$work/run.err" >&2; fail "gl_features churn failed"; }
rm -f "$work/s.glcs"
cat "$work/journal.log"
lines=$(grep -vc '^#' "$work/journal.log")
[ "$lines" -ge 3 ] || fail "only $lines journal log lines: the run was too short"
# The reference: the line at 1 s (the working set is built by then), the last line.
ref=$(grep -v '^#' "$work/journal.log" | sed -n 2p)
last=$(grep -v '^#' "$work/journal.log" | tail -1)
awk -v r="$ref" -v l="$last" 'BEGIN {
  split(r, a, " "); split(l, b, " ")
  # fields: seconds frame records bytes live records_seen bytes_seen unclassified rss_kib
  if (b[7] < 3 * a[7]) { print "FAIL: the run did not go on long enough (state bytes seen " a[7] " -> " b[7] ")"; exit 1 }
  for (i = 3; i <= 5; ++i)
    if (b[i] > a[i] * 1.05 + 1) { print "FAIL: journal field " i " grew from " a[i] " to " b[i]; exit 1 }
  if (b[9] > a[9] + 5120) { print "FAIL: RSS grew from " a[9] " to " b[9] " KiB"; exit 1 }
  printf "journal after %.0f s: %d records, %d bytes, %d live objects (after 1 s: %d, %d, %d) of %.1f MB of state records seen; RSS %d -> %d KiB\n",
    b[1], b[3], b[4], b[5], a[3], a[4], a[5], b[7] / 1e6, a[9], b[9]
}' || exit 1
