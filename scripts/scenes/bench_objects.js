// A scripting-overhead scene: --set objects=N (default 1000) objects, each with a position,
// a velocity and a spin updated by the script every frame (bouncing in a 3 m box), over the
// Cornell box. Run with --stats to see the script's share of the frame time.
//   glcave-host scripts/scenes/bench_objects.js --frames 300 --stats
var objects = [];

function OnInit() {
  var n = GetSetting("objects", 1000);
  for (var i = 0; i < n; ++i) {
    var a = i * 2.399963;  // golden angle: spread them out
    objects.push({ p: [Math.cos(a), 1 + (i % 17) / 17, Math.sin(a)],
                   v: [0.3 * Math.sin(a * 3), 0.2 * Math.cos(a * 5), 0.3 * Math.cos(a * 2)],
                   angle: 0, spin: 0.5 + (i % 7) / 7 });
  }
  LoadGltf("assets/cornell_box.gltf");
  SetCamera([0, 1, 3.9], [0, 1, 0], [0, 1, 0], 40);
}

function OnFrame(dt) {
  for (var i = 0; i < objects.length; ++i) {
    var o = objects[i];
    for (var k = 0; k < 3; ++k) {
      o.p[k] += o.v[k] * dt;
      var lo = k == 1 ? 0 : -1, hi = k == 1 ? 2 : 1;
      if (o.p[k] < lo || o.p[k] > hi) o.v[k] = -o.v[k];
    }
    o.angle += o.spin * dt;
  }
}
