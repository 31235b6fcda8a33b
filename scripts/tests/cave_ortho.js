// e2e.host_cave_ortho (tests/e2e/host_cave_ortho.sh): three textured quads facing +z at
// different depths, lit by a directional light, seen from (0, 1, 3); --set ortho=1 makes the
// same camera orthographic. The host's frames differ between the two; the CAVE walls, which
// undo the told projection and draw their own head-tracked perspective views, must not.
function OnInit() {
  [[-1.2, 1.2, -1], [1.1, 1.6, -2], [0.2, 0.7, 0.5]].forEach(function (p) {
    var q = LoadGltf("assets/textured_quad.gltf");
    q.root.setPosition(p[0], p[1], p[2]);
    q.root.setScale(0.5);
  });
  var sun = CreateNode("sun");
  sun.rotate(1, 0, 0, -20);
  sun.setLight({type: "directional", intensity: 0.8});
  SetCamera([0, 1, 3], [0, 1, 0], [0, 1, 0], 50);
  if (GetSetting("ortho", 0)) SetOrthographic(2, 1.5, 0.1, 20);
  Clear(0.1, 0.1, 0.15, 1);
}
