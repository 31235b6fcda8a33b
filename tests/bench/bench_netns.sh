# Network-namespace hosts for the transport benchmarks (sourced): a bridge namespace
# PREFIX-br, a master PREFIX-m (10.77.0.1) and receivers PREFIX-s1..N (10.77.0.2, ...), each
# with eth0 on the bridge and a multicast route. Every namespace made is appended to the
# caller's ns_list array, so its cleanup can delete them (bench_drop_hosts does it by prefix).
# The master's eth0 segments UDP GSO runs (gso_max_segs 1), as a NIC without UDP
# segmentation offload does, so a loss rule on the receivers drops single datagrams.

# bench_workdir NAME: a fresh folder $logs (/tmp/NAME.XXXXXX) for the run's logs, empty
# arrays pids and ns_list, and traps that on exit kill every pid in pids, delete every
# namespace in ns_list and remove $logs.
bench_workdir() {
  logs=$(mktemp -d "/tmp/$1.XXXXXX")
  pids=()
  ns_list=()
  trap bench_cleanup EXIT
  trap 'exit 130' INT TERM
}
bench_cleanup() {
  local x
  for x in "${pids[@]}"; do kill "$x" 2>/dev/null; done
  for x in "${ns_list[@]}"; do ip netns del "$x" 2>/dev/null; done
  rm -rf "$logs"
}
# field NAME LINE: the VALUE of the first " NAME=VALUE" in LINE.
field() { sed -n "s/.* $1=\([^ ]*\).*/\1/p" <<<"$2" | head -1; }

# bench_make_hosts PREFIX N: returns non-zero when a namespace cannot be made.
bench_make_hosts() {
  local P=$1 n=$2 h i=1
  ip netns add "$P-br" || return 1
  ns_list+=("$P-br")
  ip -n "$P-br" link set lo up
  ip -n "$P-br" link add name br0 type bridge
  # Flood multicast to every port: no IGMP querier exists here.
  ip -n "$P-br" link set br0 type bridge mcast_snooping 0
  ip -n "$P-br" link set br0 up
  for h in m $(seq -f "s%g" 1 "$n"); do
    ip netns add "$P-$h" || return 1
    ns_list+=("$P-$h")
    ip -n "$P-br" link add name "v$h" type veth peer name eth0 netns "$P-$h"
    ip -n "$P-br" link set dev "v$h" master br0
    ip -n "$P-br" link set dev "v$h" up
    ip -n "$P-$h" link set lo up
    ip -n "$P-$h" addr add "10.77.0.$i/24" dev eth0
    ip -n "$P-$h" link set eth0 up
    ip -n "$P-$h" route add 224.0.0.0/4 dev eth0
    i=$((i + 1))
  done
  ip -n "$P-m" link set dev eth0 gso_max_segs 1
}

# bench_drop_hosts PREFIX: deletes the namespaces of that prefix (and forgets them).
bench_drop_hosts() {
  local x keep=()
  for x in "${ns_list[@]}"; do
    if [ "${x#"$1"-}" != "$x" ]; then ip netns del "$x" 2>/dev/null; else keep+=("$x"); fi
  done
  ns_list=("${keep[@]}")
}
