// Script API tests, run by CTest (js.api_test): every assert is counted by the host.
var frames = 0, timers = 0, lastDt = 0, inited = false;

function OnInit() {
  inited = true;
  assert(typeof log === "function", "log is a built-in");
  assert(GetSetting("speed", 2.5) === 2.5, "a setting not given keeps its default");
  assert(GetSetting("title", "none") === "none", "string default");
  SetTimer(100);  // every 100 ms of scene time
  Clear(0.25, 0.5, 0.75, 1);
}

function OnFrame(dt) {
  frames++;
  lastDt = dt;
  assert(inited, "OnInit ran before OnFrame");
  assert(Math.abs(dt - 1 / 60) < 1e-9, "fixed time step in headless runs");
  assert(Math.abs(Time() - frames / 60) < 1e-9, "Time() is the scene time");
}

function OnTimer() { timers++; }

function OnExit() {
  assert(frames === 30, "30 frames ran (got " + frames + ")");
  // 30 frames = 0.5 s: five 100 ms timer ticks (within one step of rounding).
  assert(timers >= 4 && timers <= 5, "timer ticks: " + timers);
  log("api_test:", frames, "frames,", timers, "timer ticks");
}
