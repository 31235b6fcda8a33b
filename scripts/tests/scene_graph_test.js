// The scene graph (js.scene_graph_test): parent/child transforms, world matrices, reparenting,
// meshes attached to nodes (one glTF mesh drawn at several nodes) and the errors.
var quads, extra, phase = 0;
function close(a, b, tol) {
  for (var i = 0; i < b.length; ++i) if (Math.abs(a[i] - b[i]) > (tol || 1e-5)) return false;
  return true;
}
function threw(f, want) {
  try { f(); } catch (e) { return String(e).indexOf(want) >= 0 ? "" : String(e); }
  return "no error";
}
function OnInit() {
  var root = SceneRoot();
  assert(root.name === "root" && root.parent() === null, "the root has no parent");
  var a = CreateNode("a"), b = CreateNode("b");
  assert(a.parent().id === root.id && a.parent() === root, "new nodes hang under the root (same object)");
  a.addChild(b);
  assert(b.parent() === a && a.children().length === 1 && root.children().indexOf(b) < 0,
         "addChild reparents");
  a.setPosition(1, 0, 0);
  a.rotate(0, 1, 0, 90);   // z -> x
  a.setScale(2);
  b.setPosition(0, 0, 1);
  assert(close(b.worldPosition(), [3, 0, 0]), "world = parent * local: " + b.worldPosition());
  var m = b.worldMatrix();
  assert(m.length === 16 && close([m[12], m[13], m[14], m[15]], [3, 0, 0, 1]),
         "worldMatrix is column-major with the translation last: " + m);
  assert(close(a.rotation(), [0, Math.SQRT1_2, 0, Math.SQRT1_2]), "rotate builds a quaternion: " + a.rotation());
  assert(close(a.scale(), [2, 2, 2]) && close(b.position(), [0, 0, 1]), "scale and position read back");
  a.translate(0, 1, 0);
  assert(close(b.worldPosition(), [3, 1, 0]), "translate moves the subtree: " + b.worldPosition());
  a.setRotation(0, 0, 0, 2);  // normalised
  assert(close(a.rotation(), [0, 0, 0, 1]), "setRotation normalises");
  assert(root.find("b") === b && a.find("a") === a && b.find("a") === null, "find searches the subtree");
  b.detach();
  assert(b.parent() === null && a.children().length === 0, "detach");

  // Errors: one line, a JavaScript exception.
  assert(threw(function () { b.addChild(b); }, "a cycle") === "", "a node cannot hold itself");
  a.addChild(b);
  assert(threw(function () { b.addChild(a); }, "(a cycle)") === "", "nor its ancestor");
  assert(threw(function () { a.setPosition(1, "x", 3); }, "TypeError: Node.setPosition: expected (x, y, z)") === "",
         "setPosition needs numbers");
  assert(threw(function () { a.rotate(0, 0, 0, 10); }, "a zero axis") === "", "rotate needs an axis");
  assert(threw(function () { a.addMesh(999); }, "Node.addMesh(999): no such mesh") === "", "unknown mesh");
  assert(threw(function () { a.addChild({}); }, "expected a Node") === "", "addChild needs a Node");
  assert(threw(function () { SceneRoot().detach(); }, "the scene root has no parent") === "", "the root stays");
  assert(threw(function () { a.position.call({}); }, "not called on a Node") === "", "methods need a Node");

  // glTF: the file's nodes under a node named after it; its meshes can be drawn again.
  quads = LoadGltf("assets/two_quads.gltf");
  assert(quads.root.children().length === 2 && quads.meshIds.length === 2, "two nodes, two meshes");
  assert(quads.root.children()[0].meshes()[0] === quads.meshIds[0], "node0 holds mesh 0");
  extra = CreateNode("extra");
  extra.addMesh(quads.meshIds[0]);  // the red quad again
  extra.setPosition(0, 10, 0);      // out of view for now
  SetCamera([0, 0, 5], [0, 0, 0], [0, 1, 0], 50);
  Clear(0, 0, 1, 1);
}
function OnFrame() {
  ++phase;
  if (phase === 2) {
    var p = ReadPixel(480, 240);
    assert(p[1] > 150 && p[0] < 80, "the green quad on the right: " + p);
    quads.root.setVisible(false);   // hides the file's subtree
    extra.setPosition(2.2, 0, 0);   // the red quad moved onto the green one's place
  } else if (phase === 3) {
    var p = ReadPixel(480, 240), q = ReadPixel(160, 240);
    assert(p[0] > 150 && p[1] < 80, "the extra red quad where the green one was: " + p);
    assert(q[2] === 255 && q[0] === 0, "the hidden file's red quad is gone: " + q);
    Exit();
  }
}
function OnExit() { assert(phase === 3, "all phases ran: " + phase); }
