#!/usr/bin/env python3
"""Writes the small generated seed cases of fuzz/corpus/ (run once; the files are committed).

gltf/: minimal glTF 2.0 files that load (data: buffers, the fuzz target's external buffer.bin,
a GLB container, strips and fans, a node tree with camera and lights) and a few that are refused
for one reason each, so that mutations start next to both sides of every check.
view_spec/: view/light JSON specs in every light mode, with edge values.
"""
import base64, json, os, struct

here = os.path.dirname(os.path.abspath(__file__))


def write(path, data):
    path = os.path.join(here, "corpus", path)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def doc(positions, indices=None, mode=None, uri=None, extra=None):
    pos = b"".join(struct.pack("<3f", *p) for p in positions)
    idx = b"".join(struct.pack("<H", i) for i in indices) if indices else b""
    pad = b"\0" * ((4 - len(idx) % 4) % 4)
    blob = pos + idx + pad
    lo = [min(p[k] for p in positions) for k in range(3)]
    hi = [max(p[k] for p in positions) for k in range(3)]
    prim = {"attributes": {"POSITION": 0}}
    views = [{"buffer": 0, "byteOffset": 0, "byteLength": len(pos)}]
    accessors = [{"bufferView": 0, "componentType": 5126, "count": len(positions),
                  "type": "VEC3", "min": lo, "max": hi}]
    if indices:
        views.append({"buffer": 0, "byteOffset": len(pos), "byteLength": len(idx)})
        accessors.append({"bufferView": 1, "componentType": 5123, "count": len(indices),
                          "type": "SCALAR"})
        prim["indices"] = 1
    if mode is not None:
        prim["mode"] = mode
    buffer = {"byteLength": len(blob)}
    if uri != "glb":
        buffer["uri"] = uri or ("data:application/octet-stream;base64," +
                                base64.b64encode(blob).decode())
    d = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
         "nodes": [{"mesh": 0}], "meshes": [{"primitives": [prim]}],
         "buffers": [buffer], "bufferViews": views, "accessors": accessors}
    if extra:
        extra(d)
    return d, blob


def glb(d, blob):
    j = json.dumps(d, separators=(",", ":")).encode()
    j += b" " * ((4 - len(j) % 4) % 4)
    body = struct.pack("<II", len(j), 0x4E4F534A) + j + struct.pack("<II", len(blob), 0x004E4942) + blob
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body


tri = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]
quad = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
cube = [(v & 1, (v >> 1) & 1, (v >> 2) & 1) for v in range(8)]
box_idx = [0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
           2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5]

write("gltf/triangle.gltf", json.dumps(doc(tri)[0]))
write("gltf/quad_indexed.gltf", json.dumps(doc(quad, [0, 1, 2, 0, 2, 3])[0]))
write("gltf/strip.gltf", json.dumps(doc(quad, [0, 1, 3, 2], mode=5)[0]))
write("gltf/fan.gltf", json.dumps(doc(quad, [0, 1, 2, 3], mode=6)[0]))
write("gltf/points.gltf", json.dumps(doc(quad, mode=0)[0]))
write("gltf/box.glb", glb(*doc(cube, box_idx, uri="glb")))
write("gltf/triangle.glb", glb(*doc(tri, uri="glb")))


def external(d):  # the fuzz target's buffer.bin: 8 cube corners, then 36 uint16 indices
    d["buffers"] = [{"uri": "buffer.bin", "byteLength": 168}]
    d["bufferViews"] = [{"buffer": 0, "byteOffset": 0, "byteLength": 96},
                        {"buffer": 0, "byteOffset": 96, "byteLength": 72}]
    d["accessors"][1]["count"] = 36


write("gltf/box_external.gltf", json.dumps(doc(cube, box_idx, extra=external)[0]))


def scene_tree(d):
    d["nodes"] = [
        {"children": [1, 2, 3], "translation": [1, 2, 3], "rotation": [0, 0.7071068, 0, 0.7071068],
         "scale": [2, 2, 2]},
        {"mesh": 0, "matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 0, 0, 1]},
        {"camera": 0, "translation": [0, 1, 10]},
        {"extensions": {"KHR_lights_punctual": {"light": 0}}, "rotation": [-0.5, 0, 0, 0.8660254]},
    ]
    d["cameras"] = [{"type": "perspective",
                     "perspective": {"yfov": 0.8, "znear": 0.1, "zfar": 100, "aspectRatio": 1.5}}]
    d["extensionsUsed"] = ["KHR_lights_punctual"]
    d["extensions"] = {"KHR_lights_punctual": {"lights": [{"type": "directional"},
                                                          {"type": "point"}]}}


write("gltf/tree_camera_light.gltf", json.dumps(doc(cube, box_idx, extra=scene_tree)[0]))


def no_scenes(d):
    del d["scene"], d["scenes"]
    d["nodes"].append({"mesh": 0, "translation": [0, 0, 1]})


write("gltf/no_scenes.gltf", json.dumps(doc(tri, extra=no_scenes)[0]))
# Refused, one reason each.
write("gltf/bad_index.gltf", json.dumps(doc(tri, [0, 1, 7])[0]))
write("gltf/bad_uri_escape.gltf", json.dumps(doc(tri, uri="../../etc/x.bin")[0]))


def sparse(d):
    d["accessors"][0]["sparse"] = {"count": 1, "indices": {"bufferView": 0, "componentType": 5125},
                                   "values": {"bufferView": 0}}


write("gltf/bad_sparse.gltf", json.dumps(doc(tri, extra=sparse)[0]))


def cycle(d):
    d["nodes"] = [{"mesh": 0, "children": [1]}, {"children": [0]}]


write("gltf/bad_cycle.gltf", json.dumps(doc(tri, extra=cycle)[0]))
write("gltf/bad_truncated.glb", glb(*doc(tri, uri="glb"))[:40])

views = {
    "gamma.json": {"camera": {"position": [-40, 2, 40], "target": [0, 0.5, 0], "fov": 60,
                              "far": 150, "fn": 1000, "image": [64, 48]},
                   "light": {"gamma": 80, "azimuth": 75}},
    "direction.json": {"camera": {"position": [0, 5, 0], "direction": [0, -0.1, -1],
                                  "up": [0, 1, 0], "near": 0.5, "far": 500},
                       "light": {"direction": [0.3, -1, 0.2]}},
    "point.json": {"description": "x", "light": {"point": [2, 5, 1]}},
    "dueling.json": {"camera": {"fov": 179.9, "fn": 1e6}, "light": {"gamma": 0}},
    "behind.json": {"camera": {"image": [16384, 1]}, "light": {"gamma": 180, "azimuth": -720}},
    "empty.json": {},
    "bad_both.json": {"camera": {"target": [0, 0, 0], "direction": [0, 0, -1]}},
}
for name, v in views.items():
    write("view_spec/" + name, json.dumps(v))
write("view_spec/bad_syntax.json", '{"camera": {"fov": 60,}')
