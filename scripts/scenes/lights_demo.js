// Lights, textures, the scene graph and input together: the Cornell box lit by a point light
// that circles under the ceiling (a child of a turning node) and a spot light from the camera,
// the textured test quad hanging on the back wall. Keys: Space stops/starts the turning, L
// toggles the spot light, S switches sRGB/linear output; the mouse's x turns the pivot when
// held (left button). A head tracker (--tracker ...) moves the camera's eye.
//   glcave-host scripts/scenes/lights_demo.js --window
//   glcave-host scripts/scenes/lights_demo.js --frames 60 --dump out --tracker circle
var pivot, bulb, spot, turning = true, srgb = true;
function OnInit() {
  LoadGltf("assets/cornell_box.gltf");
  var quad = LoadGltf("../tests/assets/textured_quad.gltf");
  quad.root.setPosition(0, 1.2, -0.95);
  quad.root.setScale(0.3);
  pivot = CreateNode("pivot");
  pivot.setPosition(0, 1.7, 0);
  bulb = CreateNode("bulb");
  pivot.addChild(bulb);
  bulb.setPosition(0.6, 0, 0);
  bulb.setLight({type: "point", color: [1, 0.9, 0.7], intensity: 1.2, range: 4});
  spot = CreateNode("spot");
  spot.setPosition(0, 1, 3.9);
  spot.setLight({type: "spot", intensity: 6, innerConeAngle: 0.15, outerConeAngle: 0.3});
  SetAmbient(0.08, 0.08, 0.08);
  SetColorEncoding("srgb");
  SetCamera([0, 1, 3.9], [0, 1, 0], [0, 1, 0], 40);
}
function OnEvent(type, args) {
  if (type === "keydown" && args.key === "Space") turning = !turning;
  if (type === "keydown" && args.key === "L") spot.setVisible(!spot.visible());
  if (type === "keydown" && args.key === "S") SetColorEncoding((srgb = !srgb) ? "srgb" : "linear");
  if (type === "mousemove" && MouseButton("left")) pivot.setRotation(0, Math.sin(args.x / 200), 0, Math.cos(args.x / 200));
  if (type === "tracker" && args.name === "head") {
    var p = args.position;  // tracker space, metres: used directly as the eye near the box
    SetCamera([p[0], p[1] - 0.7, 3.9 + p[2]], [0, 1, 0], [0, 1, 0], 40);
  }
}
function OnFrame(dt) {
  if (turning) pivot.rotate(0, 1, 0, 45 * dt);
}
