#!/usr/bin/env python3
"""codec_seeds.py ROOT OUT — seeds of fuzz_draco and fuzz_meshopt (OUT/draco, OUT/meshopt), cut from the test
assets tests/data/gltf/draco.glb and meshopt.glb: each compressed stream with the header its target reads
(fuzz_draco.cpp, fuzz_meshopt.cpp), so libFuzzer starts from streams the libraries made. Stdlib only."""
import json
import os
import struct
import sys


def glb(path):
    d = open(path, "rb").read()
    jl = struct.unpack("<I", d[12:16])[0]
    doc = json.loads(d[20:20 + jl])
    b = 20 + jl
    bl = struct.unpack("<I", d[b:b + 4])[0]
    return doc, d[b + 8:b + 8 + bl]


def main():
    root, out = sys.argv[1], sys.argv[2]
    data = os.path.join(root, "tests", "data", "gltf")
    os.makedirs(os.path.join(out, "draco"), exist_ok=True)
    os.makedirs(os.path.join(out, "meshopt"), exist_ok=True)
    doc, binary = glb(os.path.join(data, "draco.glb"))
    for mi, mesh in enumerate(doc["meshes"]):
        for pi, p in enumerate(mesh["primitives"]):
            ext = p["extensions"]["KHR_draco_mesh_compression"]
            view = doc["bufferViews"][ext["bufferView"]]
            stream = binary[view.get("byteOffset", 0):view.get("byteOffset", 0) + view["byteLength"]]
            points = doc["accessors"][p["attributes"]["POSITION"]]["count"]
            indices = doc["accessors"][p["indices"]]["count"] if "indices" in p else 0
            sem = ["POSITION", "NORMAL", "TEXCOORD_0", "TEXCOORD_1"]
            mask = sum(1 << (k - 1) for k in range(1, 4) if sem[k] in ext["attributes"]) | (8 if "indices" in p else 0)
            ids = bytes(ext["attributes"].get(s, 0) & 255 for s in sem)
            for variant, m in (("all", mask), ("position", mask & 8)):
                with open(os.path.join(out, "draco", "%d-%d-%s" % (mi, pi, variant)), "wb") as f:
                    f.write(struct.pack("<HHB", points & 0xFFFF, indices & 0xFFFF, m) + ids + stream)
    doc, binary = glb(os.path.join(data, "meshopt.glb"))
    modes, filters = ["ATTRIBUTES", "TRIANGLES", "INDICES"], ["NONE", "OCTAHEDRAL", "QUATERNION", "EXPONENTIAL"]
    for i, view in enumerate(doc["bufferViews"]):
        e = view.get("extensions", {}).get("EXT_meshopt_compression")
        if not e:
            continue
        src = binary[e.get("byteOffset", 0):e.get("byteOffset", 0) + e["byteLength"]]
        head = struct.pack("<BBBHB", modes.index(e["mode"]), filters.index(e.get("filter", "NONE")),
                           e["byteStride"] - 1, e["count"] & 0xFFFF, 1 if "byteStride" in view else 0)
        with open(os.path.join(out, "meshopt", "view%d" % i), "wb") as f:
            f.write(head + src)


if __name__ == "__main__":
    main()
