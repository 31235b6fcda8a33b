// js.library_api: the script API the library scene uses, and its errors (each one line naming
// the function): the VLF plugin's dynamic objects (vlf.volume/dynamicBox/dynamicAvatar/setPose/
// setMode/drawDynamic/timing/timings), the physics plugin, the avatar plugin's setHandPath and
// its C mesh interface as the VLF plugin sees it. Bakes a small library (seconds); one frame
// drawn checks that a dynamic box is lit by the irradiance volume (its top brighter than its side).
// Run by CTest (tests/e2e/CMakeLists.txt) with --set dir=scripts/scenes --set out=DIR.
var vlf, av, ph, box, who;
var dir = GetSetting("dir", "scripts/scenes"), out = GetSetting("out", ".");
var eye = [0, 2.0, 1.6], target = [0, 1.0, 0];
function caught(f) {
  try { f(); } catch (e) { return String(e); }
  return "";
}
function has(s, part, what) { assert(s.indexOf(part) >= 0, what + ": " + s); }

function OnInit() {
  vlf = LoadPlugin("vlf");
  ph = LoadPlugin("physics");
  has(caught(function () { vlf.volume(4, 4, 4); }), "nothing loaded", "volume before load");
  has(caught(function () { vlf.bake(dir + "/library.obj", out + "/x.vlf", 2, 8, 1, "shiny"); }),
      "flag 'shiny'", "bad bake flag");
  // A bake without emitter visibility: the dynamic passes refuse it with the flag to use.
  vlf.bake(dir + "/library.obj", out + "/plain.vlf", 2, 16, 2);
  vlf.load(out + "/plain.vlf");
  vlf.dynamicBox(0.1, 0.1, 0.1, 1, 0, 0);
  has(caught(function () { vlf.drawDynamic(0, 1, 2, 0, 1, 0, 50); }), "emitter-visibility",
      "drawDynamic without emitter visibility");
  vlf.bake(dir + "/library.obj", out + "/api.vlf", 2, 24, 4, "emitter-visibility");
  vlf.load(out + "/api.vlf");  // drops the objects of the VLF before
  has(caught(function () { vlf.setPose(0, 0, 0, 0); }), "no dynamic object 0", "objects reset by load");
  has(caught(function () { vlf.volume(0, 4, 4); }), "1..256", "volume size");
  has(caught(function () { vlf.volume(out + "/missing.irv"); }), "missing.irv", "volume file");
  has(vlf.volume(6, 3, 5, 4), "irradiance volume 6 x 3 x 5", "volume built");
  has(caught(function () { vlf.dynamicBox(0, 1, 1, 1, 1, 1); }), "half extents", "box size");
  has(caught(function () { vlf.dynamicBox(1, 1, 1, 1, 1, 1, "sideways"); }), "mode 'sideways'", "box mode");
  has(caught(function () { vlf.dynamicBox(1, 1, 1, 1, 1); }), "expected 6 arguments", "box args");
  // A green box in front of the camera, lit by the volume.
  box = vlf.dynamicBox(0.15, 0.15, 0.15, 0.1, 0.9, 0.1, "direct");
  assert(box === 0, "first object id 0");
  vlf.setPose(box, 0, 1.0, 0, 0, Math.sin(0.3), 0, Math.cos(0.3));
  has(caught(function () { vlf.setPose(box, 0, 1, 0, 0, 0, 0, 0); }), "quaternion is zero", "zero quaternion");
  has(caught(function () { vlf.setPose(7, 0, 1, 0); }), "no dynamic object 7", "object id");
  has(caught(function () { vlf.setMode(box, "x"); }), "mode 'x'", "setMode");
  has(caught(function () { vlf.dynamicAvatar(0); }), "avatar plugin is not loaded", "avatar before LoadPlugin");
  av = LoadPlugin("avatar");
  has(caught(function () { vlf.dynamicAvatar(3); }), "no character 3", "avatar id");
  who = av.load(dir + "/library_avatar.gltf");
  has(caught(function () { av.setHandPath(who, "left", dir + "/library_hand_left.csv"); }), "setArm first",
      "hand path before setArm");
  av.setArm(who, "left", "shoulder_L", "elbow_L", "hand_L");
  has(caught(function () { av.setHandPath(who, "left", out + "/none.csv"); }), "none.csv", "hand path file");
  // A malformed pose log (library_bad_hand.csv: a word for a number on line 3): one line naming
  // the file and the line.
  var bad = caught(function () { av.setHandPath(who, "left", dir + "/library_bad_hand.csv"); });
  has(bad, "library_bad_hand.csv", "bad hand path names its file");
  has(bad, ":3", "bad hand path names its line");
  assert(av.setHandPath(who, "left", dir + "/library_hand_left.csv") === 301, "301 hand samples");
  av.setBody(who, 0, 0, 0, 0);
  av.update(who, 0.5);
  // The hand follows the path's sample at 0.5 s (model frame = world here): x 0.25.
  var hand = JSON.parse(av.bone(who, "hand_L")).translation;
  assert(Math.abs(hand[0] - 0.25) < 0.01, "left hand at the path's x: " + hand);
  var avatarObj = vlf.dynamicAvatar(who, "hidden");
  assert(avatarObj === 1, "avatar object id 1");
  // physics
  has(caught(function () { ph.box(0.1, -1, 0.1, 1, 0, 0, 0); }), "half extents", "physics box size");
  has(caught(function () { ph.box(0.1, 0.1, 0.1, 1, 0, 0); }), "physics.box(", "physics box args");
  has(caught(function () { ph.pose(0); }), "no body 0", "physics pose id");
  has(caught(function () { ph.step(5); }), "0..1 seconds", "physics step");
  var b = ph.box(0.1, 0.1, 0.1, 1, 0, 1, 0);
  ph.step(0.25);
  var p = ph.pose(b).split(" ").map(Number);
  assert(Math.abs(p[1] - (1 - 0.5 * 9.81 * 0.0625)) < 0.02, "free fall: " + p);
  has(caught(function () { vlf.shadowOptions(8, 6, 8); }), "map size 16..4096", "shadow options");
  vlf.shadowOptions(256, 4, 4);
  vlf.timing(1);
  has(caught(function () { vlf.drawDynamic(0, 1, 2, 0, 1, 2, 50); }), "bad camera", "drawDynamic camera");
  SetCamera(eye, target, [0, 1, 0], 50);
  Clear(0, 0, 0, 1);
}

var frames = 0;
function OnDraw() {
  vlf.draw(eye[0], eye[1], eye[2], target[0], target[1], target[2], 50);
  vlf.drawDynamic(eye[0], eye[1], eye[2], target[0], target[1], target[2], 50);
  has(caught(function () { vlf.dynamicBox(1, 1, 1, 1, 1, 1); }), "before drawDynamic", "adding late");
  has(caught(function () { vlf.shadowOptions(512, 6, 8); }), "before the first drawDynamic", "late shadow options");
  ++frames;
}

function OnFrame() {
  if (frames !== 1) return;
  // The box lit by the volume (the light is on the ceiling): its top face (projecting to
  // (64, 54)) gets more light than its side facing the camera ((70, 69)); with a constant
  // radiance they would be equal. Both green.
  var top = ReadPixel(64, 54), side = ReadPixel(70, 69);
  assert(top[1] > 2 * top[0] && side[1] > 2 * side[0] && side[1] > 10, "green faces: " + top + " / " + side);
  assert(top[1] > 1.4 * side[1], "top face brighter than the side: " + top + " / " + side);
  var t = JSON.parse(vlf.timings(0));
  assert(t.frames === 1 && t.total.median > 0 && t.shadow.median >= 0, "timings: " + vlf.timings(0));
}
