// The avatar plugin's assimp route (CTest js.avatar_assimp, registered in avatar/CMakeLists.txt):
// assimp-testmodels' BCN_Epileptic.X (--set model=PATH) loaded with options, its bones and
// animation named, the arm chain of docs/avatar.md's bone map driven by IK, drawn; the bad
// calls of this route raising one line each. SKIPPED (logged, passes) where the file is absent.
var av, who = -1, frames = 0;
var model = GetSetting("model", "/usr/share/assimp/models/X/BCN_Epileptic.X");

function caught(f) {
  try { f(); } catch (e) { return String(e); }
  return "";
}
function near(a, b, eps) { return Math.abs(a - b) <= eps; }

function OnInit() {
  av = LoadPlugin("avatar");
  var e;
  e = caught(function () { av.load("nothere.x"); });
  assert(e.indexOf("avatar.load: nothere.x: file not found") >= 0, e);
  e = caught(function () { av.load(model, "up=w"); });
  assert(e.indexOf("option up='w': expected y or z") >= 0, e);
  e = caught(function () { av.load("some.gltf", "ground"); });
  assert(e.indexOf("options are for the formats read through assimp (.x .fbx") >= 0, e);
  e = caught(function () { av.load("model.obj"); });
  assert(e.indexOf("or a skinned mesh assimp reads (.x .fbx") >= 0, e);
  e = caught(function () { who = av.load(model, "ground"); });
  if (e.indexOf("file not found") >= 0) {
    log("SKIPPED: missing " + model + " (Debian package assimp-testmodels)");
    return;
  }
  assert(e === "", e);
  var info = JSON.parse(av.info(who));
  assert(info.format === "assimp" && info.vertices === 3014 && info.bones === 54 &&
         info.animations.length === 1 && info.animations[0] === "Epileptisch", "BCN_Epileptic.X: " + av.info(who));
  // The procedural walk (avatar/procedural_walk.h): added as "walk", its bad calls one line.
  e = caught(function () { av.walk(who, "B_Hip_Left", "B_Shin_Left", "B_Hip_Right", "B_Knee_Right"); });
  assert(e.indexOf("avatar.walk: walk: no bone 'B_Shin_Left' in the skeleton") >= 0, e);
  e = caught(function () { av.walk(who, "B_Hip_Left", "B_Knee_Left", "B_Hip_Right", "B_Knee_Right", 0); });
  assert(e.indexOf("walk: period 0.000000 s is not in (0.05, 60)") >= 0, e);
  av.walk(who, "B_Hip_Left", "B_Knee_Left", "B_Hip_Right", "B_Knee_Right", 1.2, 20, 40);
  info = JSON.parse(av.info(who));
  assert(info.animations.length === 2 && info.animations[1] === "walk", "walk added: " + av.info(who));
  e = caught(function () { av.walk(who, "B_Hip_Left", "B_Knee_Left", "B_Hip_Right", "B_Knee_Right"); });
  assert(e.indexOf("an animation 'walk' is there already") >= 0, e);
  // The body walk (the ninth argument, docs/avatar.md): feet, pelvis, spine, arms by bone name,
  // on a second copy; its bad items one line each.
  var body = "ankles=B_Ankle_Left,B_Ankle_Right toes=B_Toe_Left,B_Toe_Right pelvis=B_Root_Pelvis_L " +
             "spine=B_Spine1 arms=B_UpperArm_Left,B_ForeArm_Left,B_UpperArm_Right,B_ForeArm_Right";
  var body2 = av.load(model, "ground");
  function walk2(b) { av.walk(body2, "B_Hip_Left", "B_Knee_Left", "B_Hip_Right", "B_Knee_Right", 1.1, 22, 45, b); }
  e = caught(function () { walk2("ankles=B_Ankle_Left"); });
  assert(e.indexOf("avatar.walk: body item 'ankles=B_Ankle_Left': expected two bone names L,R") >= 0, e);
  e = caught(function () { walk2(body + " bob=low"); });
  assert(e.indexOf("avatar.walk: body item 'bob=low': expected a number") >= 0, e);
  e = caught(function () { walk2("wings=2"); });
  assert(e.indexOf("avatar.walk: body item 'wings=2': unknown key") >= 0, e);
  e = caught(function () { walk2("pelvis=B_Pelvis"); });
  assert(e.indexOf("avatar.walk: walk: no bone 'B_Pelvis' in the skeleton") >= 0, e);
  assert(JSON.parse(av.info(body2)).animations.length === 1, "bad walks add nothing: " + av.info(body2));
  walk2(body + " bob=0.02 arm=15");
  assert(JSON.parse(av.info(body2)).animations[1] === "walk", "body walk added: " + av.info(body2));
  var rest2 = JSON.parse(av.capture(body2));
  av.blendCycle(body2, "walk", 1, 0);
  av.update(body2, 0);
  av.update(body2, 1.1 / 4);  // the left heel strike: the pelvis 0.02 m down, the feet on the floor
  var strike = JSON.parse(av.capture(body2));
  assert(strike.min[1] > -0.002 && strike.min[1] < 0.05, "feet at the floor: " + av.capture(body2));
  assert(near(rest2.max[1] - strike.max[1], 0.02, 0.006), "the body 0.02 m down: " + av.capture(body2));
  log("walk body: lowest point " + strike.min[1].toFixed(4) + " m at the left heel strike, the top " + (rest2.max[1] - strike.max[1]).toFixed(4) + " m lower than at rest");
  var b = JSON.parse(av.capture(who));  // the grounded rest pose
  assert(near(b.min[1], 0, 1e-4) && b.max[1] > 1.7 && b.max[1] < 1.9, "stands on y = 0: " + av.capture(who));
  av.blendCycle(who, "Epileptisch", 1, 0);
  av.update(who, 0);
  av.update(who, 1.6);  // the top of the jump
  var up = JSON.parse(av.capture(who));
  assert(up.min[1] > 0.2, "it jumps: " + av.capture(who));
  // The bone map: shoulder, elbow, hand of each arm.
  av.setBody(who, 0.5, 0, -1, 30);
  av.setArm(who, "left", "B_UpperArm_Left", "B_ForeArm_Left", "B_Hand_Left");
  av.setArm(who, "right", "B_UpperArm_Right", "B_ForeArm_Right", "B_Hand_Right");
  var s = JSON.parse(av.bone(who, "B_UpperArm_Left")).translation;
  var t = [s[0] + 0.1, s[1] + 0.2, s[2] + 0.3];
  av.setIkTarget(who, "left", t[0], t[1], t[2], 1, -1, 0);
  av.update(who, 0.1);
  var hand = JSON.parse(av.bone(who, "B_Hand_Left")).translation;
  assert(near(hand[0], t[0], 1e-3) && near(hand[1], t[1], 1e-3) && near(hand[2], t[2], 1e-3),
         "left hand at the target " + t + ": " + hand);
  e = caught(function () { av.setArm(who, "right", "B_UpperArm_Right", "B_Hand_Right", "B_ForeArm_Right"); });
  assert(e.indexOf("the elbow must be a child of the shoulder") >= 0, e);
  // Looking at the chest (B_Spine3), wherever the jump has taken it.
  var chest = JSON.parse(av.bone(who, "B_Spine3")).translation;
  SetCamera([chest[0], chest[1] + 0.2, chest[2] + 3], chest, [0, 1, 0], 45);
  av.setCamera(chest[0], chest[1] + 0.2, chest[2] + 3, chest[0], chest[1], chest[2], 45);
  Clear(0, 0, 0, 1);
}

function OnFrame(dt) {
  frames++;
  if (who >= 0 && frames > 3) av.update(who, dt);  // still until the centre is read
  if (who >= 0 && frames === 3) {
    var c = ReadPixel(320, 240);
    assert(c[0] + c[1] + c[2] > 60, "the character is drawn at the centre: " + c);
  }
}

function OnDraw() {
  if (who >= 0) av.draw(who);
}
