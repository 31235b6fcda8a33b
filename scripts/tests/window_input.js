// Window mode (js.host_window, under Xvfb): the frame is a GLFW window's; an "A" key from
// --events turns the clear colour red; the frames are read back from the window.
var pressedAt = -1, frames = 0, checked = 0;
function OnInit() { Clear(0, 0, 1, 1); }
function OnEvent(type, args) {
  if (type === "keydown" && args.key === "A") {
    pressedAt = frames + 1;  // delivered before that frame's OnFrame; it reads the frame before
    Clear(1, 0, 0, 1);
  }
}
function OnFrame() {
  ++frames;
  var s = FrameSize();
  assert(s[0] === 160 && s[1] === 120, "the window's drawable is --size: " + s);
  if (frames < 2) return;
  var p = ReadPixel(5, 5);
  if (pressedAt < 0 || frames === pressedAt) {
    assert(p[2] === 255 && p[0] === 0, "blue before the key: " + p);
  } else {
    assert(p[0] === 255 && p[2] === 0, "red after the key: " + p);
    ++checked;
  }
}
function OnExit() {
  assert(pressedAt > 0, "the key came in window mode");
  assert(checked > 0, "a red frame was read back from the window");
}
