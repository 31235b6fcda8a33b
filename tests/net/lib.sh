# Shared helpers of the real-socket tests (sourced). Every process gets a timeout and is
# killed on exit; all traffic stays on loopback.

pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; }
trap cleanup EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }

# field LINE KEY: the value of key=value in a summary line.
field() { tr ' ' '\n' <<<"$1" | sed -n "s/^$2=//p"; }

# summary FILE PREFIX: the last summary line starting with PREFIX.
summary() { grep "^$2 " "$1" | tail -1; }
