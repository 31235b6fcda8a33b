#!/usr/bin/env bash
# Two builds of the shim side by side on bench_encoder's small calls (glColor4f) and bulk
# calls (glBufferSubData of 1 MiB), the runs interleaved A, B, A, B, ... so machine load hits
# both alike; streaming with no slave (GLCAVE_STREAM=1 GLCAVE_CODEC=none), with the state
# journal on (the default) and off (GLCAVE_JOURNAL=0: the encoder alone). Prints every run
# (M calls/s, GB/s), then medians and B/A.
# Usage: encoder_ab.sh BENCH_ENCODER SHIM_A SHIM_B [ROUNDS (5)]
# Network: ENCODER_AB_GROUP (239.255.85.10), ENCODER_AB_PORT (46150); loopback only.
set -euo pipefail
bench=${1:?usage: encoder_ab.sh BENCH_ENCODER SHIM_A SHIM_B [ROUNDS]}
a=${2:?shim A}
b=${3:?shim B}
rounds=${4:-5}
for f in "$bench" "$a" "$b"; do [ -e "$f" ] || { echo "encoder_ab: $f does not exist" >&2; exit 1; }; done
run() { # SHIM JOURNAL: "SMALL_PER_S BULK_BYTES_PER_S"
  env GLCAVE_STREAM=1 GLCAVE_GROUP="${ENCODER_AB_GROUP:-239.255.85.10}" \
    GLCAVE_PORT="${ENCODER_AB_PORT:-46150}" GLCAVE_INTERFACE=127.0.0.1 GLCAVE_CODEC=none \
    GLCAVE_JOURNAL="$2" LD_PRELOAD="$1" "$bench" --small 2000000 --bulk-mib "${ENCODER_AB_BULK_MIB:-64}" --reps 3 \
    2>/dev/null | awk -F'[= ]' '/^small_calls_per_s=/ { s = $2 } /^bulk_bytes_per_s=/ { b = $2 } END { print s, b }'
}
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for _ in $(seq "$rounds"); do
  for j in 1 0; do
    echo "A journal=$j $(run "$a" "$j")" | tee -a "$out"
    echo "B journal=$j $(run "$b" "$j")" | tee -a "$out"
  done
done
for j in 1 0; do
  awk -v j="journal=$j" '
    function med(v, n,   i, k, t) {
      for (i = 1; i <= n; i++) for (k = i + 1; k <= n; k++) if (v[k] < v[i]) { t = v[i]; v[i] = v[k]; v[k] = t }
      return n % 2 ? v[(n + 1) / 2] : (v[n / 2] + v[n / 2 + 1]) / 2
    }
    $2 == j && $1 == "A" { sa[++na] = $3; ba[na] = $4 }
    $2 == j && $1 == "B" { sb[++nb] = $3; bb[nb] = $4 }
    END {
      ms = med(sa, na); ns = med(sb, nb); mb = med(ba, na); nbb = med(bb, nb)
      printf "%s small: A median %.2f M calls/s, B median %.2f M calls/s, B/A %.2f\n", j, ms / 1e6, ns / 1e6, ns / ms
      printf "%s bulk:  A median %.2f GB/s, B median %.2f GB/s, B/A %.2f\n", j, mb / 1e9, nbb / 1e9, nbb / mb
    }' "$out"
done
