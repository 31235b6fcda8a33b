#!/usr/bin/env bash
# The simulated FDP loss benchmark (fdp_sim_bench) for an older revision's sender and receiver
# against the working tree's: REV's protocol/ and common/ sources are built with this tree's
# simulator (protocol/fdp_sim.*) and bench, so both run the same network model. Never a test.
#
#   tests/bench/fdp_sim_ab.sh REV NEW_FDP_SIM_BENCH [--seeds 7] [bench flags...]
#
# REV's receiver had no in-flight cap and its endpoint cut the window to a third of the socket
# buffer: the old side gets --window (queue / 3), 5461K for the default 16 MiB queue.
set -eu
[ $# -ge 2 ] || { sed -n 2,9p "$0" >&2; exit 2; }
rev=$1 new=$2
shift 2
root=$(git -C "$(dirname "$0")" rev-parse --show-toplevel)
dir=$(mktemp -d /tmp/fdp-sim-ab.XXXXXX)
trap 'rm -rf "$dir"' EXIT
git -C "$root" archive "$rev" protocol common tests/bench | tar -x -C "$dir"
cp "$root/protocol/fdp_sim.h" "$root/protocol/fdp_sim.cpp" "$dir/protocol/"
# The bench as in this tree, less the receiver settings REV does not have.
grep -v 'in_flight_bytes\|socket_bytes' "$root/tests/bench/fdp_sim_bench.cpp" >"$dir/tests/bench/fdp_sim_bench.cpp"
g++ -std=c++20 -O2 -I"$dir" -o "$dir/old_bench" "$dir/tests/bench/fdp_sim_bench.cpp" \
  "$dir/protocol/fdp_sim.cpp" "$dir/protocol/fdp_sender.cpp" "$dir/protocol/fdp_receiver.cpp" \
  "$dir/protocol/wire.cpp" $(pkg-config --cflags --libs libsodium)
echo "== old ($rev)"
"$dir/old_bench" --window 5461K "$@"
echo "== new ($new)"
"$new" "$@"
