#!/usr/bin/env python3
"""The paper's Figure 1 situation from library.js's own frames (docs/vlf-dynamic.md, "Figure 1"):
three pictures of one moment, written as PNGs, and what each shows, in numbers.

usage: library_figure1.py RUN K0_RUN PROBE OUT_DIR
  RUN, K0_RUN: --dump folders of library.js runs with --set probe=PROBE, the first with the
  scene's .vlf, the second with a .vlf of the same scene with the mirror's Ks set to 0;
  frame PROBE+1 shows the character drawn, PROBE+2 only its shadow and reflection, PROBE+3
  hidden.
Writes OUT_DIR/figure1.png (frame PROBE+1), figure1_mirror_light.png (frame PROBE+3 minus the
same frame without the mirror's reflectance, the light the mirror adds, x 4; the mirror's own
pixels (inside its projection), which show the reflected room against a dark mirror, are drawn at a quarter of their difference)
and figure1_character.png (|frame PROBE+2 - PROBE+3| x 4: the character's soft shadow and its
mirror image only).
"""
import os
import struct
import sys
import zlib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import library_scene as L  # noqa: E402


def write_png(path, img):
    h, w = len(img), len(img[0])
    raw = b"".join(b"\0" + bytes(v for p in row for v in p[:3]) for row in img)

    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
                chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    run, k0, probe, out = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
    frame = lambda d, k: L.read_png(f"{d}/frame_{k:06d}.png")  # noqa: E731
    direct, only, hidden = (frame(run, probe + i) for i in (1, 2, 3))
    black = frame(k0, probe + 3)
    h, w = len(direct), len(direct[0])
    write_png(f"{out}/figure1.png", [[tuple(p[:3]) for p in row] for row in direct])
    # The mirror's light: brighter with the mirror's reflectance than without it. The mirror's
    # own pixels (inside its projection: library_gen.py's mirror, x -2..1, y 0.3..2.5 at z -2.49)
    # show the reflected room against a dark mirror, not light it throws.
    L.W, L.H = w, h
    quad = [L.project(p) for p in ((-2.0, 0.3, -2.49), (1.0, 0.3, -2.49), (1.0, 2.5, -2.49),
                                   (-2.0, 2.5, -2.49))]

    def in_mirror(x, y):
        inside = False
        for (x0, y0), (x1, y1) in zip(quad, quad[1:] + quad[:1]):
            if (y0 > y) != (y1 > y) and x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
                inside = not inside
        return inside

    light, n_lit, sx, sy, n_mirror = [], 0, 0.0, 0.0, 0
    sum_with = sum_without = 0.0
    for y in range(h):
        row = []
        for x in range(w):
            a, b = hidden[y][x], black[y][x]
            own = in_mirror(x + 0.5, y + 0.5)
            d = [max(0, a[c] - b[c]) for c in range(3)]
            if own:
                n_mirror += 1
                row.append(tuple(min(255, v) for v in d))
                continue
            sum_with += L.lum(a)
            sum_without += L.lum(b)
            if L.lum(a) - L.lum(b) > 2:
                n_lit += 1
                sx += x
                sy += y
            row.append(tuple(min(255, 4 * v) for v in d))
        light.append(row)
    write_png(f"{out}/figure1_mirror_light.png", light)
    print(f"mirror's light: {n_lit} pixels outside the mirror brighter by > 2 levels "
          f"({100 * n_lit / (w * h):.1f} % of the frame), centred at "
          f"({sx / max(1, n_lit):.0f}, {sy / max(1, n_lit):.0f}); outside the mirror the frame is "
          f"{sum_with / sum_without:.2f} x as bright (mean luminance {sum_with / (w * h - n_mirror):.1f} "
          f"against {sum_without / (w * h - n_mirror):.1f}); the mirror's own {n_mirror} pixels")
    # The character only in its shadow and reflection.
    char, dark, bright = [], 0, 0
    for y in range(h):
        row = []
        for x in range(w):
            a, b = only[y][x], hidden[y][x]
            d = L.lum(a) - L.lum(b)
            dark += d < -2
            bright += d > 2
            row.append(tuple(min(255, 4 * abs(a[c] - b[c])) for c in range(3)))
        char.append(row)
    write_png(f"{out}/figure1_character.png", char)
    print(f"character's shadow and reflection: {dark} pixels darkened, {bright} brightened by > 2 levels")


if __name__ == "__main__":
    main()
