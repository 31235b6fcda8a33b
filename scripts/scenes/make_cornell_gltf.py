#!/usr/bin/env python3
"""Converts the Cornell box OBJ/MTL of ../shared/assets/cornell-box into the glTF 2.0 file the
scripting host loads (scripts/scenes/assets/cornell_box.gltf). Standard library only.

glTF's core emissive factor stops at 1: the emitter keeps its colour normalised to 1 there, and
its full radiance (Ke 17 12 4 in the MTL) in KHR_materials_emissive_strength and in extras.
Usage: make_cornell_gltf.py OBJ OUT.gltf
"""
import base64
import json
import os
import struct
import sys


def read_mtl(path):
    mats, cur = {}, None
    for line in open(path):
        f = line.split('#')[0].split()
        if not f:
            continue
        if f[0] == 'newmtl':
            cur = mats.setdefault(f[1], {'Kd': [0.8] * 3, 'Ke': [0.0] * 3})
        elif cur is not None and f[0] in ('Kd', 'Ke'):
            cur[f[0]] = [float(x) for x in f[1:4]]
    return mats


def main(obj_path, out_path):
    verts, groups, mtllib, cur = [], [], None, None
    for line in open(obj_path):
        f = line.split('#')[0].split()
        if not f:
            continue
        if f[0] == 'mtllib':
            mtllib = f[1]
        elif f[0] == 'v':
            verts.append(tuple(float(x) for x in f[1:4]))
        elif f[0] == 'usemtl':
            cur = {'material': f[1], 'faces': []}
            groups.append(cur)
        elif f[0] == 'f':
            idx = []
            for t in f[1:]:
                i = int(t.split('/')[0])
                idx.append(i - 1 if i > 0 else len(verts) + i)
            cur['faces'].append(idx)
    mats = read_mtl(os.path.join(os.path.dirname(obj_path), mtllib))
    names = sorted({g['material'] for g in groups if g['faces']})
    buf, views, accessors, meshes, nodes = b'', [], [], [], []
    for g in groups:
        if not g['faces']:
            continue  # a usemtl with no faces after it
        pos, idx = [], []
        for face in g['faces']:
            base = len(pos)
            pos.extend(verts[i] for i in face)
            for k in range(1, len(face) - 1):  # a fan of triangles
                idx.extend((base, base + k, base + k + 1))
        pb = b''.join(struct.pack('<3f', *p) for p in pos)
        ib = b''.join(struct.pack('<I', i) for i in idx)
        for data, kind in ((pb, 'pos'), (ib, 'idx')):
            views.append({'buffer': 0, 'byteOffset': len(buf), 'byteLength': len(data)})
            buf += data
            while len(buf) % 4:
                buf += b'\0'
        lo = [min(p[k] for p in pos) for k in range(3)]
        hi = [max(p[k] for p in pos) for k in range(3)]
        accessors.append({'bufferView': len(views) - 2, 'componentType': 5126, 'count': len(pos),
                          'type': 'VEC3', 'min': lo, 'max': hi})
        accessors.append({'bufferView': len(views) - 1, 'componentType': 5125, 'count': len(idx),
                          'type': 'SCALAR'})
        meshes.append({'name': g['material'], 'primitives': [{
            'attributes': {'POSITION': len(accessors) - 2}, 'indices': len(accessors) - 1,
            'material': names.index(g['material'])}]})
        nodes.append({'name': g['material'], 'mesh': len(meshes) - 1})
    materials = []
    for n in names:
        kd, ke = mats[n]['Kd'], mats[n]['Ke']
        m = {'name': n, 'pbrMetallicRoughness': {'baseColorFactor': kd + [1.0],
                                                 'metallicFactor': 0.0, 'roughnessFactor': 1.0}}
        strength = max(ke)
        if strength > 0:
            m['emissiveFactor'] = [c / strength for c in ke]
            m['extensions'] = {'KHR_materials_emissive_strength': {'emissiveStrength': strength}}
            m['extras'] = {'Ke': ke}
        materials.append(m)
    gltf = {'asset': {'version': '2.0',
                      'generator': 'glcave scripts/scenes/make_cornell_gltf.py',
                      'copyright': 'Cornell box data: Guedis Cardenas and Morgan McGuire, '
                                   'Williams College 2011, public domain'},
            'extensionsUsed': ['KHR_materials_emissive_strength'],
            'scene': 0, 'scenes': [{'nodes': list(range(len(nodes)))}], 'nodes': nodes,
            'meshes': meshes, 'materials': materials, 'accessors': accessors,
            'bufferViews': views,
            'buffers': [{'byteLength': len(buf),
                         'uri': 'data:application/octet-stream;base64,' +
                                base64.b64encode(buf).decode()}]}
    with open(out_path, 'w') as out:
        json.dump(gltf, out, indent=1)
        out.write('\n')


if __name__ == '__main__':
    if len(sys.argv) != 3:
        sys.exit('usage: make_cornell_gltf.py OBJ OUT.gltf')
    main(sys.argv[1], sys.argv[2])
