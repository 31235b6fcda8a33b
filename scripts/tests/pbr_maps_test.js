// The PBR textures of glTF materials (js.pbr_maps_test): make_host_assets.py's maps_*.gltf,
// each a 2x2 m quad at the origin facing +z with nearest-filtered textures of known texels.
// The camera is orthographic (SetOrthographic) so every view ray is -z: v = (0, 0, 1) on the
// whole quad, and each texel's pixels have one predicted value. Predictions are computed here
// from the texels with glTF 2.0 Appendix B (the pi-scaled BRDF of docs/scripting.md
// "Shading"), independently of the renderer's shader:
//   - metallicRoughnessTexture: B scales metallicFactor, G roughnessFactor (linear texels);
//     Lambert ignores it;
//   - occlusionTexture: R scales the ambient term by 1 + strength (R - 1), lights untouched;
//   - emissiveTexture: sRGB texels times emissiveFactor, seen with no light at all;
//   - normalTexture: tangent-space normals tilted 30 degrees to +x / +y turn the lit side, with
//     tangents derived from the uvs (upright and turned a quarter, and on a mirroring node) or
//     read from TANGENT;
//   - all five at once.
var steps = [], step = -1, cur = null, lamp;
function at(X, Y) {  // world X, Y on the quad (z = 0) to the pixel under the camera below
  var s = FrameSize();
  return ReadPixel(Math.floor(s[0] * (0.5 + 0.5 * X / 1.2)), Math.floor(s[1] * (0.5 - 0.5 * Y / 0.9)));
}
function uvXY(u, v) { return [2 * u - 1, 1 - 2 * v]; }  // the upright quad's mapping
function decode(c) { c /= 255; return c <= 0.04045 ? c / 12.92 : Math.pow((c + 0.055) / 1.055, 2.4); }
function encode(c) {
  c = Math.min(Math.max(c, 0), 1);
  return 255 * (c <= 0.0031308 ? 12.92 * c : 1.055 * Math.pow(c, 1 / 2.4) - 0.055);
}
function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
function norm(a) { var l = Math.sqrt(dot(a, a)); return [a[0] / l, a[1] / l, a[2] / l]; }
function add(a, b, k) { return [a[0] + k * b[0], a[1] + k * b[1], a[2] + k * b[2]]; }
// glTF 2.0 Appendix B, one colour channel, times pi (E = 1 head-on on white rough: about 1).
function brdf(base, metallic, rough, n, v, l) {
  var h = norm(add(l, v, 1)), nl = Math.max(dot(n, l), 0), nv = Math.max(dot(n, v), 1e-4);
  var nh = Math.max(dot(n, h), 0), vh = Math.max(dot(v, h), 0);
  var a = rough * rough, a2 = Math.max(a * a, 1e-6);
  var f0 = 0.04 + (base - 0.04) * metallic, f = f0 + (1 - f0) * Math.pow(1 - vh, 5);
  var d = a2 / (Math.PI * Math.pow(nh * nh * (a2 - 1) + 1, 2));
  var vis = 0.5 / (nl * Math.sqrt(nv * nv * (1 - a2) + a2) + nv * Math.sqrt(nl * nl * (1 - a2) + a2));
  return Math.PI * ((1 - f) * base * (1 - metallic) / Math.PI + f * d * vis) * nl;
}
function ambientTerm(base, metallic) { return base * (1 - metallic) + 0.04 + (base - 0.04) * metallic; }
// A tangent-space normal from its texel, in the frame (t, b, n).
function mapped(texel, t, b, n) {
  var tn = norm([texel[0] / 255 * 2 - 1, texel[1] / 255 * 2 - 1, texel[2] / 255 * 2 - 1]);
  return norm(add(add([tn[2] * n[0], tn[2] * n[1], tn[2] * n[2]], t, tn[0]), b, tn[1]));
}
var V = [0, 0, 1], Z = [0, 0, 1];
function expectGrey(p, want, tol, what) {
  var ok = true;
  for (var k = 0; k < 3; ++k) if (Math.abs(p[k] - Math.min(want, 255)) > tol) ok = false;
  assert(ok, what + ": " + p + " against " + want.toFixed(1));
}
function expectRgb(p, want, tol, what) {
  var ok = true;
  for (var k = 0; k < 3; ++k) if (Math.abs(p[k] - Math.min(want[k], 255)) > tol) ok = false;
  assert(ok, what + ": " + p + " against " + want.map(function (x) { return x.toFixed(1); }));
}
// The light: directional, intensity i, coming from direction `from` (a unit vector).
function light(i, from) {
  lamp.setRotation(0, 0, 0, 1);
  // Turn -z onto -from: about the axis z x from, by the angle between them.
  var axis = [-from[1], from[0], 0], c = from[2];
  if (Math.sqrt(dot(axis, axis)) > 1e-6) lamp.rotate(axis[0], axis[1], axis[2], Math.acos(c) * 180 / Math.PI);
  lamp.setLight({type: "directional", intensity: i});
}
function show(file) {
  if (cur) cur.root.setVisible(false);
  cur = LoadGltf("assets/" + file);
}
var S = Math.SQRT1_2, fromX = [S, 0, S], fromY = [0, S, S];

// 1. metallicRoughnessTexture: columns metal 0 / 1, rows roughness 1 / 178/255.
steps.push({
  setup: function () {
    show("maps_metal_rough.gltf");
    SetShadingModel("pbr");
    SetAmbient(0, 0, 0);
    light(0.25, Z);
  },
  check: function () {
    var got = [];
    [[0, 1], [1, 1], [0, 178 / 255], [1, 178 / 255]].forEach(function (mr, i) {
      var xy = uvXY(i % 2 ? 0.75 : 0.25, i < 2 ? 0.25 : 0.75), p = at(xy[0], xy[1]);
      expectGrey(p, 255 * 0.25 * brdf(0.8, mr[0], mr[1], Z, V, Z), 2,
                 "metallic " + mr[0] + " roughness " + mr[1].toFixed(2));
      got.push(p[0]);
    });
    assert(got[0] > 3 * got[1], "metal 0 against 1 (rough): diffuse against Fresnel only: " + got);
    assert(got[3] > 1.8 * got[1], "the smoother metal's highlight is brighter: " + got);
    log("metallic-roughness texels (dielectric, metal; rough 1, 0.7): " + got);
    SetShadingModel("lambert");
  },
});
steps.push({
  check: function () {
    var xy = uvXY(0.75, 0.25);
    expectGrey(at(xy[0], xy[1]), 255 * 0.25 * 0.8, 2, "Lambert ignores the metallic texture");
  },
});
// 2. occlusionTexture: R 255 / 128 left and right; strength 1, then 0.5.
function occlusion(file, strength, pbr) {
  return {
    setup: function () {
      show(file);
      SetShadingModel(pbr ? "pbr" : "lambert");
      SetAmbient(0.4, 0.4, 0.4);
      light(0.5, Z);
    },
    check: function () {
      var l = uvXY(0.25, 0.5), r = uvXY(0.75, 0.5);
      var ao = [1, 1 + strength * (128 / 255 - 1)], tag = file + (pbr ? " pbr" : " lambert");
      for (var k = 0; k < 2; ++k) {
        var want = pbr ? 0.5 * brdf(0.8, 0, 1, Z, V, Z) + 0.4 * ao[k] * ambientTerm(0.8, 0)
                       : 0.8 * (0.4 * ao[k] + 0.5);
        var xy = k ? r : l;
        expectGrey(at(xy[0], xy[1]), 255 * want, 2, tag + " occlusion " + ao[k].toFixed(3));
      }
      var drop = at(l[0], l[1])[0] - at(r[0], r[1])[0];
      log(tag + ": unoccluded " + at(l[0], l[1])[0] + ", occluded " + at(r[0], r[1])[0]);
      var ambient = 255 * 0.4 * (pbr ? ambientTerm(0.8, 0) : 0.8);
      assert(Math.abs(drop - ambient * (1 - ao[1])) < 2.5,
             tag + ": the occluded half loses " + (1 - ao[1]).toFixed(3) + " of the ambient term (" +
             (ambient * (1 - ao[1])).toFixed(1) + "): " + drop);
    },
  };
}
steps.push(occlusion("maps_occlusion.gltf", 1, true));
steps.push(occlusion("maps_occlusion_half.gltf", 0.5, true));
steps.push(occlusion("maps_occlusion.gltf", 1, false));
// Two texture-coordinate sets: base colour (white / grey 128 left and right) through
// TEXCOORD_0, the occlusion (255 / 128) through TEXCOORD_1 turned a quarter (bottom / top).
steps.push({
  setup: function () {
    show("maps_two_uv_sets.gltf");
    SetShadingModel("lambert");
    SetAmbient(1, 1, 1);
    light(0, Z);
  },
  check: function () {
    var base = [0.8, 0.8 * decode(128)], ao = [1, 128 / 255], got = [];
    for (var k = 0; k < 4; ++k) {
      var right = k % 2, top = k >= 2, p = at(right ? 0.5 : -0.5, top ? 0.5 : -0.5);
      expectGrey(p, 255 * base[right] * ao[top ? 1 : 0], 2,
                 "two uv sets: " + (top ? "top " : "bottom ") + (right ? "right" : "left"));
      got.push(p[0]);
    }
    log("two uv sets (bottom left, bottom right, top left, top right): " + got);
  },
});
// 3. emissiveTexture (sRGB) times emissiveFactor (1, 0.5, 1), no light, sRGB output.
steps.push({
  setup: function () {
    show("maps_emissive.gltf");
    SetShadingModel("pbr");
    SetAmbient(0, 0, 0);
    light(0, Z);
    SetColorEncoding("srgb");
  },
  check: function () {
    var l = uvXY(0.25, 0.5), r = uvXY(0.75, 0.5);
    expectRgb(at(l[0], l[1]), [200, encode(0.5 * decode(100)), 50], 2,
              "emissive texel (200, 100, 50) times (1, 0.5, 1), unlit");
    expectRgb(at(r[0], r[1]), [0, 0, 0], 0, "a black emissive texel on a black base: nothing");
    log("emissive texel (200, 100, 50) times (1, 0.5, 1): " + at(l[0], l[1]));
    SetColorEncoding("linear");
  },
});
// 4. normalTexture: thirds flat, tilted to +x, tilted to +y; lit from +x, then from +y.
var TEX = [[128, 128, 255], [191, 128, 238], [128, 191, 238]];
function bumps(file, t, b, xyOf, from, mirror) {
  return {
    setup: function () {
      show(file);
      if (mirror) cur.root.setScale(-1, 1, 1);
      SetShadingModel("lambert");
      SetAmbient(0, 0, 0);
      light(1, from);
    },
    check: function () {
      var got = [];
      for (var k = 0; k < 3; ++k) {
        var xy = xyOf((k + 0.5) / 3, 0.5), p = at(xy[0], xy[1]);
        expectGrey(p, 255 * Math.max(dot(mapped(TEX[k], t, b, Z), from), 0), 2,
                   file + " third " + k + " lit from " + from.map(function (x) { return x.toFixed(2); }));
        got.push(p[0]);
      }
      log(file + (mirror ? " mirrored" : "") + " lit from " + (from[0] > 0 ? "+x" : "+y") +
          ": flat, +X texel, +Y texel = " + got);
    },
  };
}
var turned = function (u, v) { return [2 * v - 1, 2 * u - 1]; };  // u along +y, v along +x
[fromX, fromY].forEach(function (from) {
  steps.push(bumps("maps_normal.gltf", [1, 0, 0], [0, 1, 0], uvXY, from));
  steps.push(bumps("maps_normal_turned.gltf", [0, 1, 0], [-1, 0, 0], turned, from));
  steps.push(bumps("maps_normal_tangent.gltf", [0, 1, 0], [-1, 0, 0], uvXY, from));
});
// A mirroring node (x scaled by -1): u runs along -x, so the tangent does, but the image's up
// stays +y: the handedness turns with the matrix's determinant.
var mirrored = function (u, v) { return [1 - 2 * u, 1 - 2 * v]; };
steps.push(bumps("maps_normal.gltf", [-1, 0, 0], [0, 1, 0], mirrored, fromX, true));
steps.push(bumps("maps_normal.gltf", [-1, 0, 0], [0, 1, 0], mirrored, fromY, true));
steps.push(bumps("maps_normal_tangent.gltf", [0, 1, 0], [-1, 0, 0], uvXY, fromY));
steps.push({
  check: function () {  // after the last: maps_normal_tangent lit from +y, the +X texel bright
    var xy = uvXY(0.5, 0.5);
    assert(at(xy[0], xy[1])[0] > 240, "TANGENT (0, 1, 0): the +X texel faces +y: " + at(xy[0], xy[1]));
  },
});
// 5. All five textures on one material.
steps.push({
  setup: function () {
    show("maps_all.gltf");
    SetShadingModel("pbr");
    SetAmbient(0.3, 0.3, 0.3);
    light(0.6, fromX);
  },
  check: function () {
    var base = [decode(255), decode(128), decode(64)], m = 128 / 255, r = 153 / 255;
    var n = mapped([191, 128, 238], [1, 0, 0], [0, 1, 0], Z), ao = 128 / 255, glow = decode(40);
    var want = base.map(function (c) {
      return 255 * (glow + 0.3 * ao * ambientTerm(c, m) + 0.6 * brdf(c, m, r, n, V, fromX));
    });
    expectRgb(at(0, 0), want, 3, "all five textures");
    log("all maps: " + at(0, 0) + " predicted " + want.map(function (x) { return x.toFixed(1); }));
  },
});

function OnInit() {
  SetCamera([0, 0, 3], [0, 0, 0], [0, 1, 0]);
  SetOrthographic(1.2, 0.9, 0.1, 10);
  lamp = CreateNode("lamp");
  Clear(0, 0, 0, 1);
}
function OnFrame() {
  if (step >= 0 && steps[step].check) steps[step].check();
  ++step;
  if (step >= steps.length) return Exit();
  if (steps[step].setup) steps[step].setup();
}
