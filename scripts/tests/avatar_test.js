// The avatar plugin (avatar/plugin): a synthetic Cal3D cylinder animated by CalMixer, skinned
// on the GPU (LBS and DQS), an arm posed by IK, the body placed from a tracked pose; the
// shared Cal3D and glTF assets loaded (skipped with a message where ../shared/assets is
// absent); every bad call raising one line; and the character drawn in OnDraw.
var av, cyl, frames = 0, drawn = false;

function caught(f) {
  try { f(); } catch (e) { return String(e); }
  return "";
}
function near(a, b, eps) { return Math.abs(a - b) <= eps; }

// Where ../shared/assets is from the directory CTest runs the host in (build/scripts).
function assets() {
  var tries = ["../../../shared/assets", "../../shared/assets", "../shared/assets"];
  for (var i = 0; i < tries.length; ++i)
    if (caught(function () { av.unload(av.load(tries[i] + "/gltf/SimpleSkin.gltf")); }) === "") return tries[i];
  return null;
}

function OnInit() {
  av = LoadPlugin("avatar");
  assert(av.version === "1.0", "plugin version");
  cyl = av.cylinder(3, 16, 20);
  var info = JSON.parse(av.info(cyl));
  assert(info.vertices === 21 * 16 && info.bones === 3 && info.triangles === 640, "cylinder: " + av.info(cyl));
  assert(info.animations.length === 1 && info.animations[0] === "bend", "animation named by its file");
  assert(info.format === "cal3d" && info.skinning === "lbs", "defaults: " + av.info(cyl));

  // The mixer bends the cylinder: its GPU-skinned bounds leave the bind pose's.
  var bind = JSON.parse(av.capture(cyl));
  assert(near(bind.max[0], 2, 1e-5) && near(bind.min[1], -0.25, 1e-5), "bind bounds " + av.capture(cyl));
  av.blendCycle(cyl, "bend", 1.0, 0.0);
  av.update(cyl, 0);  // CalMixer starts a first cycle's clock on the update after blendCycle
  av.update(cyl, 1.0);
  var bent = JSON.parse(av.capture(cyl));
  assert(bent.max[0] < 1.9 && bent.min[1] < -0.5, "bent bounds " + av.capture(cyl));
  av.setSkinning(cyl, "dqs");
  assert(av.skinning(cyl) === "dqs", "switched to DQS");
  var dq = JSON.parse(av.capture(cyl));
  assert(near(dq.max[0], bent.max[0], 0.05) && dq.min[1] < -0.5, "DQS bends alike " + av.capture(cyl));
  av.clearCycle(cyl, "bend", 0.0);
  av.executeAction(cyl, "bend", 0.1, 0.1);

  // IK: the hand bone reaches a target within 1 mm, in world space with the body moved.
  av.setBody(cyl, 1, 0, 0, 90);
  av.setArm(cyl, "right", "bone0", "bone1", "bone2");
  av.setIkTarget(cyl, "right", 1.3, 0.5, -0.6, 0, 0, 1);
  av.update(cyl, 0.1);
  var hand = JSON.parse(av.bone(cyl, "bone2")).translation;
  assert(near(hand[0], 1.3, 1e-3) && near(hand[1], 0.5, 1e-3) && near(hand[2], -0.6, 1e-3),
         "hand at the target: " + hand);
  var root = JSON.parse(av.bone(cyl, "bone0")).translation;
  assert(near(root[0], 1, 1e-5) && near(root[2], 0, 1e-5), "body position: " + root);
  av.clearIkTarget(cyl, "right");
  av.setBoneRotation(cyl, "bone1", 0, 0, Math.sin(Math.PI / 4), Math.cos(Math.PI / 4));
  av.update(cyl, 0);
  var r = JSON.parse(av.bone(cyl, "bone1")).rotation;
  assert(av.boneCount(cyl) === 3 && av.boneName(cyl, 2) === "bone2", "bone names");
  av.clearBoneRotation(cyl, "bone1");
  av.setBody(cyl, 0, 0, 0, 0);
  av.setHead(cyl, "bone2", 0, 0, 0, 1);  // a tracked head: identity in the world
  av.update(cyl, 0);
  r = JSON.parse(av.bone(cyl, "bone2")).rotation;
  assert(near(Math.abs(r[3]), 1, 1e-5), "head rotation from the tracker: " + r);

  // Bad calls: one line each.
  var e;
  e = caught(function () { av.load("nothere.cfg"); });
  assert(e.indexOf("avatar.load: nothere.cfg: cannot open the model file") >= 0, e);
  e = caught(function () { av.load("model.obj"); });
  assert(e.indexOf("expected a Cal3D .cfg, .xsf or .csf, or a glTF .gltf/.glb") >= 0, e);
  e = caught(function () { av.blendCycle(cyl, "walk", 1, 0.3); });
  assert(e.indexOf("avatar.blendCycle: no animation 'walk' (loaded: bend)") >= 0, e);
  e = caught(function () { av.setSkinning(cyl, "sdef"); });
  assert(e.indexOf("'sdef' is not \"lbs\" or \"dqs\"") >= 0, e);
  e = caught(function () { av.update(42, 0.1); });
  assert(e.indexOf("avatar.update: no character 42") >= 0, e);
  e = caught(function () { av.bone(cyl, "nose"); });
  assert(e.indexOf("no bone 'nose'") >= 0, e);
  e = caught(function () { av.setArm(cyl, "left", "bone0", "bone2", "bone1"); });
  assert(e.indexOf("the elbow must be a child of the shoulder") >= 0, e);
  e = caught(function () { av.setShader(cyl, "fragment", "#version 330 core\nvoid main() { oops }"); });
  assert(e.indexOf("fragment shader (lbs, draw) does not compile") >= 0, e);
  e = caught(function () { av.update(cyl, "soon"); });
  assert(e.indexOf("argument 2 must be a number") >= 0, e);

  // The shared assets.
  var dir = assets();
  if (dir === null) {
    log("SKIPPED: the shared assets (../shared/assets) are not there");
  } else {
    var base = av.load(dir + "/cal3d-base/base.xsf");  // with base.xmf, .xaf, .xrf beside it
    var bi = JSON.parse(av.info(base));
    assert(bi.bones === 19 && bi.vertices === 24, "base: " + av.info(base));
    assert(bi.warnings.length === 2 && bi.warnings[0].indexOf("NUMBONES=\"12\" but the file has 19") >= 0 &&
           bi.warnings[1].indexOf("texture 'texture.tga' not found") >= 0, "quirks reported: " + bi.warnings);
    av.blendCycle(base, "base", 1, 0);
    av.update(base, 0.5);
    var skin = av.load(dir + "/gltf/SimpleSkin.gltf");
    var si = JSON.parse(av.info(skin));
    assert(si.format === "gltf" && si.bones === 2 && si.vertices === 10, "SimpleSkin: " + av.info(skin));
    av.blendCycle(skin, "animation0", 1, 0);
    av.update(skin, 1.0);  // key 2: 90 degrees about z
    var q = JSON.parse(av.bone(skin, "node2")).rotation;
    assert(near(q[2], 0.7071, 1e-3) && near(q[3], 0.7071, 1e-3), "SimpleSkin joint at t = 1: " + q);
    av.update(skin, 3.0);  // t = 4: key 8, -90 degrees
    q = JSON.parse(av.bone(skin, "node2")).rotation;
    var s = q[3] < 0 ? -1 : 1;  // q and -q are the same rotation
    assert(near(s * q[2], -0.7071, 1e-3) && near(s * q[3], 0.7071, 1e-3), "SimpleSkin joint at t = 4: " + q);
    var bounds = JSON.parse(av.capture(skin));
    assert(bounds.max[0] > 0.9, "the skin bends with its joint: " + av.capture(skin));
    av.unload(base);
    av.unload(skin);
  }
  SetCamera([1, 1, 4], [1, 0, 0], [0, 1, 0], 45);
  av.setCamera(1, 1, 4, 1, 0, 0, 45);
  av.setSkinning(cyl, "lbs");
  Clear(0, 0, 0, 1);
}

function OnFrame(dt) {
  frames++;
  av.update(cyl, dt);
  if (frames === 3) {
    var c = ReadPixel(320, 240);
    assert(c[0] > 40 && c[0] > c[2], "the character is drawn at the centre: " + c);
    assert(av.paletteBytes(cyl) === 3 * 48, "LBS uploads 48 bytes a bone: " + av.paletteBytes(cyl));
    av.setSkinning(cyl, "dqs");
  }
  if (frames === 5) {
    assert(av.paletteBytes(cyl) === 3 * 32, "DQS uploads 32 bytes a bone: " + av.paletteBytes(cyl));
    var c2 = ReadPixel(320, 240);
    assert(c2[0] > 40, "DQS draws it too: " + c2);
    // Shading replaced from the script: a flat blue fragment shader.
    av.setShader(cyl, "fragment", "#version 330 core\nout vec4 color;\nvoid main() { color = vec4(0.0, 0.0, 1.0, 1.0); }\n");
  }
  if (frames === 7) {
    var c3 = ReadPixel(320, 240);
    assert(c3[2] === 255 && c3[0] === 0 && c3[1] === 0, "the script's fragment shader draws: " + c3);
    av.setShader(cyl, "fragment", "");  // back to the built-in
  }
  if (frames === 9) {
    var c4 = ReadPixel(320, 240);
    assert(c4[0] > 40 && c4[2] < 200, "the built-in shader is back: " + c4);
    drawn = true;
    Exit();
  }
}

function OnDraw() { av.draw(cyl); }

function OnExit() { assert(drawn, "frames were checked"); }
