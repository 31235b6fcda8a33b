#!/usr/bin/env python3
"""Writes a variant of a CAVE config for an end-to-end test (stdout): this run's network, a
fixed head, the world placement, every wall's stereo mode and resolution, the program's
projection. The template may carry // comment lines (as configs/*.json do).

usage: cave_config.py TEMPLATE --group G --port P [--head X,Y,Z] [--world OX,OY,OZ,SCALE]
                      [--stereo MODE] [--resolution WxH] [--program-projection FOV,NEAR,FAR]
"""
import argparse
import json
import re
import sys


def numbers(text, count, what):
    parts = text.split(",")
    if len(parts) != count:
        sys.exit(f"cave_config.py: {what} '{text}': expected {count} comma-separated numbers")
    return [float(p) for p in parts]


def main():
    ap = argparse.ArgumentParser(description="a CAVE config variant for a test")
    ap.add_argument("template")
    ap.add_argument("--group", required=True)
    ap.add_argument("--port", type=int, required=True)
    ap.add_argument("--head")
    ap.add_argument("--world")
    ap.add_argument("--stereo")
    ap.add_argument("--resolution")
    ap.add_argument("--program-projection")
    a = ap.parse_args()
    with open(a.template) as f:
        config = json.loads(re.sub(r"^\s*//.*$", "", f.read(), flags=re.M))
    config["net"]["group"], config["net"]["port"] = a.group, a.port
    if a.head:
        config["tracker"] = {"source": "fixed", "position": numbers(a.head, 3, "--head")}
    if a.world:
        w = numbers(a.world, 4, "--world")
        config["world"] = {"origin": w[:3], "scale": w[3]}
    if a.program_projection:
        fov, near, far = numbers(a.program_projection, 3, "--program-projection")
        config["program"] = {"projection": {"fov_y": fov, "near": near, "far": far}}
    for wall in config["walls"]:
        if a.stereo:
            wall["stereo"] = a.stereo
        if a.resolution:
            wall["resolution"] = [int(v) for v in a.resolution.split("x")]
    json.dump(config, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
