// The Cornell box with global illumination from the VLF plugin, drawn into glcave-host's own
// frame by vlf.draw in OnDraw (so under the shim it streams to the CAVE walls like the host's
// meshes). Bakes vlf_cornell_box.obj on first use (1.0 s here with the defaults below: 8
// directions, resolution 128, 16 iterations) or loads a .vlf given with --set vlf=FILE:
//   glcave-host scripts/scenes/vlf_cornell.js --size 256x256 --frames 1 --dump out
//   glcave-host scripts/scenes/vlf_cornell.js --set vlf=cb.vlf
// Plugin paths are the process's (run from the repository root). Settings: vlf (load this .vlf
// instead of baking), obj (the scene baked, default scripts/scenes/vlf_cornell_box.obj), out
// (where the bake goes, default vlf_cornell.vlf), directions/resolution/iterations (the bake's,
// default 8/128/16).
var vlf;
var eye = [0, 1, 3.9], target = [0, 1, 0], up = [0, 1, 0], fov = 40;

function OnInit() {
  vlf = LoadPlugin("vlf");
  var file = GetSetting("vlf", "");
  if (file === "") {
    file = GetSetting("out", "vlf_cornell.vlf");
    vlf.bake(GetSetting("obj", "scripts/scenes/vlf_cornell_box.obj"), file, Number(GetSetting("directions", "8")),
             Number(GetSetting("resolution", "128")), Number(GetSetting("iterations", "16")));
  }
  log("VLF Cornell box:", vlf.load(file));
  SetCamera(eye, target, up, fov);
  Clear(0, 0, 0, 1);
}

function OnDraw() {
  vlf.draw(eye[0], eye[1], eye[2], target[0], target[1], target[2], fov, up[0], up[1], up[2]);
}
