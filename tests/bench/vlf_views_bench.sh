#!/usr/bin/env bash
# Frame-time stability of the VLF renderer over 64 viewpoints of the mirror room (issue 6, "What
# must be shown" 2; docs/performance.md): one or two `vlf` binaries, their runs alternating
# A, B, A, B, ... so that the machine's load falls on both alike. Each run is
#   LP_NUM_THREADS=0 vlf views mr.vlf ORBIT --count 64 --repeat R --noise-view K --pass-times
# (llvmpipe in the calling thread; viewpoints interleaved over R rounds, each round starting at
# another viewpoint; every frame followed by one of viewpoint K, the noise floor under the same
# statistic; per-pass times in extra rounds). Prints every run's summary lines, then per binary
# the median over the runs of: frame median, max/median (least of rounds), noise floor, the fit
# line's own max/median, VLF/diffuse, tiled/diffuse per pixel.
# Usage: vlf_views_bench.sh VLF_A [VLF_B] [--runs N (3)] [--repeat R (10)] [--vlf FILE.vlf]
#        [--noise-view K (the viewpoint of median tiled share)] [--each]
# Without --vlf it bakes scripts/scenes/vlf_mirror_room.obj with the defaults (about 10 s).
# A benchmark, never a CTest test (minutes).
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
bins=()
runs=3 repeat=10 vlf="" noise="" each=""
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) runs=${2:?--runs N}; shift 2 ;;
    --repeat) repeat=${2:?--repeat R}; shift 2 ;;
    --vlf) vlf=${2:?--vlf FILE}; shift 2 ;;
    --noise-view) noise=${2:?--noise-view K}; shift 2 ;;
    --each) each=--each; shift ;;
    -*) echo "vlf_views_bench: unknown option $1" >&2; exit 2 ;;
    *) bins+=("$1"); shift ;;
  esac
done
[ ${#bins[@]} -ge 1 ] && [ ${#bins[@]} -le 2 ] || {
  echo "usage: vlf_views_bench.sh VLF_A [VLF_B] [--runs N] [--repeat R] [--vlf FILE.vlf] [--noise-view K] [--each]" >&2
  exit 2
}
for b in "${bins[@]}"; do [ -x "$b" ] || { echo "vlf_views_bench: $b is not executable" >&2; exit 1; }; done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
if [ -z "$vlf" ]; then
  vlf=$tmp/mr.vlf
  "${bins[0]}" bake "$here/scripts/scenes/vlf_mirror_room.obj" -o "$vlf" > /dev/null
fi
V=(--eye 0,1.3,1.5 --target 0,1.0,-2 --fov 60 --orbit 0,1.3,0.3,1.2 --count 64)
if [ -z "$noise" ]; then
  # The viewpoint whose tiled share is the orbit's median: its frame is a typical one.
  LP_NUM_THREADS=0 "${bins[0]}" views "$vlf" "${V[@]}" --each > "$tmp/shares.txt"
  noise=$(sed -n 's/^view \([0-9]*\): tiled pixels \([0-9.]*\) %.*/\2 \1/p' "$tmp/shares.txt" |
    sort -n | awk '{ v[NR] = $2 } END { print v[int((NR + 1) / 2)] }')
fi
echo "vlf_views_bench: $(date -u +%FT%TZ), load $(cut -d' ' -f1-3 /proc/loadavg), noise view $noise, $runs run(s) x $repeat round(s)"
for r in $(seq "$runs"); do
  for i in "${!bins[@]}"; do
    name=$([ "$i" = 0 ] && echo A || echo B)
    LP_NUM_THREADS=0 "${bins[$i]}" views "$vlf" "${V[@]}" --repeat "$repeat" --noise-view "$noise" \
      --pass-times $each > "$tmp/$name.$r.txt"
    echo "== $name run $r (${bins[$i]}), load $(cut -d' ' -f1 /proc/loadavg)"
    grep -v '^view ' "$tmp/$name.$r.txt" || true
    [ -n "$each" ] && grep '^view ' "$tmp/$name.$r.txt" || true
  done
done
for i in "${!bins[@]}"; do
  name=$([ "$i" = 0 ] && echo A || echo B)
  cat "$tmp/$name".*.txt | awk -v who="$name" '
    function med(a, n,   i, j, t) {
      for (i = 1; i <= n; ++i) for (j = i + 1; j <= n; ++j) if (a[j] < a[i]) { t = a[i]; a[i] = a[j]; a[j] = t }
      return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2
    }
    /^views: CPU time, least of/ {
      match($0, /VLF frame median [0-9.]+/); fm[++n] = substr($0, RSTART + 17, RLENGTH - 17)
      match($0, /max\/median [0-9.]+;/); mm[n] = substr($0, RSTART + 11, RLENGTH - 12)
      match($0, /VLF\/diffuse [0-9.]+/); vd[n] = substr($0, RSTART + 12, RLENGTH - 12)
    }
    /^views: noise floor/ { match($0, /[0-9.]+ \(least of rounds/); nf[++k] = substr($0, RSTART, index(substr($0, RSTART), " ") - 1) }
    /^views: fit/ { match($0, /over the viewpoints [0-9.]+/); fl[++l] = substr($0, RSTART + 20, RLENGTH - 20) }
    /^views: passes/ { match($0, /ratio [0-9.]+/); pr[++p] = substr($0, RSTART + 6, RLENGTH - 6) }
    END {
      printf "%s: median over %d run(s): VLF frame median %.3f ms, max/median %.3f (least of rounds), noise floor %.3f, fit line max/median %.3f, VLF/diffuse %.2f, tiled/diffuse per pixel %.2f\n",
        who, n, med(fm, n), med(mm, n), med(nf, k), med(fl, l), med(vd, n), med(pr, p)
    }'
done
