// vlf.draw of a textured scene (issue 6, per-texel albedo): the Cornell box as glTF with a
// 4 x 4 checker base-colour texture on its floor (obj_to_gltf.py --albedo-texture
// floor=checker:4; sRGB 255 and 64, linear 1 and 0.051) and the same box without the texture,
// both baked small by the plugin and drawn into glcave-host's frame with the host's context,
// the untextured one first. Along a floor row near the bottom of the frame the ratio textured /
// untextured (linear) follows the checker: cells near 1 and cells near 0.05 alternate (with the
// texture averaged per primitive, as before per-texel albedo, the ratio would be one value).
// Run by CTest as js.vlf_draw_textured with --headless --size 128x128 --dump DIR
// --set scene=TEXTURED.glb --set plain=UNTEXTURED.glb --set out=DIR;
// vlf.draw_textured_matches_render compares the last dumped frame (the textured VLF) with
// `vlf render` of out/cb_tex_draw.vlf (scripts/tests/vlf_draw_compare.sh).
var vlf, out, phase = 0, since = 0, plainRow = null;
function linear(c) {
  c /= 255;
  return c <= 0.04045 ? c / 12.92 : Math.pow((c + 0.055) / 1.055, 2.4);
}
function row(y) {
  var w = FrameSize()[0], r = [];
  for (var x = 0; x < w; ++x) {
    var p = ReadPixel(x, y);
    r.push(linear(p[0]) + linear(p[1]) + linear(p[2]));
  }
  return r;
}

function OnInit() {
  vlf = LoadPlugin("vlf");
  out = GetSetting("out", "");
  vlf.bake(GetSetting("plain", ""), out + "/cb_plain_draw.vlf", 4, 48, 6);
  vlf.bake(GetSetting("scene", ""), out + "/cb_tex_draw.vlf", 4, 48, 6);
  vlf.load(out + "/cb_plain_draw.vlf");
  SetCamera([0, 1, 3.9], [0, 1, 0], [0, 1, 0], 40);
  Clear(0, 0, 0, 1);
}

function OnDraw() {
  vlf.draw(0, 1, 3.9, 0, 1, 0, 40, 0, 1, 0, 0.05, 1000);
}

function OnFrame(dt) {
  var h = FrameSize()[1], y = h - 10;
  if (Time() < 3 / 60) return;
  if (phase === 0) {  // the untextured frame: keep its floor row, draw the textured VLF next
    plainRow = row(y);
    vlf.load(out + "/cb_tex_draw.vlf");
    phase = 1;
    since = Time();
    return;
  }
  if (Time() < since + 2 / 60) return;
  var texRow = row(y), dark = 0, bright = 0, edges = 0, last = 0, ratios = [];
  for (var x = 0; x < texRow.length; ++x) {
    if (plainRow[x] < 0.01) { ratios.push("-"); continue; }  // off the floor (clear colour)
    var r = texRow[x] / plainRow[x], cls = r < 0.3 ? -1 : r > 0.6 ? 1 : 0;
    ratios.push(r.toFixed(2));
    if (cls === -1) ++dark;
    if (cls === 1) ++bright;
    if (cls !== 0 && last !== 0 && cls !== last) ++edges;
    if (cls !== 0) last = cls;
  }
  log("vlf_draw_textured: floor row", y, "textured / untextured:", ratios.join(" "));
  log("vlf_draw_textured:", dark, "dark-cell pixels,", bright, "bright-cell pixels,", edges, "cell edges");
  assert(dark >= 10 && bright >= 10, "both checker colours: " + dark + " dark, " + bright + " bright");
  assert(edges >= 2, "the checker's cells alternate: " + edges + " edges");
  Exit();
}
