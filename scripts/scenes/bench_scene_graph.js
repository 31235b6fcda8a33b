// Scene-graph overhead (docs/performance.md "Scene graph"): --set nodes=N (default 1000)
// nodes in 10 groups under the root, each turned and moved by the script every frame through
// the Node API, each drawing the Cornell box's small box mesh when --set draw=1.
// --set api=0 runs the same JavaScript arithmetic without calling the Node API (the baseline).
//   glcave-host scripts/scenes/bench_scene_graph.js --frames 300 --stats [--set api=0] [--set draw=0]
var nodes = [], state = [], api = 1;

function OnInit() {
  var n = GetSetting("nodes", 1000), draw = GetSetting("draw", 1);
  api = GetSetting("api", 1);
  var box = LoadGltf("assets/cornell_box.gltf");
  var mesh = box.meshIds[box.meshIds.length - 1];
  var groups = [];
  for (var g = 0; g < 10; ++g) {
    groups.push(CreateNode("group" + g));
    groups[g].setPosition(0, 0.1 * g, 0);
  }
  for (var i = 0; i < n; ++i) {
    var node = CreateNode("n" + i);
    groups[i % 10].addChild(node);
    node.setScale(0.05);
    if (draw) node.addMesh(mesh);
    nodes.push(node);
    var a = i * 2.399963;
    state.push({x: Math.cos(a) * 0.8, y: 0.5 + (i % 17) / 20, z: Math.sin(a) * 0.8, spin: 0.5 + (i % 7) / 7});
  }
  SetCamera([0, 1, 3.9], [0, 1, 0], [0, 1, 0], 40);
}

function OnFrame(dt) {
  var t = Time(), sum = 0;
  for (var i = 0; i < state.length; ++i) {
    var s = state[i], y = s.y + 0.1 * Math.sin(t + i);
    if (api) {
      nodes[i].setPosition(s.x, y, s.z);
      nodes[i].rotate(0, 1, 0, s.spin * dt * 57.3);
    } else {
      sum += s.x + y + s.z + s.spin * dt;
    }
  }
  return sum;
}
