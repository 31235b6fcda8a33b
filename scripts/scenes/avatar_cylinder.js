// An animated Cal3D character for the avatar's measurements: a synthetic cylinder (written with
// CalSaver by the plugin) of `bones` bones, `around` x (`rings` + 1) vertices, bending through
// CalMixer, skinned on the GPU with `skinning` (lbs or dqs), optionally `count` copies side by
// side. Used by tests/e2e/avatar_*.sh (wire bytes per frame, slave replay) and the skinning
// benchmark in docs/performance.md.
//   glcave-host scripts/scenes/avatar_cylinder.js --set rings=31 --set around=32 --frames 60
var av, ids = [];
var bones = GetSetting("bones", 8), around = GetSetting("around", 32), rings = GetSetting("rings", 31);
var skinning = GetSetting("skinning", "lbs"), count = GetSetting("count", 1);

function OnInit() {
  av = LoadPlugin("avatar");
  for (var i = 0; i < count; ++i) {
    var id = av.cylinder(bones, around, rings);
    av.setSkinning(id, skinning);
    av.blendCycle(id, "bend", 1.0, 0.0);
    var per_row = Math.ceil(Math.sqrt(count));
    av.setBody(id, (i % per_row) * 0.6 - 1, 0.2 + Math.floor(i / per_row) * 0.6 - 0.5, 0, 0);
    av.update(id, 0);
    ids.push(id);
  }
  var info = JSON.parse(av.info(ids[0]));
  log("avatar_cylinder: " + count + " x " + info.vertices + " vertices, " + info.bones + " bones, " +
      info.batches + " palette batch(es), " + skinning);
  SetCamera([0, 0.5, 4.5], [0, 0, 0], [0, 1, 0], 45);
  av.setCamera(0, 0.5, 4.5, 0, 0, 0, 45);
  Clear(0.1, 0.1, 0.15, 1);
}

function OnFrame(dt) {
  for (var i = 0; i < ids.length; ++i) av.update(ids[i], dt);
}

function OnDraw() {
  for (var i = 0; i < ids.length; ++i) av.draw(ids[i]);
}
