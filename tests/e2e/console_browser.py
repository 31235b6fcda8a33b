#!/usr/bin/python3
"""The operator's console in headless Chromium (Debian's chromium + chromium-driver, driven
by python3-selenium) against a running 4-wall `glcave run --console --dump DIR`.

Checks (issue 10, "What must be shown"): the page shows the 4 live nodes with rising frame
counters and 4 thumbnails equal to the walls' dumped frames (box-filtered as the slave does);
bad input (no token, a wrong token, malformed requests, an oversized head, a flood of
connections) is refused or bounded while the CAVE keeps running; Pause holds every node at its
frame with the walls live and the page saying so, Recentre (pressed while paused) brings the head
the walls report to the CAVE's centre looking at the front wall, Resume lets every node go on,
and the stereo switch turns every wall side-by-side at one frame without restarting a slave; the
master's row (made from the stream) is there with
rising frames; killing a slave turns its row red within the liveness timeout, glcave run starts it
again and the row is live again with rising frames; the Restart button of a node (clicked in the
page) restarts it and it comes back; a restart of a node that is not there is refused. Screenshots
go to SHOTS_DIR.

Usage: console_browser.py URL KEY DUMP_DIR SHOTS_DIR LIVENESS_MS
"""
import json
import math
import os
import socket
import struct
import sys
import threading
import time
import urllib.error
import urllib.request
import zlib

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By

url, key, dump, shots, liveness_ms = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[5])
host, port = url.split("//")[1].strip("/").split(":")
port = int(port)
WALLS = ["floor", "front", "left", "right"]
NODES = ["master"] + WALLS
t_start = time.time()


def log(msg):
    print("[%5.1f s] %s" % (time.time() - t_start, msg), flush=True)


def fail(msg):
    print("FAIL: " + msg, flush=True)
    sys.exit(1)


def http(path, method="GET", headers=None):
    req = urllib.request.Request(url.rstrip("/") + path, method=method, headers=headers or {})
    try:
        with urllib.request.urlopen(req, timeout=5) as r:
            return r.status, r.read().decode()
    except urllib.error.HTTPError as e:
        return e.code, e.read().decode()


def raw(data, timeout=5):
    s = socket.create_connection((host, port), timeout=timeout)
    s.sendall(data)
    out = b""
    try:
        while True:
            b = s.recv(65536)
            if not b:
                break
            out += b
    except socket.timeout:
        pass
    s.close()
    return out.decode(errors="replace")


def state():
    code, body = http("/api/state?token=" + key)
    if code != 200:
        fail("/api/state answered %d: %s" % (code, body))
    return {n["node"]: n for n in json.loads(body)["state"]["nodes"]}


# --- PNG (8-bit RGBA, as stb writes the dumps) and the slave's box filter -------------------
def read_png(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, colour = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and colour == 6, "expected RGBA8"
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw_rows, stride, bpp = zlib.decompress(idat), w * 4, 4
    out, prev = bytearray(), bytearray(stride)
    for y in range(h):
        f = raw_rows[y * (stride + 1)]
        row = bytearray(raw_rows[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = row[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if f == 1:
                row[i] = (row[i] + a) & 255
            elif f == 2:
                row[i] = (row[i] + b) & 255
            elif f == 3:
                row[i] = (row[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                row[i] = (row[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        out += row
        prev = row
    return w, h, bytes(out)


def downscale(w, h, rgba, side):
    tw, th = w, h
    if max(w, h) > side:
        tw, th = max(1, w * side // max(w, h)), max(1, h * side // max(w, h))
    out = bytearray()
    for y in range(th):
        y0 = y * h // th
        y1 = max(y0 + 1, (y + 1) * h // th)
        for x in range(tw):
            x0 = x * w // tw
            x1 = max(x0 + 1, (x + 1) * w // tw)
            n = (y1 - y0) * (x1 - x0)
            for k in range(3):
                s = sum(rgba[(sy * w + sx) * 4 + k] for sy in range(y0, y1) for sx in range(x0, x1))
                out.append((s + n // 2) // n)
    return tw, th, bytes(out)


# Keep the dump bounded: the newest 1500 frames of each wall.
stop_prune = threading.Event()


def prune():
    while not stop_prune.wait(0.5):
        for wall in WALLS:
            d = os.path.join(dump, wall)
            try:
                files = sorted(f for f in os.listdir(d) if f.startswith("frame_"))
            except FileNotFoundError:
                continue
            for f in files[:-1500]:
                try:
                    os.remove(os.path.join(d, f))
                except FileNotFoundError:
                    pass


threading.Thread(target=prune, daemon=True).start()

# --- 1. Tokens, before any browser ---------------------------------------------------------
code, body = http("/api/state")
if code != 401:
    fail("no token: expected 401, got %d" % code)
code, body = http("/events?token=wrong-token")
if code != 403:
    fail("wrong token on /events: expected 403, got %d" % code)
code, body = http("/api/control?action=pause&token=wrong-token", "POST", {"X-Glcave-Console": "1"})
if code != 403:
    fail("wrong token on /api/control: expected 403, got %d" % code)
log("no token: 401, wrong token: 403 (events, control)")

o = webdriver.ChromeOptions()
for a in ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
          "--window-size=1400,1250", "--disable-background-networking"]:
    o.add_argument(a)
o.binary_location = "/usr/bin/chromium"
driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=o)
try:
    driver.get(url + "?token=wrong-token")
    deadline = time.time() + 15
    while time.time() < deadline and not driver.find_element(By.ID, "login").is_displayed():
        time.sleep(0.2)
    why = driver.find_element(By.ID, "login-why").text
    if "Wrong token" not in why:
        fail("the page with a wrong token says %r" % why)
    driver.save_screenshot(os.path.join(shots, "console-token.png"))
    log("page with a wrong token asks again: %r" % why)

    # --- 2. Four live nodes, rising frame counters, four thumbnails -------------------------
    driver.get(url + "?token=" + key)

    def rows():
        return driver.execute_script(
            "return [...document.querySelectorAll('#nodes tbody tr')].map(r => ({node: r.dataset.node,"
            " cls: r.classList.contains('alive') ? 'alive' : r.classList.contains('dead') ? 'dead' : r.className,"
            " state: r.children[2].textContent, frames: parseInt(r.children[3].textContent) || 0,"
            " bg: getComputedStyle(r.children[0]).backgroundColor}))")

    def wait_for(what, pred, timeout):
        end = time.time() + timeout
        while time.time() < end:
            v = pred()
            if v:
                return v
            time.sleep(0.2)
        fail("timed out waiting for " + what)

    first = wait_for("the master and 4 live walls with frames", lambda: (lambda r: r if len(r) == 5 and all(
        x["cls"] == "alive" and x["frames"] > 0 for x in r) else None)(rows()), 30)
    if first[0]["node"] != "master":
        fail("the master's row is not the first: " + first[0]["node"])
    log("5 live rows: " + ", ".join("%s %d" % (r["node"], r["frames"]) for r in first))
    time.sleep(2)
    second = rows()
    for a, b in zip(first, second):
        if not (b["cls"] == "alive" and b["frames"] > a["frames"]):
            fail("%s: frames did not rise (%d -> %d, %s)" % (a["node"], a["frames"], b["frames"], b["cls"]))
    log("frames rose: " + ", ".join("%s %d->%d" % (a["node"], a["frames"], b["frames"]) for a, b in zip(first, second)))

    thumbs_js = """return [...document.querySelectorAll('#unfold canvas')].filter(c => c.dataset.frame)
      .map(c => { const x = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        let rgb = []; for (let i = 0; i < x.length; i += 4) rgb.push(x[i], x[i + 1], x[i + 2]);
        return {id: c.id, frame: parseInt(c.dataset.frame), w: c.width, h: c.height, rgb: rgb}; });"""
    # Compared round after round (each must match) until one wall shows the gears: on a loaded
    # machine the first frames can all be dark, and a dark picture proves little.
    for round_ in range(6):
        thumbs = wait_for("4 thumbnails", lambda: (lambda t: t if len(t) == 4 else None)(driver.execute_script(thumbs_js)), 20)
        lit_walls = 0
        for t in thumbs:
            node = t["id"][len("thumb-"):]
            png = os.path.join(dump, node, "frame_%06d.png" % t["frame"])
            if not os.path.exists(png):
                fail("%s: no dumped frame %d to compare its thumbnail with" % (node, t["frame"]))
            w, h, rgba = read_png(png)
            tw, th, want = downscale(w, h, rgba, max(t["w"], t["h"]))
            if (tw, th) != (t["w"], t["h"]):
                fail("%s: thumbnail %dx%d, the dump downscales to %dx%d" % (node, t["w"], t["h"], tw, th))
            diff = [abs(a - b) for a, b in zip(want, t["rgb"])]
            mean, worst = sum(diff) / len(diff), max(diff)
            lit = sum(1 for v in want if v > 16) / len(want)
            log("%s: thumbnail of frame %d, %dx%d, against the dump: mean diff %.3f, max %d (%.0f%% lit)"
                % (node, t["frame"], tw, th, mean, worst, 100 * lit))
            if mean > 0.5 or worst > 8:
                fail("%s: the thumbnail does not match the dumped frame %d" % (node, t["frame"]))
            lit_walls += lit > 0.05
        if lit_walls >= 1:
            break
        time.sleep(2)
    if lit_walls < 1:
        fail("no thumbnail shows the gears (all walls dark): the comparison would prove little")
    time.sleep(1.5)  # let the plots gather a few samples
    driver.save_screenshot(os.path.join(shots, "console-live.png"))

    # The tracked hands: every wall reports both, beside the head (tracking::handBeside:
    # 0.22 m aside, 0.4 m below, 0.25 m ahead: 0.52 m away, +-0.1 m swinging), and the top
    # view names them.
    st = state()
    for n in WALLS:
        hands = {h["body"]: h["position"] for h in st[n].get("hands", [])}
        if sorted(hands) != ["left", "right"]:
            fail("%s reports hands %r" % (n, sorted(hands)))
        head = st[n]["head"]["position"]
        for side, p in hands.items():
            d = math.dist(head, p)
            if not 0.4 < d < 0.65:
                fail("%s: the %s hand is %.2f m from the head" % (n, side, d))
    top_text = driver.execute_script("return document.getElementById('hands').textContent")
    if "not tracked" in top_text:
        fail("the page says the hands are not tracked: %r" % top_text)
    log("hands: every wall reports left and right, %.2f and %.2f m from the head (front); the page: %r"
        % (math.dist(st["front"]["head"]["position"], st["front"]["hands"][0]["position"]),
           math.dist(st["front"]["head"]["position"], st["front"]["hands"][1]["position"]), top_text))

    # --- 3. Bad input: refused or bounded, the CAVE keeps running ----------------------------
    before = state()
    r = raw(b"GARBAGE\r\n\r\n")
    if not r.startswith("HTTP/1.1 400"):
        fail("malformed request: " + r[:80])
    r = raw(b"GET / HTTP/1.1\r\nHost: x\r\nX-Big: " + b"a" * 20000 + b"\r\n\r\n")
    if not r.startswith("HTTP/1.1 431"):
        fail("oversized head: " + r[:80])
    r = raw(b"GET /api/state?token=%zz HTTP/1.1\r\nHost: x\r\n\r\n")
    if not r.startswith("HTTP/1.1 400"):
        fail("bad escape: " + r[:80])
    r = raw(b"GET /api/state HTTP/1.1\r\nHost: evil.example:%d\r\n\r\n" % port)
    if not r.startswith("HTTP/1.1 403"):
        fail("foreign Host: " + r[:80])
    log("malformed request 400, oversized head 431, bad escape 400, foreign Host 403")
    flood, refused = [], 0
    for _ in range(300):
        s = socket.create_connection((host, port), timeout=5)
        flood.append(s)
    for s in flood:
        s.settimeout(0.05)
        try:
            if s.recv(64).startswith(b"HTTP/1.1 503"):
                refused += 1
        except (socket.timeout, ConnectionResetError):
            pass
    log("flood of 300 idle connections: %d answered 503 at once, the rest held until the request timeout" % refused)
    if refused < 300 - 40:
        fail("the flood was not bounded: only %d of 300 refused" % refused)
    for s in flood:
        s.close()
    after = state()
    for n in WALLS:
        if not (after[n]["alive"] and after[n]["frames"] > before[n]["frames"]):
            fail("%s stopped during the bad-input checks" % n)
    log("the CAVE kept running: " + ", ".join("%s %d->%d" % (n, before[n]["frames"], after[n]["frames"]) for n in WALLS))

    # --- 4. Pause, Recentre while paused, Resume; the stereo switch --------------------------
    def press(cid, value=None):
        why = driver.execute_script(
            "const b = document.getElementById('control-' + arguments[0]);"
            " if (!b || b.disabled) return b ? b.title : 'no button';"
            " if (arguments[1] !== null) document.getElementById('choice-' + arguments[0]).value = arguments[1];"
            " document.getElementById('control-result').textContent = ''; b.click(); return '';", cid, value)
        if why:
            fail("button %s cannot be pressed: %r" % (cid, why))
        return wait_for(cid + " to be done", lambda: (lambda t: t if "done" in t or "refused" in t else None)(
            driver.find_element(By.ID, "control-result").text), 5)

    def head_of(st):
        p, q = st["head"]["position"], st["head"]["orientation"]  # x, y, z, w
        x, y, z, w = q
        fwd_x, fwd_z = -2 * (x * z + w * y), -(1 - 2 * (x * x + y * y))  # the head's -z
        return math.hypot(p[0], p[2]), fwd_x, fwd_z  # distance from the CAVE's centre (0, 0)

    for n in WALLS:
        d, _, _ = head_of(state()[n])
        if d < 0.3:
            fail("%s: the head is %.2f m from the centre before recentring: the check would prove little" % (n, d))
    said = press("pause")
    if "done" not in said:
        fail("pause: " + said)
    time.sleep(1.0)  # the frame in flight
    s1 = state()
    time.sleep(2.5)
    s2 = state()
    for n in NODES:
        if s2[n]["last_frame"] != s1[n]["last_frame"] or s2[n]["frames"] != s1[n]["frames"]:
            fail("%s went on while paused: frame %d -> %d" % (n, s1[n]["last_frame"], s2[n]["last_frame"]))
    for n in WALLS:
        if not s2[n]["alive"]:
            fail("%s is not live while the program is paused (%s)" % (n, s2[n]["state"]))
    note = driver.find_element(By.ID, "note").text
    if "paused" not in note:
        fail("the page does not say the stream is paused: %r" % note)
    held = s2["front"]["last_frame"]
    driver.save_screenshot(os.path.join(shots, "console-paused.png"))
    log("paused: every node held at its frame for 2.5 s (walls at %s), walls live (%s), the page says %r"
        % (", ".join(str(s2[n]["last_frame"]) for n in WALLS), s2["front"]["state"], note))
    said = press("recentre", "head")
    if "done" not in said:
        fail("recentre: " + said)
    ctl = open(os.path.join(dump, "run-control")).read()
    if "head_offset 0.000000 0.000000 0.000000 0.000000" in ctl:
        fail("recentre wrote no offset: " + ctl)
    said = press("resume")
    if "done" not in said:
        fail("resume: " + said)
    after = wait_for("the walls to go on after the resume", lambda: (lambda st: st if all(
        st[n]["last_frame"] > held for n in WALLS) else None)(state()), 10)
    for n in WALLS:
        d, fx, fz = head_of(after[n])
        log("%s after the recentre: frame %d, head %.3f m from the centre, looking (%.2f, %.2f)"
            % (n, after[n]["last_frame"], d, fx, fz))
        if d > 0.25 or fz > -0.8:
            fail("%s: the recentred head is %.2f m from the centre, looking (%.2f, %.2f)" % (n, d, fx, fz))
    log("resumed: walls at %s; recentre put the head at the centre looking at the front wall"
        % ", ".join(str(after[n]["last_frame"]) for n in WALLS))
    said = press("recentre", "reset")
    if "done" not in said or "head_offset 0.000000 0.000000 0.000000 0.000000" not in open(os.path.join(dump, "run-control")).read():
        fail("recentre reset: " + said)

    # Stereo: the switch goes into the run-control file; the shim sends it in every FrameBegin,
    # so the walls change mode at one frame, in the same processes (each logs the frame; the
    # side-by-side drawing itself is tested by e2e.library_cave and e2e.stereo_switch).
    import re
    pids_before = {n: state()[n]["pid"] for n in WALLS}
    said = press("stereo", "side-by-side")
    if "done" not in said:
        fail("stereo: " + said)
    if "stereo side-by-side" not in open(os.path.join(dump, "run-control")).read():
        fail("the stereo switch is not in the run-control file")
    t_switch = time.time()
    switched = {}
    def all_switched():
        for n in WALLS:
            m = re.search(r"wall %s: side-by-side from frame (\d+)" % n, open(os.path.join(dump, n + ".log")).read())
            if m:
                switched[n] = int(m.group(1))
        return len(switched) == len(WALLS) or None
    wait_for("every wall to log its switch to side-by-side", all_switched, 20)
    took_switch = time.time() - t_switch
    if len(set(switched.values())) != 1:
        fail("the walls switched at different frames: %s" % switched)
    after_switch = wait_for("the walls to go on in side-by-side", lambda: (lambda st: st if all(
        st[n]["alive"] and st[n]["last_frame"] > switched[n] for n in WALLS) else None)(state()), 10)
    for n in WALLS:
        if after_switch[n]["pid"] != pids_before[n]:
            fail("%s was restarted by the stereo switch (pid %s -> %s)" % (n, pids_before[n], after_switch[n]["pid"]))
    now_says = driver.find_element(By.ID, "current-stereo").text
    if "side-by-side" not in now_says:
        fail("the page does not show the new stereo mode: %r" % now_says)
    log("stereo side-by-side: the 4 walls switched at frame %d, no slave restarted, seen in the logs %.1f s after the press"
        % (next(iter(switched.values())), took_switch))
    driver.save_screenshot(os.path.join(shots, "console-stereo.png"))
    code, body = http("/api/control?action=stereo&value=wobble&token=" + key, "POST", {"X-Glcave-Console": "1"})
    if code != 400 or "one of mono" not in body:
        fail("stereo with a bad value: expected 400, got %d %s" % (code, body))
    code, body = http("/api/control?action=pause&token=" + key, "POST")
    if code != 403:
        fail("a control POST without X-Glcave-Console: expected 403, got %d" % code)
    log("stereo with a bad value: 400; a control POST without the CSRF header: 403")

    # --- 5. Kill a slave: its row turns red within the liveness timeout, glcave run starts it
    # again (it joins late through the master's state journal) and the row is live again.
    def back_alive(node, old_pid, timeout):
        def ok():
            st = state()[node]
            return st if st["alive"] and st.get("pid") != old_pid and st["frames"] > 0 else None
        st = wait_for("%s to come back (a new process, live, with frames)" % node, ok, timeout)

        def rising():
            st2 = state()[node]
            r = [x for x in rows() if x["node"] == node]
            return st2 if st2["alive"] and st2["frames"] > st["frames"] and r and r[0]["cls"] == "alive" else None
        time.sleep(0.5)
        st2 = wait_for("%s's frames to rise, its row live" % node, rising, 15)
        return st, st2

    victim = "left"
    before_kill = state()
    pid = before_kill[victim]["pid"]
    os.kill(pid, 9)
    t_kill = time.time()
    seen = wait_for("the killed node's row to turn red", lambda: (lambda r: r[0] if r and r[0]["cls"] == "dead" else None)(
        [r for r in rows() if r["node"] == victim]), liveness_ms / 1000 + 3)
    took = time.time() - t_kill
    row = [r for r in rows() if r["node"] == victim][0]
    log("killed %s (pid %d): row red (%s, %r) after %.2f s (liveness %d ms)" % (victim, pid, row["bg"], seen["state"], took, liveness_ms))
    if took > liveness_ms / 1000 + 0.4:
        fail("the row turned red after %.2f s, beyond the timeout (+0.4 s)" % took)
    rgb = [int(v) for v in row["bg"][row["bg"].index("(") + 1:row["bg"].index(")")].split(",")[:3]]
    if row["state"].startswith("restarting") or row["state"] == "silent":
        pass
    else:
        fail("the dead row says %r (expected restarting or silent)" % row["state"])
    if not (rgb[0] > 2 * rgb[1] and rgb[0] > 2 * rgb[2]):
        fail("the dead row is not red: " + row["bg"])
    driver.save_screenshot(os.path.join(shots, "console-dead-node.png"))
    st, st2 = back_alive(victim, pid, 30)
    took_back = time.time() - t_kill
    log("glcave run started %s again: pid %d, live with frames %d -> %d, %.1f s after the kill, restarts %d"
        % (victim, st["pid"], st["frames"], st2["frames"], took_back, st2["restarts"]))
    if st2["restarts"] < 1:
        fail("the console counted no restart of " + victim)
    others = state()
    for n in WALLS:
        if n != victim and not (others[n]["alive"] and others[n]["frames"] > before_kill[n]["frames"]):
            fail("%s stopped while %s was restarted" % (n, victim))

    # --- 6. The Restart button of a node, clicked in the page -------------------------------
    target = "right"
    before = state()[target]
    btn_ok = driver.execute_script(
        "const b = document.querySelector('#nodes tr[data-node=\"' + arguments[0] + '\"] button');"
        " if (!b || b.disabled) return [false, b ? b.title : 'no button']; b.click(); return [true, ''];", target)
    if not btn_ok[0]:
        fail("the restart button of %s cannot be pressed: %r" % (target, btn_ok[1]))
    t_press = time.time()
    wait_for("the page to say the restart was done", lambda: "done" in driver.find_element(By.ID, "control-result").text, 5)
    seen = wait_for("the restarted node's row to turn red", lambda: (lambda r: r[0] if r and r[0]["cls"] == "dead" else None)(
        [r for r in rows() if r["node"] == target]), liveness_ms / 1000 + 3)
    log("pressed Restart of %s: %r, row red (%r) after %.2f s" % (
        target, driver.find_element(By.ID, "control-result").text, seen["state"], time.time() - t_press))
    # Every other wall may go at the same time: the master takes each back into its barrier.
    front_pid, floor_pid = state()["front"]["pid"], state()["floor"]["pid"]
    for n in ("front", "floor"):
        code, body = http("/api/control?action=restart&node=%s&token=%s" % (n, key), "POST", {"X-Glcave-Console": "1"})
        if code != 200:
            fail("restart of %s: expected 200, got %d %s" % (n, code, body))
    log("restart of front and floor too: 200, 200 (three walls restarting at once)")
    st, st2 = back_alive(target, before["pid"], 30)
    log("%s restarted by the operator: pid %d -> %d, live with frames %d -> %d, %.1f s after the press"
        % (target, before["pid"], st["pid"], st["frames"], st2["frames"], time.time() - t_press))
    for n, old in (("front", front_pid), ("floor", floor_pid)):
        st, st2 = back_alive(n, old, 30)
        log("%s restarted by the operator: pid %d -> %d, live with frames %d -> %d" % (n, old, st["pid"], st["frames"], st2["frames"]))
    # Refusals: a node this run did not start, and no node at all.
    code, body = http("/api/control?action=restart&node=nosuch&token=" + key, "POST", {"X-Glcave-Console": "1"})
    if code != 409 or "not a slave" not in body:
        fail("restart of an unknown node: expected 409, got %d %s" % (code, body))
    code, body = http("/api/control?action=restart&token=" + key, "POST", {"X-Glcave-Console": "1"})
    if code != 400:
        fail("restart without a node: expected 400, got %d %s" % (code, body))
    log("restart of an unknown node: 409; without a node: 400")

    # --- 7. The master's row: frames still rising ---------------------------------------------
    m1 = state()["master"]
    time.sleep(0.5)
    m2 = wait_for("the master's row to rise with bytes on the wire", lambda: (lambda m: m if m["alive"] and m["frames"] > m1["frames"]
                  and m["bytes_per_s"] > 0 else None)(state()["master"]), 5)
    walls = state()
    log("master row: frames %d -> %d, %.1f fps, %.0f kB/s on the wire, %d repairs; walls' last frames %s"
        % (m1["frames"], m2["frames"], m2["fps"], m2["bytes_per_s"] / 1e3, m2["repairs"],
           ", ".join("%s %d" % (n, walls[n]["last_frame"]) for n in WALLS)))
    time.sleep(1)
    driver.save_screenshot(os.path.join(shots, "console-live-after-restarts.png"))
finally:
    driver.quit()
    stop_prune.set()
print("console_browser: master + 4 live nodes, rising frames, 4 thumbnails equal to the dumps, bad input "
      "bounded, pause/recentre/resume/stereo act, dead node red in %.2f s and back in %.1f s, operator restart back (%.0f s)"
      % (took, took_back, time.time() - t_start))
