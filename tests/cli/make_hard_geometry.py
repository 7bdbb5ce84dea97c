#!/usr/bin/env python3
"""make_hard_geometry.py — glTF files whose silhouettes are hard to cover alike (coverage_test.sh).

Writes into OUT (stdlib only, deterministic):
  slivers.gltf       long thin triangles (0.001 .. 0.5 px wide) at random angles, both windings, one
                     single-sided and one double-sided primitive
  shared_edges.gltf  a fan of 512 triangles around one vertex and a jittered 48 x 48 grid: every edge shared
  grazing.gltf       planes and a thin fin seen nearly edge-on (0.05 .. 3 degrees off the view direction)
  near_plane.gltf    a ground grid and walls around a camera inside them: triangles cross the near plane
  pixel_edges.gltf   for --camera 0,0,DIST at --size WxH: rectangles whose edges run exactly through pixel
                     centres and triangles with vertices at pixel centres and 45-degree edges through them
                     (the top-left rule decides those pixels), in both windings
Usage: make_hard_geometry.py OUT WIDTH HEIGHT DIST   (the view pixel_edges.gltf is made for)
"""
import base64
import json
import math
import os
import random
import struct
import sys


def gltf(path, primitives):
    """primitives: list of (positions [(x, y, z)], indices [i], double_sided)."""
    buf = b""
    views, accessors, meshes_prims, materials = [], [], [], []
    for pos, idx, double_sided in primitives:
        normals = []
        for _ in pos:
            normals.append((0.0, 0.0, 1.0))  # shading is not under test; the loader wants unit normals
        pbytes = b"".join(struct.pack("<3f", *p) for p in pos)
        nbytes = b"".join(struct.pack("<3f", *n) for n in normals)
        ibytes = b"".join(struct.pack("<I", i) for i in idx)
        lo = [min(p[k] for p in pos) for k in range(3)]
        hi = [max(p[k] for p in pos) for k in range(3)]
        for data, target in ((pbytes, 34962), (nbytes, 34962), (ibytes, 34963)):
            views.append({"buffer": 0, "byteOffset": len(buf), "byteLength": len(data), "target": target})
            buf += data
            while len(buf) % 4:
                buf += b"\0"
        base = len(views) - 3
        accessors.append({"bufferView": base, "componentType": 5126, "count": len(pos), "type": "VEC3",
                          "min": lo, "max": hi})
        accessors.append({"bufferView": base + 1, "componentType": 5126, "count": len(pos), "type": "VEC3"})
        accessors.append({"bufferView": base + 2, "componentType": 5125, "count": len(idx), "type": "SCALAR"})
        materials.append({"doubleSided": double_sided, "pbrMetallicRoughness": {"roughnessFactor": 0.0}})
        meshes_prims.append({"attributes": {"POSITION": len(accessors) - 3, "NORMAL": len(accessors) - 2},
                             "indices": len(accessors) - 1, "material": len(materials) - 1})
    doc = {
        "asset": {"version": "2.0", "generator": "diffenv tests/cli/make_hard_geometry.py"},
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": meshes_prims}], "materials": materials,
        "buffers": [{"byteLength": len(buf),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(buf).decode()}],
        "bufferViews": views, "accessors": accessors,
    }
    with open(path, "w") as f:
        json.dump(doc, f)


def tri_list(tris):
    pos, idx = [], []
    for t in tris:
        for p in t:
            idx.append(len(pos))
            pos.append(p)
    return pos, idx


def slivers(rng):
    single, double = [], []
    for k in range(300):
        cx, cy = rng.uniform(-1, 1), rng.uniform(-0.75, 0.75)
        a = rng.uniform(0, math.pi)
        length = rng.uniform(0.2, 1.5)
        width = 10 ** rng.uniform(-4.5, -1.5)  # ~0.001 .. 0.5 px at 160 px across the unit
        dx, dy = math.cos(a) * length / 2, math.sin(a) * length / 2
        nx, ny = -math.sin(a) * width, math.cos(a) * width
        z = rng.uniform(-0.2, 0.2)
        t = [(cx - dx, cy - dy, z), (cx + dx, cy + dy, z), (cx + nx * rng.uniform(-1, 1), cy + ny, z)]
        if k % 2:
            t = [t[0], t[2], t[1]]
        (single if k % 3 else double).append(t)
    return [tri_list(single) + (False,), tri_list(double) + (True,)]


def shared_edges(rng):
    pos, idx = [(0.0, 0.0, 0.0)], []
    n = 512
    for k in range(n):
        a = 2 * math.pi * k / n
        r = 0.5 + 0.02 * math.sin(7 * a)
        pos.append((r * math.cos(a) - 0.5, r * math.sin(a), 0.0))
    for k in range(n):
        idx += [0, 1 + k, 1 + (k + 1) % n]
    fan = (pos, idx, False)
    m = 48
    gpos, gidx = [], []
    for j in range(m + 1):
        for i in range(m + 1):
            jx = rng.uniform(-0.3, 0.3) / m if 0 < i < m else 0.0
            jy = rng.uniform(-0.3, 0.3) / m if 0 < j < m else 0.0
            gpos.append((0.1 + i / m + jx, -0.5 + j / m + jy, 0.05 * math.sin(5 * i / m)))
    for j in range(m):
        for i in range(m):
            a, b, c, d = j * (m + 1) + i, j * (m + 1) + i + 1, (j + 1) * (m + 1) + i, (j + 1) * (m + 1) + i + 1
            gidx += [a, b, d, a, d, c] if (i + j) % 2 else [a, b, c, b, d, c]
    return [fan, (gpos, gidx, False)]


def grazing(rng):
    tris = []
    # Planes containing the view direction (the camera looks down -Z at yaw 0) up to a few degrees off it.
    for k, deg in enumerate([0.05, 0.2, 0.5, 1.0, 2.0, 3.0, -0.1, -1.5]):
        x0 = -0.9 + 0.22 * k
        s = math.tan(math.radians(deg))
        y0, y1 = -0.6, 0.6
        p = [(x0, y0, -1.0), (x0 + 2 * s, y0, 1.0), (x0 + 2 * s, y1, 1.0), (x0, y1, -1.0)]
        tris += [[p[0], p[1], p[2]], [p[0], p[2], p[3]]]
    # A thin fin across the view, tilted so it is seen at a grazing angle from above.
    for k in range(6):
        y = -0.7 + 0.25 * k
        s = math.tan(math.radians(0.3 + k))
        p = [(-1.0, y, -1.0), (1.0, y, -1.0), (1.0, y + 2 * s, 1.0), (-1.0, y + 2 * s, 1.0)]
        tris += [[p[0], p[1], p[2]], [p[0], p[2], p[3]]]
    pos, idx = tri_list(tris)
    return [(pos, idx, True)]


def near_plane(rng):
    pos, idx = [], []
    m = 16
    for j in range(m + 1):
        for i in range(m + 1):
            pos.append((-1 + 2 * i / m, -0.3 + 0.02 * math.sin(3 * i + j), -1 + 2 * j / m))
    for j in range(m):
        for i in range(m):
            a, b, c, d = j * (m + 1) + i, j * (m + 1) + i + 1, (j + 1) * (m + 1) + i, (j + 1) * (m + 1) + i + 1
            idx += [a, c, d, a, d, b]  # counter-clockwise seen from above
    walls = []
    for k in range(8):
        a0, a1 = 2 * math.pi * k / 8, 2 * math.pi * (k + 0.7) / 8
        r = 0.35
        p = [(r * math.cos(a0), -0.3, r * math.sin(a0)), (r * math.cos(a1), -0.3, r * math.sin(a1)),
             (r * math.cos(a1), 0.6, r * math.sin(a1)), (r * math.cos(a0), 0.6, r * math.sin(a0))]
        walls += [[p[0], p[1], p[2]], [p[0], p[2], p[3]]]
    wpos, widx = tri_list(walls)
    return [(pos, idx, False), (wpos, widx, True)]


def pixel_edges(width, height, dist):
    # The orbit camera at yaw 0, pitch 0 looks down -Z at the bounds' centre from dist * radius. The
    # rectangles and triangles lie in z = 0, symmetric about the origin in x and y; two tiny triangles at
    # z = +-R (off every pixel centre) make the centre the origin and the radius R. A point (x, y, 0) then
    # lands on window x = (x / (aspect R dist tan 20deg) + 1) W / 2 (y down): solved for window positions
    # at and between pixel centres (i + 0.5), which the sub-pixel snap then hits exactly.
    R = 2.0
    tan = math.tan(math.radians(20.0))
    aspect = width / height
    assert math.hypot(aspect, 1.0) * tan * dist < 1.0, "the view's corners must lie inside the radius"

    def to_world(px, py):
        xn, yn = px / width * 2 - 1, py / height * 2 - 1
        return (xn * aspect * tan * dist * R, -yn * tan * dist * R, 0.0)

    # Window rectangles [x0, x1] x [y0, y1] (edges on centres and between them), triangles with vertices on
    # centres and 45-degree edges through centres; each also mirrored through the image centre.
    rects = [(3.5, 9.5, 4.5, 11.5), (10.0, 14.5, 2.5, 7.0), (15.5, 20.5, 13.5, 19.5), (6.5, 20.5, 14.0, 14.5),
             (24.5, 25.5, 3.5, 3.5 + 12), (26.5, 27.0, 3.5, 20.5)]
    shapes = []
    for (x0, x1, y0, y1) in rects:
        q = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
        shapes += [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]
    shapes += [[(4.5, 20.5), (12.5, 28.5), (4.5, 28.5)], [(14.5, 22.5), (22.5, 22.5), (22.5, 30.5)],
               [(28.5, 5.5), (30.5, 5.5), (28.5, 9.5)], [(2.5, 33.5), (9.5, 40.5), (9.5, 33.5)]]
    shapes += [[(width - x, height - y) for (x, y) in s] for s in list(shapes)]
    tris = []
    for k, s in enumerate(shapes):
        pts = [to_world(x, y) for (x, y) in s]
        # Window y runs down, world y up: a list clockwise in the window is counter-clockwise (front) in
        # the world. Every other shape is turned round: double-sided, so both windings are drawn.
        tris.append(pts if k % 2 == 0 else [pts[0], pts[2], pts[1]])
    e = 1e-4
    tris += [[(0.0, 0.0, z), (e, 0.0, z), (0.0, e, z)] for z in (-R, R)]
    pos, idx = tri_list(tris)
    return [(pos, idx, True)]


def main():
    out, width, height, dist = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4])
    os.makedirs(out, exist_ok=True)
    rng = random.Random(20)
    gltf(os.path.join(out, "slivers.gltf"), slivers(rng))
    gltf(os.path.join(out, "shared_edges.gltf"), shared_edges(rng))
    gltf(os.path.join(out, "grazing.gltf"), grazing(rng))
    gltf(os.path.join(out, "near_plane.gltf"), near_plane(rng))
    gltf(os.path.join(out, "pixel_edges.gltf"), pixel_edges(width, height, dist))


if __name__ == "__main__":
    main()
