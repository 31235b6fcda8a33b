#!/usr/bin/env python3
"""Writes the glTF assets of the host's light, texture and bad-input tests (stdlib only):
  textured_quad.gltf   a 2x2 quad, base-colour texture 2x2 (sRGB): red, green / blue, white
  lit_wall.gltf        a 4x2 wall facing +z and a KHR_lights_punctual point light in front, left
  bad_light.gltf       a light of type "area"
  missing_texture.gltf a texture whose image file does not exist
  corrupt_texture.gltf a texture whose image bytes are not an image
  cameras.gltf         the textured quad seen by glTF cameras: "front" (0, 0, 3), yfov 0.6;
                       "wide" (0, 0, 3), yfov 1.2, no zfar; "side" at (3, 0, 0) turned +90
                       degrees about y (looking down -x); "flat" at (0, 0, 3), orthographic,
                       xmag 2, ymag 1.5
  bad_camera.gltf      a perspective camera with yfov 4 (more than pi)
  pbr_metal.gltf       a 2x2 quad, metallicFactor 1, roughnessFactor 0.3, gold base colour
  pbr_rough.gltf       a 2x2 quad, metallicFactor 0, roughnessFactor 1, grey 0.8
  bad_metal.gltf       metallicFactor 1.5
  The PBR textures (js.pbr_maps_test; nearest filtering, so each texel covers its part of the
  quad exactly), on the 2x2 quad, grey 0.8 unless said:
  maps_metal_rough.gltf metallicRoughnessTexture 2x2: columns metal 0 / 1 (B), rows roughness
                       1 / 0.7 (G 255 / 178); R is 200 everywhere (not read)
  maps_occlusion.gltf  occlusionTexture 2x1: R 255 / 128 (G, B 0: not read), strength 1;
  maps_occlusion_half.gltf the same with strength 0.5
  maps_emissive.gltf   emissiveTexture 2x1 (sRGB): (200, 100, 50) / black, emissiveFactor
                       1, 0.5, 1; base colour black
  maps_normal.gltf     white; normalTexture 3x1: flat (128, 128, 255), tilted 30 degrees to
                       +x (191, 128, 238), to +y (128, 191, 238); no TANGENT: derived
  maps_normal_turned.gltf the same, the texture turned a quarter (u along +y), no TANGENT
  maps_normal_tangent.gltf the upright uvs with TANGENT (0, 1, 0, 1): read, not derived
  maps_all.gltf        all five textures, 1x1 each (base (255, 128, 64), metal-rough B 128
                       G 153, normal tilted to +x, occlusion 0.5, emissive (40, 40, 40))
  maps_two_uv_sets.gltf base colour 2x1 white / grey 128 through TEXCOORD_0, the occlusion
                       texture through TEXCOORD_1 (turned a quarter: u along +y)
  bad_three_uv_sets.gltf textures reading TEXCOORD_0, _1 and _2
  bad_texture_index.gltf a normalTexture naming texture 7 of 1
  bad_normal_uv.gltf   a normalTexture on a primitive without TEXCOORD_0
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


def quad(x0, y0, x1, y1, uv=True, tex=None, tangent=None, tex1=None):
    """Positions, normals (+z), uvs (image top at the top, or `tex` per corner: bottom left,
    bottom right, top right, top left), an optional TANGENT for every vertex, and indices of a
    quad at z = 0; `tex1`: a TEXCOORD_1 as `tex`."""
    pos = [(x0, y0, 0), (x1, y0, 0), (x1, y1, 0), (x0, y1, 0)]
    nrm = [(0, 0, 1)] * 4
    tex = tex or [(0, 1), (1, 1), (1, 0), (0, 0)]
    idx = [0, 1, 2, 0, 2, 3]
    blob = b"".join(struct.pack("<3f", *p) for p in pos) + b"".join(struct.pack("<3f", *n) for n in nrm)
    if uv:
        blob += b"".join(struct.pack("<2f", *t) for t in tex)
    if tex1:
        blob += b"".join(struct.pack("<2f", *t) for t in tex1)
    if tangent:
        blob += struct.pack("<4f", *tangent) * 4
    blob += struct.pack("<6H", *idx)
    views, accessors, off = [], [], 0
    for count, comp, typ, size, target in ([4, 5126, "VEC3", 48, 34962], [4, 5126, "VEC3", 48, 34962]) + \
            (([4, 5126, "VEC2", 32, 34962],) if uv else ()) + \
            (([4, 5126, "VEC2", 32, 34962],) if tex1 else ()) + \
            (([4, 5126, "VEC4", 64, 34962],) if tangent else ()) + ([6, 5123, "SCALAR", 12, 34963],):
        views.append({"buffer": 0, "byteOffset": off, "byteLength": size, "target": target})
        acc = {"bufferView": len(views) - 1, "componentType": comp, "count": count, "type": typ}
        if len(accessors) == 0:
            acc["min"], acc["max"] = [x0, y0, 0], [x1, y1, 0]
        accessors.append(acc)
        off += size
    attrs = {"POSITION": 0, "NORMAL": 1}
    if uv:
        attrs["TEXCOORD_0"] = 2
    if tex1:
        attrs["TEXCOORD_1"] = 3
    if tangent:
        attrs["TANGENT"] = len(accessors) - 2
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


NEAREST = [{"magFilter": 9728, "minFilter": 9728, "wrapS": 33071, "wrapT": 33071}]


def mapped(material, uv=True, tex=None, tangent=None, samplers=None, tex1=None, **slots):
    """A quad whose material has the given texture slots, each {"slot": image rows, ...} or
    (rows, extra texture-info fields); nearest filtering unless `samplers` says."""
    blob, views, acc, prim = quad(-1, -1, 1, 1, uv=uv, tex=tex, tangent=tangent, tex1=tex1)
    material = json.loads(json.dumps(material))
    textures, imgs = [], []
    for slot, info in slots.items():
        rows, extra = info if isinstance(info, tuple) else (info, {})
        imgs.append({"uri": data_uri("image/png", png(rows))})
        textures.append({"source": len(imgs) - 1, "sampler": 0})
        ref = dict(extra, index=len(textures) - 1)
        if slot in ("baseColorTexture", "metallicRoughnessTexture"):
            material.setdefault("pbrMetallicRoughness", {})[slot] = ref
        else:
            material[slot] = ref
    return doc(blob, views, acc, prim, material,
               {"textures": textures, "samplers": samplers or NEAREST, "images": imgs})


def maps(files):
    grey = {"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1], "metallicFactor": 1,
                                     "roughnessFactor": 1}}
    files["maps_metal_rough.gltf"] = mapped(dict(grey, name="mr"), metallicRoughnessTexture=[
        [(200, 255, 0), (200, 255, 255)], [(200, 178, 0), (200, 178, 255)]])
    dielectric = {"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1],
                                           "metallicFactor": 0, "roughnessFactor": 1}}
    ao = [[(255, 0, 0), (128, 0, 0)]]
    files["maps_occlusion.gltf"] = mapped(dict(dielectric, name="ao"), occlusionTexture=ao)
    files["maps_occlusion_half.gltf"] = mapped(dict(dielectric, name="ao_half"),
                                               occlusionTexture=(ao, {"strength": 0.5}))
    files["maps_emissive.gltf"] = mapped({
        "name": "glow", "emissiveFactor": [1, 0.5, 1],
        "pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1], "metallicFactor": 0}},
        emissiveTexture=[[(200, 100, 50), (0, 0, 0)]])
    white = {"pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0}}
    bumps = [[(128, 128, 255), (191, 128, 238), (128, 191, 238)]]
    files["maps_normal.gltf"] = mapped(dict(white, name="bumps"), normalTexture=bumps)
    files["maps_normal_turned.gltf"] = mapped(dict(white, name="turned"),
                                              tex=[(0, 0), (0, 1), (1, 1), (1, 0)],
                                              normalTexture=bumps)
    files["maps_normal_tangent.gltf"] = mapped(dict(white, name="tangent"),
                                               tangent=(0, 1, 0, 1), normalTexture=bumps)
    base = [[(255, 128, 64)]]
    factors = {"emissiveFactor": [1, 1, 1],
               "pbrMetallicRoughness": {"metallicFactor": 1, "roughnessFactor": 1}}
    files["maps_all.gltf"] = mapped(dict(factors, name="all"), baseColorTexture=base,
                                    metallicRoughnessTexture=[[(0, 153, 128)]],
                                    normalTexture=[[(191, 128, 238)]],
                                    occlusionTexture=[[(128, 128, 128)]],
                                    emissiveTexture=[[(40, 40, 40)]])
    # Two texture-coordinate sets: the base colour through TEXCOORD_0 (upright), the occlusion
    # through TEXCOORD_1 (turned a quarter: its halves are the bottom and the top).
    files["maps_two_uv_sets.gltf"] = mapped(
        dict(dielectric, name="two_sets"), tex1=[(0, 0), (0, 1), (1, 1), (1, 0)],
        baseColorTexture=[[(255, 255, 255), (128, 128, 128)]],
        occlusionTexture=(ao, {"texCoord": 1}))
    files["bad_three_uv_sets.gltf"] = mapped(
        dict(dielectric, name="three_sets"), tex1=[(0, 0), (0, 1), (1, 1), (1, 0)],
        baseColorTexture=[[(255, 255, 255)]], occlusionTexture=(ao, {"texCoord": 1}),
        emissiveTexture=([[(9, 9, 9)]], {"texCoord": 2}))
    bad = mapped(dict(white, name="bad_index"), normalTexture=bumps)
    bad["materials"][0]["normalTexture"]["index"] = 7
    files["bad_texture_index.gltf"] = bad
    files["bad_normal_uv.gltf"] = mapped(dict(white, name="no_uv"), uv=False,
                                         normalTexture=bumps)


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
         "orthographic": {"xmag": 2, "ymag": 1.5, "znear": 0, "zfar": 10}}]}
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

    maps(files)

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
