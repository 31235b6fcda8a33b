#!/usr/bin/env python3
"""e2e.library_scene: scripts/scenes/library.js in glcave-host headless, checked from its frames.

Runs the scene with --set probe=F: frames advance (walk, hand paths, falling books) until F; from
then on time stands still and the dumped frames F+1, F+2, F+3 (1-based files) show the character
drawn directly, only in its shadow and reflection, and hidden. From the images:
  1. the character is visible where the camera puts it: frame F+1 - F+2 changes only its own pixels,
     many of them, centred on its projected body, none off its projected box;
  2. its reflection in the mirror: F+2 - F+3 changes pixels inside the mirror's projection, centred
     on the projection of the body reflected about the mirror plane;
  3. its shadow: F+2 - F+3 darkens floor pixels around its feet (off the mirror);
  4. the books moved: frame 1 and frame F differ in the books' starting place on the top shelf.
Prints the scene's per-pass frame times. Usage: library_scene.py GLCAVE_HOST PLUGIN_DIR SCENES_DIR
WORK_DIR [FRAMES_BEFORE_PROBE [KEY=VALUE...]]; each KEY=VALUE goes to the scene as --set KEY=VALUE
(e.g. character=bcn, the real skinned human; a character_file that does not exist: exit 77,
skipped).
"""
import math
import os
import re
import struct
import subprocess
import sys
import zlib

W, H = 320, 240
EYE, TARGET, FOV = (1.6, 1.5, 2.3), (-0.6, 1.0, -1.5), 55.0
MIRROR_Z = -2.49           # library_gen.py: the mirror 1 cm in front of the back wall
MIRROR = (-2.0, 1.0, 0.3, 2.5)  # x0, x1, y0, y1
WALK = (-0.6, 0.8, -0.2, 0.55)  # library.js: x0, x1, z, speed


def read_png(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    pos, idat, w, h, ctype = 8, b"", 0, 0, 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and ctype in (2, 6), f"{path}: 8-bit RGB(A) expected"
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    bpp = 3 if ctype == 2 else 4
    stride = w * bpp
    rows, prev, i = [], bytearray(stride), 0
    for _ in range(h):
        f = raw[i]
        line = bytearray(raw[i + 1:i + 1 + stride])
        i += 1 + stride
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if f == 1:
                line[x] = (line[x] + a) & 255
            elif f == 2:
                line[x] = (line[x] + b) & 255
            elif f == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append([(line[x * bpp], line[x * bpp + 1], line[x * bpp + 2]) for x in range(w)])
        prev = line
    return rows


def sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def norm(a):
    n = math.sqrt(sum(x * x for x in a))
    return tuple(x / n for x in a)


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def project(p):
    """Pixel (x right, y down) of world point p: glm::lookAt + perspective as vlf Camera."""
    f = norm(sub(TARGET, EYE))
    s = norm(cross(f, (0, 1, 0)))
    u = cross(s, f)
    d = sub(p, EYE)
    xe, ye, ze = dot(d, s), dot(d, u), -dot(d, f)
    t = math.tan(math.radians(FOV) / 2)
    ndx = xe / (-ze * t * W / H)
    ndy = ye / (-ze * t)
    return ((ndx + 1) / 2 * W, (1 - ndy) / 2 * H)


def diff(a, b, thr):
    out = []
    for y in range(H):
        for x in range(W):
            if max(abs(p - q) for p, q in zip(a[y][x], b[y][x])) > thr:
                out.append((x, y))
    return out


def lum(c):
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]


def box_of(points):
    xs = [p[0] for p in points]
    ys = [p[1] for p in points]
    return min(xs), max(xs), min(ys), max(ys)


def centroid(px):
    return (sum(p[0] for p in px) / len(px), sum(p[1] for p in px) / len(px))


def main():
    host, plugins, scenes, work = sys.argv[1:5]
    probe = int(sys.argv[5]) if len(sys.argv) > 5 else 40
    settings = sys.argv[6:]
    for kv in settings:
        key, _, value = kv.partition("=")
        if key == "character_file" and not os.path.exists(value):
            print(f"library_scene: SKIPPED: {value} is missing (scripts/setup.sh installs it)")
            sys.exit(77)
    dump = os.path.join(work, "frames")
    os.makedirs(dump, exist_ok=True)
    for f in os.listdir(dump):
        os.remove(os.path.join(dump, f))
    cmd = [host, os.path.join(scenes, "library.js"), "--headless", "--strict",
           "--size", f"{W}x{H}", "--frames", str(probe + 3), "--dump", dump,
           "--plugin-path", plugins, "--set", f"dir={scenes}", "--set", f"probe={probe}",
           "--set", "out=" + os.path.join(work, "library.vlf")]
    for kv in settings:
        cmd += ["--set", kv]
    print(" ".join(cmd), flush=True)
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=110)
    sys.stdout.write(r.stdout)
    sys.stderr.write(r.stderr)
    if r.returncode != 0:
        sys.exit(f"library_scene: glcave-host exited {r.returncode}")
    if "per-pass ms" not in r.stdout + r.stderr:
        sys.exit("library_scene: no per-pass timing line")
    frame = lambda k: read_png(os.path.join(dump, f"frame_{k:06d}.png"))
    first, before, direct, shadow, hidden = (frame(1), frame(probe), frame(probe + 1),
                                             frame(probe + 2), frame(probe + 3))
    failures = []

    def check(ok, what):
        print(("ok   " if ok else "FAIL ") + what)
        if not ok:
            failures.append(what)

    # Where the character is at the probe (library.js: ping-pong walk; its clock stopped after
    # probe - 1 frames of 1/60 s).
    x0, x1, z, speed = WALK
    clock = (probe - 1) / 60.0
    length, s = x1 - x0, (clock * speed) % (2 * (x1 - x0))
    x = x0 + s if s < length else x1 - (s - length)
    body = [(x + dx, y, z + dz) for dx in (-0.35, 0.35) for dz in (-0.35, 0.35)
            for y in (0.0, 1.8)]
    body_box = box_of([project(p) for p in body])
    centre = project((x, 0.95, z))

    own = diff(direct, shadow, 2)
    inside = [p for p in own if body_box[0] - 2 <= p[0] <= body_box[1] + 2 and
              body_box[2] - 2 <= p[1] <= body_box[3] + 2]
    check(len(own) > 300, f"1. the character's own pixels: {len(own)} changed (> 300)")
    check(len(inside) == len(own),
          f"1. all of them inside its projected box {tuple(round(v) for v in body_box)}: "
          f"{len(own) - len(inside)} outside")
    if own:
        c = centroid(own)
        check(abs(c[0] - centre[0]) < 12 and abs(c[1] - centre[1]) < 25,
              f"1. centred at ({c[0]:.1f}, {c[1]:.1f}), body centre projects to "
              f"({centre[0]:.1f}, {centre[1]:.1f})")

    mirror_px = [project((mx, my, MIRROR_Z)) for mx in MIRROR[:2] for my in MIRROR[2:]]
    mb = box_of(mirror_px)
    rest = diff(shadow, hidden, 2)
    on_mirror = [p for p in rest if mb[0] <= p[0] <= mb[1] and mb[2] <= p[1] <= mb[3]]
    check(len(on_mirror) > 50, f"2. reflection: {len(on_mirror)} changed pixels on the mirror (> 50)")
    refl = project((x, 0.95, 2 * MIRROR_Z - z))
    if on_mirror:
        c = centroid(on_mirror)
        check(abs(c[0] - refl[0]) < 10 and abs(c[1] - refl[1]) < 20,
              f"2. centred at ({c[0]:.1f}, {c[1]:.1f}), the reflected body centre projects to "
              f"({refl[0]:.1f}, {refl[1]:.1f})")

    feet = project((x, 0.0, z))
    darker = [p for p in rest if not (mb[0] <= p[0] <= mb[1] and mb[2] <= p[1] <= mb[3]) and
              lum(shadow[p[1]][p[0]]) < lum(hidden[p[1]][p[0]]) - 1]
    near_feet = [p for p in darker if abs(p[0] - feet[0]) < 60 and abs(p[1] - feet[1]) < 30]
    check(len(near_feet) > 100,
          f"3. shadow: {len(near_feet)} pixels darkened within 60 x 30 px of the feet at "
          f"({feet[0]:.1f}, {feet[1]:.1f}) ({len(darker)} darkened in all)")
    # (Elsewhere the falling books' own shadows change too: hiding the character refits the
    # shadow map around the books alone, and the PCF jitter differs.)
    brighter = [p for p in rest if not (mb[0] <= p[0] <= mb[1] and mb[2] <= p[1] <= mb[3]) and
                abs(p[0] - feet[0]) < 60 and abs(p[1] - feet[1]) < 30 and
                lum(shadow[p[1]][p[0]]) > lum(hidden[p[1]][p[0]]) + 1]
    check(len(brighter) == 0, f"3. no pixel near the feet brightened by the character: {len(brighter)}")

    shelf = box_of([project((-2.72 + dx, y, zz)) for dx in (-0.12, 0.12) for y in (2.05, 2.36)
                    for zz in (-0.8, -0.42)])
    region = [(x_, y_) for y_ in range(max(0, int(shelf[2])), min(H, int(shelf[3]) + 1))
              for x_ in range(max(0, int(shelf[0])), min(W, int(shelf[1]) + 1))]
    moved = [p for p in region if max(abs(a - b) for a, b in
                                      zip(first[p[1]][p[0]], before[p[1]][p[0]])) > 8]
    check(len(region) > 0 and len(moved) > 0.2 * len(region),
          f"4. books moved: {len(moved)} of {len(region)} pixels of their starting place changed "
          f"between frame 1 and frame {probe}")
    m = re.search(r"library: per-pass ms.*", r.stdout + r.stderr)
    if m:
        print(m.group(0))
    if failures:
        sys.exit(f"library_scene: {len(failures)} check(s) failed (frames in {dump})")
    print("library_scene: all checks passed")


if __name__ == "__main__":
    main()
