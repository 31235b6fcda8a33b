// The Cornell box scene drawn headless: the left wall red, the right wall green, and the
// brightest pixel of the upper part of the image is the light, at the top centre.
function lum(p) { return p[0] + p[1] + p[2]; }

function OnInit() {
  var box = LoadGltf("../scenes/assets/cornell_box.gltf");
  assert(box.meshes === 8, "8 meshes (floor, ceiling, back, left, right, light, two boxes)");
  SetCamera([0, 1, 3.9], [0, 1, 0], [0, 1, 0], 40);
  Clear(0, 0, 0, 1);
}

function OnFrame(dt) {
  if (Time() < 2 / 60) return;  // frame 1 is drawn after the first OnFrame
  var size = FrameSize(), w = size[0], h = size[1], y = Math.floor(h / 2), x, p;
  for (x = 0; x < w && lum(ReadPixel(x, y)) < 30; ++x) {}
  p = ReadPixel(x + 3, y);
  assert(p[0] > 2 * p[1] && p[0] > 2 * p[2], "the first wall from the left is red: " + p);
  for (x = w - 1; x > 0 && lum(ReadPixel(x, y)) < 30; --x) {}
  p = ReadPixel(x - 3, y);
  assert(p[1] > 1.5 * p[0] && p[1] > 1.5 * p[2], "the first wall from the right is green: " + p);
  var best = -1, bx = 0, by = 0;
  for (var yy = 0; yy < h / 3; yy += 2)
    for (var xx = 0; xx < w; xx += 2) {
      var l = lum(ReadPixel(xx, yy));
      if (l > best) { best = l; bx = xx; by = yy; }
    }
  var light = ReadPixel(bx, by);
  assert(Math.abs(bx - w / 2) < w * 0.1, "the light is at the horizontal centre: x " + bx + " of " + w);
  assert(light[0] > light[2], "the light is warm (Ke 17 12 4): " + light);
  log("cornell_test: red wall, green wall, light at", bx, by, "=", light);
  Exit();
}
