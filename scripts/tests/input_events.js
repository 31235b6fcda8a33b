// Input (js.input_events): keyboard and mouse replayed from assets/input_events.jsonl
// (--events), the head from the pose log assets/head_poses.csv and the left hand fixed
// (--tracker). Run: glcave-host input_events.js --events assets/input_events.jsonl
//   --tracker log:assets/head_poses.csv --tracker left=fixed:0.3,1.2,-0.4 --frames 30
var got = [], trackerEvents = {}, checkedMid = false;
function close(a, b, tol) {
  for (var i = 0; i < b.length; ++i) if (Math.abs(a[i] - b[i]) > tol) return false;
  return true;
}
function OnEvent(type, args) {
  if (type === "tracker") {
    trackerEvents[args.name] = (trackerEvents[args.name] || 0) + 1;
    return;
  }
  got.push({type: type, args: args, t: Time()});
}
function OnInit() {
  var names = Tracker.names();
  assert(names.length === 2 && names[0] === "head" && names[1] === "left", "two trackers: " + names);
  assert(Tracker.hand("right") === null, "no right hand tracked");
  var caught = "";
  try { Tracker.hand("middle"); } catch (e) { caught = String(e); }
  assert(caught.indexOf("left or right") >= 0, "hand names: " + caught);
  caught = "";
  try { KeyDown("Hyper"); } catch (e) { caught = String(e); }
  assert(caught.indexOf("not a key name") >= 0, "KeyDown of an unknown key: " + caught);
}
function OnFrame() {
  var t = Time();
  if (Math.abs(t - 4 / 60) < 1e-9) {  // after the shift-A press at 0.05 s (frame 3)
    assert(got.length === 1 && got[0].type === "keydown" && got[0].args.key === "A", "key down first");
    assert(got[0].args.shift === true && got[0].args.ctrl === false, "with shift");
    assert(Math.abs(got[0].t - 3 / 60) < 1e-9, "delivered at the first frame at or after t: " + got[0].t);
    assert(KeyDown("A") && KeyDown("a") && !KeyDown("B"), "KeyDown follows the key");
  }
  if (Math.abs(t - 0.15) < 1e-9) {
    assert(MouseButton("left") && !MouseButton("right"), "left button held");
    assert(close(MousePosition(), [100, 50], 0), "mouse position: " + MousePosition());
  }
  if (Math.abs(t - 0.25) < 1e-9) {
    var h = Tracker.head();
    assert(close(h.position, [0.5, 1.7, 0], 1e-6), "head halfway along the log: " + h.position);
    checkedMid = true;
  }
}
function OnExit() {
  var types = [];
  for (var i = 0; i < got.length; ++i) types.push(got[i].type);
  assert(types.join() === "keydown,mousemove,mousedown,mouseup,keyup,wheel,keydown",
         "every event in order: " + types.join());
  assert(got[2].args.button === "left" && got[2].args.x === 100 && got[2].args.y === 50,
         "mousedown carries the position: " + JSON.stringify(got[2].args));
  assert(got[3].args.x === 110 && got[3].args.y === 60, "mouseup moved the mouse");
  assert(got[4].args.key === "A" && !KeyDown("A"), "key up (named in lower case in the file)");
  assert(got[5].args.dy === -1 && got[5].args.x === 110, "wheel: " + JSON.stringify(got[5].args));
  assert(got[6].args.key === "Space" && KeyDown("Space"), "Space still held");
  var h = Tracker.head();
  assert(close(h.position, [1, 1.7, 0], 1e-6), "head at the log's last pose: " + h.position);
  assert(close(h.orientation, [0, Math.SQRT1_2, 0, Math.SQRT1_2], 1e-6), "quaternion x, y, z, w");
  assert(close(h.forward, [-1, 0, 0], 1e-6), "turned 90 degrees left: forward -x: " + h.forward);
  var l = Tracker.hand("left");
  assert(close(l.position, [0.3, 1.2, -0.4], 1e-6) && close(l.forward, [0, 0, -1], 1e-9), "left hand fixed");
  assert(trackerEvents.left === 1, "a fixed pose is announced once: " + trackerEvents.left);
  // The log moves for 0.5 s = 30 frames, then holds: an event each frame it changed.
  assert(trackerEvents.head >= 29, "the moving head: " + trackerEvents.head + " events");
  assert(checkedMid, "the mid-log pose was checked");
}
