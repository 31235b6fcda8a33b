// A glTF viewer: loads the model given with --set model=PATH (default: the test scene),
// frames it and orbits around it.
//   glcave-host scripts/scenes/gltf_viewer.js --set model=scene.gltf --frames 120 --dump out
var model, centre, radius;

function OnInit() {
  var path = GetSetting("model", "../tests/assets/two_quads.gltf");
  model = LoadGltf(path);
  centre = [0, 1, 2].map(function (k) { return (model.min[k] + model.max[k]) / 2; });
  var size = [0, 1, 2].map(function (k) { return model.max[k] - model.min[k]; });
  radius = Math.max(size[0], size[1], size[2], 1e-3) * 1.5;
  log("loaded", path + ":", model.meshes, "meshes,", model.nodes, "nodes");
  Clear(0.1, 0.1, 0.12, 1);
}

function OnFrame(dt) {
  var a = Time() * 0.5;  // radians per second
  var eye = [centre[0] + radius * Math.sin(a), centre[1] + radius * 0.3, centre[2] + radius * Math.cos(a)];
  SetCamera(eye, centre, [0, 1, 0], 45);
}
