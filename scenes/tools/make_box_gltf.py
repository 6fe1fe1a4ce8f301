"""Writes scenes/box.gltf: a textured unit cube seen by a glTF camera (weft's own asset).

The cube's node is rotated so three faces show; its baseColor texture is checker.png with a
KHR_texture_transform scaling uvs by 2, so each face shows 2×2 copies of the checker.
"""
import base64, json, math, struct

faces = [  # (normal, u axis, v axis)
    ((1, 0, 0), (0, 0, -1), (0, 1, 0)), ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
    ((0, 1, 0), (1, 0, 0), (0, 0, -1)), ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
    ((0, 0, 1), (1, 0, 0), (0, 1, 0)), ((0, 0, -1), (-1, 0, 0), (0, 1, 0)),
]
pos, nrm, uv, idx = [], [], [], []
for n, u, v in faces:
    base = len(pos)
    for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
        pos.append([0.5 * (n[i] + su * u[i] + sv * v[i]) for i in range(3)])
        nrm.append(list(n))
        uv.append([(su + 1) / 2, 1 - (sv + 1) / 2])  # glTF: v = 0 at the image's top
    idx += [base, base + 1, base + 2, base, base + 2, base + 3]
blob = b"".join(struct.pack("<3f", *p) for p in pos) + b"".join(struct.pack("<3f", *p) for p in nrm) \
    + b"".join(struct.pack("<2f", *p) for p in uv) + b"".join(struct.pack("<H", i) for i in idx)
nv = len(pos)

def quat(axis, deg):
    s = math.sin(math.radians(deg) / 2)
    return [axis[0] * s, axis[1] * s, axis[2] * s, math.cos(math.radians(deg) / 2)]

def qmul(a, b):
    ax, ay, az, aw = a; bx, by, bz, bw = b
    return [aw*bx + ax*bw + ay*bz - az*by, aw*by - ax*bz + ay*bw + az*bx,
            aw*bz + ax*by - ay*bx + az*bw, aw*bw - ax*bx - ay*by - az*bz]

doc = {
    "asset": {"version": "2.0", "generator": "weft scenes/tools/make_box_gltf.py"},
    "extensionsUsed": ["KHR_texture_transform"],
    "scene": 0,
    "scenes": [{"nodes": [0, 1]}],
    "nodes": [
        {"mesh": 0, "rotation": qmul(quat((1, 0, 0), 25), quat((0, 1, 0), 35))},
        {"camera": 0, "translation": [0, 0, 3.2]},
    ],
    "cameras": [{"type": "perspective", "perspective": {"yfov": 0.6, "aspectRatio": 1.0, "znear": 0.01}}],
    "meshes": [{"name": "cube", "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0}]}],
    "materials": [{"name": "checker", "pbrMetallicRoughness": {"baseColorFactor": [1, 0.9, 0.8, 1],
        "baseColorTexture": {"index": 0, "extensions": {"KHR_texture_transform": {"scale": [2, 2]}}}}}],
    "textures": [{"source": 0, "sampler": 0}],
    "samplers": [{"wrapS": 10497, "wrapT": 10497}],
    "images": [{"uri": "checker.png"}],
    "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
    "bufferViews": [
        {"buffer": 0, "byteOffset": 0, "byteLength": nv * 12},
        {"buffer": 0, "byteOffset": nv * 12, "byteLength": nv * 12},
        {"buffer": 0, "byteOffset": nv * 24, "byteLength": nv * 8},
        {"buffer": 0, "byteOffset": nv * 32, "byteLength": len(idx) * 2},
    ],
    "accessors": [
        {"bufferView": 0, "componentType": 5126, "count": nv, "type": "VEC3", "min": [-0.5] * 3, "max": [0.5] * 3},
        {"bufferView": 1, "componentType": 5126, "count": nv, "type": "VEC3"},
        {"bufferView": 2, "componentType": 5126, "count": nv, "type": "VEC2"},
        {"bufferView": 3, "componentType": 5123, "count": len(idx), "type": "SCALAR"},
    ],
}
with open(__file__.rsplit("/", 2)[0] + "/box.gltf", "w") as f:
    json.dump(doc, f, indent=1)
