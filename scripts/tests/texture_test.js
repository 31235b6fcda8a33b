// Base-colour textures (js.texture_test): a quad textured with a 2x2 sRGB image (red, green /
// blue, white; make_host_assets.py) fills the middle of the frame. With full ambient light and
// sRGB output each quarter shows its texel's own value; with linear output the GL's sRGB
// decode shows (200 -> 147, 40 -> 5, 230 -> 202).
var quad, phase = 0;
function near(p, want, tol) {
  for (var k = 0; k < 3; ++k) if (Math.abs(p[k] - want[k]) > tol) return false;
  return true;
}
function quarters() {
  var s = FrameSize(), w = s[0], h = s[1];
  return [ReadPixel(w * 0.35, h * 0.35), ReadPixel(w * 0.65, h * 0.35),
          ReadPixel(w * 0.35, h * 0.65), ReadPixel(w * 0.65, h * 0.65)];
}
function OnInit() {
  quad = LoadGltf("assets/textured_quad.gltf");
  assert(quad.meshes === 1 && quad.textures === 1, "one mesh, one texture: " + quad.textures);
  assert(quad.root.name === "textured_quad", "the file's root node is named after it: " + quad.root.name);
  SetCamera([0, 0, 2.5], [0, 0, 0], [0, 1, 0], 50);
  SetAmbient(1, 1, 1);
  // A light of intensity 0: the scene has lights, so no head light; the ambient 1 alone.
  CreateNode("off").setLight({type: "directional", intensity: 0});
  SetColorEncoding("srgb");
  Clear(0, 0, 0, 1);
}
function OnFrame() {
  ++phase;
  if (phase === 2) {
    var q = quarters();
    assert(near(q[0], [200, 40, 40], 2), "top left red texel: " + q[0]);
    assert(near(q[1], [40, 200, 40], 2), "top right green texel: " + q[1]);
    assert(near(q[2], [40, 40, 200], 2), "bottom left blue texel: " + q[2]);
    assert(near(q[3], [230, 230, 230], 2), "bottom right white texel: " + q[3]);
    assert(near(ReadPixel(2, 2), [0, 0, 0], 0), "outside the quad: the clear colour");
    SetColorEncoding("linear");
  } else if (phase === 3) {
    var q = quarters();
    assert(near(q[0], [147, 5, 5], 2), "linear output shows the decoded red texel: " + q[0]);
    assert(near(q[3], [202, 202, 202], 2), "decoded white texel: " + q[3]);
    // The quad turned around its vertical axis by 180 degrees: the texture is mirrored.
    SetColorEncoding("srgb");
    quad.root.rotate(0, 1, 0, 180);
  } else if (phase === 4) {
    var q = quarters();
    assert(near(q[0], [40, 200, 40], 2), "turned around: green on the top left: " + q[0]);
    assert(near(q[1], [200, 40, 40], 2), "turned around: red on the top right: " + q[1]);
    var caught = "";
    try { SetColorEncoding("gamma"); } catch (e) { caught = String(e); }
    assert(caught.indexOf("\"srgb\" or \"linear\"") >= 0, "unknown encoding: " + caught);
    Exit();
  }
}
function OnExit() { assert(phase === 4, "all phases ran: " + phase); }
