// vlf.draw among the host's own meshes: the host draws two quads in the plane z = 0 (red left,
// green right, scripts/tests/assets/two_quads.gltf) and vlf.draw the Cornell box around them,
// depth-tested against the host's depth. Where the green quad is nearer than the box's back
// wall it stays green; where the box's floor is nearer than the quad (the quad reaches below
// the floor) the floor covers it. Frames after the first check that vlf.draw put the host's GL
// state back (the host's quads still draw). Run by CTest as js.vlf_draw_depth.
var vlf;
var eye = [0, 1, 3.9], target = [0, 1, 0], fov = 40;

// Pixel of world point p for this camera (looking down -z from eye), x right, y down.
function pixelOf(p, w, h) {
  var d = eye[2] - p[2], t = Math.tan(fov * Math.PI / 360);
  return [Math.floor(w / 2 + (p[0] / d / t) * h / 2), Math.floor(h / 2 - ((p[1] - eye[1]) / d / t) * h / 2)];
}

function OnInit() {
  vlf = LoadPlugin("vlf");
  var out = GetSetting("out", "");
  vlf.bake(GetSetting("scene", ""), out + "/cb_depth.vlf", 4, 48, 6);
  vlf.load(out + "/cb_depth.vlf");
  var quads = LoadGltf("assets/two_quads.gltf");
  assert(quads.meshes === 2, "two quads");
  SetCamera(eye, target, [0, 1, 0], fov);
  Clear(0, 0, 0, 1);
}

function OnDraw() { vlf.draw(eye[0], eye[1], eye[2], target[0], target[1], target[2], fov); }

function OnFrame(dt) {
  if (Time() < 3 / 60) return;
  var size = FrameSize(), w = size[0], h = size[1];
  var q = pixelOf([0.6, 0.85, 0], w, h), p = ReadPixel(q[0], q[1]);
  assert(p[1] > 2 * p[0] && p[1] > 2 * p[2], "the green quad in front of the back wall at " + q + ": " + p);
  q = pixelOf([-0.6, 0.85, 0], w, h);
  p = ReadPixel(q[0], q[1]);
  assert(p[0] > 2 * p[1] && p[0] > 2 * p[2], "the red quad in front of the back wall at " + q + ": " + p);
  // The floor at (0.9, 0, 0.5): the ray on to z = 0 meets the green quad at y = -0.15.
  q = pixelOf([0.9, 0, 0.5], w, h);
  p = ReadPixel(q[0], q[1]);
  assert(p[1] < 1.3 * p[0] && p[0] > 20, "the VLF floor in front of the quad at " + q + ": " + p);
  // The back wall above the quads (y 1.5 at z = -1): the VLF, not the clear colour.
  q = pixelOf([0.6, 1.5, -1], w, h);
  p = ReadPixel(q[0], q[1]);
  assert(p[0] > 20 && p[1] < 1.3 * p[0], "the VLF back wall above the quads at " + q + ": " + p);
  Exit();
}
