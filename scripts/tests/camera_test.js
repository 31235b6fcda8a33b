// glTF cameras (js.camera_test): cameras.gltf (make_host_assets.py) has the 2x2 textured quad
// (red, green / blue, white; +-1 m) and four cameras on nodes. UseCamera(node) looks from the
// node down its -z axis with the glTF camera's projection: "front" (3 m away, yfov 0.6 rad)
// shows the quad over 81 % of the frame's width, "wide" (yfov 1.2) over 37 %, "side" (turned
// to look down -x from x = 3) sees it edge on; "flat" is orthographic, which the host's camera
// is not, and bad_camera.gltf's yfov of 4 rad is refused.
var scene, phase = 0;
function near(p, want, tol) {
  for (var k = 0; k < 3; ++k) if (Math.abs(p[k] - want[k]) > tol) return false;
  return true;
}
function cam(name) {
  for (var i = 0; i < scene.cameras.length; ++i)
    if (scene.cameras[i].name === name) return scene.cameras[i];
  assert(false, "no camera " + name);
}
function at(fx, fy) { var s = FrameSize(); return ReadPixel(s[0] * fx, s[1] * fy); }
function blank(p) { return near(p, [0, 0, 0], 0); }
function OnInit() {
  scene = LoadGltf("assets/cameras.gltf");
  assert(scene.cameras.length === 4, "four cameras, got " + scene.cameras.length);
  var f = cam("front");
  assert(f.type === "perspective" && Math.abs(f.yfov - 0.6 * 180 / Math.PI) < 1e-4,
         "front: perspective, yfov in degrees: " + f.yfov);
  assert(f.znear === 0.1 || Math.abs(f.znear - 0.1) < 1e-6, "front znear: " + f.znear);
  assert(Math.abs(f.zfar - 100) < 1e-4 && cam("wide").zfar === 0, "zfar, none for wide");
  assert(f.node.name === "front_cam" && cam("side").node.name === "side_cam", "the nodes");
  assert(cam("flat").type === "orthographic", "flat is orthographic");
  var caught = "";
  try { UseCamera(cam("flat").node); } catch (e) { caught = String(e); }
  assert(caught.indexOf("orthographic") >= 0, "an orthographic camera is refused: " + caught);
  caught = "";
  try { UseCamera("front"); } catch (e) { caught = String(e); }
  assert(caught.indexOf("TypeError") >= 0, "UseCamera needs a Node: " + caught);
  caught = "";
  try { LoadGltf("assets/bad_camera.gltf"); } catch (e) { caught = String(e); }
  assert(caught.indexOf("bad_camera.gltf: camera 0 ('fisheye')") >= 0 && caught.indexOf("yfov") >= 0,
         "a yfov of 4 rad is refused, naming the file and camera: " + caught);
  caught = "";
  try { SetProjection(1, 0.5); } catch (e) { caught = String(e); }
  assert(caught.indexOf("RangeError") >= 0, "far < near is refused: " + caught);
  SetAmbient(1, 1, 1);
  CreateNode("off").setLight({type: "directional", intensity: 0});
  SetColorEncoding("srgb");
  Clear(0, 0, 0, 1);
  UseCamera(cam("front").node);
}
function OnFrame() {
  ++phase;
  if (phase === 2) {
    assert(near(at(0.35, 0.35), [200, 40, 40], 2), "front: top left red texel: " + at(0.35, 0.35));
    assert(near(at(0.65, 0.65), [230, 230, 230], 2), "front: bottom right white: " + at(0.65, 0.65));
    assert(!blank(at(0.12, 0.5)) && !blank(at(0.88, 0.5)), "front: the quad reaches 12 % and 88 %");
    assert(blank(at(0.07, 0.5)) && blank(at(0.93, 0.5)), "front: not 7 % and 93 %");
    UseCamera(cam("wide").node);
  } else if (phase === 3) {
    assert(!blank(at(0.34, 0.45)) && !blank(at(0.66, 0.55)), "wide: the quad at 34 % and 66 %");
    assert(blank(at(0.29, 0.5)) && blank(at(0.71, 0.5)), "wide: not at 29 % and 71 %");
    assert(blank(at(0.5, 0.3)) === false, "wide: the middle column is the quad");
    UseCamera(cam("side").node);
  } else if (phase === 4) {
    var hits = 0;
    for (var x = 0.05; x < 1; x += 0.05) if (!blank(at(x, 0.4))) ++hits;
    assert(hits <= 2, "side: the quad edge on, at most a sliver: " + hits + " of 19 samples");
    Exit();
  }
}
