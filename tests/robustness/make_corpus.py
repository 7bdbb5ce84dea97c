#!/usr/bin/env python3
"""make_corpus.py — writes the malformed-input corpus that run_corpus.py feeds to `diffenv render`.

Python standard library only; everything is generated at test time (nothing big is committed) from
small models and images made here plus the repository's own files (tests/data, assets/). Deterministic:
the same --seed gives the same bytes.

Layout under OUT:
  decoy.bin, decoy.png, decoy.hdr   files outside every model folder that no run may ever open
  cases/NNNN-name/                  one folder per case: the file under test and its companions
  manifest.tsv                      id, kind (model|env), main file (relative to the case folder),
                                    expect (2: must be refused, 0: must load, any: 0 or 2), group, note,
                                    flags (extra `render` flags, e.g. --tint basecolor; may be empty)

Groups: seed (valid inputs), truncation, bitflip, count (huge or wrong counts, offsets, strides),
cycle (node graphs), uri (escapes and bad URIs), structure (wrong types and references), image
(roughness textures inside models), material (normal maps, tangents, base colour, KHR_texture_transform,
KHR_mesh_quantization), header (.hdr/.exr headers), shared (tests/data/bad and hard).
"""
import argparse
import base64
import copy
import json
import math
import os
import random
import shutil
import struct
import zlib

# ----------------------------------------------------------------------------------------- encoders


def png_bytes(width, height, channels=3, bit_depth=8, rows=None, color_type=None):
    """A valid PNG (filter 0 on every row). rows: bytes per row, else a gradient."""
    if color_type is None:
        color_type = {1: 0, 2: 4, 3: 2, 4: 6}[channels]
    bpp = channels * bit_depth // 8
    raw = bytearray()
    for y in range(height):
        raw.append(0)
        if rows is not None:
            raw += rows[y]
        else:
            raw += bytes(((x * 37 + y * 91 + c * 53) & 0xFF) for x in range(width) for c in range(bpp))
    ihdr = struct.pack(">IIBBBBB", width, height, bit_depth, color_type, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", ihdr) + png_chunk(b"IDAT", zlib.compress(bytes(raw), 9)) + \
        png_chunk(b"IEND", b"")


def png_chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def rgbe(r, g, b):
    v = max(r, g, b)
    if v < 1e-32:
        return bytes(4)
    m, e = math.frexp(v)
    s = m * 256.0 / v
    return bytes([min(255, int(r * s)), min(255, int(g * s)), min(255, int(b * s)), e + 128])


def hdr_pixels(width, height):
    return [[rgbe(0.05 + 4.0 * x / width, 0.1 + y / height, 0.3 + ((x ^ y) & 3), ) for x in range(width)]
            for y in range(height)]


def hdr_bytes(width, height, rle=True, header=None, resolution=None):
    """Radiance RGBE: new-style RLE scanlines (literal runs only) or flat pixels."""
    head = header if header is not None else b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\nEXPOSURE=1.0\n\n"
    res = resolution if resolution is not None else b"-Y %d +X %d\n" % (height, width)
    out = bytearray(head + res)
    for row in hdr_pixels(width, height):
        if not rle or not 8 <= width <= 32767:
            out += b"".join(row)
            continue
        out += bytes([2, 2, width >> 8, width & 0xFF])
        for c in range(4):
            comp = bytes(p[c] for p in row)
            for i in range(0, len(comp), 128):
                chunk = comp[i:i + 128]
                out.append(len(chunk))
                out += chunk
    return bytes(out)


def half_bits(f):
    return struct.unpack("<H", struct.pack("<e", f))[0]


class Exr:
    """A single-part OpenEXR file: scanline (NO, RLE, ZIPS, ZIP) or one-level tiled, channels sorted."""

    NO, RLE, ZIPS, ZIP = 0, 1, 2, 3
    LINES = {0: 1, 1: 1, 2: 1, 3: 16}

    def __init__(self, width, height, channels=("B", "G", "R"), pixel_type=1, compression=3, tile=None):
        self.width, self.height = width, height
        self.channels = sorted(channels)
        self.pixel_type = pixel_type  # 0 UINT, 1 HALF, 2 FLOAT
        self.compression = compression
        self.tile = tile  # (tx, ty) or None
        self.extra = []   # (name, type, bytes) attributes added after the standard ones

    def value(self, x, y, c):
        return 0.1 + 0.5 * ((x * 3 + y * 5 + c * 7) % 11) + (8.0 if (x, y) == (1, 1) else 0.0)

    def pixel_row(self, y, x0, x1):
        out = bytearray()
        for ci, _ in enumerate(self.channels):
            for x in range(x0, x1):
                v = self.value(x, y, ci)
                if self.pixel_type == 1:
                    out += struct.pack("<H", half_bits(v))
                elif self.pixel_type == 2:
                    out += struct.pack("<f", v)
                else:
                    out += struct.pack("<I", int(v * 100))
        return bytes(out)

    def compress(self, raw):
        if self.compression == self.NO:
            return raw
        if self.compression == self.RLE:
            data = exr_rle(exr_predict(exr_interleave(raw)))
        else:
            data = zlib.compress(exr_predict(exr_interleave(raw)), 9)
        return data if len(data) < len(raw) else raw

    def header(self):
        chl = b"".join(name.encode() + b"\0" + struct.pack("<iB3xii", self.pixel_type, 0, 1, 1)
                       for name in self.channels) + b"\0"
        box = struct.pack("<iiii", 0, 0, self.width - 1, self.height - 1)
        attrs = [("channels", "chlist", chl), ("compression", "compression", bytes([self.compression])),
                 ("dataWindow", "box2i", box), ("displayWindow", "box2i", box),
                 ("lineOrder", "lineOrder", b"\0"), ("pixelAspectRatio", "float", struct.pack("<f", 1.0)),
                 ("screenWindowCenter", "v2f", struct.pack("<ff", 0, 0)),
                 ("screenWindowWidth", "float", struct.pack("<f", 1.0))]
        if self.tile:
            attrs.append(("tiles", "tiledesc", struct.pack("<IIB", self.tile[0], self.tile[1], 0)))
        attrs += self.extra
        version = 2 | (0x200 if self.tile else 0)
        out = bytearray(b"\x76\x2f\x31\x01" + struct.pack("<I", version))
        for name, kind, data in attrs:
            out += name.encode() + b"\0" + kind.encode() + b"\0" + struct.pack("<i", len(data)) + data
        out += b"\0"
        return bytes(out)

    def chunks(self):
        if self.tile:
            tx, ty = self.tile
            for j in range((self.height + ty - 1) // ty):
                for i in range((self.width + tx - 1) // tx):
                    x0, x1 = i * tx, min(self.width, (i + 1) * tx)
                    raw = b"".join(self.pixel_row(y, x0, x1) for y in range(j * ty, min(self.height, (j + 1) * ty)))
                    data = self.compress(raw)
                    yield struct.pack("<iiiii", i, j, 0, 0, len(data)) + data
        else:
            lines = self.LINES[self.compression]
            for y0 in range(0, self.height, lines):
                raw = b"".join(self.pixel_row(y, 0, self.width) for y in range(y0, min(self.height, y0 + lines)))
                data = self.compress(raw)
                yield struct.pack("<ii", y0, len(data)) + data

    def bytes(self):
        head = self.header()
        chunks = list(self.chunks())
        offset = len(head) + 8 * len(chunks)
        table = bytearray()
        for c in chunks:
            table += struct.pack("<Q", offset)
            offset += len(c)
        return head + bytes(table) + b"".join(chunks)


def exr_interleave(raw):
    return raw[0::2] + raw[1::2]


def exr_predict(data):
    out = bytearray(data)
    for i in range(len(out) - 1, 0, -1):
        out[i] = (data[i] - data[i - 1] + 128) & 0xFF
    return bytes(out)


def exr_rle(data):
    out, i = bytearray(), 0
    while i < len(data):
        run = 1
        while i + run < len(data) and data[i + run] == data[i] and run < 128:
            run += 1
        if run >= 3:
            out += struct.pack("b", run - 1) + data[i:i + 1]
            i += run
        else:
            j = i
            while j < len(data) and j - i < 127 and not (j + 2 < len(data) and data[j] == data[j + 1] == data[j + 2]):
                j += 1
            out += struct.pack("b", -(j - i)) + data[i:j]
            i = j
    return bytes(out)


def exr_attr(name, kind, data):
    return name.encode() + b"\0" + kind.encode() + b"\0" + struct.pack("<i", len(data)) + data


def replace_attr(blob, name, kind, data=None, size=None):
    """Replaces attribute `name`'s value (and/or its size field) in an EXR header."""
    key = name.encode() + b"\0" + kind.encode() + b"\0"
    at = blob.index(key) + len(key)
    old = struct.unpack("<i", blob[at:at + 4])[0]
    value = blob[at + 4:at + 4 + old] if data is None else data
    n = len(value) if size is None else size
    return blob[:at] + struct.pack("<i", n) + value + blob[at + 4 + old:]


def glb_bytes(doc, binary, json_pad=b" "):
    js = json.dumps(doc, separators=(",", ":")).encode()
    js += json_pad * ((4 - len(js) % 4) % 4)
    out = struct.pack("<II", len(js), 0x4E4F534A) + js
    if binary is not None:
        binary = binary + b"\0" * ((4 - len(binary) % 4) % 4)
        out += struct.pack("<II", len(binary), 0x004E4942) + binary
    return b"glTF" + struct.pack("<II", 2, 12 + len(out)) + out


# ----------------------------------------------------------------------------------------- the quad model


def quad_binary():
    pos = [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)]
    nrm = [(0, 0, 1)] * 4
    uv = [(0, 0), (1, 0), (1, 1), (0, 1)]
    idx = [0, 1, 2, 0, 2, 3]
    b = b"".join(struct.pack("<3f", *p) for p in pos)   # 0..48
    b += b"".join(struct.pack("<3f", *n) for n in nrm)  # 48..96
    b += b"".join(struct.pack("<2f", *t) for t in uv)   # 96..128
    b += struct.pack("<6H", *idx)                       # 128..140
    b += struct.pack("<2H", 2, 3)                        # 140..144: sparse indices (2 of them, uint16)
    b += struct.pack("<6f", 1, 1, 0.25, -1, 1, 0.25)     # 144..168: sparse POSITION values
    return b


def quad_doc(buffer_uri="quad.bin", image_uri="rough.png", image_view=False, bin_length=None, sparse=False):
    doc = {
        "asset": {"version": "2.0", "generator": "diffenv make_corpus.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"children": [1], "translation": [0, 0, -0.5]}, {"mesh": 0, "scale": [1, 1, 1]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3,
                                    "material": 0, "mode": 4}]}],
        "materials": [{"pbrMetallicRoughness": {"roughnessFactor": 0.8, "metallicFactor": 1.0,
                                                "metallicRoughnessTexture": {"index": 0}}}],
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"wrapS": 10497, "wrapT": 33648}],
        "images": [{"uri": image_uri}],
        "buffers": [{"byteLength": bin_length if bin_length is not None else len(quad_binary()), "uri": buffer_uri}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 48, "target": 34962},
            {"buffer": 0, "byteOffset": 48, "byteLength": 48, "target": 34962},
            {"buffer": 0, "byteOffset": 96, "byteLength": 32, "target": 34962},
            {"buffer": 0, "byteOffset": 128, "byteLength": 12, "target": 34963},
            {"buffer": 0, "byteOffset": 140, "byteLength": 4},
            {"buffer": 0, "byteOffset": 144, "byteLength": 24},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1, -1, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"},
        ],
    }
    if buffer_uri is None:
        del doc["buffers"][0]["uri"]
    if image_view:
        doc["images"] = [{"bufferView": 6, "mimeType": "image/png"}]
    if sparse:
        doc["accessors"][0]["sparse"] = {"count": 2, "indices": {"bufferView": 4, "componentType": 5123},
                                         "values": {"bufferView": 5}}
    return doc


def set_path(doc, path, value):
    """Returns a copy of doc with doc[path...] = value (a missing key/index is created or the value deleted)."""
    d = copy.deepcopy(doc)
    node = d
    for key in path[:-1]:
        node = node[key]
    if value is DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return d


DELETE = object()

# ----------------------------------------------------------------------------------------- the corpus


class Corpus:
    def __init__(self, root, seed):
        self.root = root
        self.rng = random.Random(seed)
        self.rows = []
        os.makedirs(os.path.join(root, "cases"), exist_ok=True)
        # The decoys: outside every case folder (cases/NNNN/ is two levels down). No run may open them.
        self.decoy = os.path.join(root, "decoy.bin")
        with open(self.decoy, "wb") as f:
            f.write(quad_binary())  # a perfectly good buffer: loading it would "work"
        with open(os.path.join(root, "decoy.png"), "wb") as f:
            f.write(png_bytes(4, 4))
        with open(os.path.join(root, "decoy.hdr"), "wb") as f:
            f.write(hdr_bytes(16, 8))

    def add(self, kind, name, main, files, expect="any", group="", note="", links=None, fifos=(), dirs=(), flags=""):
        case = "%04d-%s" % (len(self.rows), name)
        d = os.path.join(self.root, "cases", case)
        os.makedirs(d)
        for rel, data in files.items():
            p = os.path.join(d, rel)
            os.makedirs(os.path.dirname(p), exist_ok=True)
            with open(p, "wb") as f:
                f.write(data)
        for rel, target in (links or {}).items():
            os.symlink(target, os.path.join(d, rel))
        for rel in fifos:
            os.mkfifo(os.path.join(d, rel))
        for rel in dirs:
            os.makedirs(os.path.join(d, rel), exist_ok=True)
        self.rows.append((case, kind, main, expect, group, note.replace("\t", " "), flags))

    def write_manifest(self):
        with open(os.path.join(self.root, "manifest.tsv"), "w") as f:
            f.write("id\tkind\tmain\texpect\tgroup\tnote\tflags\n")
            for r in self.rows:
                f.write("\t".join(r) + "\n")

    # ---- helpers

    def flips(self, data, n, lo=0, hi=None, bits=1):
        """n copies of data, each with `bits` random bit flips in [lo, hi)."""
        hi = len(data) if hi is None else hi
        out = []
        for _ in range(n):
            b = bytearray(data)
            for _ in range(bits):
                i = self.rng.randrange(lo, hi)
                b[i] ^= 1 << self.rng.randrange(8)
            out.append(bytes(b))
        return out

    def cut_points(self, size, n, must=()):
        pts = set(p for p in must if 0 <= p < size)
        while len(pts) < min(n, size):
            pts.add(self.rng.randrange(size))
        return sorted(pts)


def gltf_cases(c):
    qb = quad_binary()
    rough = png_bytes(4, 4)
    base = quad_doc()
    txt = lambda d: json.dumps(d, indent=1).encode()
    companions = {"quad.bin": qb, "rough.png": rough}

    def model(name, doc, expect="any", group="structure", note="", extra=None, links=None, fifos=(), dirs=(), omit=(),
              flags=""):
        files = {k: v for k, v in companions.items() if k not in omit}
        files.update(extra or {})
        files["model.gltf"] = doc if isinstance(doc, bytes) else txt(doc)
        c.add("model", name, "model.gltf", files, expect, group, note, links, fifos, dirs, flags)

    glb_bin = qb + b"\0" * ((4 - len(qb) % 4) % 4)
    glb_doc = quad_doc(buffer_uri=None, image_view=True, bin_length=len(glb_bin) + len(rough))
    glb_doc["bufferViews"].append({"buffer": 0, "byteOffset": len(glb_bin), "byteLength": len(rough)})
    glb = glb_bytes(glb_doc, glb_bin + rough)
    data_doc = quad_doc(buffer_uri="data:application/octet-stream;base64," + base64.b64encode(qb).decode(),
                        image_uri="data:image/png;base64," + base64.b64encode(rough).decode())

    # ---- seeds: valid, must load
    model("seed-quad", base, "0", "seed", "external .bin and roughness .png")
    model("seed-sparse", quad_doc(sparse=True), "0", "seed", "sparse POSITION substitution")
    model("seed-data-uri", data_doc, "0", "seed", "buffer and image as data: URIs")
    c.add("model", "seed-glb", "model.glb", {"model.glb": glb}, "0", "seed", "GLB with a bufferView image")
    model("seed-subfolder", set_path(set_path(base, ["buffers", 0, "uri"], "sub/dir/quad.bin"),
                                     ["images", 0, "uri"], "sub/rough%20map.png"),
          "0", "seed", "URIs into sub-folders, %20 decoded", {"sub/dir/quad.bin": qb, "sub/rough map.png": rough})
    model("seed-inner-dotdot", set_path(base, ["buffers", 0, "uri"], "sub/../quad.bin"), "any", "uri",
          "a '..' that stays inside (refusing it is fine too)", {"sub/x": b""})

    # ---- truncations
    gt = txt(base)
    for n in c.cut_points(len(gt), 14, (0, 1, len(gt) // 2, len(gt) - 2, len(gt) - 1)):
        model("cut-gltf-%d" % n, gt[:n], "2", "truncation", "JSON cut to %d of %d bytes" % (n, len(gt)))
    for n in c.cut_points(len(qb), 6, (0, 47, 139)):
        model("cut-bin-%d" % n, base, "2", "truncation", ".bin cut to %d of %d bytes" % (n, len(qb)),
              {"quad.bin": qb[:n]})
    for n in c.cut_points(len(rough), 5, (8, 33, len(rough) - 12)):
        model("cut-png-%d" % n, base, "any", "truncation", "roughness PNG cut to %d of %d bytes" % (n, len(rough)),
              {"rough.png": rough[:n]})
    json_len = struct.unpack("<I", glb[12:16])[0]
    for n in c.cut_points(len(glb), 22, (0, 3, 4, 11, 12, 19, 20, 21, 20 + json_len, 28 + json_len, len(glb) - 1)):
        c.add("model", "cut-glb-%d" % n, "model.glb", {"model.glb": glb[:n]}, "2", "truncation",
              "GLB cut to %d of %d bytes" % (n, len(glb)))

    # ---- bit flips (0, 2 or 8 bits per copy)
    for i, b in enumerate(c.flips(glb, 15, 0, 20) + c.flips(glb, 12, 20, len(glb), 2) + c.flips(glb, 8, 20, len(glb), 8)):
        c.add("model", "flip-glb-%d" % i, "model.glb", {"model.glb": b}, "any", "bitflip", "GLB with flipped bits")
    for i, b in enumerate(c.flips(gt, 15, bits=1) + c.flips(gt, 6, bits=6)):
        model("flip-gltf-%d" % i, b, "any", "bitflip", "glTF JSON with flipped bits")
    for i, b in enumerate(c.flips(qb, 10, bits=2)):
        model("flip-bin-%d" % i, base, "any", "bitflip", ".bin with flipped bits", {"quad.bin": b})
    for i, b in enumerate(c.flips(rough, 6, 16, len(rough), 2)):
        model("flip-png-%d" % i, base, "any", "bitflip", "roughness PNG with flipped bits", {"rough.png": b})

    # ---- huge or wrong counts, offsets, strides, lengths
    big = [0, 1, 5, 2**31 - 1, 2**31, 2**32, 2**32 + 3, 2**53, 2**63 - 1, 2**64 - 1, -1, 1.5, "4", None]
    for v in big:
        model("count-%s" % v, set_path(base, ["accessors", 0, "count"], v), "2" if v not in (0, 1, 5) else "any",
              "count", "POSITION accessor count %r" % (v,))
    for v in [2**31 - 1, 2**32 + 6, 2**62, -6]:
        model("icount-%s" % v, set_path(base, ["accessors", 3, "count"], v), "2", "count", "indices count %r" % (v,))
    for v in [1, 2, 3, 4, 4000, 2**31, 2**63 - 1, -4]:  # tinygltf ignores a negative byteOffset (reads it as 0)
        model("aoffset-%s" % v, set_path(base, ["accessors", 0, "byteOffset"], v), "2" if v >= 4 else "any",
              "count", "accessor byteOffset %r" % (v,))
    for field, vals in [("byteOffset", [1, 140, 169, 2**32, 2**64 - 1, -48]), ("byteLength", [0, 47, 169, 2**31, 2**64 - 1]),
                        ("byteStride", [1, 3, 4, 8, 12, 16, 252, 256, 2**31, -12])]:
        for v in vals:
            model("view-%s-%s" % (field, v), set_path(base, ["bufferViews", 0, field], v), "any", "count",
                  "bufferView 0 %s %r" % (field, v))
    for v in [0, 1, 139, 169, 10**12, 2**64 - 1, -1]:
        model("blen-%s" % v, set_path(base, ["buffers", 0, "byteLength"], v), "any" if v == 169 else "2", "count",
              "buffer byteLength %r" % (v,))
    for v in [0, 3, 5, 2**31, -1]:
        model("sparse-count-%s" % v, set_path(quad_doc(sparse=True), ["accessors", 0, "sparse", "count"], v),
              "any" if v == 3 else "2", "count", "sparse count %r" % (v,))
    bad_sparse_bin = qb[:140] + struct.pack("<2H", 2, 4000) + qb[144:]
    model("sparse-index-range", quad_doc(sparse=True), "2", "count", "sparse index 4000 >= count 4",
          {"quad.bin": bad_sparse_bin})
    for v in [4, 5, 65535]:
        b = qb[:128] + struct.pack("<6H", 0, 1, 2, 0, 2, v) + qb[140:]
        model("index-%d" % v, base, "2", "count", "index value %d >= vertex count 4" % v, {"quad.bin": b})
    for ct in [5120, 5121, 5122, 5125, 5130, 0, 9999]:
        model("ctype-%d" % ct, set_path(base, ["accessors", 0, "componentType"], ct), "any", "count",
              "POSITION componentType %d" % ct)
    for t in ["SCALAR", "VEC2", "VEC4", "MAT2", "MAT3", "MAT4", "FOO", 3]:
        model("type-%s" % t, set_path(base, ["accessors", 0, "type"], t), "any", "count", "POSITION type %r" % (t,))
    many = copy.deepcopy(base)
    many["accessors"] += [dict(base["accessors"][1]) for _ in range(100000)]
    model("accessors-100k", many, "any", "count", "100 000 accessors")
    wide = copy.deepcopy(base)
    wide["meshes"][0]["primitives"] = [dict(base["meshes"][0]["primitives"][0]) for _ in range(20000)]
    model("primitives-20k", wide, "any", "count", "20 000 primitives of one mesh")

    # ---- node graphs
    def nodes(ns, roots=(0,)):
        d = copy.deepcopy(base)
        d["nodes"] = ns
        d["scenes"] = [{"nodes": list(roots)}]
        return d
    model("cycle-self", nodes([{"children": [0], "mesh": 0}]), "2", "cycle", "a node that is its own child")
    model("cycle-two", nodes([{"children": [1]}, {"children": [0], "mesh": 0}]), "2", "cycle", "0 -> 1 -> 0")
    model("cycle-three", nodes([{"children": [1]}, {"children": [2]}, {"children": [1], "mesh": 0}]), "2", "cycle",
          "0 -> 1 -> 2 -> 1")
    noscene = nodes([{"children": [1], "mesh": 0}, {"children": [0]}])
    del noscene["scenes"], noscene["scene"]
    model("cycle-no-roots", noscene, "2", "cycle", "no scene, every node has a parent")
    model("chain-200", nodes([{"children": [i + 1]} for i in range(199)] + [{"mesh": 0}]), "0", "cycle",
          "a 200-deep chain (within the depth limit)")
    model("chain-100k", nodes([{"children": [i + 1]} for i in range(99999)] + [{"mesh": 0}]), "2", "cycle",
          "a 100 000-deep chain")
    model("dag-2^40", nodes([{"children": [i + 1, i + 1]} for i in range(40)] + [{"mesh": 0}]), "2", "cycle",
          "each node twice the child of the last: 2^40 instances")
    model("dag-2^12", nodes([{"children": [i + 1, i + 1]} for i in range(12)] + [{"mesh": 0}]), "0", "cycle",
          "4096 instances of one mesh")
    for v in [-1, 2, 2**31, "0"]:
        model("child-%s" % v, nodes([{"children": [v], "mesh": 0}]), "2" if v != "0" else "any", "cycle",
              "child index %r" % (v,))
    for v in [-2, 1, 2**31]:
        model("scene-%s" % v, set_path(base, ["scene"], v), "2", "cycle", "default scene %r" % (v,))
        model("root-%s" % v, set_path(base, ["scenes", 0, "nodes"], [v]), "2" if v != 1 else "any", "cycle",
              "scene root %r" % (v,))
    model("mesh-index-5", set_path(base, ["nodes", 1, "mesh"], 5), "2", "cycle", "node refers to mesh 5")
    for key, v in [("matrix", [1] * 15), ("matrix", [1e308] * 16), ("scale", [1e39, 0, -1e39]), ("rotation", [0, 0, 0, 0]),
                   ("translation", [1, 2]), ("scale", [0, 0, 0]), ("matrix", [0] * 16)]:
        model("xform-%s-%d" % (key, len(c.rows)), set_path(base, ["nodes", 1, key], v), "any", "cycle",
              "node %s %s" % (key, json.dumps(v)[:40]))

    # ---- URIs: escapes (must be refused and never opened) and other bad URIs
    decoy = c.decoy
    escapes = [("dotdot", "../../decoy.bin"), ("dotdot-deep", "../../../../../../../../" + decoy.lstrip("/")),
               ("absolute", decoy), ("double-slash", "/" + decoy), ("backslash", "..\\..\\decoy.bin"),
               ("pct-dotdot", "%2e%2e/%2E%2E/decoy.bin"), ("pct-slash", "..%2F..%2Fdecoy.bin"),
               ("inner-escape", "sub/../../../decoy.bin"), ("dot-escape", "./../../decoy.bin"),
               ("file-scheme", "file://" + decoy), ("file-rel", "file:../../decoy.bin"),
               ("http", "http://127.0.0.1:9/decoy.bin"), ("https", "https://example.invalid/decoy.bin"),
               ("plus-space", "..+/decoy.bin"), ("tilde", "~/decoy.bin"), ("env-var", "$HOME/decoy.bin"),
               ("nul", "quad.bin%00../../decoy.bin"), ("empty", ""), ("dot", "."), ("slash", "/"),
               ("long", "a/" * 3000 + "quad.bin"), ("proc", "/proc/self/environ"), ("dev-zero", "/dev/zero"),
               ("etc-passwd", "../../../../../../../../etc/passwd")]
    for name, uri in escapes:
        model("uri-buf-" + name, set_path(base, ["buffers", 0, "uri"], uri), "2", "uri", "buffer URI " + uri[:60],
              {"sub/x": b""})
        model("uri-img-" + name, set_path(base, ["images", 0, "uri"], uri.replace("decoy.bin", "decoy.png")), "2",
              "uri", "roughness image URI " + uri[:60], {"sub/x": b""})
    model("uri-symlink", set_path(base, ["buffers", 0, "uri"], "link.bin"), "2", "uri",
          "buffer is a symlink to ../../decoy.bin", links={"link.bin": "../../decoy.bin"})
    model("uri-symlink-abs", set_path(base, ["buffers", 0, "uri"], "link.bin"), "2", "uri",
          "buffer is a symlink to the decoy's absolute path", links={"link.bin": decoy})
    model("uri-symlink-dir", set_path(base, ["buffers", 0, "uri"], "up/decoy.bin"), "2", "uri",
          "a folder symlink up/ -> ../.. inside the model folder", links={"up": "../.."})
    model("uri-symlink-img", base, "any", "uri", "roughness image is a symlink to the decoy PNG",
          links={"rough.png": "../../decoy.png"}, omit=("rough.png",))
    model("uri-symlink-loop", set_path(base, ["buffers", 0, "uri"], "loop.bin"), "2", "uri", "a symlink loop",
          links={"loop.bin": "loop.bin"})
    model("uri-dangling", set_path(base, ["buffers", 0, "uri"], "gone.bin"), "2", "uri", "a dangling symlink",
          links={"gone.bin": "nowhere/gone.bin"})
    model("uri-fifo", set_path(base, ["buffers", 0, "uri"], "pipe.bin"), "2", "uri", "buffer URI names a FIFO",
          fifos=["pipe.bin"])
    model("uri-fifo-img", set_path(base, ["images", 0, "uri"], "pipe.png"), "any", "uri", "image URI names a FIFO",
          fifos=["pipe.png"])
    model("uri-directory", set_path(base, ["buffers", 0, "uri"], "sub"), "2", "uri", "buffer URI names a folder",
          dirs=["sub"])
    model("uri-missing", set_path(base, ["buffers", 0, "uri"], "missing.bin"), "2", "uri", "missing buffer file")
    for name, uri in [("b64-bad", "data:application/octet-stream;base64,@@@@"),
                      ("b64-short", "data:application/octet-stream;base64," + base64.b64encode(qb[:100]).decode()),
                      ("no-comma", "data:application/octet-stream;base64"), ("empty-data", "data:")]:
        model("uri-" + name, set_path(base, ["buffers", 0, "uri"], uri), "2", "uri", "data URI " + uri[:50])
    model("uri-mime", set_path(base, ["buffers", 0, "uri"], "data:text/plain;base64," + base64.b64encode(qb).decode()),
          "any", "uri", "buffer data URI with a text/plain type (tinygltf accepts it)")
    model("uri-img-data-bad", set_path(base, ["images", 0, "uri"], "data:image/png;base64,!!!!"), "any", "uri",
          "image data URI with bad base64")
    c.add("model", "model-is-fifo", "model.gltf", {}, "2", "uri", "the model file itself is a FIFO", fifos=["model.gltf"])
    c.add("model", "model-is-dir", "model.gltf", {"model.gltf/x": b""}, "2", "uri", "the model path is a folder")
    c.add("model", "model-to-dev-zero", "model.glb", {}, "2", "uri", "the model is a symlink to /dev/zero",
          links={"model.glb": "/dev/zero"})
    c.add("model", "model-empty", "model.gltf", {"model.gltf": b""}, "2", "truncation", "an empty .gltf")

    # ---- roughness images inside models
    for name, img in [("huge-ihdr", rough[:16] + struct.pack(">II", 100000, 100000) + rough[24:]),
                      ("zero-ihdr", rough[:16] + struct.pack(">II", 0, 0) + rough[24:]),
                      ("bad-crc", rough[:29] + b"\0\0\0\0" + rough[33:]), ("grey16", png_bytes(3, 2, 1, 16)),
                      ("rgba", png_bytes(5, 3, 4)), ("grey-alpha", png_bytes(2, 2, 2)),
                      ("bitdepth-3", rough[:24] + b"\x03" + rough[25:]), ("colortype-9", rough[:25] + b"\x09" + rough[26:]),
                      ("large-1k", png_bytes(1024, 1024, 1)),
                      ("jpeg-garbage", b"\xff\xd8\xff\xe0" + bytes(range(256)) * 4), ("text", b"not an image\n"),
                      ("gif", b"GIF89a" + bytes(40))]:
        model("img-" + name, base, "any", "image", "roughness image: " + name, {"rough.png": img})
    for v in [99, -1, 2**31, "x"]:
        model("img-view-%s" % v, set_path(glb_doc, ["images", 0, "bufferView"], v), "any", "image",
              "image bufferView %r" % (v,))
    big_view = copy.deepcopy(glb_doc)
    big_view["bufferViews"][6]["byteLength"] = 2**40
    c.add("model", "img-view-huge", "model.glb", {"model.glb": glb_bytes(big_view, glb_bin + rough)}, "2", "image",
          "image bufferView byteLength 2^40")
    for path, v, what in [(["textures", 0, "source"], 7, "texture source 7"), (["textures", 0, "sampler"], 7, "sampler 7"),
                          (["materials", 0, "pbrMetallicRoughness", "metallicRoughnessTexture", "index"], 9,
                           "texture index 9"),
                          (["materials", 0, "pbrMetallicRoughness", "roughnessFactor"], -3, "roughnessFactor -3"),
                          (["materials", 0, "pbrMetallicRoughness", "roughnessFactor"], 1e300, "roughnessFactor 1e300"),
                          (["materials", 0, "pbrMetallicRoughness", "roughnessFactor"], "x", "roughnessFactor 'x'"),
                          (["samplers", 0, "wrapS"], 12345, "wrapS 12345"), (["meshes", 0, "primitives", 0, "material"], 4,
                                                                             "material 4"),
                          (["images", 0, "uri"], DELETE, "image without uri or bufferView")]:
        model("mat-%d" % len(c.rows), set_path(base, path, v), "any", "image", what)

    # ---- structure: types and references
    for path, v, what in [([], None, "JSON null"), ([], [], "JSON array root"), (["asset"], DELETE, "no asset"),
                          (["asset", "version"], "1.0", "asset version 1.0"), (["meshes"], {}, "meshes is an object"),
                          (["meshes", 0, "primitives"], [], "no primitives"),
                          (["meshes", 0, "primitives", 0, "attributes"], {}, "no attributes"),
                          (["meshes", 0, "primitives", 0, "mode"], 99, "mode 99"),
                          (["meshes", 0, "primitives", 0, "mode"], 0, "points"),
                          (["meshes", 0, "primitives", 0, "mode"], 5, "triangle strip"),
                          (["meshes", 0, "primitives", 0, "mode"], 6, "triangle fan"),
                          (["meshes", 0, "primitives", 0, "indices"], 0, "POSITION accessor as indices"),
                          (["meshes", 0, "primitives", 0, "attributes", "POSITION"], 3, "indices accessor as POSITION"),
                          (["meshes", 0, "primitives", 0, "attributes", "NORMAL"], 2, "VEC2 as NORMAL"),
                          (["meshes", 0, "primitives", 0, "attributes", "POSITION"], 77, "POSITION accessor 77"),
                          (["accessors", 0, "bufferView"], 99, "accessor bufferView 99"),
                          (["accessors", 0, "bufferView"], -7, "accessor bufferView -7"),
                          (["bufferViews", 0, "buffer"], 3, "bufferView buffer 3"),
                          (["extensionsRequired"], ["KHR_draco_mesh_compression"], "a required extension"),
                          (["extensionsRequired"], "KHR_x", "extensionsRequired is a string"),
                          (["nodes", 1, "mesh"], "0", "mesh index as a string"), (["accessors", 0, "min"], ["a"], "min ['a']")]:
        d = v if path == [] else set_path(base, path, v)
        model("struct-%d" % len(c.rows), d, "any", "structure", what)
    deep = b'{"asset":{"version":"2.0","extras":' + b'[' * 100000 + b']' * 100000 + b'}}'
    model("deep-extras", deep, "2", "structure", "extras nested 100 000 deep")
    deep_obj = b'{"asset":{"version":"2.0"},"extras":' + b'{"a":' * 20000 + b'1' + b'}' * 20000 + b'}'
    model("deep-objects", deep_obj, "2", "structure", "objects nested 20 000 deep")
    model("utf8-garbage", b'{"asset":{"version":"2.0\xff\xfe"},"scenes":[{"nodes":[]}]}', "any", "structure",
          "invalid UTF-8 in a string")
    model("bom", b"\xef\xbb\xbf" + txt(base), "any", "structure", "UTF-8 byte order mark")
    model("numbers-huge", txt(base).replace(b'"count": 4', b'"count": 1e999'), "any", "structure", "count 1e999")
    material_cases(c, base, qb, model)


def material_docs(base, qb):
    """The quad with TANGENT (accessor 4, bufferView 6 after the sparse views), a normal map (image 1,
    normal.png) and a base colour (image 2, base.png, read with --tint basecolor only); the quad in
    KHR_mesh_quantization formats. Returns (doc, buffer, quantized doc, its buffer)."""
    tan_bin = qb + b"".join(struct.pack("<4f", 1, 0, 0, 1) for _ in range(4))
    mat = copy.deepcopy(base)
    mat["buffers"][0]["byteLength"] = len(tan_bin)
    mat["bufferViews"].append({"buffer": 0, "byteOffset": len(qb), "byteLength": 64, "target": 34962})
    mat["accessors"].append({"bufferView": 6, "componentType": 5126, "count": 4, "type": "VEC4"})
    mat["meshes"][0]["primitives"][0]["attributes"]["TANGENT"] = 4
    mat["materials"][0]["normalTexture"] = {"index": 1, "scale": 0.8}
    mat["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 2}
    mat["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = [0.9, 0.5, 0.2, 1.0]
    mat["textures"] += [{"source": 1, "sampler": 0}, {"source": 2}]
    mat["images"] += [{"uri": "normal.png"}, {"uri": "base.png"}]
    # SHORT positions (half size, under a node scale of 2), BYTE normals, USHORT texture coordinates.
    qbin = b"".join(struct.pack("<3h2x", *p) for p in [(-16384, -16384, 0), (16384, -16384, 0), (16384, 16384, 0),
                                                       (-16384, 16384, 0)])  # 0..32
    qbin += b"".join(struct.pack("<3bx", 0, 0, 127) for _ in range(4))       # 32..48
    qbin += b"".join(struct.pack("<2H", *t) for t in [(0, 0), (65535, 0), (65535, 65535), (0, 65535)])  # 48..64
    qbin += struct.pack("<6H", 0, 1, 2, 0, 2, 3)                              # 64..76
    qdoc = copy.deepcopy(base)
    qdoc["extensionsUsed"] = ["KHR_mesh_quantization"]
    qdoc["extensionsRequired"] = ["KHR_mesh_quantization"]
    qdoc["nodes"][1]["scale"] = [2, 2, 2]
    qdoc["buffers"][0]["byteLength"] = len(qbin)
    qdoc["bufferViews"] = [{"buffer": 0, "byteOffset": 0, "byteLength": 32, "byteStride": 8},
                           {"buffer": 0, "byteOffset": 32, "byteLength": 16, "byteStride": 4},
                           {"buffer": 0, "byteOffset": 48, "byteLength": 16},
                           {"buffer": 0, "byteOffset": 64, "byteLength": 12}]
    qdoc["accessors"] = [{"bufferView": 0, "componentType": 5122, "normalized": True, "count": 4, "type": "VEC3"},
                         {"bufferView": 1, "componentType": 5120, "normalized": True, "count": 4, "type": "VEC3"},
                         {"bufferView": 2, "componentType": 5123, "normalized": True, "count": 4, "type": "VEC2"},
                         {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"}]
    return mat, tan_bin, qdoc, qbin


TRANSFORM = {"KHR_texture_transform": {"offset": [0.5, -1], "rotation": 1.2, "scale": [3, -2]}}


def with_transforms(mat):
    d = copy.deepcopy(mat)
    m = d["materials"][0]
    for slot in (m["normalTexture"], m["pbrMetallicRoughness"]["baseColorTexture"],
                 m["pbrMetallicRoughness"]["metallicRoughnessTexture"]):
        slot["extensions"] = copy.deepcopy(TRANSFORM)
    d["extensionsUsed"] = ["KHR_texture_transform"]
    d["extensionsRequired"] = ["KHR_texture_transform"]
    return d


def material_cases(c, base, qb, model):
    """Normal maps, tangents, base colour, KHR_texture_transform, KHR_mesh_quantization (group material).
    Bit flips use their own generator, so the other groups' cases keep their bytes."""
    rng = random.Random(c.rng.random())
    nmap = png_bytes(4, 4)
    mat, tan_bin, qdoc, qbin = material_docs(base, qb)
    mfiles = {"quad.bin": tan_bin, "normal.png": nmap, "base.png": png_bytes(3, 5, 4)}
    tint = "--tint basecolor"

    def flips(data, n, lo, hi, bits):
        out = []
        for _ in range(n):
            b = bytearray(data)
            for _ in range(bits):
                b[rng.randrange(lo, hi)] ^= 1 << rng.randrange(8)
            out.append(bytes(b))
        return out

    model("mat-seed", mat, "0", "material", "normal map, TANGENT, base colour (tinted)", mfiles, flags=tint)
    model("mat-seed-generated", set_path(mat, ["meshes", 0, "primitives", 0, "attributes", "TANGENT"], DELETE), "0",
          "material", "normal map, tangents generated", mfiles)
    model("mat-seed-transform", with_transforms(mat), "0", "material", "KHR_texture_transform on every slot", mfiles,
          flags=tint)
    for i, bad in enumerate([{"offset": [1e308, 1e308]}, {"rotation": "x"}, {"scale": [0, 0]}, {"scale": 3},
                             {"texCoord": 2**40}, {"texCoord": -1}, [], {"offset": [1, 2, 3]}]):
        d = set_path(mat, ["materials", 0, "normalTexture", "extensions"], {"KHR_texture_transform": bad})
        model("mat-transform-%d" % i, d, "0", "material", "bad KHR_texture_transform %s (ignored)" % json.dumps(bad),
              mfiles)
    # TANGENT accessors and normalTexture references: wrong formats, counts, bounds, indices, values.
    for i, (path, v, what) in enumerate([
            (["accessors", 4, "type"], "VEC3", "TANGENT VEC3"), (["accessors", 4, "componentType"], 5121, "TANGENT ubyte"),
            (["accessors", 4, "count"], 3, "TANGENT count 3 of 4"), (["accessors", 4, "count"], 2**31, "TANGENT count 2^31"),
            (["accessors", 4, "byteOffset"], 4, "TANGENT past its view"),
            (["bufferViews", 6, "byteOffset"], 2**32, "TANGENT view offset 2^32"),
            (["meshes", 0, "primitives", 0, "attributes", "TANGENT"], 99, "TANGENT accessor 99"),
            (["materials", 0, "normalTexture", "index"], 9, "normalTexture index 9"),
            (["materials", 0, "normalTexture", "scale"], 1e300, "normalTexture scale 1e300"),
            (["materials", 0, "normalTexture", "scale"], "x", "normalTexture scale 'x'"),
            (["materials", 0, "normalTexture", "texCoord"], 3, "normalTexture TEXCOORD_3"),
            (["textures", 1, "source"], 9, "normal texture source 9"),
            (["meshes", 0, "primitives", 0, "attributes", "TEXCOORD_0"], DELETE, "normal map without TEXCOORD_0")]):
        model("mat-tangent-%d" % i, set_path(mat, path, v), "any", "material", what, mfiles)
    nan_tan = qb + b"".join(struct.pack("<4f", *t) for t in [(0, 0, 0, 1), (float("nan"), 0, 0, 1),
                                                             (float("inf"), 1, 0, -1), (0, 0, 1, 0)])
    model("mat-tangent-values", mat, "0", "material", "zero, NaN, Inf and normal-parallel TANGENTs (repaired)",
          dict(mfiles, **{"quad.bin": nan_tan}))
    for i, b in enumerate(flips(tan_bin, 6, len(qb), len(tan_bin), 3)):
        model("mat-tangent-flip-%d" % i, mat, "0", "material", "TANGENT bytes with flipped bits",
              dict(mfiles, **{"quad.bin": b}))
    # Normal maps and base colours as images: the same checks as roughness textures; only used ones opened.
    for name, img in [("cut", nmap[:40]), ("huge-ihdr", nmap[:16] + struct.pack(">II", 100000, 100000) + nmap[24:]),
                      ("text", b"not an image\n"), ("grey16", png_bytes(3, 2, 1, 16)), ("grey-alpha", png_bytes(2, 2, 2))]:
        model("mat-normal-" + name, mat, "any", "material", "normal map: " + name, dict(mfiles, **{"normal.png": img}))
        model("mat-base-" + name, mat, "any", "material", "base colour (tinted): " + name,
              dict(mfiles, **{"base.png": img}), flags=tint)
    model("mat-base-unused", mat, "0", "material", "a broken base colour is never opened without the tint",
          dict(mfiles, **{"base.png": b"garbage"}))
    model("mat-normal-unused", mat, "0", "material", "a broken normal map is never opened with --no-normal-maps",
          dict(mfiles, **{"normal.png": b"garbage"}), flags="--no-normal-maps")
    for name, uri in [("dotdot", "../../decoy.png"), ("absolute", os.path.join(c.root, "decoy.png"))]:
        model("mat-uri-normal-" + name, set_path(mat, ["images", 1, "uri"], uri), "2", "uri", "normal map URI " + uri,
              mfiles)
        model("mat-uri-base-" + name, set_path(mat, ["images", 2, "uri"], uri), "2", "uri",
              "base colour URI (tinted) " + uri, mfiles, flags=tint)
    for i, (v, what) in enumerate([([2, -1, 0.5, 1], "factor out of range"), ([1, 1], "factor of 2 values"),
                                   ("red", "factor a string")]):
        model("mat-base-factor-%d" % i, set_path(mat, ["materials", 0, "pbrMetallicRoughness", "baseColorFactor"], v),
              "any", "material", "base colour: " + what, mfiles, flags=tint)
    model("mat-base-index", set_path(mat, ["materials", 0, "pbrMetallicRoughness", "baseColorTexture", "index"], 7),
          "2", "material", "base colour texture 7 (tinted)", mfiles, flags=tint)
    # KHR_mesh_quantization: valid; without the extension; formats it does not allow; flipped bytes.
    qfiles = {"quad.bin": qbin}
    model("quant-seed", qdoc, "0", "material", "KHR_mesh_quantization quad", qfiles)
    model("quant-undeclared", set_path(set_path(qdoc, ["extensionsUsed"], DELETE), ["extensionsRequired"], DELETE), "2",
          "material", "quantized attributes without the extension", qfiles)
    for i, (path, v, what) in enumerate([(["accessors", 1, "normalized"], False, "NORMAL BYTE not normalized"),
                                         (["accessors", 0, "componentType"], 5125, "POSITION UNSIGNED_INT"),
                                         (["accessors", 0, "byteOffset"], 8, "POSITION past its view"),
                                         (["accessors", 2, "count"], 5, "TEXCOORD count 5 of 4")]):
        model("quant-%d" % i, set_path(qdoc, path, v), "2", "material", what, qfiles)
    for i, b in enumerate(flips(qbin, 6, 0, len(qbin), 3)):
        model("quant-flip-%d" % i, qdoc, "any", "material", "quantized buffer with flipped bits", {"quad.bin": b})


def env_cases(c, root):
    small_rle, small_flat = hdr_bytes(32, 16), hdr_bytes(16, 8, rle=False)
    c.add("env", "seed-hdr-rle", "env.hdr", {"env.hdr": small_rle}, "0", "seed", "32x16 RLE Radiance")
    c.add("env", "seed-hdr-flat", "env.hdr", {"env.hdr": small_flat}, "0", "seed", "16x8 flat Radiance")
    exrs = {"no": Exr(16, 8, compression=Exr.NO), "rle": Exr(16, 8, compression=Exr.RLE),
            "zips": Exr(16, 8, compression=Exr.ZIPS), "zip": Exr(24, 20, ("A", "B", "G", "R"), compression=Exr.ZIP),
            "float": Exr(16, 8, pixel_type=2, compression=Exr.ZIP), "tiled": Exr(24, 12, compression=Exr.ZIP, tile=(8, 8)),
            "grey": Exr(16, 8, ("Y",), compression=Exr.NO)}
    blobs = {k: e.bytes() for k, e in exrs.items()}
    for k, b in blobs.items():
        c.add("env", "seed-exr-" + k, "env.exr", {"env.exr": b}, "0", "seed", "valid EXR (%s)" % k)

    # ---- Radiance headers
    hdr_heads = [
        ("no-magic", b"FORMAT=32-bit_rle_rgbe\n\n", None, "2"), ("rgbe-magic", b"#?RGBE\nFORMAT=32-bit_rle_rgbe\n\n", None, "any"),
        ("xyze", b"#?RADIANCE\nFORMAT=32-bit_rle_xyze\n\n", None, "any"), ("no-format", b"#?RADIANCE\n\n", None, "any"),
        ("bad-format", b"#?RADIANCE\nFORMAT=24-bit\n\n", None, "any"),
        ("exposure-0", b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\nEXPOSURE=0\n\n", None, "any"),
        ("exposure-neg", b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\nEXPOSURE=-1e300\n\n", None, "any"),
        ("no-blank", b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n", None, "2"),
        ("long-line", b"#?RADIANCE\n#" + b"x" * 100000 + b"\nFORMAT=32-bit_rle_rgbe\n\n", None, "2"),
        ("crlf", b"#?RADIANCE\r\nFORMAT=32-bit_rle_rgbe\r\n\r\n", None, "any"),
    ]
    for name, head, res, expect in hdr_heads:
        c.add("env", "hdr-" + name, "env.hdr", {"env.hdr": hdr_bytes(32, 16, header=head, resolution=res)}, expect,
              "header", "Radiance header: " + name)
    for res, expect in [(b"-Y 0 +X 0\n", "2"), (b"-Y -16 +X 32\n", "2"), (b"-Y 16 +X 99999999\n", "2"),
                        (b"-Y 4294967312 +X 32\n", "2"), (b"+X 32 -Y 16\n", "any"), (b"-Y 16 -X 32\n", "any"),
                        (b"+Y 16 +X 32\n", "any"), (b"-Y 16 +X 32 junk\n", "2"), (b"-Y 16\n", "2"),
                        (b"-Y 17 +X 32\n", "2"), (b"-Y 16 +X 33\n", "2"), (b"-Y 16 +X 31\n", "any"),
                        (b"-Y 16384 +X 16384\n", "2"), (b"-Y 8 +X 16\n", "any"), (b"-Y 16 +X 32", "2")]:
        c.add("env", "hdr-res-%d" % len(c.rows), "env.hdr", {"env.hdr": hdr_bytes(32, 16, resolution=res)}, expect,
              "header", "resolution line %r on 32x16 data" % res)
    start = small_rle.index(b"\n-Y") + len(b"\n-Y 16 +X 32\n")
    for name, patch in [("rle-count-0", (start + 4, b"\x00")), ("rle-run-over", (start + 4, b"\xff")),
                        ("rle-width", (start + 2, b"\x01")), ("rle-marker", (start, b"\x02\x03"))]:
        at, data = patch
        b = small_rle[:at] + data + small_rle[at + len(data):]
        c.add("env", "hdr-" + name, "env.hdr", {"env.hdr": b}, "any", "header", "RLE scanline: " + name)
    for n in c.cut_points(len(small_rle), 14, (0, 1, 2, 10, start - 1, start, start + 3, start + 5, len(small_rle) - 1)):
        c.add("env", "cut-hdr-%d" % n, "env.hdr", {"env.hdr": small_rle[:n]}, "2", "truncation",
              "RLE .hdr cut to %d of %d bytes" % (n, len(small_rle)))
    for i, b in enumerate(c.flips(small_rle, 12, bits=1) + c.flips(small_rle, 6, 0, start, 3) +
                          c.flips(small_flat, 5, bits=4)):
        c.add("env", "flip-hdr-%d" % i, "env.hdr", {"env.hdr": b}, "any", "bitflip", ".hdr with flipped bits")

    # ---- OpenEXR headers
    base = blobs["zip"]
    scan = blobs["no"]
    win = lambda *v: struct.pack("<iiii", *v)
    mut = [("window-huge", replace_attr(base, "dataWindow", "box2i", win(0, 0, 2**31 - 1, 19)), "2"),
           ("window-inverted", replace_attr(base, "dataWindow", "box2i", win(0, 0, 23, -5)), "2"),
           ("window-min-max", replace_attr(base, "dataWindow", "box2i", win(-2**31, -2**31, 2**31 - 1, 2**31 - 1)), "2"),
           ("window-offset", replace_attr(base, "dataWindow", "box2i", win(100, 100, 123, 119)), "any"),
           ("window-tall", replace_attr(base, "dataWindow", "box2i", win(0, 0, 23, 16383)), "2"),
           ("display-huge", replace_attr(base, "displayWindow", "box2i", win(0, 0, 2**31 - 1, 2**31 - 1)), "any"),
           ("attr-size-huge", replace_attr(base, "dataWindow", "box2i", size=1500000000), "2"),
           ("attr-size-neg", replace_attr(base, "dataWindow", "box2i", size=-16), "2"),
           ("attr-size-zero", replace_attr(base, "compression", "compression", size=0), "any"),
           ("compression-99", replace_attr(base, "compression", "compression", b"\x63"), "2"),
           ("compression-piz-claim", replace_attr(base, "compression", "compression", b"\x04"), "2"),
           ("compression-dwaa-claim", replace_attr(base, "compression", "compression", b"\x08"), "2"),
           ("compression-none-claim", replace_attr(base, "compression", "compression", b"\x00"), "2"),
           ("lineorder-7", replace_attr(base, "lineOrder", "lineOrder", b"\x07"), "any"),
           ("no-channels", replace_attr(base, "channels", "chlist", b"\0"), "2"),
           ("chan-type-7", replace_attr(base, "channels", "chlist", b"R\0" + struct.pack("<iB3xii", 7, 0, 1, 1) + b"\0"), "2"),
           ("chan-sampling-0", replace_attr(base, "channels", "chlist", b"R\0" + struct.pack("<iB3xii", 1, 0, 0, 0) + b"\0"), "2"),
           ("chan-sampling-3", replace_attr(base, "channels", "chlist", b"R\0" + struct.pack("<iB3xii", 1, 0, 3, 3) + b"\0"), "2"),
           ("chan-2000", replace_attr(base, "channels", "chlist",
                                      b"".join(b"c%04d\0" % i + struct.pack("<iB3xii", 1, 0, 1, 1) for i in range(2000)) + b"\0"),
            "2"),
           ("chan-unterminated", replace_attr(base, "channels", "chlist", b"R" * 40), "2"),
           ("version-3", base[:4] + b"\x03" + base[5:], "2"), ("flag-deep", base[:5] + b"\x08" + base[6:], "2"),
           ("flag-multipart", base[:5] + b"\x10" + base[6:], "2"), ("flag-tiled", base[:5] + b"\x02" + base[6:], "2"),
           ("flag-longnames", base[:5] + b"\x04" + base[6:], "any"),
           ("bad-magic", b"\x76\x2f\x31\x02" + base[4:], "2"),
           ("offset-past-end", None, "2"), ("offset-zero", None, "any"), ("chunk-size-huge", None, "2"),
           ("chunk-size-neg", None, "2"), ("chunk-y-wrong", None, "2"),
           ("extra-attr-huge-string", None, "any"),
           ]
    head_len = len(exrs["zip"].header())
    nchunks = 2
    table_end = head_len + 8 * nchunks
    for name, blob, expect in mut:
        if blob is None:
            b = bytearray(base)
            if name == "offset-past-end":
                b[head_len:head_len + 8] = struct.pack("<Q", 10**12)
            elif name == "offset-zero":
                b[head_len:table_end] = bytes(8 * nchunks)
            elif name == "chunk-size-huge":
                b[table_end + 4:table_end + 8] = struct.pack("<i", 2**31 - 1)
            elif name == "chunk-size-neg":
                b[table_end + 4:table_end + 8] = struct.pack("<i", -100)
            elif name == "chunk-y-wrong":
                b[table_end:table_end + 4] = struct.pack("<i", 5000)
            else:
                e = Exr(24, 20, ("A", "B", "G", "R"), compression=Exr.ZIP)
                e.extra = [("comments", "string", b"x" * 200000)]
                b = bytearray(e.bytes())
            blob = bytes(b)
        c.add("env", "exr-" + name, "env.exr", {"env.exr": blob}, expect, "header", "OpenEXR: " + name)
    tiled = blobs["tiled"]
    for name, desc, expect in [("tile-0", struct.pack("<IIB", 0, 0, 0), "2"), ("tile-huge", struct.pack("<IIB", 16187408, 16, 0), "2"),
                               ("tile-2^31", struct.pack("<IIB", 2**31, 2**31, 0), "2"), ("tile-mode-3", struct.pack("<IIB", 8, 8, 3), "2"),
                               ("tile-mipmap", struct.pack("<IIB", 8, 8, 1), "2"), ("tile-4", struct.pack("<IIB", 4, 4, 0), "2")]:
        c.add("env", "exr-" + name, "env.exr", {"env.exr": replace_attr(tiled, "tiles", "tiledesc", desc)}, expect,
              "header", "OpenEXR tiles: " + name)
    for k in ["zip", "tiled", "rle", "no"]:
        b = blobs[k]
        for n in c.cut_points(len(b), 8, (0, 4, 8, len(b) // 2, len(b) - 1)):
            c.add("env", "cut-exr-%s-%d" % (k, n), "env.exr", {"env.exr": b[:n]}, "2", "truncation",
                  "EXR (%s) cut to %d of %d bytes" % (k, n, len(b)))
        for i, f in enumerate(c.flips(b, 5, bits=1) + c.flips(b, 3, len(b) // 2, len(b), 8)):
            c.add("env", "flip-exr-%s-%d" % (k, i), "env.exr", {"env.exr": f}, "any", "bitflip", "EXR (%s) with flipped bits" % k)

    # ---- wrong extensions and odd files
    c.add("env", "hdr-is-exr", "env.hdr", {"env.hdr": base}, "any", "header", "an EXR named .hdr")
    c.add("env", "exr-is-hdr", "env.exr", {"env.exr": small_rle}, "2", "header", "a Radiance file named .exr")
    c.add("env", "png-env", "env.png", {"env.png": png_bytes(16, 8)}, "any", "header", "an 8-bit PNG as environment")
    c.add("env", "env-fifo", "env.hdr", {}, "2", "header", "the environment is a FIFO", fifos=["env.hdr"])
    c.add("env", "env-dir", "env.exr", {"env.exr/x": b""}, "2", "header", "the environment path is a folder")
    c.add("env", "env-to-dev-zero", "env.hdr", {}, "2", "header", "the environment is a symlink to /dev/zero",
          links={"env.hdr": "/dev/zero"})

    # ---- the real HDRIs: truncated and flipped (big files: a few of each)
    for p in [os.path.join(root, "tests", "data", "hdri", "courtyard.hdr"),
              os.path.join(root, "assets", "hdri", "studio.exr")]:
        name = os.path.basename(p)
        data = open(p, "rb").read()
        ext = os.path.splitext(name)[1]
        for n in c.cut_points(len(data), 4, (len(data) // 3,)):
            c.add("env", "cut-real-%s-%d" % (name, n), "env" + ext, {"env" + ext: data[:n]}, "2", "truncation",
                  "%s cut to %d of %d bytes" % (name, n, len(data)))
        for i, f in enumerate(c.flips(data, 2, 0, min(len(data), 4096), 2) + c.flips(data, 2, bits=16)):
            c.add("env", "flip-real-%s-%d" % (name, i), "env" + ext, {"env" + ext: f}, "any", "bitflip",
                  "%s with flipped bits" % name)


def shared_cases(c, root):
    """tests/data/bad and hard, each in a folder of its own (with its companion .bin); Box and Cube."""
    data_dir = os.path.join(root, "tests", "data")
    bad = os.path.join(data_dir, "bad")
    for sub, kind in [("gltf", "model"), ("hdr", "env")]:
        folder = os.path.join(bad, sub)
        companions = {n: open(os.path.join(folder, n), "rb").read() for n in sorted(os.listdir(folder))
                      if n.endswith(".bin")}
        for n in sorted(os.listdir(folder)):
            if n.endswith((".gltf", ".glb", ".hdr")):
                files = dict(companions) if kind == "model" else {}
                files[n] = open(os.path.join(folder, n), "rb").read()
                c.add(kind, "shared-bad-" + n, n, files, "2", "shared", "tests/data/bad/%s/%s" % (sub, n))
    hard = os.path.join(data_dir, "hard")
    for n, kind in [("nan-inf-negative.exr", "env"), ("nan-transform.gltf", "model")]:
        p = os.path.join(hard, n)
        c.add(kind, "shared-hard-" + n, n, {n: open(p, "rb").read()}, "0", "shared", "tests/data/hard/" + n)
    box = os.path.join(root, "assets", "gltf", "Box", "glTF-Binary", "Box.glb")
    data = open(box, "rb").read()
    for i, f in enumerate(c.flips(data, 8, bits=3)):
        c.add("model", "flip-Box.glb-%d" % i, "Box.glb", {"Box.glb": f}, "any", "bitflip", "Box.glb with flipped bits")
    cube = os.path.join(root, "assets", "gltf", "Cube", "glTF")
    files = {n: open(os.path.join(cube, n), "rb").read() for n in ["Cube.gltf", "Cube.bin", "Cube_MetallicRoughness.png"]}
    c.add("model", "shared-Cube", "Cube.gltf", files, "0", "seed", "Cube (its unused base colour PNG left out)")
    png = files["Cube_MetallicRoughness.png"]
    for i, f in enumerate(c.flips(png, 4, 8, len(png), 2)):
        g = dict(files)
        g["Cube_MetallicRoughness.png"] = f
        c.add("model", "flip-Cube-png-%d" % i, "Cube.gltf", g, "any", "bitflip", "Cube roughness PNG with flipped bits")


def seeds_only(out, root):
    """Small files for the fuzzers' seed corpora: out/gltf/* and out/image/*, prefixed with the
    fuzzers' selector byte (see tests/fuzz/fuzz_gltf.cpp and fuzz_image.cpp)."""
    os.makedirs(os.path.join(out, "gltf"), exist_ok=True)
    os.makedirs(os.path.join(out, "image"), exist_ok=True)
    qb, rough = quad_binary(), png_bytes(4, 4)
    base = quad_doc(buffer_uri="b.bin", image_uri="t.png")
    docs = {"quad": base, "sparse": quad_doc(sparse=True, buffer_uri="b.bin", image_uri="t.png"),
            "data-uri": quad_doc(buffer_uri="data:application/octet-stream;base64," + base64.b64encode(qb).decode(),
                                 image_uri="data:image/png;base64," + base64.b64encode(rough).decode()),
            "cycle": set_path(base, ["nodes"], [{"children": [1]}, {"children": [0], "mesh": 0}]),
            "escape": set_path(base, ["buffers", 0, "uri"], "../b.bin")}
    # Normal map, TANGENT, base colour, KHR_texture_transform, KHR_mesh_quantization: all in data: URIs (the
    # fuzzer writes the model file alone, and loads with normal maps and base colour on).
    b64 = lambda mime, data: "data:%s;base64,%s" % (mime, base64.b64encode(data).decode())
    mat, tan_bin, qdoc, qbin = material_docs(base, qb)
    mat["buffers"][0]["uri"] = b64("application/octet-stream", tan_bin)
    for i, img in enumerate([rough, png_bytes(4, 4), png_bytes(3, 5, 4)]):
        mat["images"][i]["uri"] = b64("image/png", img)
    docs["material"] = mat
    docs["material-generated"] = set_path(mat, ["meshes", 0, "primitives", 0, "attributes", "TANGENT"], DELETE)
    docs["material-transform"] = with_transforms(mat)
    qdoc["buffers"][0]["uri"] = b64("application/octet-stream", qbin)
    qdoc["images"][0]["uri"] = b64("image/png", rough)
    docs["quantized"] = qdoc
    for name, d in docs.items():
        with open(os.path.join(out, "gltf", name + ".gltf"), "wb") as f:
            f.write(b"\x00" + json.dumps(d).encode())
    glb_bin = qb + b"\0" * ((4 - len(qb) % 4) % 4)
    glb_doc = quad_doc(buffer_uri=None, image_view=True, bin_length=len(glb_bin) + len(rough))
    glb_doc["bufferViews"].append({"buffer": 0, "byteOffset": len(glb_bin), "byteLength": len(rough)})
    with open(os.path.join(out, "gltf", "quad.glb"), "wb") as f:
        f.write(b"\x01" + glb_bytes(glb_doc, glb_bin + rough))
    images = {"rle.hdr": (0, hdr_bytes(32, 16)), "flat.hdr": (0, hdr_bytes(8, 4, rle=False)),
              "zip.exr": (1, Exr(16, 8, compression=Exr.ZIP).bytes()), "no.exr": (1, Exr(8, 4, compression=Exr.NO).bytes()),
              "rle.exr": (1, Exr(8, 4, compression=Exr.RLE).bytes()),
              "tiled.exr": (1, Exr(16, 8, compression=Exr.ZIPS, tile=(8, 8)).bytes()),
              "float.exr": (1, Exr(8, 4, ("A", "B", "G", "R"), pixel_type=2, compression=Exr.ZIPS).bytes()),
              "grey.png": (2, png_bytes(4, 4, 1)), "rgba.png": (2, png_bytes(3, 3, 4))}
    for name, (selector, data) in images.items():
        with open(os.path.join(out, "image", name), "wb") as f:
            f.write(bytes([selector]) + data)
    for sub, folder, selector in [("gltf", "bad/gltf", None), ("image", "bad/hdr", 0), ("image", "hard", 1)]:
        d = os.path.join(root, "tests", "data", folder)
        for n in sorted(os.listdir(d)):
            if n.endswith((".txt", ".bin")) or (sub == "image" and not n.endswith((".hdr", ".exr"))):
                continue
            data = open(os.path.join(d, n), "rb").read()
            if len(data) > 20000:
                continue
            sel = selector if selector is not None else (1 if n.endswith(".glb") else 0)
            if sub == "image" and n.endswith(".exr"):
                sel = 1
            with open(os.path.join(out, sub, "shared-" + n), "wb") as f:
                f.write(bytes([sel]) + data)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out", help="output folder (emptied first)")
    ap.add_argument("--root", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."),
                    help="the source tree (its tests/data and assets/ are read)")
    ap.add_argument("--seed", type=int, default=20240613)
    ap.add_argument("--fuzz-seeds", action="store_true", help="write only the fuzzers' seed corpora (gltf/, image/)")
    a = ap.parse_args()
    shutil.rmtree(a.out, ignore_errors=True)
    os.makedirs(a.out)
    if a.fuzz_seeds:
        seeds_only(a.out, a.root)
        return
    c = Corpus(os.path.abspath(a.out), a.seed)
    gltf_cases(c)
    env_cases(c, a.root)
    shared_cases(c, a.root)
    c.write_manifest()
    print("make_corpus: %d cases in %s" % (len(c.rows), a.out))


if __name__ == "__main__":
    main()
