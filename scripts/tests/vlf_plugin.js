// The VLF plugin (vlfplugin/plugin/vlf_plugin.cpp) in glcave-host: bake the Cornell box small,
// load it, render it twice on the GPU (the plugin's own EGL context; the host's must be current
// again afterwards: the host keeps drawing its frames), and the errors reach the script.
// Run by CTest as vlf.plugin with --set scene=... --set out=... (vlfplugin/CMakeLists.txt).
var vlf;

function OnInit() {
  vlf = LoadPlugin("vlf");
  var scene = GetSetting("scene", "");
  var out = GetSetting("out", "");
  var crossings = vlf.bake(scene, out + "/cb.vlf", 4, 48, 6);
  assert(crossings > 100000, "bake returns the crossings: " + crossings);
  var summary = vlf.load(out + "/cb.vlf");
  assert(summary.indexOf("32 triangles") === 0, "load summary: " + summary);
  var ms = vlf.render(out + "/cb_plugin", 0, 1, 3.9, 0, 1, 0, 40, 64, 64);
  assert(ms > 0, "render returns a frame time: " + ms);
  var caught = "";
  try { vlf.load(out + "/missing.vlf"); } catch (e) { caught = String(e); }
  assert(caught.indexOf("cannot open") >= 0, "missing file: " + caught);
  caught = "";
  try { vlf.render(out + "/x", 0, 1, 3.9, 0, 1, 3.9, 40, 64, 64); } catch (e) { caught = String(e); }
  assert(caught.indexOf("bad camera") >= 0, "eye on target: " + caught);
  caught = "";
  try { vlf.bake(out + "/nothere.obj", out + "/x.vlf"); } catch (e) { caught = String(e); }
  assert(caught.indexOf("nothere.obj") >= 0, "missing scene: " + caught);
  SetCamera([0, 1, 3.9], [0, 1, 0], [0, 1, 0], 40);
  Clear(0.25, 0.5, 0.75, 1);
}

var frames = 0;
function OnFrame(dt) {
  // The host's own frames still draw with its context after the plugin rendered.
  if (++frames === 3) {
    var px = ReadPixel(0, 0);
    assert(px[0] === 64 && px[1] === 128 && px[2] === 191, "host clear colour: " + px);
    Exit();
  }
}
