// glcave console page: no libraries, no network but this console. Live data arrive over
// Server-Sent Events (/events): hello (everything once), nodes (2 per second), sample
// (1 per second, for the plots) and thumb (a wall's picture, about 1 per second per node).
"use strict";
const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
let token = params.get("token") || sessionStorage.getItem("glcave-token") || "";
let hello = null, nodes = [], history = [], controls = [];
const thumbs = {};  // node -> {frame, width, height, rgb (Uint8Array)}
const colours = ["#4fc3f7", "#ffb74d", "#81c784", "#e57373", "#ba68c8", "#fff176", "#90a4ae", "#f06292"];

function q(extra) {
  const p = new URLSearchParams(extra || {});
  if (token) p.set("token", token);
  const s = p.toString();
  return s ? "?" + s : "";
}
function fmt(v, digits) { return v === null || v === undefined ? "–" : Number(v).toFixed(digits); }
function bytes(v) {
  if (v === null || v === undefined) return "–";
  if (v >= 1e6) return (v / 1e6).toFixed(2) + " M";
  if (v >= 1e3) return (v / 1e3).toFixed(1) + " k";
  return v.toFixed(0) + " ";
}
function colourOf(name) {
  const names = nodes.map((n) => n.node).sort();
  const i = Math.max(0, names.indexOf(name));
  return colours[i % colours.length];
}

function showLogin(why) {
  $("main").hidden = true;
  $("login").hidden = false;
  $("login-why").textContent = why;
  $("link").textContent = "locked";
  $("link").className = "badge bad";
}
$("login-form").addEventListener("submit", (e) => {
  e.preventDefault();
  token = $("token").value;
  sessionStorage.setItem("glcave-token", token);
  setInterval(() => {
  if (!hello) return;
  const t = performance.now();
  for (const n of nodes) {
    if (!n.alive || n.seen_at === undefined || t - n.seen_at <= hello.liveness_ms) continue;
    n.alive = false;
    n.state = "silent";
    const tr = document.querySelector('#nodes tr[data-node="' + CSS.escape(n.node) + '"]');
    if (tr) { tr.className = "dead"; tr.children[2].textContent = "silent"; }
    const cell = document.querySelector('.cell[data-node="' + CSS.escape(n.node) + '"]');
    if (cell) cell.classList.add("dead");
  }
}, 100);

start();
});

async function start() {
  // Ask once with fetch, which shows the status (EventSource hides 401/403).
  let r;
  try { r = await fetch("/api/state" + q()); } catch (e) { $("link").textContent = "no console"; return; }
  if (r.status === 401) return showLogin("This console needs a token (console.key of the CAVE config).");
  if (r.status === 403) return showLogin("Wrong token (" + (await r.text()).trim() + ").");
  $("login").hidden = true;
  $("main").hidden = false;
  const es = new EventSource("/events" + q());
  es.addEventListener("hello", (e) => onHello(JSON.parse(e.data)));
  es.addEventListener("nodes", (e) => onNodes(JSON.parse(e.data)));
  es.addEventListener("sample", (e) => { history.push(JSON.parse(e.data)); if (history.length > 300) history.shift(); drawPlots(); });
  es.addEventListener("thumb", (e) => onThumb(JSON.parse(e.data)));
  es.addEventListener("controls", (e) => { controls = JSON.parse(e.data); buildControls(); });
  es.onopen = () => { $("link").textContent = "live"; $("link").className = "badge ok"; };
  es.onerror = () => { $("link").textContent = "reconnecting"; $("link").className = "badge bad"; };
}

function onHello(h) {
  hello = h;
  $("cave-name").textContent = h.name ? "— " + h.name : "";
  history = h.history || [];
  controls = h.controls || [];
  $("hands").textContent = "Hands: " + h.hands + "." + (h.master && h.master !== "from the stream" ? " " + h.master + "." : "");
  for (const t of h.thumbs || []) onThumb(t);
  buildControls();
  buildUnfold();
  onNodes(h.state);
  drawPlots();
}

function buildControls() {
  const box = $("controls");
  box.textContent = "";
  for (const c of controls) {
    if (c.per_node) {
      const d = document.createElement("div");
      d.className = "control";
      d.innerHTML = "<b></b>: a button per node in the table<span class=why></span>";
      d.querySelector("b").textContent = c.label;
      d.querySelector(".why").textContent = c.available ? "" : "unavailable: " + c.unavailable;
      box.appendChild(d);
      continue;
    }
    const d = document.createElement("div");
    d.className = "control";
    const b = document.createElement("button");
    b.textContent = c.label;
    b.id = "control-" + c.id;
    b.disabled = !c.available;
    b.title = c.available ? "" : c.unavailable;
    let pick = null;
    if (c.choices && c.choices.length) {
      // A choice beside the button (stereo mode, recentre or reset), and what is in force.
      pick = document.createElement("select");
      pick.id = "choice-" + c.id;
      pick.disabled = !c.available;
      for (const v of c.choices) {
        const o = document.createElement("option");
        o.value = o.textContent = v;
        pick.appendChild(o);
      }
    }
    b.onclick = () => act(c.id, "", pick ? pick.value : "");
    d.appendChild(b);
    if (pick) d.appendChild(pick);
    if (c.current) {
      const now = document.createElement("span");
      now.className = "why";
      now.id = "current-" + c.id;
      now.textContent = "now: " + c.current;
      d.appendChild(now);
    }
    if (!c.available) {
      const w = document.createElement("span");
      w.className = "why";
      w.textContent = "unavailable: " + c.unavailable;
      d.appendChild(w);
    }
    box.appendChild(d);
  }
}

async function act(id, node, value) {
  const args = { action: id };
  if (node) args.node = node;
  if (value) args.value = value;
  const r = await fetch("/api/control" + q(args),
                        { method: "POST", headers: { "X-Glcave-Console": "1" } });
  let text;
  try { const j = await r.json(); text = j.ok ? j.message : "refused: " + j.error; }
  catch (e) { text = "refused: " + r.status; }
  $("control-result").textContent = (node ? node + ": " : "") + text;
}

function onNodes(s) {
  // The master's row (made from the stream, not a report) first, then the walls.
  nodes = (s.nodes || []).slice().sort((a, b) => (b.source === "stream") - (a.source === "stream"));
  $("note").textContent = s.note || "";
  const body = document.querySelector("#nodes tbody");
  body.textContent = "";
  const restart = controls.find((c) => c.id === "restart");
  for (const n of nodes) {
    const tr = document.createElement("tr");
    tr.dataset.node = n.node;
    tr.className = n.alive ? "alive" : (n.state === "ended" ? "ended" : "dead");
    const cells = [n.node, n.source === "stream" ? "(stream)" : n.wall || "", n.state, n.frames ?? "–", fmt(n.fps, 1),
      n.frame_lag ?? "–", bytes(n.bytes_per_s) + "B", n.codec_ratio ? fmt(n.codec_ratio, 2) + "×" : "–",
      n.nacks_sent ?? "–", n.repairs ?? "–", n.source === "stream" ? "–" : n.lost ?? "–",
      n.barrier_wait_ms === undefined || n.source === "stream" ? "–" : fmt(n.barrier_wait_ms, 2) + " / " + fmt(n.barrier_max_ms, 1) + " ms",
      n.restarts, n.last_error || ""];
    cells.forEach((v, i) => {
      const td = document.createElement("td");
      td.textContent = v;
      if (i === 13) { td.className = "err"; td.title = v; }
      if (i === 2 && n.host_note) { td.title = n.host_note; td.textContent = v + " ⟳"; }
      tr.appendChild(td);
    });
    if (n.source === "stream") {
      tr.classList.add("master");
      const f = n.sender;
      tr.title = f
        ? `the master's own report: ${f.retransmits} retransmits (${f.unicast_repairs} unicast, ${f.group_repairs} to the group), ` +
          `${f.nacks_received} NACKs received, ${f.members_dead} receivers declared dead, ${f.window_stalls} window stalls, ` +
          `${f.bytes_sent} bytes sent, ${f.receivers} receivers, round trip ${fmt(f.srtt_ms, 2)} ms`
        : "the master: figures from the stream itself (its barrier Readys and DATA on the group; most repairs and NACKs are not heard there)";
    }
    const td = document.createElement("td");
    if (restart && n.source !== "stream") {
      const b = document.createElement("button");
      b.textContent = restart.label;
      b.disabled = !restart.available;
      b.title = restart.available ? "" : restart.unavailable;
      b.onclick = () => act("restart", n.node);
      td.appendChild(b);
    }
    tr.appendChild(td);
    body.appendChild(tr);
  }
  // Liveness between server updates: a row turns red as soon as its node has been silent
  // for the liveness timeout, judged here every 100 ms from the silence the server saw.
  const t = performance.now();
  for (const n of nodes) if (n.silent_ms !== undefined) n.seen_at = t - n.silent_ms;
  $("bad").textContent = s.bad_datagrams ? s.bad_datagrams + " status datagrams refused; last: " + s.last_bad_datagram : "";
  for (const n of nodes) {
    const cell = document.querySelector('.cell[data-node="' + CSS.escape(n.node) + '"]');
    if (cell) cell.classList.toggle("dead", !n.alive);
  }
  drawTop();
}

// The unfolded CAVE (common/unfold.h): ceiling above the front, left and right beside it,
// floor below; walls with other names (and per-eye nodes) follow in extra rows.
function buildUnfold() {
  const grid = $("unfold");
  grid.textContent = "";
  const layout = [[null, "ceiling", null], ["left", "front", "right"], [null, "floor", null]];
  const byWall = {};
  for (const w of hello.walls) byWall[w.name] = w;
  const names = (hello.state.nodes || []).map((n) => n.node);
  const nodesOf = (wall) => {
    const w = byWall[wall];
    if (!w) return [];
    const own = names.filter((n) => n === wall || n === wall + "-left" || n === wall + "-right" || n === w.node);
    return own.length ? own : [w.node];
  };
  const used = new Set();
  const addCell = (wall, node) => {
    const c = document.createElement("div");
    c.className = "cell";
    if (!node) { c.innerHTML = "&nbsp;"; grid.appendChild(c); return; }
    c.dataset.node = node;
    const cv = document.createElement("canvas");
    cv.width = 8; cv.height = 8;
    cv.id = "thumb-" + node;
    c.appendChild(cv);
    const l = document.createElement("span");
    l.textContent = wall === node ? wall : wall + " (" + node + ")";
    c.appendChild(l);
    grid.appendChild(c);
    used.add(node);
    if (thumbs[node]) drawThumb(node);
  };
  for (const row of layout)
    for (const wall of row) {
      const ns = wall ? nodesOf(wall) : [];
      addCell(wall, wall && byWall[wall] ? ns[0] : null);
    }
  const rest = [];
  for (const w of hello.walls) for (const n of nodesOf(w.name)) if (!used.has(n)) rest.push([w.name, n]);
  for (const [w, n] of rest) addCell(w, n);
}

function onThumb(t) {
  const raw = atob(t.rgb);
  const rgb = new Uint8Array(raw.length);
  for (let i = 0; i < raw.length; ++i) rgb[i] = raw.charCodeAt(i);
  thumbs[t.node] = { frame: t.frame, width: t.width, height: t.height, rgb };
  drawThumb(t.node);
}

function drawThumb(node) {
  const t = thumbs[node], cv = $("thumb-" + node);
  if (!t || !cv) return;
  cv.width = t.width; cv.height = t.height;
  const ctx = cv.getContext("2d");
  const img = ctx.createImageData(t.width, t.height);
  for (let i = 0, j = 0; i < t.rgb.length; i += 3, j += 4) {
    img.data[j] = t.rgb[i]; img.data[j + 1] = t.rgb[i + 1]; img.data[j + 2] = t.rgb[i + 2]; img.data[j + 3] = 255;
  }
  ctx.putImageData(img, 0, 0);
  cv.dataset.frame = t.frame;
  cv.title = node + ": frame " + t.frame;
}

function plot(id, series, unit) {
  const cv = $(id), ctx = cv.getContext("2d"), W = cv.width, H = cv.height, L = 40, B = 18;
  ctx.clearRect(0, 0, W, H);
  ctx.font = "11px sans-serif";
  let max = 0, tmin = Infinity, tmax = -Infinity;
  for (const s of series) for (const [t, v] of s.points) { max = Math.max(max, v); tmin = Math.min(tmin, t); tmax = Math.max(tmax, t); }
  if (!isFinite(tmin)) { ctx.fillStyle = "#778"; ctx.fillText("no data yet", L + 10, H / 2); return; }
  max = max > 0 ? max * 1.15 : 1;
  const span = Math.max(10, tmax - tmin);
  const x = (t) => L + (W - L - 6) * (t - (tmax - span)) / span, y = (v) => H - B - (H - B - 6) * v / max;
  ctx.strokeStyle = "#333"; ctx.fillStyle = "#889";
  for (let k = 0; k <= 4; ++k) {
    const v = max * k / 4;
    ctx.beginPath(); ctx.moveTo(L, y(v)); ctx.lineTo(W, y(v)); ctx.stroke();
    ctx.fillText(max < 1 ? v.toFixed(2) : max < 10 ? v.toFixed(1) : v.toFixed(0), 2, y(v) + 4);
  }
  ctx.fillText("-" + span.toFixed(0) + " s", L, H - 4);
  ctx.fillText("now", W - 26, H - 4);
  series.forEach((s, i) => {
    ctx.strokeStyle = s.colour; ctx.beginPath();
    s.points.forEach(([t, v], k) => (k ? ctx.lineTo(x(t), y(v)) : ctx.moveTo(x(t), y(v))));
    ctx.stroke();
    ctx.fillStyle = s.colour; ctx.fillText(s.name, L + 6 + i * 70, 12);
  });
  if (unit) { ctx.fillStyle = "#889"; ctx.fillText(unit, W - 40, 12); }
}

function drawPlots() {
  const names = new Set();
  for (const h of history) for (const k of Object.keys(h.fps || {})) names.add(k);
  const per = (key, scale) => [...names].sort().map((n) => ({
    name: n, colour: colourOf(n),
    points: history.filter((h) => h[key] && h[key][n] !== undefined).map((h) => [h.t, h[key][n] * scale]) }));
  plot("plot-fps", per("fps", 1), "fps");
  plot("plot-bw", per("bytes_per_s", 1e-6), "MB/s");
  plot("plot-spread", [{ name: "spread", colour: "#ffd54f",
    points: history.filter((h) => h.spread_ms !== null && h.spread_ms !== undefined).map((h) => [h.t, h.spread_ms]) }], "ms");
}

// Top view: tracker space seen from above (x right, -z up the page), walls as lines, the
// floor and ceiling as outlines, the head where the last frame put it, its view direction.
function drawTop() {
  if (!hello) return;
  const cv = $("topview"), ctx = cv.getContext("2d"), W = cv.width, H = cv.height;
  ctx.clearRect(0, 0, W, H);
  let xs = [], zs = [];
  for (const w of hello.walls) for (const c of [w.lower_left, w.lower_right, w.upper_left]) { xs.push(c[0]); zs.push(c[2]); }
  // Every wall reports the head of the last frame it replayed: show the newest one.
  const heads = nodes.filter((n) => n.head && n.alive && n.source !== "stream").sort((a, b) => b.last_frame - a.last_frame).slice(0, 1);
  for (const n of heads) {
    xs.push(n.head.position[0]); zs.push(n.head.position[2]);
    for (const h of n.hands || []) { xs.push(h.position[0]); zs.push(h.position[2]); }
  }
  const cx = (Math.min(...xs) + Math.max(...xs)) / 2, cz = (Math.min(...zs) + Math.max(...zs)) / 2;
  const span = Math.max(1, Math.max(...xs) - Math.min(...xs), Math.max(...zs) - Math.min(...zs)) * 1.25;
  const px = (x) => W / 2 + (x - cx) * W / span, pz = (z) => H / 2 + (z - cz) * H / span;
  ctx.font = "11px sans-serif";
  for (const w of hello.walls) {
    const ll = w.lower_left, lr = w.lower_right, ul = w.upper_left;
    const up = [ul[0] - ll[0], ul[1] - ll[1], ul[2] - ll[2]];
    const flat = Math.abs(up[1]) < 1e-6 * Math.hypot(...up);  // floor or ceiling
    const node = nodes.find((n) => n.wall === w.name);
    ctx.strokeStyle = node && !node.alive ? "#e53935" : "#7e8a99";
    ctx.lineWidth = flat ? 1 : 4;
    ctx.beginPath();
    if (flat) {
      const ur = [lr[0] + up[0], lr[1], lr[2] + up[2]];
      ctx.setLineDash([4, 4]);
      ctx.moveTo(px(ll[0]), pz(ll[2])); ctx.lineTo(px(lr[0]), pz(lr[2]));
      ctx.lineTo(px(ur[0]), pz(ur[2])); ctx.lineTo(px(ul[0]), pz(ul[2])); ctx.closePath();
    } else {
      ctx.setLineDash([]);
      ctx.moveTo(px(ll[0]), pz(ll[2])); ctx.lineTo(px(lr[0]), pz(lr[2]));
    }
    ctx.stroke();
    ctx.setLineDash([]);
    ctx.fillStyle = "#aab";
    const mx = flat ? (ll[0] + lr[0] + up[0]) / 2 : (ll[0] + lr[0]) / 2, mz = flat ? (ll[2] + ul[2]) / 2 + 0.15 * span : (ll[2] + lr[2]) / 2;
    ctx.fillText(w.name, px(mx) - 12, pz(mz) + (flat ? 0 : 14));
  }
  ctx.lineWidth = 2;
  for (const n of heads) {
    const p = n.head.position, o = n.head.orientation;
    // Forward (-z) rotated by the quaternion (x, y, z, w).
    const [x, y, z, w] = o;
    const fx = -(2 * (x * z + w * y)), fz = -(1 - 2 * (x * x + y * y));
    ctx.fillStyle = "#ffd54f"; ctx.strokeStyle = "#ffd54f";
    ctx.beginPath(); ctx.arc(px(p[0]), pz(p[2]), 6, 0, 2 * Math.PI); ctx.fill();
    ctx.beginPath(); ctx.moveTo(px(p[0]), pz(p[2])); ctx.lineTo(px(p[0] + fx * 0.4), pz(p[2] + fz * 0.4)); ctx.stroke();
    ctx.fillText("head " + p.map((v) => v.toFixed(2)).join(", "), 6, H - 6);
    // The hands: a dot each (left cyan, right magenta), joined to the head.
    for (const h of n.hands || []) {
      const q = h.position, c = h.body === "left" ? "#4dd0e1" : h.body === "right" ? "#f06292" : "#bbb";
      ctx.strokeStyle = c; ctx.fillStyle = c; ctx.lineWidth = 1;
      ctx.beginPath(); ctx.moveTo(px(p[0]), pz(p[2])); ctx.lineTo(px(q[0]), pz(q[2])); ctx.stroke();
      ctx.beginPath(); ctx.arc(px(q[0]), pz(q[2]), 4, 0, 2 * Math.PI); ctx.fill();
    }
    if ((n.hands || []).length)
      ctx.fillText(n.hands.map((h) => h.body + " " + h.position.map((v) => v.toFixed(2)).join(", ")).join("  "), 6, H - 20);
  }
  ctx.lineWidth = 1;
}

setInterval(() => {
  if (!hello) return;
  const t = performance.now();
  for (const n of nodes) {
    if (!n.alive || n.seen_at === undefined || t - n.seen_at <= hello.liveness_ms) continue;
    n.alive = false;
    n.state = "silent";
    const tr = document.querySelector('#nodes tr[data-node="' + CSS.escape(n.node) + '"]');
    if (tr) { tr.className = "dead"; tr.children[2].textContent = "silent"; }
    const cell = document.querySelector('.cell[data-node="' + CSS.escape(n.node) + '"]');
    if (cell) cell.classList.add("dead");
  }
}, 100);

start();
