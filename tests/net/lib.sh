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

# A port and a multicast group for this run: two test runs on one host (a developer's and
# CI's, or parallel trees) must not hear each other. Group 239.255.<base-octet>.<pid-derived>.
run_slot=$(( $$ % 200 + 20 ))
run_port() { echo $(( $1 + run_slot * 7 )); }     # run_port BASE
run_group() { echo "239.255.$1.$run_slot"; }      # run_group THIRD-OCTET
