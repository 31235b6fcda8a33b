// The shim's head and hands (js.tracker_env): run with GLCAVE_HEAD=0.1,1.6,0.2,
// GLCAVE_HAND_LEFT=path and GLCAVE_HAND_RIGHT=0.3,1.1,-0.2 in the environment (what glcave
// run sets from the CAVE config) and --tracker right=fixed:0,1,0, Tracker has the head and
// the left hand from the environment and keeps the right hand --tracker gave.
function near(a, b, tol) {
  for (var i = 0; i < b.length; ++i) if (Math.abs(a[i] - b[i]) > tol) return false;
  return true;
}
function OnInit() {
  var names = Tracker.names().slice().sort();
  assert(names.join(",") === "head,left,right", "head and both hands tracked: " + names);
  var h = Tracker.head(), l = Tracker.hand("left"), r = Tracker.hand("right");
  assert(near(h.position, [0.1, 1.6, 0.2], 1e-6), "the head from GLCAVE_HEAD: " + h.position);
  assert(near(r.position, [0, 1, 0], 1e-6), "--tracker wins over GLCAVE_HAND_RIGHT: " + r.position);
  var d = Math.sqrt(Math.pow(l.position[0] - 0.1, 2) + Math.pow(l.position[1] - 1.6, 2) +
                    Math.pow(l.position[2] - 0.2, 2));
  assert(d > 0.4 && d < 0.65, "the 'path' left hand beside the head: " + d.toFixed(3) + " m");
  assert(l.position[0] < 0.1, "on the head's left (it looks down -z): " + l.position);
  Exit();
}
