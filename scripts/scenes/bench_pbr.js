// Per-frame cost of the "pbr" shading with all five glTF textures against base colour only
// (docs/performance.md "PBR textures"; tests/bench/host_pbr_bench.sh writes the models and
// runs both side by side). The model's quad fills the frame under an orthographic camera, lit
// by a directional light and the ambient; every frame after the first is read back (one
// ReadPixel turns that on), so the frame time holds the frame's GL work.
//   glcave-host scripts/scenes/bench_pbr.js --set model=FILE.gltf --frames 200 --stats
function OnInit() {
  var model = GetSetting("model", "");
  if (model === "") throw new Error("bench_pbr.js: --set model=FILE.gltf");
  LoadGltf(model);
  SetShadingModel(GetSetting("shading", "pbr"));
  SetCamera([0, 0, 2], [0, 0, 0], [0, 1, 0]);
  SetOrthographic(1, 0.75, 0.1, 10);
  var sun = CreateNode("sun");
  sun.rotate(0, 1, 0, 30);
  sun.setLight({type: "directional", intensity: 0.8});
  SetAmbient(0.3, 0.3, 0.3);
  Clear(0, 0, 0, 1);
}
var frame = 0;
function OnFrame() {
  if (++frame === 2) ReadPixel(0, 0);  // from now on every frame is read back
}
