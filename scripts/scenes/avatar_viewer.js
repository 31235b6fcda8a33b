// A character viewer: loads the Cal3D (.cfg, or a .xsf/.csf with its files beside it) or glTF
// skin given with --set model=PATH (relative to the directory the host runs in), plays its
// first animation (or --set animation=NAME) as a cycle, skins it with --set skinning=lbs|dqs,
// frames it and orbits around it.
//   glcave-host scripts/scenes/avatar_viewer.js --set model=../shared/assets/gltf/SimpleSkin.gltf
//               --set skinning=dqs --frames 120 --dump out
var av, c, centre, radius;

function OnInit() {
  av = LoadPlugin("avatar");
  var path = GetSetting("model", "../shared/assets/gltf/SimpleSkin.gltf");
  c = av.load(path);
  var info = JSON.parse(av.info(c));
  av.setSkinning(c, GetSetting("skinning", "lbs"));
  var anim = GetSetting("animation", info.animations.length ? info.animations[0] : "");
  if (anim !== "") av.blendCycle(c, anim, 1.0, 0.0);
  var b = JSON.parse(av.capture(c));
  centre = [0, 1, 2].map(function (k) { return (b.min[k] + b.max[k]) / 2; });
  var size = [0, 1, 2].map(function (k) { return b.max[k] - b.min[k]; });
  radius = Math.max(size[0], size[1], size[2], 1e-3) * 1.6;
  log("loaded " + path + ": " + info.vertices + " vertices, " + info.bones + " bones, " +
      info.animations.length + " animation(s), playing '" + anim + "', " + av.skinning(c));
  Clear(0.1, 0.1, 0.12, 1);
}

function OnFrame(dt) {
  av.update(c, dt);
  var a = Time() * 0.3;  // radians per second
  var eye = [centre[0] + radius * Math.sin(a), centre[1] + radius * 0.3, centre[2] + radius * Math.cos(a)];
  SetCamera(eye, centre, [0, 1, 0], 45);
  av.setCamera(eye[0], eye[1], eye[2], centre[0], centre[1], centre[2], 45);
}

function OnDraw() { av.draw(c); }
