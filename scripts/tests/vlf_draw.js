// vlf.draw: the VLF plugin draws the baked Cornell box into glcave-host's own frame, with the
// host's context, in OnDraw. Bakes small (seconds), draws at the classic camera and checks the
// frame read back: the left wall red, the right wall green, the light at the top centre, the
// host's clear colour where nothing is drawn; and the errors reach the script.
// Run by CTest as js.vlf_draw (vlfplugin/CMakeLists.txt) with --headless --size 128x128 --dump
// and --set scene=... --set out=...; vlf.draw_matches_render then compares the dumped frame with
// `vlf render` of out/cb_draw.vlf (scripts/tests/vlf_draw_compare.sh).
var vlf;
function lum(p) { return p[0] + p[1] + p[2]; }
// Mean colour of the pixels [x0, x1) x [y0, y1) (the small bake is blotchy pixel by pixel).
function mean(x0, x1, y0, y1) {
  var m = [0, 0, 0], n = (x1 - x0) * (y1 - y0);
  for (var y = y0; y < y1; ++y)
    for (var x = x0; x < x1; ++x) {
      var p = ReadPixel(x, y);
      for (var c = 0; c < 3; ++c) m[c] += p[c] / n;
    }
  return m;
}

function OnInit() {
  vlf = LoadPlugin("vlf");
  var scene = GetSetting("scene", "");
  var out = GetSetting("out", "");
  var caught = "";
  try { vlf.draw(0, 1, 3.9, 0, 1, 0, 40); } catch (e) { caught = String(e); }
  assert(caught.indexOf("nothing loaded") >= 0, "draw before load: " + caught);
  vlf.bake(scene, out + "/cb_draw.vlf", 4, 48, 6);
  vlf.load(out + "/cb_draw.vlf");
  caught = "";
  try { vlf.draw(0, 1, 3.9, 0, 1, 3.9, 40); } catch (e) { caught = String(e); }
  assert(caught.indexOf("bad camera") >= 0, "eye on target: " + caught);
  caught = "";
  try { vlf.draw(0, 1, 3.9, 0, 1, 0); } catch (e) { caught = String(e); }
  assert(caught.indexOf("vlf.draw(") >= 0, "missing fov: " + caught);
  caught = "";
  try { vlf.draw(0, 1, 3.9, 0, 1, 0, 40, 0, 1, 0, 2, 1); } catch (e) { caught = String(e); }
  assert(caught.indexOf("near < far") >= 0, "near beyond far: " + caught);
  SetCamera([0, 1, 3.9], [0, 1, 0], [0, 1, 0], 40);
  Clear(0.25, 0.5, 0.75, 1);
}

function OnDraw() {
  vlf.draw(0, 1, 3.9, 0, 1, 0, 40, 0, 1, 0, 0.05, 1000);
}

function OnFrame(dt) {
  if (Time() < 3 / 60) return;  // a frame drawn twice: the GL state the draw left is the host's
  var size = FrameSize(), w = size[0], h = size[1], y = Math.floor(h / 2), x, p;
  assert(w === 128 && h === 128, "frame size " + w + "x" + h);
  // The image corner is outside the box (the camera sees past its front edge): clear colour.
  p = ReadPixel(0, 0);
  assert(p[0] === 64 && p[1] === 128 && p[2] === 191, "host clear colour in the corner: " + p);
  for (x = 0; x < w && (ReadPixel(x, y)[2] === 191); ++x) {}
  p = mean(x + 2, x + 10, y - 8, y + 8);
  assert(x < w / 3 && p[0] > 2 * p[1] && p[0] > 2 * p[2], "left wall red at x " + x + ": " + p);
  for (x = w - 1; x > 0 && (ReadPixel(x, y)[2] === 191); --x) {}
  p = mean(x - 9, x - 1, y - 8, y + 8);
  assert(x > 2 * w / 3 && p[1] > 1.3 * p[0] && p[1] > 2 * p[2],  // sRGB lifts the red
         "right wall green at x " + x + ": " + p);
  var best = -1, bx = 0, by = 0;
  for (var yy = 0; yy < h / 3; ++yy)
    for (var xx = 0; xx < w; ++xx) {
      var l = lum(ReadPixel(xx, yy));
      if (l > best) { best = l; bx = xx; by = yy; }
    }
  var light = ReadPixel(bx, by);
  assert(Math.abs(bx - w / 2) < w * 0.1, "the light at the horizontal centre: x " + bx);
  assert(light[0] === 255 && light[1] === 255, "the light is saturated: " + light);
  log("vlf_draw: red wall, green wall, light at", bx, by, "=", light);
  // The last frame (drawn after this OnFrame, and dumped) on black, as `vlf render` leaves the
  // pixels no surface covers: vlf.draw_matches_render compares the two.
  Clear(0, 0, 0, 1);
  Exit();
}
