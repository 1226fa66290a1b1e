#!/usr/bin/env python3
"""Regenerates tiny.gltf + tiny.png, the loader's test fixture (run from this folder).

Contents: a root node (translation 0,1,0) whose child (matrix: scale 2) holds an indexed,
textured quad; a node rotated 90 degrees about +Y holding a non-indexed triangle without
normals and a LINES primitive (skipped with a warning); a point light; two materials (texture
with KHR_texture_transform, emission with KHR_materials_emissive_strength).
"""
import base64, json, struct, zlib


def png(width, height, rows):
    raw = b"".join(b"\x00" + bytes(r) for r in rows)
    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data))
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


with open("tiny.png", "wb") as f:
    f.write(png(2, 2, [[255, 0, 0, 0, 255, 0], [0, 0, 255, 128, 128, 128]]))

quad_pos = [-0.5, 0, 0, 0.5, 0, 0, 0.5, 1, 0, -0.5, 1, 0]
quad_nrm = [0, 0, 1] * 4
quad_uv = [0, 1, 1, 1, 1, 0, 0, 0]
quad_idx = [0, 1, 2, 0, 2, 3]
tri_pos = [0, 0, 0, 1, 0, 0, 0, 1, 0]
line_pos = [0, 0, 0, 0, 0, 1]
blob = b""
views = []
def add(data, fmt):
    global blob
    while len(blob) % 4:
        blob += b"\x00"
    off = len(blob)
    blob += struct.pack("<%d%s" % (len(data), fmt), *data)
    views.append({"buffer": 0, "byteOffset": off, "byteLength": len(blob) - off})
    return len(views) - 1
v_qp, v_qn, v_qu = add(quad_pos, "f"), add(quad_nrm, "f"), add(quad_uv, "f")
v_qi = add(quad_idx, "H")
v_tp, v_lp = add(tri_pos, "f"), add(line_pos, "f")
while len(blob) % 4:
    blob += b"\x00"
acc = [
    {"bufferView": v_qp, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-0.5, 0, 0], "max": [0.5, 1, 0]},
    {"bufferView": v_qn, "componentType": 5126, "count": 4, "type": "VEC3"},
    {"bufferView": v_qu, "componentType": 5126, "count": 4, "type": "VEC2"},
    {"bufferView": v_qi, "componentType": 5123, "count": 6, "type": "SCALAR"},
    {"bufferView": v_tp, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
    {"bufferView": v_lp, "componentType": 5126, "count": 2, "type": "VEC3", "min": [0, 0, 0], "max": [0, 0, 1]},
]
s = 0.7071067811865476
gltf = {
    "asset": {"version": "2.0", "generator": "codedvo tests/data/scenes/make_tiny.py"},
    "extensionsUsed": ["KHR_texture_transform", "KHR_materials_emissive_strength", "KHR_lights_punctual"],
    "extensions": {"KHR_lights_punctual": {"lights": [{"type": "point", "color": [1, 0.5, 0.25], "intensity": 10}]}},
    "scene": 0,
    "scenes": [{"nodes": [0, 2, 3]}],
    "nodes": [
        {"name": "root", "translation": [0, 1, 0], "children": [1]},
        {"name": "quad", "matrix": [2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1], "mesh": 0},
        {"name": "tri", "rotation": [0, s, 0, s], "mesh": 1},
        {"name": "lamp", "translation": [0, 2, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
    ],
    "meshes": [
        {"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0}]},
        {"primitives": [{"attributes": {"POSITION": 4}, "material": 1},
                        {"attributes": {"POSITION": 5}, "mode": 1, "material": 1}]},
    ],
    "materials": [
        {"name": "textured", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0, "extensions": {
            "KHR_texture_transform": {"scale": [2, 2], "offset": [0.5, 0]}}}, "metallicFactor": 0},
         "emissiveFactor": [1, 0.5, 0.25], "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 4}}},
        {"name": "plain", "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.4, 0.6, 1], "metallicFactor": 0, "roughnessFactor": 0.3}},
    ],
    "samplers": [{"magFilter": 9728, "minFilter": 9728}],
    "textures": [{"source": 0, "sampler": 0}],
    "images": [{"uri": "tiny.png"}],
    "accessors": acc,
    "bufferViews": views,
    "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
}
with open("tiny.gltf", "w") as f:
    json.dump(gltf, f, indent=1)
    f.write("\n")
