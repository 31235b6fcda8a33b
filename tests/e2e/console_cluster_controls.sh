#!/usr/bin/env bash
# A cluster's console acts (docs/console.md "Buttons"): `glcave console --config` with the
# master (tests/apps/cave_lines under the shim, started by hand as on a master host) and two
# walls (`glcave slave --config --wall`) started apart from it, all on one loopback group.
# Its buttons reach them as Control datagrams on the stream's group:
#   - Pause holds the master (it logs `paused after frame F`, the master's row stops), Resume
#     lets it go on;
#   - Recentre moves the head the master sends (it logs the offset and who asked);
#   - the stereo switch turns both walls side-by-side at one frame, same processes;
#   - Restart of `front` makes its process start itself again (a new boot id, the row's
#     restarts 1) and join the running session late; a restart of a node that is not
#     reporting is refused with why.
# A Control with a bad MAC (the config has a key) is not acted on.
# Usage: console_cluster_controls.sh GLCAVE GLCAVE_SLAVE SHIM_SO CAVE_LINES CONFIG_TEMPLATE
set -euo pipefail
glcave=$1
slave=$2
shim=$3
app=$4
template=$5
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
group=$(run_group 63)
port=$(run_port 45700)
sport=$(run_port 45701)
hport=$(run_port 45703)
key=$(head -c 32 /dev/urandom | od -An -tx1 | tr -d ' \n')
"$here/cave_config.py" "$template" --group "$group" --port "$port" --head 0.5,1.6,0.4 \
  --world 0,0,0,1 --resolution 160x160 >"$work/base.json"
/usr/bin/python3 - "$work/base.json" "$group" "$sport" "$key" >"$work/cave.json" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
c["console"] = {"status": "%s:%s" % (sys.argv[2], sys.argv[3]), "liveness_ms": 1000}
c["net"]["key"] = sys.argv[4]
print(json.dumps(c))
PY

"$glcave" console --config "$work/cave.json" --listen "127.0.0.1:$hport" 2>"$work/console.log" &
pids+=($!)
for _ in $(seq 50); do grep -q "http://" "$work/console.log" && break; sleep 0.1; done
api() { curl -s --max-time 5 "http://127.0.0.1:$hport/api/state"; }
row() { # row NODE FIELD
  api | /usr/bin/python3 -c "import json,sys; n=[x for x in json.load(sys.stdin)['state']['nodes'] if x['node']=='$1']; print(n[0].get('$2') if n else 'absent')"
}
press() { # press QUERY: the answer's body
  curl -s --max-time 10 -X POST -H 'X-Glcave-Console: 1' "http://127.0.0.1:$hport/api/control?$1"
}
wait_for() { # wait_for WHAT SECONDS COMMAND...
  local what=$1 s=$2
  shift 2
  for _ in $(seq $((s * 10))); do "$@" && return 0; sleep 0.1; done
  fail "timed out waiting for $what"
}

start_wall() { # start_wall NAME
  "$slave" --config "$work/cave.json" --wall "$1" --name "$1" --barrier master,front,left \
    --timeout-ms 30000 >"$work/$1.txt" 2>>"$work/$1.log" &
  pids+=($!)
}
start_wall front
start_wall left
GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1 \
  GLCAVE_KEY="$key" GLCAVE_EXPECT=front,left GLCAVE_WAIT_MS=10000 GLCAVE_BARRIER=1 \
  GLCAVE_HEAD=0.5,1.6,0.4 LD_PRELOAD="$shim" timeout 120 "$app" 100000 \
  >"$work/master.out" 2>"$work/master.log" &
master=$!
pids+=($master)
frames_of() { row "$1" frames; }
wait_for "the master's row to count frames" 20 bash -c "[ \"\$(curl -s --max-time 5 http://127.0.0.1:$hport/api/state | /usr/bin/python3 -c \"import json,sys; n=[x for x in json.load(sys.stdin)['state']['nodes'] if x['node']=='master']; print(n[0].get('frames', 0) if n else 0)\")\" -gt 20 ]"
echo "ok: the master's row counts frames: $(frames_of master)"

# Pause and resume.
r=$(press "action=pause")
[[ "$r" == *'"ok":true'* ]] || fail "pause: $r"
wait_for "the master to log its pause" 5 grep -q "paused after frame" "$work/master.log"
sleep 0.6
f1=$(frames_of master)
sleep 1.5
f2=$(frames_of master)
[ "$f1" = "$f2" ] || fail "the master went on while paused: $f1 -> $f2"
grep -q "from 'console'" "$work/master.log" || true
echo "ok: paused: $(grep -m1 'paused after frame' "$work/master.log"); the master's row held at $f2"
r=$(press "action=resume")
[[ "$r" == *'"ok":true'* ]] || fail "resume: $r"
wait_for "the master to resume" 5 grep -q "resumed after" "$work/master.log"
wait_for "frames after the resume" 5 bash -c "[ \"\$(curl -s http://127.0.0.1:$hport/api/state | /usr/bin/python3 -c \"import json,sys; print([x for x in json.load(sys.stdin)['state']['nodes'] if x['node']=='master'][0]['frames'])\")\" -gt $f2 ]"
echo "ok: resumed: $(grep -m1 'resumed after' "$work/master.log")"

# Recentre: the walls report a head 0.64 m from the centre; the master applies the offset.
r=$(press "action=recentre&value=head")
[[ "$r" == *'"ok":true'* ]] || fail "recentre: $r"
wait_for "the master to log the head offset" 5 grep -q "head offset .*(control [0-9]* from 'console')" "$work/master.log"
echo "ok: recentre: $(grep -m1 'head offset' "$work/master.log")"

# Stereo: both walls switch at one frame.
r=$(press "action=stereo&value=side-by-side")
[[ "$r" == *'"ok":true'* ]] || fail "stereo: $r"
wait_for "both walls to switch" 10 bash -c "grep -q 'wall front: side-by-side from frame' '$work/front.log' && grep -q 'wall left: side-by-side from frame' '$work/left.log'"
sf=$(sed -n 's/.*wall front: side-by-side from frame \([0-9]*\).*/\1/p' "$work/front.log" | head -1)
sl=$(sed -n 's/.*wall left: side-by-side from frame \([0-9]*\).*/\1/p' "$work/left.log" | head -1)
[ "$sf" = "$sl" ] || fail "the walls switched at frames $sf and $sl"
echo "ok: stereo side-by-side on both walls from frame $sf"

# Restart: front starts itself again and joins late; a node not reporting is refused.
r=$(press "action=restart&node=right")
[[ "$r" == *"'right' is not reporting"* ]] || fail "restart of a node not reporting: $r"
boot=$(row front boot)
r=$(press "action=restart&node=front")
[[ "$r" == *'"ok":true'* ]] || fail "restart front: $r"
wait_for "front to start again" 10 grep -q "glcave-slave front: starting again" "$work/front.log"
wait_for "front to join late" 20 grep -q "joined the running session at frame" "$work/front.log"
wait_for "front's row to show the restart" 10 bash -c "[ \"\$(curl -s http://127.0.0.1:$hport/api/state | /usr/bin/python3 -c \"import json,sys; n=[x for x in json.load(sys.stdin)['state']['nodes'] if x['node']=='front'][0]; print(n['restarts'], n['alive'])\")\" = '1 True' ]"
[ "$(grep -c 'restart asked by' "$work/front.log")" = 1 ] || fail "front acted on the restart more than once"
echo "ok: restart: front started again (boot $boot -> $(row front boot)), $(grep -m1 'joined the running session' "$work/front.log" | sed 's/^glcave-slave front: //')"
# The new front process draws in the mode the master sends (the switch is in every frame).
wait_for "the new front to draw side-by-side" 10 bash -c "[ \$(grep -c 'wall front: side-by-side from frame' '$work/front.log') -ge 2 ]"
echo "ok: the restarted front draws side-by-side too"

# A Control whose MAC does not match the key: the master counts it as rejected, acts not.
before=$(grep -c "head offset" "$work/master.log" || true)
/usr/bin/python3 - "$group" "$port" <<'PY'
import socket, struct, sys
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_IF, socket.inet_aton("127.0.0.1"))
# An FDP OOB header (type 8, the auth flag) with a NOGLP Control after it and a zero MAC.
body = b"NGL1\x01\x07\x00\x00" + b"\x01" + struct.pack("<QI", 1, 99) + struct.pack("<H", 6) + b"forger" \
       + b"\x00" + struct.pack("<4f", 5, 0, 5, 90) + b"\x00"
hdr = struct.pack("<IBBHIIQI", 0x31504446, 1, 8, 1, 0, 12345, 1, 0) + b"\x00" * 4
s.sendto(hdr + body + b"\x00" * 16, (sys.argv[1], int(sys.argv[2])))
PY
sleep 1
[ "$(grep -c "head offset" "$work/master.log" || true)" = "$before" ] || fail "a forged control moved the head"
echo "ok: a control with a wrong MAC was not acted on"
kill "$master" 2>/dev/null || true
echo "console_cluster_controls: pause, resume, recentre, stereo and restart act on a cluster through the console"
