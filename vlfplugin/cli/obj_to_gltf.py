#!/usr/bin/env python3
"""Writes an OBJ/MTL scene (the VLF material subset: Kd, Ke; Ks must be 0) as glTF 2.0, for the
VLF's glTF tests (docs/vlf.md "glTF input"). Stdlib only.

  obj_to_gltf.py SCENE.obj OUT.gltf|OUT.glb [--transforms] [--light-texture split|uniform:V]
                 [--light-material NAME] [--albedo-texture MATERIAL=split|uniform:V|checker:N]
                 [--albedo-size S] [--mode N]

Triangles keep the OBJ's order (faces split as tinyobjloader does: a quad along its shorter
diagonal, larger polygons as a fan): one node and mesh per OBJ
group, one primitive per run of faces with one material, so the VLF surfaces and triangles match
the OBJ loader's one for one. Kd -> baseColorFactor (metallic 0, roughness 1); Ke -> emissiveFactor
Ke / max(Ke) with KHR_materials_emissive_strength max(Ke).

--transforms   positions are written in node-local frames: every group under a parent node with
               translation, a 180-degree rotation about y and scale 2, and the group 'leftWall'
               (if any) mirrored by scale -1 in x (its winding reversed, as glTF's rule for a
               negative determinant asks), so the world positions are the OBJ's again.
--light-texture an emissive texture on the light material (8x8 PNG, sRGB): 'split' is red for
               u < 0.5 and blue for u >= 0.5 (emissiveFactor 1 1 1, strength max(Ke)); 'uniform:V'
               every texel V (0..255) with the OBJ's Ke as factor x strength. u runs along x over
               the light's vertices, v along z.
--albedo-texture a base-colour texture on MATERIAL (S x S PNG, S = --albedo-size, default 16;
               sRGB; the OBJ's Kd stays the factor): 'split' is (255, 128, 128) for u < 0.5 and
               (128, 128, 255) beyond; 'uniform:V' every texel V; 'checker:N' an N x N checker of
               255 and 64 (N divides S).
               u, v run along x and z over the material's vertices, as for the light.
               Both textures use one sampler: clamp to edge, magFilter NEAREST (crisp halves).
--mode N       the first primitive gets mode N (0 points, 1 lines, ...: a bad-input test).
"""
import json
import os
import struct
import sys
import zlib


def parse_mtl(path):
    mats, cur = {}, None
    with open(path) as f:
        for line in f:
            t = line.split('#', 1)[0].split()
            if not t:
                continue
            if t[0] == 'newmtl':
                cur = t[1]
                mats[cur] = {'Kd': [0.8, 0.8, 0.8], 'Ke': [0.0, 0.0, 0.0], 'Ks': [0.0, 0.0, 0.0]}
            elif cur and t[0] in ('Kd', 'Ke', 'Ks'):
                mats[cur][t[0]] = [float(x) for x in t[1:4]]
    return mats


def parse_obj(path):
    verts, groups, mats = [], [], {}
    group, material = 'default', None
    base = os.path.dirname(path)
    with open(path) as f:
        for line in f:
            t = line.split('#', 1)[0].split()
            if not t:
                continue
            if t[0] == 'v':
                verts.append(tuple(float(x) for x in t[1:4]))
            elif t[0] == 'mtllib':
                mats.update(parse_mtl(os.path.join(base, t[1])))
            elif t[0] in ('g', 'o'):
                group = t[1] if len(t) > 1 else 'default'
            elif t[0] == 'usemtl':
                material = t[1]
            elif t[0] == 'f':
                idx = []
                for v in t[1:]:
                    i = int(v.split('/')[0])
                    idx.append(i - 1 if i > 0 else len(verts) + i)
                if len(idx) == 4:  # tinyobjloader splits a quad along its shorter diagonal
                    q = [verts[j] for j in idx]
                    d02 = sum((q[2][c] - q[0][c]) ** 2 for c in range(3))
                    d13 = sum((q[3][c] - q[1][c]) ** 2 for c in range(3))
                    fan = [(0, 1, 2), (0, 2, 3)] if d02 < d13 else [(0, 1, 3), (1, 2, 3)]
                else:
                    fan = [(0, k, k + 1) for k in range(1, len(idx) - 1)]
                for a, b, c in fan:
                    tri = [verts[idx[a]], verts[idx[b]], verts[idx[c]]]
                    if not groups or groups[-1][0] != group:
                        groups.append((group, []))
                    runs = groups[-1][1]
                    if not runs or runs[-1][0] != material:
                        runs.append((material, []))
                    runs[-1][1].append(tri)
    return groups, mats


def png(width, height, pixels):
    """8-bit RGB PNG; pixels: rows top to bottom of (r, g, b)."""
    raw = b''.join(b'\0' + bytes(c for p in row for c in p) for row in pixels)

    def chunk(kind, data):
        return (struct.pack('>I', len(data)) + kind + data +
                struct.pack('>I', zlib.crc32(kind + data) & 0xffffffff))
    return (b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', width, height, 8, 2, 0, 0, 0)) +
            chunk(b'IDAT', zlib.compress(raw)) + chunk(b'IEND', b''))


def main(argv):
    args, opts = [], {}
    i = 1
    while i < len(argv):
        a = argv[i]
        if a == '--transforms':
            opts['transforms'] = True
        elif a in ('--light-texture', '--light-material', '--mode', '--albedo-texture',
                   '--albedo-size'):
            i += 1
            opts[a[2:]] = argv[i]
        else:
            args.append(a)
        i += 1
    if len(args) != 2:
        sys.exit(__doc__)
    src, out = args
    binary = out.lower().endswith('.glb')
    groups, mats = parse_obj(src)
    light_name = opts.get('light-material', 'light')
    albedo_name, albedo_kind = None, None
    if 'albedo-texture' in opts:
        albedo_name, albedo_kind = opts['albedo-texture'].split('=', 1)
    # Textures in use: 'light' (emissive) and 'albedo' (base colour), indices in first-use order.
    texture_index = {}

    def texture_slot(kind):
        if kind not in texture_index:
            texture_index[kind] = len(texture_index)
        return texture_index[kind]

    blob = bytearray()
    views, accessors = [], []

    def add_view(data, target=None):
        while len(blob) % 4:
            blob.append(0)
        view = {'buffer': 0, 'byteOffset': len(blob), 'byteLength': len(data)}
        if target:
            view['target'] = target
        blob.extend(data)
        views.append(view)
        return len(views) - 1

    def add_accessor(values, comps, ctype, fmt, kind, target, minmax=False):
        data = b''.join(struct.pack('<' + fmt * comps, *v) if comps > 1 else struct.pack('<' + fmt, v)
                        for v in values)
        acc = {'bufferView': add_view(data, target), 'componentType': ctype, 'count': len(values),
               'type': kind}
        if minmax:
            acc['min'] = [min(v[c] for v in values) for c in range(comps)]
            acc['max'] = [max(v[c] for v in values) for c in range(comps)]
        accessors.append(acc)
        return len(accessors) - 1

    # Materials, in first-use order.
    material_index, materials = {}, []

    def material(name):
        if name in material_index:
            return material_index[name]
        m = mats.get(name, {'Kd': [0.8] * 3, 'Ke': [0.0] * 3, 'Ks': [0.0] * 3})
        if any(x > 0 for x in m['Ks']):
            sys.exit('obj_to_gltf.py: material %s has Ks > 0 (only Kd, Ke are converted)' % name)
        g = {'name': name,
             'pbrMetallicRoughness': {'baseColorFactor': m['Kd'] + [1.0], 'metallicFactor': 0.0,
                                      'roughnessFactor': 1.0}}
        ke = m['Ke']
        peak = max(ke)
        if peak > 0:
            g['emissiveFactor'] = [x / peak for x in ke]
            if peak != 1.0:
                g['extensions'] = {'KHR_materials_emissive_strength': {'emissiveStrength': peak}}
        tex = opts.get('light-texture')
        if albedo_kind and name == albedo_name:
            g['pbrMetallicRoughness']['baseColorTexture'] = {'index': texture_slot('albedo')}
        if tex and name == light_name:
            g['emissiveTexture'] = {'index': texture_slot('light')}
            if tex == 'split':
                g['emissiveFactor'] = [1.0, 1.0, 1.0]
        materials.append(g)
        material_index[name] = len(materials) - 1
        return material_index[name]

    s, c = 2.0, (0.5, -0.25, 0.125)  # --transforms: world = T R S local, R = 180 deg about y

    def to_local(p, mirror):  # local = M^-1 S^-1 R^-1 (world - T), M the node's mirror
        x, y, z = p
        x, y, z = (x - c[0]) / s, (y - c[1]) / s, (z - c[2]) / s
        x, z = -x, -z
        return (-x, y, z) if mirror else (x, y, z)

    nodes, meshes = [], []
    first_primitive = True
    for gname, runs in groups:
        mirror = opts.get('transforms') and gname == 'leftWall'
        prims = []
        for mname, tris in runs:
            if opts.get('transforms'):
                tris = [[to_local(p, mirror) for p in t] for t in tris]
                if mirror:
                    tris = [[t[0], t[2], t[1]] for t in tris]
            flat = [p for t in tris for p in t]
            prim = {'attributes': {'POSITION': add_accessor(flat, 3, 5126, 'f', 'VEC3', 34962, True)},
                    'indices': add_accessor(list(range(len(flat))), 1, 5123, 'H', 'SCALAR', 34963),
                    'material': material(mname)}
            if ((opts.get('light-texture') and mname == light_name) or
                    (albedo_kind and mname == albedo_name)):
                src_tris = dict(runs)[mname]
                px = [p[0] for t in src_tris for p in t]
                pz = [p[2] for t in src_tris for p in t]
                uv = []
                for t in src_tris:
                    order = [t[0], t[2], t[1]] if mirror else t
                    for p in order:
                        uv.append(((p[0] - min(px)) / (max(px) - min(px)),
                                   (p[2] - min(pz)) / (max(pz) - min(pz))))
                prim['attributes']['TEXCOORD_0'] = add_accessor(uv, 2, 5126, 'f', 'VEC2', 34962)
            if first_primitive and 'mode' in opts:
                prim['mode'] = int(opts['mode'])
            first_primitive = False
            prims.append(prim)
        meshes.append({'name': gname, 'primitives': prims})
        node = {'name': gname, 'mesh': len(meshes) - 1}
        if mirror:
            node['scale'] = [-1.0, 1.0, 1.0]
        nodes.append(node)
    roots = list(range(len(nodes)))
    if opts.get('transforms'):
        nodes.append({'name': 'frame', 'children': roots, 'translation': list(c),
                      'rotation': [0.0, 1.0, 0.0, 0.0], 'scale': [s, s, s]})
        roots = [len(nodes) - 1]

    doc = {'asset': {'version': '2.0', 'generator': 'glcave obj_to_gltf.py'},
           'scene': 0, 'scenes': [{'nodes': roots}], 'nodes': nodes, 'meshes': meshes,
           'materials': materials, 'accessors': accessors, 'bufferViews': views}
    if any('extensions' in m for m in materials):
        doc['extensionsUsed'] = ['KHR_materials_emissive_strength']
    def pixels_of(kind):
        if kind == 'light':
            tex = opts['light-texture']
            if tex == 'split':
                return 8, [[(255, 0, 0) if x < 4 else (0, 0, 255) for x in range(8)] for _ in range(8)]
            v = int(tex.split(':', 1)[1])
            return 8, [[(v, v, v)] * 8 for _ in range(8)]
        size = int(opts.get('albedo-size', 16))
        if albedo_kind == 'split':
            return size, [[(255, 128, 128) if x < size // 2 else (128, 128, 255)
                           for x in range(size)] for _ in range(size)]
        if albedo_kind.startswith('checker:'):
            cell = size // int(albedo_kind.split(':', 1)[1])
            return size, [[(255,) * 3 if (x // cell + y // cell) % 2 == 0 else (64,) * 3
                           for x in range(size)] for y in range(size)]
        v = int(albedo_kind.split(':', 1)[1])
        return size, [[(v, v, v)] * size for _ in range(size)]

    if texture_index:
        doc['samplers'] = [{'wrapS': 33071, 'wrapT': 33071, 'magFilter': 9728}]
        doc['textures'], doc['images'] = [], []
        for kind, _ in sorted(texture_index.items(), key=lambda kv: kv[1]):
            size, pixels = pixels_of(kind)
            image = png(size, size, pixels)
            doc['textures'].append({'source': len(doc['images']), 'sampler': 0})
            if binary:
                doc['images'].append({'bufferView': add_view(image), 'mimeType': 'image/png'})
            else:
                name = os.path.splitext(os.path.basename(out))[0] + '_' + kind + '.png'
                with open(os.path.join(os.path.dirname(out) or '.', name), 'wb') as f:
                    f.write(image)
                doc['images'].append({'uri': name})
    while len(blob) % 4:
        blob.append(0)
    if binary:
        doc['buffers'] = [{'byteLength': len(blob)}]
        js = json.dumps(doc).encode()
        js += b' ' * ((4 - len(js) % 4) % 4)
        body = (struct.pack('<II', len(js), 0x4E4F534A) + js +
                struct.pack('<II', len(blob), 0x004E4942) + bytes(blob))
        with open(out, 'wb') as f:
            f.write(struct.pack('<III', 0x46546C67, 2, 12 + len(body)) + body)
    else:
        name = os.path.splitext(os.path.basename(out))[0] + '.bin'
        with open(os.path.join(os.path.dirname(out) or '.', name), 'wb') as f:
            f.write(blob)
        doc['buffers'] = [{'byteLength': len(blob), 'uri': name}]
        with open(out, 'w') as f:
            json.dump(doc, f, indent=1)


if __name__ == '__main__':
    main(sys.argv)
