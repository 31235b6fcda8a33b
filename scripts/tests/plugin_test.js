// The test plugin (tests/plugins/testplugin.c) loaded, called, and its errors caught.
var p;

function OnInit() {
  p = LoadPlugin("testplugin");
  assert(p.version === "1.0", "version from the plugin");
  assert(p.add(2, 3) === 5, "add(2, 3)");
  assert(p.greet("CAVE") === "hello, CAVE", "strings both ways");
  assert(p.count() === 1 && p.count() === 2, "state kept between calls");
  assert(p.hasGl() === 1, "the plugin reaches the host's GL");
  var caught = "";
  try { p.fail(); } catch (e) { caught = String(e); }
  assert(caught.indexOf("testplugin: fail() was called") >= 0, "plugin error as exception: " + caught);
  caught = "";
  try { p.add("a", 1); } catch (e) { caught = String(e); }
  assert(caught.indexOf("arguments must be numbers") >= 0, "argument check: " + caught);
  assert(LoadPlugin("testplugin") !== null, "loading twice is fine");
  caught = "";
  try { LoadPlugin("badabi"); } catch (e) { caught = String(e); }
  assert(caught.indexOf("is built for plugin ABI 99, this host has ABI 1") >= 0, "ABI mismatch: " + caught);
  caught = "";
  try { LoadPlugin("nosym"); } catch (e) { caught = String(e); }
  assert(caught.indexOf("has no glcave_plugin_entry") >= 0, "missing symbol: " + caught);
  caught = "";
  try { LoadPlugin("nothere"); } catch (e) { caught = String(e); }
  assert(caught.indexOf("libglcave_nothere.so not found") >= 0, "missing file: " + caught);
  Exit();
}
