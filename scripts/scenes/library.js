// The library scene of issue 8 (the paper's section 5): a room lit by the VLF (bookshelf, plant,
// telephone on a table, a large mirror, a ceiling area light: library.obj from library_gen.py),
// and dynamic objects drawn into the frame by the VLF plugin: a walking character (the avatar
// plugin's glTF humanoid, library_avatar.gltf) whose arms follow recorded hand paths by IK, and
// books falling from the top shelf (Bullet rigid bodies, the physics plugin). Both are lit by the
// SH irradiance volume, cast PCSS soft shadows and show in the mirror.
//   glcave-host scripts/scenes/library.js --plugin-path build/tests/plugins --frames 120 --dump out
// Settings: vlf (load this .vlf instead of baking), out (where the bake goes), directions,
// resolution, iterations (the bake's; small defaults for tests, docs/vlf-dynamic.md has the
// demo's), volume (voxels along x; y and z follow the room), dir (where library.obj and the
// character are), mode (the character: direct | shadow-reflection-only), probe (frame number F: from
// F on time stands still and frames F, F+1, F+2 show the character direct, shadow-reflection-only
// and hidden: what tests/e2e/library_scene.py compares), eye, target (x,y,z), shadow (map size,
// blocker grid, PCF grid; default 512,6,8 as DynamicShadowOptions), report (print the per-pass
// times after this many frames too), character (box | bcn, below), character_file, cycle, arms.
//
// The character (setting character): "box", the default, is library_avatar.gltf (box-built, from
// library_gen.py; what tests/e2e/library_scene.py and the CAVE tests compare). "bcn" is a real
// skinned human, assimp-testmodels' BCN_Epileptic.X (Debian; BSD-3-clause, the ASSIMP Development
// Team; setting character_file loads another), read through the avatar plugin's assimp route
// with its feet put on the floor (docs/avatar.md). Its only animation is a jump, so it walks by
// the avatar plugin's procedural walk on its leg, foot, pelvis and spine bones (av.walk: "walk",
// a 1.7 s cycle of 15 degree hip swings, strides to match the walk line's 0.55 m/s, the pelvis
// 1 cm down at each heel strike, the feet within 1 mm of the floor; setting cycle=Epileptisch plays
// the jump instead, cycle=none glides). Each
// character's bone map names its IK chains (left shoulder, elbow, hand, then right); setting
// arms=LS,LE,LH,RS,RE,RH overrides it.
var characters = {
  box: {file: "library_avatar.gltf", options: "", cycle: "walk",
        arms: ["shoulder_L", "elbow_L", "hand_L", "shoulder_R", "elbow_R", "hand_R"]},
  bcn: {file: "/usr/share/assimp/models/X/BCN_Epileptic.X", options: "ground", cycle: "walk",
        legs: ["B_Hip_Left", "B_Knee_Left", "B_Hip_Right", "B_Knee_Right"],
        // The rest of the walking body (av.walk's body argument, docs/avatar.md): feet rolling,
        // pelvis bobbing and swaying, the spine turning against it (amounts that keep the feet
        // on the floor at these hip swings: AvatarWalk.LibraryWalkKeepsTheFeetOnTheFloor). No
        // arms: the IK below poses them on the hand paths after the walk.
        body: "ankles=B_Ankle_Left,B_Ankle_Right toes=B_Toe_Left,B_Toe_Right " +
              "pelvis=B_Root_Pelvis_L spine=B_Spine1 bob=0.01 heel=8 toeOff=8",
        arms: ["B_UpperArm_Left", "B_ForeArm_Left", "B_Hand_Left",
               "B_UpperArm_Right", "B_ForeArm_Right", "B_Hand_Right"]}
};
var vlf, av, ph, who, character;
var dir = GetSetting("dir", "scripts/scenes");
var probe = GetSetting("probe", -1);
var mode = GetSetting("mode", "direct");
var report = GetSetting("report", -1);  // also print the per-pass times after this many frames
function vec(s) { var p = String(s).split(","); return [Number(p[0]), Number(p[1]), Number(p[2])]; }
var eye = vec(GetSetting("eye", "1.6,1.5,2.3")), target = vec(GetSetting("target", "-0.6,1.0,-1.5"));
var up = [0, 1, 0], fov = 55;
var frame = 0, pushed = false;

// The falling books (dynamic): standing on the top board (library_gen.py SHELF_LEVELS[-1] = 2.05)
// near its front edge, pushed out into the room at 0.1 s.
var books = [];
var bookColours = [[0.6, 0.1, 0.08], [0.1, 0.25, 0.6], [0.12, 0.45, 0.15], [0.65, 0.5, 0.12]];
// Where the character walks: along x at z = -0.2 (under the light, in front of the mirror).
var walk = {x0: -0.6, x1: 0.8, z: -0.2, speed: 0.55};
var clock = 0;

function OnInit() {
  vlf = LoadPlugin("vlf");
  av = LoadPlugin("avatar");
  ph = LoadPlugin("physics");
  var file = GetSetting("vlf", "");
  if (file === "") {
    file = GetSetting("out", "library.vlf");
    vlf.bake(dir + "/library.obj", file, GetSetting("directions", 4), GetSetting("resolution", 40),
             GetSetting("iterations", 8), "emitter-visibility");
  }
  log("library:", vlf.load(file));
  var nx = GetSetting("volume", 12);
  log("library:", vlf.volume(nx, Math.max(2, Math.round(nx / 2)), Math.max(2, Math.round(nx * 5 / 6)), 8));

  // The character: walking (or gliding), arms on recorded hand paths.
  var kind = GetSetting("character", "box"), ch = characters[kind];
  if (!ch) throw new Error("library: character '" + kind + "' is not box or bcn");
  var cfile = GetSetting("character_file", kind === "box" ? dir + "/" + ch.file : ch.file);
  who = ch.options === "" ? av.load(cfile) : av.load(cfile, ch.options);
  var cycle = GetSetting("cycle", ch.cycle);
  if (ch.legs && cycle === "walk")
    av.walk(who, ch.legs[0], ch.legs[1], ch.legs[2], ch.legs[3], 1.7, 15, 35, ch.body);
  if (cycle !== "" && cycle !== "none") av.blendCycle(who, cycle, 1.0, 0.0);
  var arms = GetSetting("arms", "") === "" ? ch.arms : String(GetSetting("arms", "")).split(",");
  if (arms.length !== 6) throw new Error("library: arms needs six bone names, got " + arms.length);
  av.setArm(who, "left", arms[0], arms[1], arms[2]);
  av.setArm(who, "right", arms[3], arms[4], arms[5]);
  av.setHandPath(who, "left", dir + "/library_hand_left.csv");
  av.setHandPath(who, "right", dir + "/library_hand_right.csv");
  placeCharacter();
  av.update(who, 0);
  character = vlf.dynamicAvatar(who, mode);

  // Rigid bodies: the floor, the left wall, the top board; four books on it.
  ph.box(4, 0.5, 4, 0, 0, -0.5, 0);
  ph.box(0.5, 2, 3, 0, -3.5, 1.5, 0);
  ph.box(0.2, 0.015, 1.2, 0, -2.8, 2.035, -0.4);
  for (var i = 0; i < 4; ++i) {
    var h = [0.11, 0.15 - 0.01 * i, 0.022 + 0.004 * i];
    var z = -0.75 + 0.09 * i;
    var body = ph.box(h[0], h[1], h[2], 0.6, -2.72, 2.05 + h[1] + 0.001, z);
    var c = bookColours[i];
    books.push({body: body, obj: vlf.dynamicBox(h[0], h[1], h[2], c[0], c[1], c[2])});
  }
  syncBooks();
  var so = String(GetSetting("shadow", "512,6,8")).split(",");
  vlf.shadowOptions(Number(so[0]), Number(so[1]), Number(so[2]));
  vlf.timing(1);
  SetCamera(eye, target, up, fov);
  Clear(0, 0, 0, 1);
}

function placeCharacter() {
  // Ping-pong along the walk line, facing the way it goes (+z of the model = forward).
  var len = walk.x1 - walk.x0, s = (clock * walk.speed) % (2 * len);
  var forward = s < len;
  var x = forward ? walk.x0 + s : walk.x1 - (s - len);
  av.setBody(who, x, 0, walk.z, forward ? 90 : -90);
}

function syncBooks() {
  for (var i = 0; i < books.length; ++i) {
    var p = ph.pose(books[i].body).split(" ").map(Number);
    vlf.setPose(books[i].obj, p[0], p[1], p[2], p[3], p[4], p[5], p[6]);
  }
}

function OnFrame(dt) {
  if (probe >= 0 && frame >= probe) {
    // Time stands still; the character direct, then only in shadow and mirror, then hidden.
    vlf.setMode(character, frame === probe ? "direct" : frame === probe + 1 ? "shadow-reflection-only" : "hidden");
  } else {
    clock += dt;
    if (!pushed && clock >= 0.1) {
      for (var i = 0; i < books.length; ++i) ph.setVelocity(books[i].body, 1.4, 0.3, 0.1 * i, 0, 0.5 * i, -6);
      pushed = true;
    }
    ph.step(dt);
    syncBooks();
    placeCharacter();
    av.update(who, dt);
  }
  ++frame;
}

function OnDraw() {
  vlf.draw(eye[0], eye[1], eye[2], target[0], target[1], target[2], fov, up[0], up[1], up[2]);
  vlf.drawDynamic(eye[0], eye[1], eye[2], target[0], target[1], target[2], fov, up[0], up[1], up[2]);
  // (Under glcave run the shim may end the program inside the swap of its last frame, before
  // OnExit.)
  if (frame === report) printTimings();
}

function OnExit() { printTimings(); }

function printTimings() {
  var t = JSON.parse(vlf.timings());
  var names = ["vlf", "update", "irradiance", "shadow", "reflection", "total"];
  var line = "library: per-pass ms over " + t.frames + " frames (median, max/median):";
  for (var i = 0; i < names.length; ++i)
    line += " " + names[i] + " " + t[names[i]].median.toFixed(2) + " (" + t[names[i]].maxOverMedian.toFixed(2) + ")";
  log(line);
}
