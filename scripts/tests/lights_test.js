// Lights (js.lights_test): a grey wall (lit_wall.gltf, base colour 0.8, facing +z) lit by the
// file's KHR_lights_punctual point light, then by lights made in the script. Output is linear
// (the default), so a pixel is 255 * 0.8 * (ambient 0.2 + irradiance) while unsaturated.
var wall, bulb, sun, spot, phase = 0;
var eye = [0, 0, 4], fovy = 45;
function lum(p) { return (p[0] + p[1] + p[2]) / 3; }
// The pixel of world point (x, y, 0) for the camera on the z axis.
function at(x, y) {
  var s = FrameSize(), t = Math.tan(fovy * Math.PI / 360) * eye[2];
  return ReadPixel(Math.round(s[0] / 2 * (1 + x / (t * s[0] / s[1]))), Math.round(s[1] / 2 * (1 - y / t)));
}
function OnInit() {
  wall = LoadGltf("assets/lit_wall.gltf");
  assert(wall.lights === 1, "the file has one light: " + wall.lights);
  bulb = wall.root.find("bulb");
  assert(bulb !== null && bulb.light().type === "point", "the bulb node holds the point light");
  assert(Math.abs(bulb.light().intensity - 0.6) < 1e-6, "intensity from the file");
  assert(bulb.worldPosition()[0] === -1.5, "the bulb is on the left: " + bulb.worldPosition());
  SetCamera(eye, [0, 0, 0], [0, 1, 0], fovy);
}
function OnFrame() {
  ++phase;
  var l, r;
  if (phase === 2) {
    l = lum(at(-1.5, 0)); r = lum(at(1.5, 0));
    assert(l > r + 60, "the file's light on the left lights the left side: " + l + " vs " + r);
    bulb.setPosition(1.5, 0, 0.5);  // moved to the right
  } else if (phase === 3) {
    l = lum(at(-1.5, 0)); r = lum(at(1.5, 0));
    assert(r > l + 60, "the light moved right lights the right side: " + l + " vs " + r);
    bulb.setLight(null);
    sun = CreateNode("sun");  // a directional light shines down its node's -z: onto the wall
    sun.setLight({type: "directional", color: [1, 1, 1], intensity: 1});
  } else if (phase === 4) {
    l = at(-1.5, 0); r = at(1.5, 0);
    assert(Math.abs(l[0] - 245) <= 2 && Math.abs(r[0] - 245) <= 2,
           "head-on directional light: 0.8 * (0.2 + 1) everywhere: " + l + " / " + r);
    sun.rotate(0, 1, 0, 90);  // now it shines along -x, grazing the wall
  } else if (phase === 5) {
    l = at(-1.5, 0);
    assert(Math.abs(l[0] - 41) <= 2, "grazing light: ambient only, 0.8 * 0.2: " + l);
    sun.setVisible(false);
    spot = CreateNode("spot");
    spot.setPosition(0, 0, 1);
    spot.setLight({type: "spot", intensity: 1, innerConeAngle: 0.2, outerConeAngle: 0.3});
  } else if (phase === 6) {
    var c = at(0, 0), e = at(1.5, 0);
    assert(Math.abs(c[0] - 245) <= 3, "spot light: the centre of its cone at 1 m: " + c);
    assert(Math.abs(e[0] - 41) <= 2, "outside the cone: ambient only: " + e);
    assert(spot.light().outerConeAngle === 0.3 || Math.abs(spot.light().outerConeAngle - 0.3) < 1e-6,
           "the spot's cone reads back");
    var caught = "";
    try { spot.setLight({type: "area"}); } catch (x) { caught = String(x); }
    assert(caught.indexOf("unknown light type 'area'") >= 0, "unknown light type: " + caught);
    caught = "";
    try { spot.setLight({type: "spot", innerConeAngle: 0.5, outerConeAngle: 0.4}); } catch (x) { caught = String(x); }
    assert(caught.indexOf("RangeError") >= 0, "inner cone wider than outer: " + caught);
    caught = "";
    try { spot.setLight({type: "point", color: [1, 1]}); } catch (x) { caught = String(x); }
    assert(caught.indexOf("TypeError") >= 0, "a bad colour: " + caught);
    assert(spot.light().type === "spot", "a refused light leaves the old one");
    Exit();
  }
}
function OnExit() { assert(phase === 6, "all phases ran: " + phase); }
