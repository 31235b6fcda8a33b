// glTF cameras (js.camera_test): cameras.gltf (make_host_assets.py) has the 2x2 textured quad
// (red, green / blue, white; +-1 m) and four cameras on nodes. UseCamera(node) looks from the
// node down its -z axis with the glTF camera's projection: "front" (3 m away, yfov 0.6 rad)
// shows the quad over 81 % of the frame's width, "wide" (yfov 1.2) over 37 %, "side" (turned
// to look down -x from x = 3) sees it edge on; "flat" (0, 0, 3) is orthographic with xmag 2,
// ymag 1.5 (the 4:3 frame): the quad covers x 25-75 % and y 16.7-83.3 % of the frame, the same
// after its node moves back to z = 8 (no perspective shrinking); SetOrthographic(4, 3, 0.1, 20)
// halves it, and a far plane of 5 in front of the quad (8 m away) clips it away.
// bad_camera.gltf's yfov of 4 rad is refused.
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
  var o = cam("flat");
  assert(o.type === "orthographic" && o.xmag === 2 && o.ymag === 1.5 && o.znear === 0 &&
         o.zfar === 10, "flat: orthographic, xmag 2, ymag 1.5, znear 0, zfar 10: " + JSON.stringify(
         [o.type, o.xmag, o.ymag, o.znear, o.zfar]));
  var caught = "";
  try { SetOrthographic(0, 1, 0, 10); } catch (e) { caught = String(e); }
  assert(caught.indexOf("RangeError") >= 0 && caught.indexOf("xmag > 0") >= 0,
         "SetOrthographic: a zero xmag is refused: " + caught);
  caught = "";
  try { SetOrthographic(1, 1, 5, 5); } catch (e) { caught = String(e); }
  assert(caught.indexOf("RangeError") >= 0, "SetOrthographic: far = near is refused: " + caught);
  caught = "";
  try { SetOrthographic(1, 1); } catch (e) { caught = String(e); }
  assert(caught.indexOf("TypeError") >= 0, "SetOrthographic needs four numbers: " + caught);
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
    UseCamera(cam("flat").node);
  } else if (phase === 5 || phase === 6) {
    // x = +-1 m at +-1/xmag = +-0.5 of the half width; y = +-1 m at +-1/1.5 of the half height.
    var tag = phase === 5 ? "flat at 3 m: " : "flat at 8 m: ";
    assert(!blank(at(0.26, 0.5)) && !blank(at(0.74, 0.5)), tag + "the quad at 26 % and 74 %");
    assert(blank(at(0.24, 0.5)) && blank(at(0.76, 0.5)), tag + "not at 24 % and 76 %");
    assert(!blank(at(0.5, 0.18)) && !blank(at(0.5, 0.82)), tag + "the quad at 18 % and 82 % of the height");
    assert(blank(at(0.5, 0.15)) && blank(at(0.5, 0.85)), tag + "not at 15 % and 85 % of the height");
    assert(near(at(0.35, 0.3), [200, 40, 40], 2) && near(at(0.65, 0.7), [230, 230, 230], 2),
           tag + "red top left, white bottom right: " + at(0.35, 0.3) + " " + at(0.65, 0.7));
    if (phase === 5) {
      cam("flat").node.setPosition(0, 0, 8);
      UseCamera(cam("flat").node);
    } else {
      SetOrthographic(4, 3, 0.1, 20);
    }
  } else if (phase === 7) {
    assert(!blank(at(0.38, 0.5)) && !blank(at(0.62, 0.5)) && blank(at(0.36, 0.5)) &&
           blank(at(0.64, 0.5)), "SetOrthographic(4, 3): the quad over 37.5-62.5 % of the width");
    assert(!blank(at(0.5, 0.35)) && blank(at(0.5, 0.32)), "and 33-67 % of the height");
    SetOrthographic(4, 3, 0.1, 5);
  } else if (phase === 8) {
    assert(blank(at(0.5, 0.5)), "far 5: the quad 8 m away is clipped: " + at(0.5, 0.5));
    Exit();
  }
}
