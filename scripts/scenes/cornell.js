// The Cornell box (converted from ../shared/assets/cornell-box by make_cornell_gltf.py) seen
// from the classic camera: eye (0, 1, 3.9), looking at (0, 1, 0), 40 degrees vertical field
// of view. Shaded directly for now; it becomes the VLF scene when the VLF plugin lands.
//   glcave-host scripts/scenes/cornell.js --size 256x256 --frames 1 --dump out
function OnInit() {
  var box = LoadGltf("assets/cornell_box.gltf");
  log("Cornell box:", box.meshes, "meshes, bounds", box.min, "to", box.max);
  SetCamera([0, 1, 3.9], [0, 1, 0], [0, 1, 0], 40);
  Clear(0, 0, 0, 1);
}
