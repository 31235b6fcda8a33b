#!/usr/bin/env python3
"""The planar mirror's caustic on the floor of caustic_scene.py's room, measured from images
(docs/vlf.md, "Light from the mirror"): the camera looks straight down at the floor (CAMERA
below), so every pixel is a floor point; the difference of two renders, the mirror with its Ks
and black, is the radiance the mirror's light adds there, Kd E / pi, so dE = pi dL / Kd.

usage: caustic_patch.py WITH.pfm WITHOUT.pfm [NAME] [--json] [--light HALF_SIZE]
prints one line: NAME: flux onto the floor (W), the patch's centroid (x, z) and spread (sd x, z),
the share of the flux inside the geometric patch (the mirror seen from the light's image), and
the same figures of the one-bounce prediction (the light's image through the mirror, integrated
over the light), then the ratios. With --json the numbers as one JSON object instead.
"""
import json
import math
import struct
import sys

import caustic_scene as S

# The camera of the renders (vlf render / vlf reference CAMERA): straight down at the floor.
EYE = (0.0, 2.3, -1.0)
FOV = 80.0
SIZE = 128
CAMERA = ["--eye", "0,2.3,-1.0", "--target", "0,0,-1.0", "--up", "0,0,-1", "--fov", "80",
          "--size", "%dx%d" % (SIZE, SIZE)]
FLOOR_KD = 0.5


def read_pfm(path):
    with open(path, "rb") as f:
        data = f.read()
    parts, pos = [], 0
    while len(parts) < 4:  # magic, width, height, scale
        while data[pos:pos + 1].isspace():
            pos += 1
        end = pos
        while not data[end:end + 1].isspace():
            end += 1
        parts.append(data[pos:end].decode())
        pos = end
    pos += 1
    if parts[0] != "PF":
        sys.exit(f"{path}: not an RGB PFM")
    w, h, scale = int(parts[1]), int(parts[2]), float(parts[3])
    fmt = ("<" if scale < 0 else ">") + "f" * (3 * w * h)
    vals = struct.unpack_from(fmt, data, pos)
    rows = [[vals[3 * (r * w + x):3 * (r * w + x) + 3] for x in range(w)] for r in range(h)]
    return w, h, rows[::-1]  # top row first


def floor_point(px, py, w, h):
    """Where pixel (px, py) (y down) sees the floor: the camera's right is +x, its up -z."""
    t = math.tan(math.radians(FOV) / 2)
    sx = (2 * (px + 0.5) / w - 1) * t * w / h
    sy = (1 - 2 * (py + 0.5) / h) * t
    return EYE[0] + EYE[1] * sx, EYE[2] - EYE[1] * sy


def pixel_area(w, h):
    t = math.tan(math.radians(FOV) / 2)
    return (2 * EYE[1] * t / w) * (2 * EYE[1] * t / h)


def on_floor(x, z):
    hx, _, hz = S.ROOM
    return -hx < x < hx and -hz < z < hz


def in_patch(x, z):
    """Whether the line from the light's centre mirrored in the mirror's plane to floor point
    (x, z) passes through the mirror: the patch the geometry puts there (umbra and penumbra of
    an area light aside)."""
    x0, x1, y0, y1, zm = S.MIRROR
    ly = S.LIGHT[1]
    lz = 2 * zm - 0.0  # the light's centre (0, ly, 0) mirrored in z = zm
    if z <= zm:
        return False
    s = (zm - lz) / (z - lz)  # along the line from the image (0, ly, lz) to (x, 0, z)
    mx, my = s * x, ly + s * (0 - ly)
    return x0 < mx < x1 and y0 < my < y1


def predicted(x, z, n=12):
    """One bounce: irradiance at floor point (x, 0, z) from the light's image behind the mirror,
    seen through the mirror's rectangle, times Ks (n x n points on the light)."""
    x0, x1, y0, y1, zm = S.MIRROR
    s, ly = S.LIGHT
    le = S.ke()  # caustic.mtl's Ke
    ks = 0.85
    e = 0.0
    da = (2 * s / n) ** 2
    for i in range(n):
        for j in range(n):
            lx = -s + (i + 0.5) * 2 * s / n
            lzr = -s + (j + 0.5) * 2 * s / n
            lz = 2 * zm - lzr
            dx, dy, dz = x - lx, -ly, z - lz
            if dz <= 0:
                continue
            t = (zm - lz) / dz
            mx, my = lx + t * dx, ly + t * dy
            if not (x0 < mx < x1 and y0 < my < y1):
                continue
            r2 = dx * dx + dy * dy + dz * dz
            cos_l = ly / math.sqrt(r2)  # the image faces down too
            cos_f = ly / math.sqrt(r2)
            e += le * cos_l * cos_f / r2 * da
    return ks * e


def moments(samples):
    """Flux, centroid and spread of (x, z, dE, area) samples."""
    flux = sum(d * a for _, _, d, a in samples)
    if flux <= 0:
        return flux, (float("nan"),) * 2, (float("nan"),) * 2
    cx = sum(x * d * a for x, _, d, a in samples) / flux
    cz = sum(z * d * a for _, z, d, a in samples) / flux
    sx = math.sqrt(max(0.0, sum((x - cx) ** 2 * d * a for x, _, d, a in samples) / flux))
    sz = math.sqrt(max(0.0, sum((z - cz) ** 2 * d * a for _, z, d, a in samples) / flux))
    return flux, (cx, cz), (sx, sz)


MARGIN = 0.3  # metres around the predicted patch's bounding box: the patch region


def measure(with_path, without_path):
    """The patch's figures. The difference also holds a broad term (the room's light that the
    mirror passes on, everywhere on the floor): its mean outside the patch region (the
    predicted patch's bounding box grown by MARGIN) is taken away before the patch is measured."""
    w, h, a = read_pfm(with_path)
    w2, h2, b = read_pfm(without_path)
    if (w, h) != (w2, h2):
        sys.exit(f"{with_path} and {without_path} differ in size")
    area = pixel_area(w, h)
    pts = []
    for py in range(h):
        for px in range(w):
            x, z = floor_point(px, py, w, h)
            if not on_floor(x, z):
                continue
            d = sum(a[py][px][c] - b[py][px][c] for c in range(3)) / 3
            pts.append((x, z, math.pi * d / FLOOR_KD, predicted(x, z)))
    lit = [(x, z) for x, z, _, e in pts if e > 0]
    box = (min(x for x, _ in lit) - MARGIN, max(x for x, _ in lit) + MARGIN,
           min(z for _, z in lit) - MARGIN, max(z for _, z in lit) + MARGIN)
    def near(x, z):
        return box[0] <= x <= box[1] and box[2] <= z <= box[3]
    out = [d for x, z, d, _ in pts if not near(x, z)]
    background = sum(out) / len(out)
    got = [(x, z, d - background, area) for x, z, d, _ in pts if near(x, z)]
    pred = [(x, z, e, area) for x, z, _, e in pts if near(x, z)]
    flux, c, sd = moments(got)
    pflux, pc, psd = moments(pred)
    inside = sum(d * ar for x, z, d, ar in got if in_patch(x, z))
    pin = sum(d * ar for x, z, d, ar in pred if in_patch(x, z))
    # mean dE inside the geometric patch against the mean in the rest of the region
    ins = [d for x, z, d, _ in got if in_patch(x, z)]
    rest = [d for x, z, d, _ in got if not in_patch(x, z)]
    pins = [e for x, z, e, _ in pred if in_patch(x, z)]
    return {"flux": flux, "centroid": c, "spread": sd, "inside": inside / flux if flux > 0 else 0,
            "background": background, "mean_inside": sum(ins) / len(ins),
            "mean_rest": sum(rest) / len(rest),
            "predicted": {"flux": pflux, "centroid": pc, "spread": psd, "inside": pin / pflux,
                          "peak": max(e for _, _, e, _ in pred), "mean_inside": sum(pins) / len(pins)}}


def line(name, m):
    p = m["predicted"]
    return (f"{name}: flux {m['flux']:.3f} W, centroid ({m['centroid'][0]:.3f}, "
            f"{m['centroid'][1]:.3f}) m, spread ({m['spread'][0]:.3f}, {m['spread'][1]:.3f}) m, "
            f"{100 * m['inside']:.0f} % inside the geometric patch (mean dE {m['mean_inside']:.3f} "
            f"inside, {m['mean_rest']:.3f} around, background {m['background']:.4f} taken "
            f"away); one bounce predicts "
            f"{p['flux']:.3f} W at ({p['centroid'][0]:.3f}, {p['centroid'][1]:.3f}) spread "
            f"({p['spread'][0]:.3f}, {p['spread'][1]:.3f}), {100 * p['inside']:.0f} % inside, mean dE "
            f"{p['mean_inside']:.3f} inside; "
            f"flux ratio {m['flux'] / p['flux']:.2f}")


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--json"]
    if "--light" in args:  # the scene was made with caustic_scene.py's LIGHT_HALF
        i = args.index("--light")
        if i + 1 >= len(args):
            sys.exit("caustic_patch.py: --light needs the light's half size in metres")
        S.LIGHT = (float(args[i + 1]), S.LIGHT[1])
        del args[i:i + 2]
    if len(args) not in (2, 3):
        sys.exit("usage: caustic_patch.py WITH.pfm WITHOUT.pfm [NAME] [--json] [--light HALF_SIZE]")
    m = measure(args[0], args[1])
    if "--json" in sys.argv:
        print(json.dumps(m))
    else:
        print(line(args[2] if len(args) == 3 else "patch", m))
