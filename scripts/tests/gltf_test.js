// The scene API: a glTF file loaded, a camera set, and the drawn frame read back: the red
// quad is left of centre, the green one right, the background is the clear colour.
var scene, checked = false;

function OnInit() {
  scene = LoadGltf("assets/two_quads.gltf");
  assert(scene.meshes === 2, "two meshes, got " + scene.meshes);
  assert(scene.nodes === 2, "two nodes");
  assert(Math.abs(scene.min[0] + 2.2) < 1e-6 && Math.abs(scene.max[0] - 2.2) < 1e-6, "x bounds");
  SetCamera([0, 0, 5], [0, 0, 0], [0, 1, 0], 50);
  Clear(0, 0, 1, 1);
  var caught = "";
  try { LoadGltf("assets/missing_buffer.gltf"); } catch (e) { caught = String(e); }
  assert(caught.indexOf("missing_buffer.gltf") >= 0, "missing buffer names the file: " + caught);
  caught = "";
  try { SetCamera([0, 0], [0, 0, 0], [0, 1, 0], 50); } catch (e) { caught = String(e); }
  assert(caught.indexOf("are [x, y, z]") >= 0, "bad camera argument: " + caught);
}

function OnFrame(dt) {
  if (Time() < 2 / 60) return;  // frame 1 is drawn after the first OnFrame
  var left = ReadPixel(160, 240), right = ReadPixel(480, 240), corner = ReadPixel(5, 5);
  assert(left[0] > 150 && left[1] < 80, "left quad red: " + left);
  assert(right[1] > 150 && right[0] < 80, "right quad green: " + right);
  assert(corner[2] === 255 && corner[0] === 0, "background is the clear colour: " + corner);
  checked = true;
  Exit();
}

function OnExit() { assert(checked, "the frame was checked"); }
