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

Normal-mapped planes (docs/numerics.md, "Normal maps"); bumps.png is a smooth 64 x 64 map of 2 x 2 bumps
(slopes up to ~35 degrees), the same texture in each, as a data: URI:
  nm_file.gltf          TANGENT in the file (+x, w = -1: the bitangent cross(n, t) w = +z is dp/dv)
  nm_generated.gltf     no TANGENT: generated at load (the same frame)
  nm_transform.gltf     KHR_texture_transform (rotated 0.6 rad, scaled 1.5, offset) on the normal texture and
                        on the roughness texture (the same image's G); required by the file
  nm_quantized.gltf     KHR_mesh_quantization: SHORT positions under a node scale 2, BYTE normals and tangents,
                        USHORT texture coordinates (all normalized)
  nm_mirrored.gltf      u mirrored on the left half (u = |x|): the generated tangents flip handedness there,
                        and the vertices on the seam are split
  nm_degenerate_uv.gltf every vertex at uv (0.3, 0.2): no triangle has a dp/du; the frame is made up (and the
                        map, read at one point, tilts every normal the same way)
  nm_bad_tangents.gltf  a quarter of the TANGENTs zero, NaN, Inf or along the normal (replaced)
  nm_steep.gltf         the map at scale 6: mapped normals turn up to ~77 degrees, many face away from the
                        viewer at grazing angles
  nm_flat_grey.gltf     a map alternating (127, 127, 127) / (128, 128, 128): filtered it averages to
                        m = 0 between texels (no direction: the interpolated normal)
"""
import base64
import json
import math
import os
import struct
import sys
import zlib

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


def png(width, height, rgb):
    """An 8-bit RGB PNG of rows of (r, g, b) tuples."""
    raw = b"".join(b"\0" + bytes(c for px in row for c in px) for row in rgb)

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")


def bumps_png(size=64, k=2, amp=0.1):
    """Normal map of the height h = amp sin(2 pi k u) sin(2 pi k v): m = normalize(-dh/du, -dh/dv, 1)."""
    rows = []
    for j in range(size):
        row = []
        for i in range(size):
            u, v = (i + 0.5) / size, (j + 0.5) / size
            w = 2 * math.pi * k
            du = amp * w * math.cos(w * u) * math.sin(w * v)
            dv = amp * w * math.sin(w * u) * math.cos(w * v)
            n = (-du, -dv, 1.0)
            l = math.sqrt(sum(c * c for c in n))
            row.append(tuple(int(round((c / l * 0.5 + 0.5) * 255)) for c in n))
        rows.append(row)
    return png(size, size, rows)


def grey_png(size=8):
    return png(size, size, [[(127,) * 3 if (i + j) % 2 else (128,) * 3 for i in range(size)] for j in range(size)])


def data_uri(mime, data):
    return "data:%s;base64,%s" % (mime, base64.b64encode(data).decode())


def gltf(pos, nrm, uv, idx, double_sided=False, nodes=None, tangents=None, normal_map=None, quantized=False,
         material=None, required=None):
    blob = bytearray()
    views, accessors, attrs = [], [], {}

    def add(data, fmt, count, comp, typ, target, minmax=None, normalized=False):
        while len(blob) % 4:
            blob.append(0)
        off = len(blob)
        size = struct.calcsize(fmt)
        stride = (size + 3) // 4 * 4  # vertex attributes stay 4-byte aligned
        for item in data:
            blob.extend(struct.pack(fmt, *(item if isinstance(item, tuple) else (item,))))
            if target == 34962:
                blob.extend(b"\0" * (stride - size))
        view = {"buffer": 0, "byteOffset": off, "byteLength": len(blob) - off, "target": target}
        if target == 34962 and stride != size:
            view["byteStride"] = stride
        views.append(view)
        acc = {"bufferView": len(views) - 1, "componentType": comp, "count": count, "type": typ}
        if normalized:
            acc["normalized"] = True
        if minmax:
            acc["min"], acc["max"] = minmax
        accessors.append(acc)
        return len(accessors) - 1

    def snorm(v, bits):
        m = (1 << (bits - 1)) - 1
        return tuple(int(round(max(-1.0, min(1.0, c)) * m)) for c in v)

    finite = [p for p in pos if all(math.isfinite(c) for c in p)]
    lo = [min(p[k] for p in finite) for k in range(3)]
    hi = [max(p[k] for p in finite) for k in range(3)]
    if quantized:
        # SHORT normalized: half the positions, and a node scale of 2 brings them back (as quantizers do).
        attrs["POSITION"] = add([snorm(tuple(c / 2 for c in p), 16) for p in pos], "<3h", len(pos), 5122, "VEC3",
                                34962, ([-1, -1, -1], [1, 1, 1]), normalized=True)
        attrs["NORMAL"] = add([snorm(n, 8) for n in nrm], "<3b", len(nrm), 5120, "VEC3", 34962, normalized=True)
        attrs["TEXCOORD_0"] = add([tuple(int(round(c * 65535)) for c in t) for t in uv], "<2H", len(uv), 5123,
                                  "VEC2", 34962, normalized=True)
        if tangents is not None:
            attrs["TANGENT"] = add([snorm(t, 8) for t in tangents], "<4b", len(tangents), 5120, "VEC4", 34962,
                                   normalized=True)
    else:
        attrs["POSITION"] = add(pos, "<3f", len(pos), 5126, "VEC3", 34962, (lo, hi))
        if nrm is not None:
            attrs["NORMAL"] = add(nrm, "<3f", len(nrm), 5126, "VEC3", 34962)
        if uv is not None:
            attrs["TEXCOORD_0"] = add(uv, "<2f", len(uv), 5126, "VEC2", 34962)
        if tangents is not None:
            attrs["TANGENT"] = add(tangents, "<4f", len(tangents), 5126, "VEC4", 34962)
    ind = add(idx, "<I", len(idx), 5125, "SCALAR", 34963)
    mat = material or {"pbrMetallicRoughness": {"roughnessFactor": 0.3}, "doubleSided": double_sided}
    doc = {
        "asset": {"version": "2.0", "generator": "diffenv tests/stability/make_hard_gltf.py"},
        "scene": 0,
        "scenes": [{"nodes": list(range(len(nodes))) if nodes else [0]}],
        "nodes": nodes if nodes else [{"mesh": 0}],
        "materials": [mat],
        "meshes": [{"primitives": [{"attributes": attrs, "indices": ind, "material": 0}]}],
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(blob)).decode()}],
        "bufferViews": views,
        "accessors": accessors,
    }
    if normal_map is not None:
        doc["images"] = [{"uri": data_uri("image/png", normal_map)}]
        doc["textures"] = [{"source": 0}]
    exts = sorted(set((required or []) + (["KHR_mesh_quantization"] if quantized else [])))
    if exts:
        doc["extensionsUsed"] = exts
        doc["extensionsRequired"] = exts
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

    # Normal maps: the plane's dp/du is +x and dp/dv is +z; cross(+y, +x) = -z, so w = -1.
    bumps = bumps_png()
    tan = [(1.0, 0.0, 0.0, -1.0)] * len(pos)

    def nm(scale=1.0, extra=None):
        m = {"pbrMetallicRoughness": {"roughnessFactor": 0.3}, "normalTexture": {"index": 0, "scale": scale}}
        if extra:
            m["normalTexture"]["extensions"] = extra
        return m

    write("nm_file.gltf", gltf(pos, nrm, uv, idx, tangents=tan, normal_map=bumps, material=nm()))
    write("nm_generated.gltf", gltf(pos, nrm, uv, idx, normal_map=bumps, material=nm()))
    transform = {"KHR_texture_transform": {"offset": [0.1, -0.2], "rotation": 0.6, "scale": [1.5, 1.5]}}
    mt = nm(extra=transform)
    mt["pbrMetallicRoughness"] = {"roughnessFactor": 0.6,
                                  "metallicRoughnessTexture": {"index": 0, "extensions": transform}}
    write("nm_transform.gltf", gltf(pos, nrm, uv, idx, tangents=tan, normal_map=bumps, material=mt,
                                    required=["KHR_texture_transform"]))
    write("nm_quantized.gltf", gltf(pos, nrm, uv, idx, tangents=tan, normal_map=bumps, material=nm(), quantized=True,
                                    nodes=[{"mesh": 0, "scale": [2.0, 2.0, 2.0]}]))
    mirrored_uv = [(abs(p[0]) * 0.5 + 0.5, t[1]) for p, t in zip(pos, uv)]
    write("nm_mirrored.gltf", gltf(pos, nrm, mirrored_uv, idx, normal_map=bumps, material=nm()))
    write("nm_degenerate_uv.gltf", gltf(pos, nrm, [(0.3, 0.2)] * len(pos), idx, normal_map=bumps, material=nm()))
    bad_tan = list(tan)
    for k in range(0, len(bad_tan), 4):
        bad_tan[k] = [(0.0, 0.0, 0.0, 1.0), (nan, 0.0, 0.0, -1.0), (inf, 0.0, 0.0, -1.0),
                      (0.0, 1.0, 0.0, -1.0)][(k // 4) % 4]
    write("nm_bad_tangents.gltf", gltf(pos, nrm, uv, idx, tangents=bad_tan, normal_map=bumps, material=nm()))
    write("nm_steep.gltf", gltf(pos, nrm, uv, idx, tangents=tan, normal_map=bumps, material=nm(6.0)))
    write("nm_flat_grey.gltf", gltf(pos, nrm, uv, idx, tangents=tan, normal_map=grey_png(), material=nm()))

if __name__ == "__main__":
    main()
