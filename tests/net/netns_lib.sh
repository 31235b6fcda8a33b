# Hosts made of network namespaces on a Linux bridge, and random loss on their input
# (sourced by the namespace tests). The caller sets p (a unique prefix), hosts (names; the
# first is the master, 10.77.0.1, then .2, .3, ...), logs (a folder), and defines fail and
# skip. Every namespace is named $p-<host>; the bridge lives in $p-br.

br="$p-br"

# make_hosts: the bridge and one namespace per host, each with eth0 on the bridge, its
# 10.77.0.x/24 address and a multicast route; the master (the first) segments GSO runs.
make_hosts() {
  ip netns add "$br" 2>"$logs/netns.err" || skip "'ip netns add' failed: $(cat "$logs/netns.err")"
  for h in $hosts; do ip netns add "$p-$h" || fail "ip netns add $p-$h"; done
  nsb ip link set lo up
  nsb ip link add br0 type bridge || fail "cannot create a bridge"
  # Flood multicast to every port: no IGMP querier exists here, so let snooping not decide.
  nsb ip link set br0 type bridge mcast_snooping 0
  nsb ip link set br0 up
  local i=1 h ns
  for h in $hosts; do
    ns="$p-$h"
    # The veth is made with one end in the bridge namespace and one in the host's, so no
    # interface ever appears in the caller's namespace.
    ip -n "$br" link add name "v$h" type veth peer name eth0 netns "$ns" || fail "veth for $h"
    nsb ip link set dev "v$h" master br0
    nsb ip link set dev "v$h" up
    ip -n "$ns" link set lo up
    ip -n "$ns" addr add "10.77.0.$i/24" dev eth0
    ip -n "$ns" link set eth0 up
    ip -n "$ns" route add 224.0.0.0/4 dev eth0
    i=$((i + 1))
  done
  # The master's sender batches datagrams into UDP GSO messages, which a veth would carry
  # whole (a loss rule would then drop 45 datagrams at a time): its eth0 segments them, as a
  # NIC without UDP segmentation offload does, so loss hits single datagrams.
  local master=${hosts%% *}
  ip -n "$p-$master" link set dev eth0 gso_max_segs 1 || fail "gso_max_segs on $p-$master's eth0"
}
delete_hosts() {
  local h
  for h in $hosts; do ip netns del "$p-$h" 2>/dev/null; done
  ip netns del "$br" 2>/dev/null
}
nsb() { ip netns exec "$br" "$@"; }
# addr_of HOST: its address.
addr_of() {
  local i=1 h
  for h in $hosts; do
    [ "$h" = "$1" ] && { echo "10.77.0.$i"; return; }
    i=$((i + 1))
  done
}

# set_loss RATE HOSTS...: a random drop of RATE % of UDP on each host's input (a drop on the
# sender's output would make sendto fail with EPERM instead of losing the datagram).
set_loss() {
  local rate=$1 s
  shift
  for s in "$@"; do
    ip netns exec "$p-$s" nft delete table inet gcvloss 2>/dev/null
    ip netns exec "$p-$s" nft -f - <<EOF || fail "nft rule in $p-$s"
table inet gcvloss {
  chain in {
    type filter hook input priority 0; policy accept;
    meta l4proto udp numgen random mod 100 < $rate counter drop
  }
}
EOF
  done
}

# start_ns_xvfb: an Xvfb for programs in the namespaces (its Unix socket is reachable from
# every namespace); sets n (the display number) and xvfb (its pid, for the caller's cleanup).
# Skips when it cannot start.
# NETNS_DISPLAY=:N uses the X server already running on display N (started by the caller).
start_ns_xvfb() {
  if [ -n "${NETNS_DISPLAY:-}" ]; then
    n=${NETNS_DISPLAY#:}
    [ -S "/tmp/.X11-unix/X$n" ] || skip "no X server on NETNS_DISPLAY=$NETNS_DISPLAY"
    return 0
  fi
  n=$((600 + $$ % 300))
  while [ -e "/tmp/.X$n-lock" ]; do n=$((n + 1)); done
  Xvfb ":$n" -nolisten tcp -screen 0 640x480x24 >"$logs/xvfb.log" 2>&1 &
  xvfb=$!
  for _ in $(seq 100); do [ -S "/tmp/.X11-unix/X$n" ] && break; sleep 0.1; done
  [ -S "/tmp/.X11-unix/X$n" ] || skip "Xvfb could not start"
}
