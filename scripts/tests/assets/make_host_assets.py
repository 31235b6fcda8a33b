#!/usr/bin/env python3
"""Writes the glTF assets of the host's light, texture and bad-input tests (stdlib only):
  textured_quad.gltf   a 2x2 quad, base-colour texture 2x2 (sRGB): red, green / blue, white
  lit_wall.gltf        a 4x2 wall facing +z and a KHR_lights_punctual point light in front, left
  bad_light.gltf       a light of type "area"
  missing_texture.gltf a texture whose image file does not exist
  corrupt_texture.gltf a texture whose image bytes are not an image
  cameras.gltf         the textured quad seen by glTF cameras: "front" (0, 0, 3), yfov 0.6;
                       "wide" (0, 0, 3), yfov 1.2, no zfar; "side" at (3, 0, 0) turned +90
                       degrees about y (looking down -x); "flat", orthographic
  bad_camera.gltf      a perspective camera with yfov 4 (more than pi)
  pbr_metal.gltf       a 2x2 quad, metallicFactor 1, roughnessFactor 0.3, gold base colour
  pbr_rough.gltf       a 2x2 quad, metallicFactor 0, roughnessFactor 1, grey 0.8
  bad_metal.gltf       metallicFactor 1.5
Run: python3 make_host_assets.py [OUT_DIR] (default: this folder)."""
import base64
import json
import os
import struct
import sys
import zlib

TEXELS = [[(200, 40, 40), (40, 200, 40)], [(40, 40, 200), (230, 230, 230)]]


def png(rows):
    def chunk(kind, data):
        c = kind + data
        return struct.pack(">I", len(data)) + c + struct.pack(">I", zlib.crc32(c) & 0xFFFFFFFF)
    h, w = len(rows), len(rows[0])
    raw = b"".join(b"\x00" + bytes(v for px in row for v in px) for row in rows)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def data_uri(mime, data):
    return "data:%s;base64,%s" % (mime, base64.b64encode(data).decode())


def quad(x0, y0, x1, y1, uv=True):
    """Positions, normals (+z), uvs (image top at the top) and indices of a quad at z = 0."""
    pos = [(x0, y0, 0), (x1, y0, 0), (x1, y1, 0), (x0, y1, 0)]
    nrm = [(0, 0, 1)] * 4
    tex = [(0, 1), (1, 1), (1, 0), (0, 0)]
    idx = [0, 1, 2, 0, 2, 3]
    blob = b"".join(struct.pack("<3f", *p) for p in pos) + b"".join(struct.pack("<3f", *n) for n in nrm)
    if uv:
        blob += b"".join(struct.pack("<2f", *t) for t in tex)
    blob += struct.pack("<6H", *idx)
    views, accessors, off = [], [], 0
    for count, comp, typ, size, target in ([4, 5126, "VEC3", 48, 34962], [4, 5126, "VEC3", 48, 34962]) + \
            (([4, 5126, "VEC2", 32, 34962],) if uv else ()) + ([6, 5123, "SCALAR", 12, 34963],):
        views.append({"buffer": 0, "byteOffset": off, "byteLength": size, "target": target})
        acc = {"bufferView": len(views) - 1, "componentType": comp, "count": count, "type": typ}
        if len(accessors) == 0:
            acc["min"], acc["max"] = [x0, y0, 0], [x1, y1, 0]
        accessors.append(acc)
        off += size
    attrs = {"POSITION": 0, "NORMAL": 1}
    if uv:
        attrs["TEXCOORD_0"] = 2
    prim = {"attributes": attrs, "indices": len(accessors) - 1, "material": 0}
    return blob, views, accessors, prim


def doc(blob, views, accessors, prim, material, extra=None, nodes=None, scene_nodes=None):
    d = {
        "asset": {"version": "2.0", "generator": "glcave scripts/tests/assets/make_host_assets.py"},
        "scene": 0,
        "scenes": [{"nodes": scene_nodes or [0]}],
        "nodes": nodes or [{"name": "quad", "mesh": 0}],
        "meshes": [{"primitives": [prim]}],
        "materials": [material],
        "buffers": [{"byteLength": len(blob), "uri": data_uri("application/octet-stream", blob)}],
        "bufferViews": views,
        "accessors": accessors,
    }
    d.update(extra or {})
    return d


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    files = {}
    blob, views, acc, prim = quad(-1, -1, 1, 1)
    textured = {"name": "checker", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}
    tex = {"textures": [{"source": 0, "sampler": 0}],
           "samplers": [{"magFilter": 9728, "minFilter": 9728, "wrapS": 33071, "wrapT": 33071}]}
    files["textured_quad.gltf"] = doc(blob, views, acc, prim, textured, dict(
        tex, images=[{"uri": data_uri("image/png", png(TEXELS))}]))
    files["missing_texture.gltf"] = doc(blob, views, acc, prim, textured, dict(
        tex, images=[{"uri": "no_such_texture.png"}]))
    files["corrupt_texture.gltf"] = doc(blob, views, acc, prim, textured, dict(
        tex, images=[{"uri": data_uri("image/png", b"this is not a PNG file at all")}]))

    s = 0.5 ** 0.5
    cameras = {"cameras": [
        {"name": "front", "type": "perspective",
         "perspective": {"yfov": 0.6, "znear": 0.1, "zfar": 100}},
        {"name": "wide", "type": "perspective", "perspective": {"yfov": 1.2, "znear": 0.1}},
        {"name": "side", "type": "perspective", "perspective": {"yfov": 0.6, "znear": 0.1}},
        {"name": "flat", "type": "orthographic",
         "orthographic": {"xmag": 1, "ymag": 1, "znear": 0, "zfar": 10}}]}
    cam_nodes = [{"name": "quad", "mesh": 0},
                 {"name": "front_cam", "translation": [0, 0, 3], "camera": 0},
                 {"name": "wide_cam", "translation": [0, 0, 3], "camera": 1},
                 {"name": "rig", "translation": [3, 0, 0], "children": [4]},
                 {"name": "side_cam", "rotation": [0, s, 0, s], "camera": 2},
                 {"name": "flat_cam", "translation": [0, 0, 3], "camera": 3}]
    files["cameras.gltf"] = doc(blob, views, acc, prim, textured, dict(
        tex, images=[{"uri": data_uri("image/png", png(TEXELS))}], **cameras), cam_nodes,
        [0, 1, 2, 3, 5])
    bad_cam = {"cameras": [{"name": "fisheye", "type": "perspective",
                            "perspective": {"yfov": 4.0, "znear": 0.1}}]}
    files["bad_camera.gltf"] = doc(blob, views, acc, prim, textured, dict(
        tex, images=[{"uri": data_uri("image/png", png(TEXELS))}], **bad_cam),
        [{"name": "quad", "mesh": 0}, {"name": "cam", "camera": 0}], [0, 1])

    blob, views, acc, prim = quad(-1, -1, 1, 1, uv=False)
    metal = {"name": "gold", "pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.6, 0.2, 1],
                                                      "metallicFactor": 1, "roughnessFactor": 0.3}}
    rough = {"name": "chalk", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1],
                                                       "metallicFactor": 0, "roughnessFactor": 1}}
    files["pbr_metal.gltf"] = doc(blob, views, acc, prim, metal)
    files["pbr_rough.gltf"] = doc(blob, views, acc, prim, rough)
    files["bad_metal.gltf"] = doc(blob, views, acc, prim, {
        "name": "plutonium", "pbrMetallicRoughness": {"metallicFactor": 1.5}})

    blob, views, acc, prim = quad(-2, -1, 2, 1, uv=False)
    grey = {"name": "grey", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1]}}
    lights = {"extensionsUsed": ["KHR_lights_punctual"],
              "extensions": {"KHR_lights_punctual": {"lights": [
                  {"name": "bulb", "type": "point", "color": [1, 1, 1], "intensity": 0.6}]}}}
    nodes = [{"name": "wall", "mesh": 0},
             {"name": "bulb", "translation": [-1.5, 0, 0.5],
              "extensions": {"KHR_lights_punctual": {"light": 0}}}]
    files["lit_wall.gltf"] = doc(blob, views, acc, prim, grey, lights, nodes, [0, 1])
    bad = json.loads(json.dumps(lights))
    bad["extensions"]["KHR_lights_punctual"]["lights"][0]["type"] = "area"
    files["bad_light.gltf"] = doc(blob, views, acc, prim, grey, bad, nodes, [0, 1])
    for name, d in files.items():
        with open(os.path.join(out, name), "w") as f:
            json.dump(d, f, indent=1)
            f.write("\n")


if __name__ == "__main__":
    main()
