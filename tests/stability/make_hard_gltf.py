#!/usr/bin/env python3
"""make_hard_gltf.py OUTDIR — numerically hard but valid glTF scenes for tests/stability (stdlib only).

Each is a 2 x 2 plane (16 x 16 quads) in y = 0 facing +Y, unless said otherwise; buffers are data: URIs.
  plane.gltf            the plain plane (normals +Y, UVs): the yardstick for the others
  inverted.gltf         normals -Y on a +Y-facing plane: every shading normal faces away from the viewer
  flipped.gltf          winding reversed (faces -Y), normals +Y, single-sided: culled seen from above
  twosided_flipped.gltf the same, double-sided: seen from above it is its back face, n = -(+Y)
  zero_area.gltf        the plane plus 64 zero-area triangles (repeated indices, collinear points)
  bad_normals.gltf      a quarter of the normals zero-length, NaN, Inf (replaced) or 1e-30 long (+Y: kept, normalised)
  no_normals.gltf       no NORMAL attribute (generated at load)
  no_uvs.gltf           no TEXCOORD_0 (spherical fallback UVs in the shader and the reference)
  huge_transform.gltf   the plane, and a copy under a node scale of 1e30 (fits float: drawn, 1e30 wide)
  overflow_transform.gltf  the plane, and a copy scaled by 1e39 (overflows float: skipped with a warning)
  nan_transform.gltf    the plane, and a copy under a zero quaternion (a NaN matrix: skipped with a warning)
"""
import base64
import json
import math
import os
import struct
import sys

N = 16  # quads per side


def grid(facing_up=True):
    pos, nrm, uv, idx = [], [], [], []
    for j in range(N + 1):
        for i in range(N + 1):
            x, z = -1.0 + 2.0 * i / N, -1.0 + 2.0 * j / N
            pos.append((x, 0.0, z))
            nrm.append((0.0, 1.0, 0.0))
            uv.append((i / N, j / N))
    for j in range(N):
        for i in range(N):
            a = j * (N + 1) + i
            b, c, d = a + 1, a + N + 1, a + N + 2
            # Counter-clockwise seen from +Y: x to the right, z toward the viewer (a, c, b) ...
            tris = [(a, c, b), (b, c, d)]
            for t in tris:
                idx.extend(t if facing_up else (t[0], t[2], t[1]))
    return pos, nrm, uv, idx


def gltf(pos, nrm, uv, idx, double_sided=False, nodes=None):
    blob = bytearray()
    views, accessors, attrs = [], [], {}

    def add(data, fmt, count, comp, typ, target, minmax=None):
        while len(blob) % 4:
            blob.append(0)
        off = len(blob)
        for item in data:
            blob.extend(struct.pack(fmt, *(item if isinstance(item, tuple) else (item,))))
        views.append({"buffer": 0, "byteOffset": off, "byteLength": len(blob) - off, "target": target})
        acc = {"bufferView": len(views) - 1, "componentType": comp, "count": count, "type": typ}
        if minmax:
            acc["min"], acc["max"] = minmax
        accessors.append(acc)
        return len(accessors) - 1

    finite = [p for p in pos if all(math.isfinite(c) for c in p)]
    lo = [min(p[k] for p in finite) for k in range(3)]
    hi = [max(p[k] for p in finite) for k in range(3)]
    attrs["POSITION"] = add(pos, "<3f", len(pos), 5126, "VEC3", 34962, (lo, hi))
    if nrm is not None:
        attrs["NORMAL"] = add(nrm, "<3f", len(nrm), 5126, "VEC3", 34962)
    if uv is not None:
        attrs["TEXCOORD_0"] = add(uv, "<2f", len(uv), 5126, "VEC2", 34962)
    ind = add(idx, "<I", len(idx), 5125, "SCALAR", 34963)
    doc = {
        "asset": {"version": "2.0", "generator": "diffenv tests/stability/make_hard_gltf.py"},
        "scene": 0,
        "scenes": [{"nodes": list(range(len(nodes))) if nodes else [0]}],
        "nodes": nodes if nodes else [{"mesh": 0}],
        "materials": [{"pbrMetallicRoughness": {"roughnessFactor": 0.3}, "doubleSided": double_sided}],
        "meshes": [{"primitives": [{"attributes": attrs, "indices": ind, "material": 0}]}],
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(blob)).decode()}],
        "bufferViews": views,
        "accessors": accessors,
    }
    # glTF JSON has no NaN/Inf literals: non-finite floats only ever live in the binary buffer.
    return json.dumps(doc, indent=1, allow_nan=False)


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)

    def write(name, text):
        with open(os.path.join(out, name), "w") as f:
            f.write(text)

    pos, nrm, uv, idx = grid()
    write("plane.gltf", gltf(pos, nrm, uv, idx))
    write("inverted.gltf", gltf(pos, [(0.0, -1.0, 0.0)] * len(nrm), uv, idx))
    fp, fn, fu, fi = grid(facing_up=False)
    write("flipped.gltf", gltf(fp, fn, fu, fi))
    write("twosided_flipped.gltf", gltf(fp, fn, fu, fi, double_sided=True))

    zi = list(idx)
    for k in range(32):
        a = k * 3 % len(pos)
        zi.extend((a, a, a))                    # a point
        zi.extend((0, N // 2, N))               # three collinear points on the first row
    write("zero_area.gltf", gltf(pos, nrm, uv, zi))

    bad = list(nrm)
    inf, nan = float("inf"), float("nan")
    for k in range(0, len(bad), 4):
        bad[k] = [(0.0, 0.0, 0.0), (nan, 1.0, 0.0), (inf, 0.0, 0.0), (0.0, 1e-30, 0.0)][(k // 4) % 4]
    write("bad_normals.gltf", gltf(pos, bad, uv, idx))
    write("no_normals.gltf", gltf(pos, None, uv, idx))
    write("no_uvs.gltf", gltf(pos, nrm, None, idx))
    write("huge_transform.gltf", gltf(pos, nrm, uv, idx, nodes=[{"mesh": 0}, {"mesh": 0, "scale": [1e30, 1e30, 1e30]}]))
    write("overflow_transform.gltf",
          gltf(pos, nrm, uv, idx, nodes=[{"mesh": 0}, {"mesh": 0, "scale": [1e39, 1.0, 1e39]}]))
    # A NaN transform: JSON has no NaN, but a zero quaternion normalises to 0/0.
    write("nan_transform.gltf", gltf(pos, nrm, uv, idx, nodes=[{"mesh": 0}, {"mesh": 0, "rotation": [0.0, 0.0, 0.0, 0.0]}]))

if __name__ == "__main__":
    main()
