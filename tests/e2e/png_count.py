#!/usr/bin/env python3
"""Counts the pixels of an 8-bit RGB or RGBA PNG (non-interlaced) whose colour is within
TOLERANCE of R,G,B, in the whole image or in one half of it: prints the count.

usage: png_count.py IMAGE.png R,G,B [--tolerance N] [--half left|right|top|bottom]
"""
import argparse
import struct
import sys
import zlib


def read_png(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        sys.exit(f"png_count.py: {path}: not a PNG file")
    pos, idat, hdr = 8, b"", None
    while pos + 8 <= len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            hdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    if hdr is None:
        sys.exit(f"png_count.py: {path}: no IHDR chunk")
    width, height, depth, ctype, _, _, interlace = hdr
    if depth != 8 or ctype not in (2, 6) or interlace != 0:
        sys.exit(f"png_count.py: {path}: only 8-bit RGB/RGBA non-interlaced PNGs are read")
    bpp = 3 if ctype == 2 else 4
    raw = zlib.decompress(idat)
    stride = width * bpp
    rows, prev = [], bytearray(stride)
    for y in range(height):
        ftype = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if ftype == 1:
                line[i] = (line[i] + a) & 255
            elif ftype == 2:
                line[i] = (line[i] + b) & 255
            elif ftype == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif ftype == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pred) & 255
            elif ftype != 0:
                sys.exit(f"png_count.py: {path}: bad filter type {ftype} in row {y}")
        rows.append(line)
        prev = line
    return width, height, bpp, rows


def main():
    ap = argparse.ArgumentParser(description="count pixels of one colour in a PNG")
    ap.add_argument("image")
    ap.add_argument("rgb")
    ap.add_argument("--tolerance", type=int, default=40)
    ap.add_argument("--half", choices=["left", "right", "top", "bottom"])
    a = ap.parse_args()
    try:
        want = [int(v) for v in a.rgb.split(",")]
    except ValueError:
        want = []
    if len(want) != 3:
        sys.exit(f"png_count.py: colour '{a.rgb}': expected R,G,B")
    width, height, bpp, rows = read_png(a.image)
    x0, x1, y0, y1 = 0, width, 0, height
    if a.half == "left":
        x1 = width // 2
    elif a.half == "right":
        x0 = width // 2
    elif a.half == "top":
        y1 = height // 2
    elif a.half == "bottom":
        y0 = height // 2
    n = 0
    for y in range(y0, y1):
        row = rows[y]
        for x in range(x0, x1):
            px = row[x * bpp:x * bpp + 3]
            if all(abs(px[k] - want[k]) <= a.tolerance for k in range(3)):
                n += 1
    print(n)


if __name__ == "__main__":
    main()
