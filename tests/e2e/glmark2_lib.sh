# Helpers of the glmark2 e2e tests (sourced after lib.sh).

# glmark2_scenes: prints glmark2's default benchmark, one scene description per line
# ("build:use-vbo=false", "jellyfish", ...), from a run of every default scene for 0.01 s
# without the shim (so the list is the installed glmark2's own, not a copy).
glmark2_scenes() {
  timeout 120 glmark2 -s 160x120 -b :duration=0.01 2>/dev/null |
    sed -n 's/^\[\([a-z0-9-]*\)\] \(.*\): FPS.*/\1 \2/p' |
    while read -r name opts; do
      if [ "$opts" = "<default>" ]; then echo "$name"; else echo "$name:$opts"; fi
    done
}

# drop_unswapped MASTER_DIR REPLAY_DIR: the replay dumps one more frame than the master when
# the program made GL calls after its last swap (glmark2 deletes its objects): the shim sends
# them as a last frame at exit, which the master never swapped, so it has no master frame.
# Removes that one frame; fails if the replay has any other frame without a master one.
# (The master's frames may start after 1, as a replay --from F's do: the extra one is the
# one after the master's highest.)
drop_unswapped() {
  local m=$1 r=$2 nm nr last top
  nm=$(ls "$m" | grep -c '^frame_.*\.png$' || true)
  nr=$(ls "$r" | grep -c '^frame_.*\.png$' || true)
  top=$(ls "$m" | grep '^frame_.*\.png$' | sort | tail -1 | sed 's/^frame_0*\([0-9]*\)\.png$/\1/')
  last=$(printf 'frame_%06d.png' $((${top:-0} + 1)))
  if [ "$nr" -eq $((nm + 1)) ] && [ -e "$r/$last" ]; then rm "$r/$last"; nr=$nm; fi
  [ "$nr" -eq "$nm" ] || fail "the master dumped $nm frames, the replay $nr"
}
