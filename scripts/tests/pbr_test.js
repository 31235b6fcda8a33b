// glTF metallic-roughness shading (js.pbr_test), SetShadingModel("pbr"). A quad 3 m in front
// of the camera, a point light at the camera (9 cd: irradiance 1 at the quad's centre; 0.2 cd
// for the metal's highlight, which would saturate), no ambient, linear output:
//   - a rough dielectric (pbr_rough.gltf: metallic 0, roughness 1, grey 0.8) shades within
//     5 % of the Lambert model at the centre (the pi-scaled BRDF there is 0.96 * 0.8 plus a
//     small specular term);
//   - a gold metal (pbr_metal.gltf: metallic 1, roughness 0.3) has its highlight where the
//     light is mirrored (the centre), far brighter against a corner than Lambert shading of
//     the same quad, and tinted by its base colour (red over blue).
var rough, metal, lamp, phase = 0;
function lum(p) { return (p[0] + p[1] + p[2]) / 3; }
function at(fx, fy) { var s = FrameSize(); return ReadPixel(s[0] * fx, s[1] * fy); }
var centre = [0.5, 0.5], corner = [0.5 + 0.8 * 0.28, 0.5 - 0.8 * 0.37];  // world (0.8, 0.8)
function OnInit() {
  var caught = "";
  try { SetShadingModel("toon"); } catch (e) { caught = String(e); }
  assert(caught.indexOf("RangeError") >= 0 && caught.indexOf("\"lambert\" or \"pbr\"") >= 0,
         "an unknown shading model is refused: " + caught);
  caught = "";
  try { LoadGltf("assets/bad_metal.gltf"); } catch (e) { caught = String(e); }
  assert(caught.indexOf("bad_metal.gltf: material 0 ('plutonium')") >= 0 &&
         caught.indexOf("0..1") >= 0, "a metallicFactor of 1.5 is refused: " + caught);
  rough = LoadGltf("assets/pbr_rough.gltf");
  metal = LoadGltf("assets/pbr_metal.gltf");
  metal.root.setVisible(false);
  SetCamera([0, 0, 3], [0, 0, 0], [0, 1, 0], 50);
  SetAmbient(0, 0, 0);
  lamp = CreateNode("lamp");
  lamp.setPosition(0, 0, 3);
  lamp.setLight({type: "point", intensity: 9});
  Clear(0, 0, 0, 1);
}
var lambertRough, pbrRough, lambertCentre, lambertCorner;
function OnFrame() {
  ++phase;
  if (phase === 2) {
    lambertRough = lum(at(centre[0], centre[1]));
    assert(Math.abs(lambertRough - 0.8 * 255) < 3, "Lambert: 0.8 at the centre: " + lambertRough);
    SetShadingModel("pbr");
  } else if (phase === 3) {
    var p = pbrRough = lum(at(centre[0], centre[1]));
    assert(Math.abs(p - lambertRough) < 0.05 * lambertRough,
           "pbr rough dielectric within 5 % of Lambert: " + p + " vs " + lambertRough);
    assert(p < lambertRough, "and a little darker (the Fresnel-weighted diffuse): " + p);
    rough.root.setVisible(false);
    metal.root.setVisible(true);
    SetShadingModel("lambert");
  } else if (phase === 4) {
    lambertCentre = lum(at(centre[0], centre[1]));
    lambertCorner = lum(at(corner[0], corner[1]));
    assert(lambertCorner > 20, "Lambert lights the corner too: " + lambertCorner);
    SetShadingModel("pbr");
    // The highlight of roughness 0.3 peaks near 30x the irradiance: dim the lamp so it does
    // not saturate (the ratios below do not depend on the intensity).
    lamp.setLight({type: "point", intensity: 0.2});
  } else if (phase === 5) {
    var c = at(centre[0], centre[1]), k = lum(at(corner[0], corner[1]));
    var pbrRatio = lum(c) / Math.max(k, 0.5), lamRatio = lambertCentre / lambertCorner;
    assert(pbrRatio > 3 * lamRatio,
           "the metal's highlight at the mirrored light: centre/corner " + pbrRatio.toFixed(1) +
           " against Lambert's " + lamRatio.toFixed(2));
    assert(c[0] > c[2] + 60, "the highlight is gold (F0 = base colour): " + c);
    log("pbr: rough dielectric " + pbrRough.toFixed(1) + " (Lambert " + lambertRough.toFixed(1) + "); " +
        "metal centre " + c + ", centre/corner " + pbrRatio.toFixed(1) + " (Lambert " + lamRatio.toFixed(2) + ")");
    Exit();
  }
}
