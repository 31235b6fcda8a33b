#!/usr/bin/env bash
# `glcave console` on a cluster config: the nodes report to the config's console.status (a
# multicast group here, on loopback). A glcave-slave with no master behind it reports
# "starting", then "failed" after its --timeout-ms; a forged and a malformed datagram on the
# group are counted, not shown as nodes; with no master heard, pause says why it cannot act; a config
# without console.status and a bad --listen are refused with one line.
# Usage: console_cluster_test.sh GLCAVE GLCAVE_SLAVE CONFIG_TEMPLATE
set -uo pipefail
glcave=$1
slave=$2
template=$3
here=$(dirname "$0")
source "$here/lib.sh"
work=$(mktemp -d)
trap 'cleanup; rm -rf "$work"' EXIT
group=$(run_group 72)
sport=$(run_port 47240)
hport=$(run_port 47241)
sed -e "s/\"group\": \"[^\"]*\"/\"group\": \"$group\"/" -e "s/\"port\": [0-9]*/\"port\": $(run_port 47242)/" \
    -e "s|\"tracker\": { \"source\": \"path\" }|\"tracker\": { \"source\": \"path\" }, \"console\": { \"status\": \"$group:$sport\", \"liveness_ms\": 1000 }|" \
    "$template" >"$work/cave.json"
sed -e 's/, "console": {[^}]*}//' "$work/cave.json" >"$work/no-status.json"

# Refusals: one line, exit 2.
out=$(timeout 10 "$glcave" console --config "$work/no-status.json" 2>&1); rc=$?
[ $rc = 2 ] && [[ "$out" == *"console.status is not set"* ]] || fail "no console.status: rc $rc: $out"
out=$(timeout 10 "$glcave" console --config "$work/cave.json" --listen localhost:80 2>&1); rc=$?
[ $rc = 2 ] && [[ "$out" == *"--listen localhost:80: expected a.b.c.d:port"* ]] || fail "bad --listen: rc $rc: $out"
echo "ok: refusals"

timeout 60 "$glcave" console --config "$work/cave.json" --listen "127.0.0.1:$hport" 2>"$work/console.log" &
pids+=($!)
for _ in $(seq 50); do grep -q "http://" "$work/console.log" && break; sleep 0.1; done
grep -q "nodes report to $group:$sport" "$work/console.log" || { cat "$work/console.log"; fail "no console line"; }
api() { curl -s --max-time 5 "http://127.0.0.1:$hport/api/state"; }
node() { api | /usr/bin/python3 -c "import json,sys; n=[x for x in json.load(sys.stdin)['state']['nodes'] if x['node']=='$1']; print(n[0]['state'] if n else 'absent')"; }
[ "$(node front)" = "not reporting" ] || fail "front should be listed as not reporting before it reports: $(node front)"

# A slave of the config with no master: it reports from the first moment.
timeout 30 "$slave" --name front --config "$work/cave.json" --wall front --timeout-ms 2500 \
  --backend osmesa >"$work/slave.txt" 2>"$work/slave.log" &
spid=$!
pids+=($spid)
for _ in $(seq 40); do [ "$(node front)" = starting ] && break; sleep 0.1; done
[ "$(node front)" = starting ] || { cat "$work/slave.log"; fail "front did not report starting: $(node front)"; }
echo "ok: front reports 'starting' over the group"
# A forged node name with a binary byte, and garbage: counted, not shown.
/usr/bin/python3 - "$group" "$sport" <<'PY'
import socket, struct, sys
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_IF, socket.inet_aton("127.0.0.1"))
to = (sys.argv[1], int(sys.argv[2]))
s.sendto(b"GCNS\x01\x01\x00\x00" + struct.pack("<H", 3) + b"a\x07b", to)
s.sendto(b"not a status at all", to)
PY
sleep 0.5
bad=$(api | /usr/bin/python3 -c "import json,sys; s=json.load(sys.stdin)['state']; print(s['bad_datagrams'], s['last_bad_datagram'])")
[[ "$bad" == "2 "*"bad magic"* ]] || fail "bad datagrams not counted: $bad"
echo "ok: bad datagrams counted: $bad"
wait $spid
for _ in $(seq 30); do [ "$(node front)" = failed ] && break; sleep 0.1; done
st=$(api | /usr/bin/python3 -c "import json,sys; n=[x for x in json.load(sys.stdin)['state']['nodes'] if x['node']=='front'][0]; print(n['state'], n['alive'], '|', n['last_error'])")
[[ "$st" == "failed False | no data for 2500 ms"* ]] || fail "front after its timeout: $st"
echo "ok: front ended 'failed' with its last error: $st"
r=$(curl -s --max-time 5 -X POST -H 'X-Glcave-Console: 1' "http://127.0.0.1:$hport/api/control?action=pause")
[[ "$r" == *"no master heard on the stream yet"* ]] || fail "pause on a cluster console: $r"
echo "ok: with no master on the stream, pause says why it cannot act (e2e.console_cluster_controls: with one)"
echo "console_cluster: passed"
