// Real X input in window mode (js.host_window): xtest_send.py moves the pointer over the
// window and types "a"; GLFW's callbacks deliver keydown A and a mousemove inside the window.
var key = false, moved = false;
function OnEvent(type, args) {
  if (type === "keydown" && args.key === "A") key = true;
  if (type === "mousemove") {
    var s = FrameSize();
    if (args.x >= 0 && args.y >= 0 && args.x < s[0] && args.y < s[1]) moved = true;
  }
  if (key && moved) Exit();
}
function OnFrame() {
  if (Time() > 20) {  // window mode runs in real time
    assert(false, "no key/mouse from X within 20 s");
    Exit();
  }
}
function OnExit() {
  assert(key, "keydown A from the X server");
  assert(moved, "a mousemove inside the window");
  log("real X input: key", key, "mouse", moved, "after", Time().toFixed(2), "s");
}
